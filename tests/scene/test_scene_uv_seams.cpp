// UV seams (src/scene/uv_seams.*): which edges are seams, and where the seam map sends a point
// outside a chart, checked against the surface itself (the 3-D point the partner chart holds
// there), not against the map's own formula.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include <gtest/gtest.h>

#include "scene/procedural_meshes.h"
#include "scene/uv_seams.h"

using namespace scene;

namespace {

// The 3-D point at a UV point, by the triangle of the atlas that holds it (none: uncovered).
std::optional<glm::dvec3> surface_at_uv(const Mesh& mesh, glm::dvec2 q) {
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const Vertex& a = mesh.vertices[mesh.indices[t]];
        const Vertex& b = mesh.vertices[mesh.indices[t + 1]];
        const Vertex& c = mesh.vertices[mesh.indices[t + 2]];
        const glm::dvec2 e1 = glm::dvec2(b.uv - a.uv), e2 = glm::dvec2(c.uv - a.uv), r = q - glm::dvec2(a.uv);
        const double det = e1.x * e2.y - e1.y * e2.x;
        if (std::abs(det) < 1e-14) continue;
        const double s = (r.x * e2.y - r.y * e2.x) / det, u = (e1.x * r.y - e1.y * r.x) / det;
        if (s < -1e-9 || u < -1e-9 || s + u > 1 + 1e-9) continue;
        return glm::dvec3(a.position) + s * glm::dvec3(b.position - a.position) + u * glm::dvec3(c.position - a.position);
    }
    return std::nullopt;
}

}  // namespace

// A latitude-longitude sphere is one chart cut along a meridian, with a fan at each pole whose
// triangles each have their own pole vertex: 2 n_lon fan seams and n_lat - 2 meridian edges.
TEST(UvSeams, SphereHasItsMeridianAndPoleFanSeams) {
    const int segments = 16;  // n_lon = 16, n_lat = 8
    const Mesh sphere = make_sphere(25.0f, segments);
    const auto sides = find_uv_seams(sphere);
    EXPECT_EQ(sides.size(), size_t(2 * (2 * 16 + 8 - 2)));
    for (const auto& s : sides) EXPECT_FALSE(s.mirror_mismatch);
    // A slab is one chart per face: its seams are the 12 box edges, each cut into subdivisions.
    const Mesh slab = make_slab(40.0f, 40.0f, 4.0f, {1, 1}, 1);
    EXPECT_GT(find_uv_seams(slab).size(), 0u);
}

// Past the meridian seam at the equator the map continues the sphere: a point d outside the chart
// edge (in UV) lands where the surface is the same distance further round, i.e. at the 3-D point
// of longitude 2 pi (u - u_edge) / u_span past the seam on the other side of the chart.
TEST(UvSeams, MapContinuesTheSphereAcrossItsMeridian) {
    const float radius = 25.0f;
    const Mesh sphere = make_sphere(radius, 64);
    const int size = 512;
    const SeamMap map = make_seam_map(sphere, find_uv_seams(sphere), size, 0.05);
    EXPECT_EQ(map.mirrored_edges, 0);
    EXPECT_GT(map.mapped_texels, 0);
    double u_lo = 1, u_hi = 0;
    for (const auto& v : sphere.vertices) u_lo = std::min(u_lo, double(v.uv.x)), u_hi = std::max(u_hi, double(v.uv.x));
    double worst_mm = 0;
    int checked = 0;
    for (double d : {0.5 / size, 2.0 / size, 6.0 / size, 0.02, 0.04})
        for (double v : {0.35, 0.5, 0.62}) {
            for (double sign : {1.0, -1.0}) {
                const glm::dvec2 q(sign > 0 ? u_hi + d : u_lo - d, v);  // outside the right / left edge
                const glm::dvec2 p = across_seam(map, q);
                ASSERT_NE(p, q) << "no map at " << q.x << "," << q.y;
                const auto at = surface_at_uv(sphere, p);
                ASSERT_TRUE(at.has_value()) << "mapped outside the chart: " << p.x << "," << p.y;
                // The surface continued: longitude from the chart's edge, sign by side; latitude by v.
                const auto expected = surface_at_uv(sphere, glm::dvec2(sign > 0 ? u_lo + d : u_hi - d, v));
                ASSERT_TRUE(expected.has_value());
                worst_mm = std::max(worst_mm, glm::length(*at - *expected));
                ++checked;
            }
        }
    std::printf("[seams] sphere meridian: %d points, worst 3-D distance from the surface continued %.2e mm\n", checked, worst_mm);
    EXPECT_LT(worst_mm, 1e-3);
}

// On the bust (head chart cut down the back, one chart per ear, pole fans): a texel q outside a
// chart, at UV distance h from its nearest seam edge a0 -> a1, stands for the surface point just
// across that edge. The surface itself says how far that is from the edge in 3-D: as far as the
// point reflected to this side, q' = q mirrored in the edge (inside this chart), to first order.
// The map's image of q, looked up on the surface of the partner chart, must be that far from the
// edge's 3-D segment (within 25 % plus a tenth of a mm: curvature and the map's isotropic scale).
TEST(UvSeams, BustMapsLandOnTheSurfaceJustAcrossTheirSeam) {
    const Mesh bust = make_bust(64);
    const int size = 256;
    const auto sides = find_uv_seams(bust);
    const SeamMap map = make_seam_map(bust, sides, size, 4.0 / size);
    std::printf("[seams] bust: %d seam edges, %d mirrored, %d mapped texels of %d\n", int(sides.size() / 2), map.mirrored_edges,
                map.mapped_texels, size * size);
    EXPECT_GT(sides.size() / 2, 100u);
    EXPECT_EQ(map.mirrored_edges, 0);
    const auto segment_3d = [](glm::dvec3 x, glm::dvec3 a, glm::dvec3 b) {
        const double t = std::clamp(glm::dot(x - a, b - a) / glm::dot(b - a, b - a), 0.0, 1.0);
        return glm::length(x - (a + t * (b - a)));
    };
    int checked = 0, within = 0;
    double worst = 0;
    for (int y = 0; y < size; y += 2)
        for (int x = 0; x < size; x += 2) {
            const glm::vec4 m = map.texels[size_t(y) * size + x];
            if (m.x == 0 && m.y == 0) continue;
            const glm::dvec2 q((x + 0.5) / size, (y + 0.5) / size);
            // The nearest seam edge this side of which q lies outside.
            const SeamSide* near = nullptr;
            double best = 1e9;
            for (const auto& s : sides) {
                const glm::dvec2 e = s.a1 - s.a0;
                if ((e.x * (q - s.a0).y - e.y * (q - s.a0).x) * s.inside_sign > 0) continue;
                const double t = std::clamp(glm::dot(q - s.a0, e) / glm::dot(e, e), 0.0, 1.0);
                const double d = glm::length(q - (s.a0 + t * e));
                if (d < best) best = d, near = &s;
            }
            ASSERT_NE(near, nullptr);
            const glm::dvec2 e = glm::normalize(near->a1 - near->a0);
            const glm::dvec2 foot = near->a0 + glm::dot(q - near->a0, e) * e;
            const glm::dvec2 mirrored = 2.0 * foot - q;
            const auto here = surface_at_uv(bust, mirrored), there = surface_at_uv(bust, across_seam(map, q));
            const auto a3 = surface_at_uv(bust, near->a0 + 1e-9 * (mirrored - q)), b3 = surface_at_uv(bust, near->a1 + 1e-9 * (mirrored - q));
            if (!here || !a3 || !b3) continue;  // the mirrored point left this chart (a corner): no 3-D yardstick
            ASSERT_TRUE(there.has_value()) << "mapped into a gutter from " << q.x << "," << q.y;
            const double want = segment_3d(*here, *a3, *b3), got = segment_3d(*there, *a3, *b3);
            worst = std::max(worst, std::abs(got - want) / std::max(want, 1e-9));
            ++checked;
            within += std::abs(got - want) <= 0.25 * want + 0.1 ? 1 : 0;
        }
    std::printf("[seams] bust: %d mapped texels checked, %d within 25 %% + 0.1 mm of the distance across their seam (worst %.3f)\n",
                checked, within, worst);
    ASSERT_GT(checked, 100);
    EXPECT_GE(within, int(0.98 * checked));
}
