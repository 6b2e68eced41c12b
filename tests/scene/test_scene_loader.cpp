// Scene files: every shipped scene parses, the embedded default scene loads, images round-trip.
#include <cmath>

#include <gtest/gtest.h>

#include "scene/image_io.h"
#include "scene/scene_loader.h"
#include "test_scene_helpers.h"

using namespace scene;
namespace fs = std::filesystem;

namespace {
const fs::path kScenes = fs::path(SKIN_SOURCE_ASSETS) / "scenes";
bool shared_assets_present() { return fs::exists(fs::path(SKIN_SHARED_DIR) / "assets/lee-perry-smith/LeePerrySmith.glb"); }
}  // namespace

TEST(SceneLoader, EveryShippedSceneParses) {
    int n = 0;
    for (const auto& entry : fs::directory_iterator(kScenes)) {
        if (entry.path().extension() != ".json") continue;
        // The head scan's scenes read ../shared, which a clean checkout may not have.
        if (entry.path().filename().string().rfind("lee-perry-smith", 0) == 0 && !shared_assets_present()) continue;
        SCOPED_TRACE(entry.path().string());
        const Scene s = load_scene_file(entry.path());
        EXPECT_FALSE(s.objects.empty());
        for (const Object& o : s.objects) {
            EXPECT_GT(o.mesh.indices.size(), 0u);
            EXPECT_GT(o.world_units_per_mm, 0.0f);
        }
        ++n;
    }
    EXPECT_GE(n, 5);
}

TEST(SceneLoader, DefaultSceneIsEmbedded) {
    const Scene s = default_scene();
    EXPECT_EQ(s.origin, "embedded:scenes/default.json");
    ASSERT_EQ(s.objects.size(), 1u);
    const Object& bust = s.objects[0];
    EXPECT_EQ(bust.world_units_per_mm, 1.0f);
    ASSERT_TRUE(bust.material.profile.has_value());
    EXPECT_EQ(bust.material.profile_origin, "embedded:profiles/skin1.json");
    EXPECT_EQ(bust.material.profile->gaussians.size(), 6u);
    EXPECT_FLOAT_EQ(bust.material.eta, 1.3f);  // from the profile (Jensen skin1, eta 1.3)
    ASSERT_EQ(s.lights.size(), 2u);
    EXPECT_TRUE(s.lights[0].cast_shadows);
    EXPECT_FALSE(s.lights[1].cast_shadows);
    EXPECT_FALSE(s.camera.orthographic);
    // Same as the file on disk.
    const Scene file = load_scene_file(kScenes / "default.json");
    EXPECT_EQ(file.objects[0].mesh.vertices.size(), bust.mesh.vertices.size());
    EXPECT_EQ(file.camera.position, s.camera.position);
}

TEST(SceneLoader, FieldsAreRead) {
    const auto dir = scene_test::temp_dir("fields");
    const Scene s = parse_scene_json(R"({
      "schema": "skin-scene/1",
      "camera": {"position": [0, 0, 10], "target": [0, 0, 0], "projection": "orthographic", "ortho_height": 4, "near": 1, "far": 20},
      "lights": [{"type": "spot", "position": [1, 2, 3], "direction": [0, 0, -2], "intensity": 5, "inner_cone_deg": 10,
                  "outer_cone_deg": 20, "cast_shadows": true, "shadow_map_size": 512},
                 {"type": "point", "position": [0, 5, 0], "color": [1, 0.5, 0.25]}],
      "ambient": [0.1, 0.2, 0.3],
      "objects": [{"name": "s", "mesh": {"procedural": "sphere", "radius": 2, "segments": 8},
                   "transform": {"translation": [1, 2, 3], "rotation_deg": [0, 90, 0], "scale": 2},
                   "world_units_per_mm": 0.5, "static": false,
                   "material": {"albedo": [0.5, 0.4, 0.3], "roughness": 0.3, "specular_intensity": 0.2, "eta": 1.33,
                                "pre_scatter_mix": 0.25}}]
    })", dir, "inline");
    EXPECT_TRUE(s.camera.orthographic);
    EXPECT_EQ(s.camera.ortho_height, 4.0f);
    EXPECT_EQ(s.camera.far_plane, 20.0f);
    ASSERT_EQ(s.lights.size(), 2u);
    EXPECT_EQ(s.lights[0].type, LightType::Spot);
    EXPECT_EQ(s.lights[0].direction, glm::vec3(0, 0, -1));
    EXPECT_EQ(s.lights[0].shadow_map_size, 512);
    EXPECT_EQ(s.lights[1].type, LightType::Point);
    EXPECT_EQ(s.lights[1].color, glm::vec3(1, 0.5f, 0.25f));
    const Object& o = s.objects[0];
    EXPECT_FALSE(o.is_static);
    EXPECT_EQ(o.world_units_per_mm, 0.5f);
    EXPECT_FALSE(o.material.profile.has_value());
    EXPECT_FLOAT_EQ(o.material.eta, 1.33f);
    // Rotation by 90 deg about y then scale 2: +x -> -z * 2, plus the translation.
    const glm::vec4 p = o.model * glm::vec4(1, 0, 0, 1);
    EXPECT_NEAR(p.x, 1.0f, 1e-5f);
    EXPECT_NEAR(p.y, 2.0f, 1e-5f);
    EXPECT_NEAR(p.z, 1.0f, 1e-5f);
}

TEST(SceneLoader, LeePerrySmithSceneLoads) {
    if (!shared_assets_present())
        GTEST_SKIP() << "Lee Perry-Smith head scan absent (expected under " << SKIN_SHARED_DIR << "/assets/lee-perry-smith/)";
    const Scene s = load_scene_file(kScenes / "lee-perry-smith.json");
    ASSERT_EQ(s.objects.size(), 1u);
    const Object& o = s.objects[0];
    EXPECT_NEAR(o.world_units_per_mm, 1.0f / 48.0f, 1e-5f);
    EXPECT_EQ(o.mesh.vertices.size(), 9279u);
    ASSERT_TRUE(o.material.albedo_texture && o.material.normal_texture && o.material.specular_texture);
    EXPECT_EQ(o.material.albedo_texture->width, 1024);
    EXPECT_TRUE(o.material.albedo_texture->srgb);
    EXPECT_FALSE(o.material.normal_texture->srgb);
    EXPECT_NO_THROW(validate_uv_atlas(o.mesh, "lps"));
    // ATTRIBUTION.md: COL mean RGB is about (193, 153, 140).
    double r = 0;
    for (size_t p = 0; p < o.material.albedo_texture->rgba.size(); p += 4) r += o.material.albedo_texture->rgba[p];
    EXPECT_NEAR(r / (1024.0 * 1024.0), 193.0, 2.0);
}

TEST(SceneImages, PngAndExrRoundTrip) {
    const auto dir = scene_test::temp_dir("images");
    ImageRgba8 png{3, 2, {}};
    for (int i = 0; i < 3 * 2 * 4; ++i) png.rgba.push_back(uint8_t(i * 10));
    write_png(dir / "a.png", png);
    const ImageRgba8 png2 = read_png(dir / "a.png");
    EXPECT_EQ(png2.width, 3);
    EXPECT_EQ(png2.height, 2);
    EXPECT_EQ(png2.rgba, png.rgba);
    ImageRgba32f exr{2, 2, {0.5f, 1e-3f, 17.25f, 1.0f, 0, 0, 0, 1, 100.0f, 2, 3, 0.5f, -1, 0.125f, 4, 1}};
    write_exr(dir / "a.exr", exr);
    const ImageRgba32f exr2 = read_exr(dir / "a.exr");
    EXPECT_EQ(exr2.width, 2);
    EXPECT_EQ(exr2.rgba, exr.rgba);  // float EXR: exact
}
