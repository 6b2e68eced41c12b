// Shared pieces of the GPU tests: one validated Vulkan context, test scenes built in code, and
// image access helpers.
#pragma once

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "gpu/context.h"
#include "scene/procedural_meshes.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace skin_test {

// One context for the whole test binary, validation on. Device from SKIN_TEST_DEVICE (default:
// the best available; lavapipe on CI).
inline gpu::Context& context() {
    static gpu::Context ctx([] {
        gpu::ContextOptions o;
        o.validation = true;
        o.print_validation = true;
        if (const char* d = std::getenv("SKIN_TEST_DEVICE")) o.device = d;
        return o;
    }());
    return ctx;
}

// The Lee Perry-Smith head scan is read from ../shared, never copied into the repository; a test
// that needs it starts with SKIP_WITHOUT_HEAD_SCAN().
inline std::filesystem::path head_scan_glb() {
    return std::filesystem::path(SKIN_SHARED_DIR) / "assets/lee-perry-smith/LeePerrySmith.glb";
}
#define SKIP_WITHOUT_HEAD_SCAN() \
    if (!std::filesystem::exists(skin_test::head_scan_glb())) GTEST_SKIP() << "head scan absent: " << skin_test::head_scan_glb()

// Fails the test if any validation message arrived while it ran.
class GpuTest : public ::testing::Test {
protected:
    void SetUp() override { messages_before_ = context().validation_message_count(); }
    void TearDown() override {
        const auto all = context().validation_messages();
        EXPECT_EQ(all.size(), messages_before_) << "validation messages during this test, first: "
                                                << (all.size() > messages_before_ ? all[messages_before_] : "");
    }
    size_t messages_before_ = 0;
};

// Three Gaussians, sigma 1, 2, 4 mm, per-channel weights with total reflectance (0.9, 0.6, 0.5).
inline sss::DiffusionProfile test_profile() {
    sss::DiffusionProfile p;
    p.eta = 1.4;
    p.gaussians = {{1.0, {0.2, 0.3, 0.1}}, {4.0, {0.3, 0.2, 0.1}}, {16.0, {0.4, 0.1, 0.3}}};
    return p;
}

// The GPU Gems 3 skin profile (d'Eon & Luebke 2007, ch. 14: six Gaussians, published numbers),
// typed in here so the physics tests do not follow edits of the shipped profile files.
inline sss::DiffusionProfile gpugems3_profile() {
    sss::DiffusionProfile p;
    p.eta = 1.4;
    p.gaussians = {{0.0064, {0.233, 0.455, 0.649}}, {0.0484, {0.100, 0.336, 0.344}},
                   {0.187, {0.118, 0.198, 0.000}},  {0.567, {0.113, 0.007, 0.007}},
                   {1.99, {0.358, 0.004, 0.000}},   {7.41, {0.078, 0.000, 0.000}}};
    return p;
}

// 100 x 100 mm slab in z = 0 (world units = mm) seen straight down by an orthographic camera,
// lit at normal incidence by a unit directional light.
inline scene::Scene slab_scene(const sss::DiffusionProfile& profile, glm::vec2 uv_scale, float ortho_height) {
    scene::Scene s;
    s.origin = "test:slab";
    s.camera.position = {0, 0, 100};
    s.camera.target = {0, 0, 0};
    s.camera.up = {0, 1, 0};
    s.camera.orthographic = true;
    s.camera.ortho_height = ortho_height;
    scene::Light l;
    l.direction = {0, 0, -1};
    l.intensity = 1.0f;
    s.lights.push_back(l);
    scene::Object o;
    o.name = "slab";
    o.mesh = scene::make_slab(100, 100, 0, uv_scale, 8);
    o.world_units_per_mm = 1.0f;
    o.material.albedo = glm::vec3(1.0f);
    o.material.eta = float(profile.eta);
    o.material.specular_intensity = 1.0f;
    o.material.roughness = 0.4f;
    o.material.profile = profile;
    s.objects.push_back(o);
    return s;
}

inline glm::vec4 pixel(const scene::ImageRgba32f& img, int x, int y) {
    const float* p = &img.rgba[(size_t(y) * img.width + x) * 4];
    return {p[0], p[1], p[2], p[3]};
}

inline bool all_finite(const scene::ImageRgba32f& img) {
    for (float v : img.rgba)
        if (!std::isfinite(v)) return false;
    return true;
}

}  // namespace skin_test
