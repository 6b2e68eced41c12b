// Procedural meshes, tangents, UV atlas validation and the glTF round trip.
#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include <algorithm>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/mesh_thickness.h"
#include "scene/procedural_meshes.h"
#include "scene/scene_loader.h"
#include "test_scene_helpers.h"

using namespace scene;

namespace {

void expect_closed(const Mesh& mesh) {
    const auto use = scene_test::welded_edge_use(mesh);
    size_t bad = 0;
    for (const auto& [edge, n] : use) bad += n != 2;
    EXPECT_EQ(bad, 0u) << mesh.name << ": edges not shared by exactly two triangles";
}

double signed_volume(const Mesh& m) {
    double v6 = 0;
    for (size_t t = 0; t < m.indices.size(); t += 3)
        v6 += glm::dot(glm::dvec3(m.vertices[m.indices[t]].position),
                       glm::cross(glm::dvec3(m.vertices[m.indices[t + 1]].position), glm::dvec3(m.vertices[m.indices[t + 2]].position)));
    return v6 / 6.0;
}

// Number of UV charts: connected components over triangles sharing a vertex index (UV seams split
// vertices, so charts share none).
int uv_chart_count(const Mesh& m) {
    std::vector<uint32_t> parent(m.vertices.size());
    for (uint32_t i = 0; i < parent.size(); ++i) parent[i] = i;
    const auto find = [&](uint32_t x) { while (parent[x] != x) x = parent[x] = parent[parent[x]]; return x; };
    for (size_t t = 0; t < m.indices.size(); t += 3) {
        parent[find(m.indices[t + 1])] = find(m.indices[t]);
        parent[find(m.indices[t + 2])] = find(m.indices[t]);
    }
    std::set<uint32_t> roots;
    for (uint32_t i : m.indices) roots.insert(find(i));
    return int(roots.size());
}

void expect_unit_frames(const Mesh& m) {
    for (const Vertex& v : m.vertices) {
        ASSERT_NEAR(glm::length(v.normal), 1.0f, 1e-4f);
        ASSERT_NEAR(glm::length(glm::vec3(v.tangent)), 1.0f, 1e-4f);
        ASSERT_NEAR(glm::dot(v.normal, glm::vec3(v.tangent)), 0.0f, 1e-4f);
        ASSERT_TRUE(v.tangent.w == 1.0f || v.tangent.w == -1.0f);
    }
}

}  // namespace

TEST(SceneMeshes, BustIsClosedHeadSizedWithSeveralCharts) {
    const Mesh bust = make_bust(64);
    expect_closed(bust);
    EXPECT_GT(signed_volume(bust), 0.0) << "triangles must wind counter-clockwise seen from outside";
    EXPECT_GE(uv_chart_count(bust), 2);
    const float height = bust.bounds_max.y - bust.bounds_min.y;
    EXPECT_GT(height, 200.0f);
    EXPECT_LT(height, 260.0f);
    EXPECT_NO_THROW(validate_uv_atlas(bust, "bust"));
    for (const Vertex& v : bust.vertices) {
        ASSERT_GE(v.uv.x, 0.0f);
        ASSERT_LE(v.uv.x, 1.0f);
        ASSERT_GE(v.uv.y, 0.0f);
        ASSERT_LE(v.uv.y, 1.0f);
    }
    expect_unit_frames(bust);
    // Deterministic: the same resolution gives the same bytes.
    const Mesh again = make_bust(64);
    ASSERT_EQ(again.vertices.size(), bust.vertices.size());
    EXPECT_EQ(std::memcmp(again.vertices.data(), bust.vertices.data(), bust.vertices.size() * sizeof(Vertex)), 0);
}

TEST(SceneMeshes, BustAtlasHasGuttersAndNonUniformStretch) {
    const Mesh bust = make_bust(64);
    // Per-chart UV bounding boxes (charts = connected vertex sets; see uv_chart_count).
    std::vector<uint32_t> parent(bust.vertices.size());
    for (uint32_t i = 0; i < parent.size(); ++i) parent[i] = i;
    const auto find = [&](uint32_t x) { while (parent[x] != x) x = parent[x] = parent[parent[x]]; return x; };
    for (size_t t = 0; t < bust.indices.size(); t += 3) {
        parent[find(bust.indices[t + 1])] = find(bust.indices[t]);
        parent[find(bust.indices[t + 2])] = find(bust.indices[t]);
    }
    std::map<uint32_t, std::pair<glm::vec2, glm::vec2>> box;
    for (uint32_t i = 0; i < bust.vertices.size(); ++i) {
        auto [it, fresh] = box.try_emplace(find(i), bust.vertices[i].uv, bust.vertices[i].uv);
        it->second.first = glm::min(it->second.first, bust.vertices[i].uv);
        it->second.second = glm::max(it->second.second, bust.vertices[i].uv);
    }
    ASSERT_EQ(box.size(), 3u);  // head and neck, two ears
    const float gutter = 4.0f / 1024.0f;
    for (auto a = box.begin(); a != box.end(); ++a) {
        EXPECT_GE(a->second.first.x, gutter);
        EXPECT_GE(a->second.first.y, gutter);
        EXPECT_LE(a->second.second.x, 1.0f - gutter);
        EXPECT_LE(a->second.second.y, 1.0f - gutter);
        for (auto b = std::next(a); b != box.end(); ++b) {
            const bool apart = a->second.second.x + gutter <= b->second.first.x || b->second.second.x + gutter <= a->second.first.x ||
                               a->second.second.y + gutter <= b->second.first.y || b->second.second.y + gutter <= a->second.first.y;
            EXPECT_TRUE(apart) << "UV charts closer than 4 texels at 1024^2";
        }
    }
    // World mm per UV unit varies over the head chart (face denser than crown and back).
    double lo = 1e30, hi = 0;
    for (size_t t = 0; t < bust.indices.size(); t += 3) {
        const Vertex &a = bust.vertices[bust.indices[t]], &b = bust.vertices[bust.indices[t + 1]], &c = bust.vertices[bust.indices[t + 2]];
        const double a3 = glm::length(glm::cross(glm::dvec3(b.position - a.position), glm::dvec3(c.position - a.position)));
        const glm::dvec2 e1 = glm::dvec2(b.uv - a.uv), e2 = glm::dvec2(c.uv - a.uv);
        const double s = std::sqrt(a3 / std::abs(e1.x * e2.y - e1.y * e2.x));
        lo = std::min(lo, s), hi = std::max(hi, s);
    }
    EXPECT_GT(hi / lo, 2.0);
}

TEST(SceneMeshes, BustHasThinEarsAndANose) {
    const Mesh bust = make_bust(64);
    // Thin part: a ray through the ear along x crosses the surface within a few mm, i.e. there
    // are vertices of the ear plate near x_max; measure the ear's thickness along its normal.
    const float x_max = bust.bounds_max.x;
    EXPECT_GT(x_max, 70.0f);
    // The nose sticks out of the face: the front-most vertex is near the mid-plane.
    const Vertex* front = &bust.vertices[0];
    for (const Vertex& v : bust.vertices)
        if (v.position.z > front->position.z) front = &v;
    EXPECT_LT(std::abs(front->position.x), 5.0f);
    EXPECT_GT(front->position.z, 95.0f);
    // Ear thickness: vertices of the outermost part with opposite normals lie < 8 mm apart.
    float min_gap = 1e9f;
    for (const Vertex& a : bust.vertices) {
        if (a.position.x < x_max - 6.0f) continue;
        for (const Vertex& b : bust.vertices)
            if (b.position.x > x_max - 12.0f && glm::dot(a.normal, b.normal) < -0.9f)
                min_gap = std::min(min_gap, glm::length(a.position - b.position));
    }
    EXPECT_LT(min_gap, 8.0f) << "the ears should be thin plates";
}

TEST(SceneMeshes, SphereAndSlabAreClosed) {
    const Mesh sphere = make_sphere(50.0f, 32);
    expect_closed(sphere);
    EXPECT_GT(signed_volume(sphere), 0.0);
    EXPECT_NEAR(signed_volume(sphere), 4.0 / 3.0 * M_PI * 50 * 50 * 50, 0.05 * 4.0 / 3.0 * M_PI * 50 * 50 * 50);
    EXPECT_NO_THROW(validate_uv_atlas(sphere, "sphere"));
    expect_unit_frames(sphere);
    const Mesh box = make_slab(100.0f, 60.0f, 10.0f, {1.0f, 1.0f}, 8);
    expect_closed(box);
    EXPECT_NEAR(signed_volume(box), 100.0 * 60.0 * 10.0, 1e-2);
    EXPECT_NEAR(box.bounds_min.z, -10.0f, 1e-6f);
}

TEST(SceneMeshes, SlabUvScaleGivesTheExpectedStretch) {
    // 100 x 100 mm with uv_scale 1:3: one mm along x is 1/100 in u, along y 3/100 in v.
    const Mesh slab = make_slab(100.0f, 100.0f, 0.0f, {1.0f, 3.0f}, 4);
    const Vertex& o = slab.vertices[0];
    const Vertex& ox = slab.vertices[1];  // next along x
    const Vertex& oy = slab.vertices[5];  // next along y (4 subdivisions: 5 per row)
    const float du_dx = std::abs(ox.uv.x - o.uv.x) / std::abs(ox.position.x - o.position.x);
    const float dv_dy = std::abs(oy.uv.y - o.uv.y) / std::abs(oy.position.y - o.position.y);
    EXPECT_NEAR(dv_dy / du_dx, 3.0f, 1e-5f);
    EXPECT_NEAR(du_dx, 0.01f, 1e-7f);
    for (const Vertex& v : slab.vertices) {
        EXPECT_EQ(v.normal, glm::vec3(0, 0, 1));
        EXPECT_NEAR(v.tangent.x, 1.0f, 1e-6f);  // tangent along +u = +x
    }
}

TEST(SceneMeshes, TangentsFollowUv) {
    // A quad with u along +y and v along +x: tangent +y, bitangent +x = -(n x t), so w = -1.
    Mesh m;
    m.vertices = {{{0, 0, 0}, {0, 0, 1}, {}, {0, 0}}, {{0, 1, 0}, {0, 0, 1}, {}, {1, 0}}, {{1, 0, 0}, {0, 0, 1}, {}, {0, 1}}};
    m.indices = {0, 2, 1};
    generate_tangents(m);
    for (const Vertex& v : m.vertices) {
        EXPECT_NEAR(v.tangent.y, 1.0f, 1e-6f);
        EXPECT_EQ(v.tangent.w, -1.0f);
    }
}

TEST(SceneMeshes, GltfRoundTripKeepsVertices) {
    const auto dir = scene_test::temp_dir("roundtrip");
    const Mesh bust = make_bust(32);
    write_glb(bust, dir / "bust.glb");
    const Mesh back = load_gltf_mesh(dir / "bust.glb", false);
    ASSERT_EQ(back.vertices.size(), bust.vertices.size());
    ASSERT_EQ(back.indices, bust.indices);
    for (size_t i = 0; i < bust.vertices.size(); ++i) {
        ASSERT_EQ(back.vertices[i].position, bust.vertices[i].position) << i;
        ASSERT_EQ(back.vertices[i].normal, bust.vertices[i].normal) << i;
        ASSERT_EQ(back.vertices[i].uv, bust.vertices[i].uv) << i;
        ASSERT_EQ(back.vertices[i].tangent, bust.vertices[i].tangent) << i;
    }
    EXPECT_EQ(back.bounds_min, bust.bounds_min);
    EXPECT_EQ(back.bounds_max, bust.bounds_max);
    // flip_v: v' = 1 - v, tangents regenerated (bitangent sign flips).
    const Mesh flipped = load_gltf_mesh(dir / "bust.glb", true);
    EXPECT_FLOAT_EQ(flipped.vertices[7].uv.y, 1.0f - bust.vertices[7].uv.y);
    EXPECT_EQ(flipped.vertices[7].tangent.w, -bust.vertices[7].tangent.w);
}

TEST(SceneMeshes, BuildMadeGlbFilesLoad) {
    for (const char* name : {"bust.glb", "slab.glb", "sphere.glb"}) {
        const Mesh m = load_gltf_mesh(std::filesystem::path(SKIN_BUILD_ASSETS) / name, false);
        EXPECT_GT(m.indices.size(), 0u) << name;
        if (std::string(name) != "slab.glb") expect_closed(m);  // the build's slab is a single quad grid
        EXPECT_NO_THROW(validate_uv_atlas(m, name));
    }
}

TEST(SceneMeshes, ZeroAreaUvTriangleIsNamed) {
    Mesh m = make_slab(10.0f, 10.0f, 0.0f, {1.0f, 1.0f}, 2);
    // Collapse triangle 3's UVs onto a point: 1/8 of the surface.
    const uint32_t* t = &m.indices[3 * 3];
    m.vertices[t[1]].uv = m.vertices[t[0]].uv;
    try {
        validate_uv_atlas(m, "scenes/x.json: objects[0].mesh");
        FAIL() << "expected a SceneError";
    } catch (const SceneError& e) {
        scene_test::expect_one_line_naming(e.what(), {"scenes/x.json: objects[0].mesh", "triangle ", "zero UV area"});
    }
}

TEST(SceneMeshes, ATinyCollapsedUvPatchIsTolerated) {
    // Like the scan's eyes: one collapsed triangle of a 10^5-triangle bust (< 0.1 % of the surface).
    Mesh m = make_bust(128);
    const uint32_t* t = &m.indices[3 * 1000];
    m.vertices[t[1]].uv = m.vertices[t[2]].uv = m.vertices[t[0]].uv;
    EXPECT_NO_THROW(validate_uv_atlas(m, "bust"));
}

TEST(SceneMeshes, LeePerrySmithPassesUvValidation) {
    const auto file = std::filesystem::path(SKIN_SHARED_DIR) / "assets/lee-perry-smith/LeePerrySmith.glb";
    if (!std::filesystem::exists(file)) GTEST_SKIP() << "Lee Perry-Smith head scan absent: " << file;
    const Mesh m = load_gltf_mesh(file, true);
    EXPECT_EQ(m.vertices.size(), 9279u);
    EXPECT_EQ(m.indices.size(), 53052u);
    EXPECT_NO_THROW(validate_uv_atlas(m, file.string()));
    expect_unit_frames(m);
    expect_closed(m);  // ATTRIBUTION.md: watertight once welded by position
    EXPECT_NEAR(m.bounds_max.y, 3.9725f, 1e-3f);
}

// Surface inside another closed part of the same mesh (the bust's ears pushed into its head) gets
// no light: buried_vertex_counts finds it by the parity of crossings along each vertex's normal.
// Checked here against the closed form for two overlapping spheres, where a vertex of one lies
// inside the other exactly when it is nearer the other's centre than its radius.
TEST(SceneMeshes, SurfaceInsideAnotherClosedPartIsFoundAsInTheClosedForm) {
    const float ra = 10.0f, rb = 8.0f;
    const glm::vec3 cb(12.0f, 1.0f, 0.5f);
    Object o;
    o.mesh = make_sphere(ra, 48);
    const Mesh b = make_sphere(rb, 40);
    const uint32_t base = uint32_t(o.mesh.vertices.size());
    for (Vertex v : b.vertices) v.position += cb, o.mesh.vertices.push_back(v);
    for (uint32_t i : b.indices) o.mesh.indices.push_back(base + i);
    o.model = glm::rotate(glm::mat4(1.0f), 0.3f, glm::vec3(0, 1, 0));  // world space differs from object space
    const std::vector<uint8_t> counts = buried_vertex_counts(o);
    ASSERT_EQ(counts.size(), o.mesh.indices.size() / 3);
    size_t checked = 0, buried = 0, straddling = 0;
    for (size_t t = 0; t < counts.size(); ++t) {
        int expected = 0;
        bool ambiguous = false;
        for (int k = 0; k < 3; ++k) {
            const uint32_t i = o.mesh.indices[3 * t + k];
            const glm::vec3 p = o.mesh.vertices[i].position;
            // distance from the other sphere's surface, negative inside it; the faceted sphere lies
            // inside the round one by up to its sag r (1 - cos(pi / segments)) along each axis
            const float d = i < base ? glm::length(p - cb) - rb : glm::length(p) - ra;
            const float sag = i < base ? rb * (1.0f - std::cos(float(M_PI) / 40)) : ra * (1.0f - std::cos(float(M_PI) / 48));
            ambiguous = ambiguous || std::abs(d) < 2.0f * sag;
            expected += d < 0;
        }
        if (ambiguous) continue;
        ++checked;
        EXPECT_EQ(int(counts[t]), expected) << "triangle " << t;
        buried += expected == 3, straddling += expected == 1 || expected == 2;
    }
    EXPECT_GT(checked, counts.size() * 9 / 10);
    EXPECT_GT(buried, 100u);
    EXPECT_GT(straddling, 20u);

    Object single;
    single.mesh = make_sphere(ra, 32);
    EXPECT_TRUE(buried_vertex_counts(single).empty()) << "one closed part: nothing inside another";
    Object open = o;
    open.mesh.indices.resize(open.mesh.indices.size() - 3);  // one triangle missing: parity means nothing
    EXPECT_FALSE(open_edges(open.mesh).empty());
    EXPECT_TRUE(buried_vertex_counts(open).empty());

    // The bust's ear plates enter its head: some of its triangles are buried.
    Object bust;
    bust.mesh = make_bust(64);
    const std::vector<uint8_t> bc = buried_vertex_counts(bust);
    EXPECT_GT(std::count(bc.begin(), bc.end(), uint8_t(3)), 100);
}
