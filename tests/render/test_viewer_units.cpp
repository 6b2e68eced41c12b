// The viewer's CPU helpers: the Gaussian-count reduction and the orbit camera.
#include <cmath>

#include <gtest/gtest.h>

#include "apps/viewer/orbit.h"
#include "sss/profile_reduce.h"

namespace {

sss::DiffusionProfile six() {
    sss::DiffusionProfile p;  // GPU Gems 3 skin (d'Eon & Luebke 2007)
    p.gaussians = {{0.0064, {0.233, 0.455, 0.649}}, {0.0484, {0.100, 0.336, 0.344}}, {0.187, {0.118, 0.198, 0.0}},
                   {0.567, {0.113, 0.007, 0.007}},  {1.99, {0.358, 0.004, 0.0}},     {7.41, {0.078, 0.0, 0.0}}};
    p.fit_error = sss::Rgb{0.01, 0.01, 0.01};
    return p;
}

}  // namespace

TEST(ViewerGaussians, ReductionKeepsTotalReflectanceAndOrder) {
    const auto full = six();
    for (int n = 1; n <= 6; ++n) {
        const auto r = sss::reduce_gaussians(full, n);
        ASSERT_EQ(int(r.gaussians.size()), n);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.weight_sum()[c], full.weight_sum()[c], 1e-12);
        for (size_t k = 1; k < r.gaussians.size(); ++k)
            EXPECT_LT(r.gaussians[k - 1].variance_mm2, r.gaussians[k].variance_mm2);
        // Variances stay inside the original range.
        EXPECT_GE(r.gaussians.front().variance_mm2, full.gaussians.front().variance_mm2 - 1e-12);
        EXPECT_LE(r.gaussians.back().variance_mm2, full.gaussians.back().variance_mm2 + 1e-12);
        EXPECT_EQ(r.fit_error.has_value(), n == 6);
    }
    EXPECT_EQ(sss::reduce_gaussians(full, 99).gaussians.size(), 6u);
    EXPECT_EQ(sss::reduce_gaussians(full, 0).gaussians.size(), 1u);
}

TEST(ViewerGaussians, MergeKeepsTheGreySecondMoment) {
    sss::DiffusionProfile p;
    p.gaussians = {{1.0, {0.2, 0.2, 0.2}}, {1.5, {0.6, 0.6, 0.6}}, {40.0, {0.1, 0.1, 0.1}}};
    const auto r = sss::reduce_gaussians(p, 2);  // 1.0 and 1.5 are closest in ratio
    ASSERT_EQ(r.gaussians.size(), 2u);
    EXPECT_NEAR(r.gaussians[0].variance_mm2, (0.2 * 1.0 + 0.6 * 1.5) / 0.8, 1e-12);
    EXPECT_NEAR(r.gaussians[0].weights[0], 0.8, 1e-12);
    EXPECT_DOUBLE_EQ(r.gaussians[1].variance_mm2, 40.0);
}

TEST(ViewerCamera, OrbitKeepsTargetAndDistance) {
    scene::Camera cam;
    cam.position = {430, 90, 560};
    cam.target = {0, 5, 0};
    const float d0 = glm::length(cam.position - cam.target);
    viewer::orbit(cam, 120, -40);
    EXPECT_NEAR(glm::length(cam.position - cam.target), d0, 1e-2f * d0 / 100);
    EXPECT_EQ(cam.target, glm::vec3(0, 5, 0));
    // Never over the pole, however far the mouse goes.
    for (int i = 0; i < 100; ++i) viewer::orbit(cam, 0, 500);
    const glm::vec3 dir = glm::normalize(cam.position - cam.target);
    EXPECT_LT(std::abs(dir.y), 1.0f);
    EXPECT_GT(glm::length(glm::cross(dir, cam.up)), 0.04f);
}

TEST(ViewerCamera, PanMovesCameraAndTargetTogether_ZoomMovesCloser) {
    scene::Camera cam;
    const glm::vec3 offset = cam.position - cam.target;
    viewer::pan(cam, 10, 5, 720);
    EXPECT_NEAR(glm::length(cam.position - cam.target - offset), 0.0f, 1e-5f);
    EXPECT_GT(glm::length(cam.target), 0.0f);
    const float d = glm::length(cam.position - cam.target);
    viewer::zoom(cam, 1);
    EXPECT_NEAR(glm::length(cam.position - cam.target), 0.9f * d, 1e-4f);
}

TEST(ViewerCamera, LightTurnsAndStaysUnitLength) {
    scene::Camera cam;
    const glm::vec3 d0 = glm::normalize(glm::vec3(-0.55f, -0.5f, -0.67f));
    const glm::vec3 d1 = viewer::turn_light(d0, cam, 50, 20);
    EXPECT_NEAR(glm::length(d1), 1.0f, 1e-5f);
    EXPECT_LT(glm::dot(d0, d1), 0.999f);
}
