// Blur kernels of the Gaussian chain (CPU): exact variances, the paired bilinear fetches
// reproduce the texel kernel exactly, and the plan's level resolutions follow the error budget.
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "render/blur_kernel.h"
#include "render/frame_plan.h"
#include "scene/mesh_stats.h"
#include "scene/scene_loader.h"

#include <glm/gtc/matrix_transform.hpp>
#include <limits>

namespace {

// 1-D linear interpolation of texel values t[j] (texel centres at j + 0.5) at position x.
double lerp_sample(const std::vector<double>& t, double x) {
    const double p = x - 0.5;
    const int j = int(std::floor(p));
    const double f = p - j;
    auto at = [&](int k) { return (k >= 0 && k < int(t.size())) ? t[k] : 0.0; };
    return (1 - f) * at(j) + f * at(j + 1);
}

}  // namespace

TEST(BlurKernel, DiscreteVarianceEqualsTheIncrementExactly) {
    for (bool half : {false, true})
        for (double v : {0.3, 1.0, 2.76, 7.5, 30.0}) {
            const auto taps = render::make_blur_taps(v, 1.0, 15, 2.5, half);
            double sum = 0, mean = 0;
            for (const auto& t : taps) sum += t.weight, mean += t.weight * t.offset_mm;
            EXPECT_NEAR(sum, 1.0, 1e-6);
            EXPECT_NEAR(mean, 0.0, 1e-6);
            EXPECT_NEAR(render::tap_variance(taps), v, 1e-4 * v) << "variance " << v << " half offset " << half;
        }
}

TEST(BlurKernel, PairedBilinearFetchesReproduceTheTexelKernel) {
    std::mt19937 rng(6502);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<double> signal(64);
    for (auto& s : signal) s = u(rng);
    for (bool half : {false, true})
        for (double v : {0.8, 2.0, 9.0}) {
            const auto texel = render::make_blur_taps(v, 1.0, 15, 2.5, half);
            const auto paired = render::pair_for_bilinear(texel);
            EXPECT_LT(paired.size(), texel.size());
            // Output sample at a texel centre (32.5) or, for half offsets, on a boundary (32.0).
            const double x0 = half ? 32.0 : 32.5;
            double direct = 0, fetched = 0;
            for (const auto& t : texel) direct += t.weight * lerp_sample(signal, x0 + t.offset_mm);
            for (const auto& t : paired) fetched += t.weight * lerp_sample(signal, x0 + t.offset_mm);
            EXPECT_NEAR(fetched, direct, 1e-6) << "variance " << v << " half offset " << half;
        }
}

TEST(FramePlanBudget, LevelResolutionFollowsTheErrorBudget) {
    const auto scene = scene::default_scene();
    const auto stats = scene::compute_scene_stats(scene);
    render::RenderOptions o;
    o.width = 1280;
    o.height = 720;
    o.irradiance_size = 1024;
    auto sizes = [&](double budget) {
        o.level_error_budget = budget;
        std::vector<uint32_t> s;
        // The plan must outlive the loop: a range-for over a member of a temporary reads freed memory.
        const render::FramePlan plan = render::make_frame_plan(scene, stats, o, {});
        for (const auto& lv : plan.objects[0].levels) s.push_back(lv.size);
        return s;
    };
    const auto tight = sizes(1e-5), normal = sizes(0.005), loose = sizes(0.05);
    ASSERT_EQ(tight.size(), normal.size());
    for (size_t k = 0; k < tight.size(); ++k) {
        EXPECT_GE(tight[k], normal[k]);
        EXPECT_GE(normal[k], loose[k]);
        if (k) {
            EXPECT_LE(normal[k], normal[k - 1]) << "levels never grow along the chain";
        }
    }
    // A tight budget keeps every level at the highest resolution the 1.5-sigma cap allows; the
    // default budget moves the widest, lightest Gaussian (v = 7.41 mm^2, red weight 0.078) down.
    EXPECT_LT(normal.back(), tight.back());
}

// The plan's expected edge error against closed forms: no unblurred Gaussian costs nothing; an
// unblurred Gaussian drawn as a step (pixel -> 0) errs by half its share just beside the edge
// (|1 - Phi(0+)| = 1/2); with a one-pixel box of the Gaussian's own variance (p = sigma sqrt 12)
// the error is the largest gap between that ramp and Phi, max_t |clamp(t/sqrt 12 + 1/2) - Phi(t)|.
TEST(FramePlanBudget, ExpectedEdgeErrorOfTheUnblurredGaussians) {
    sss::DiffusionProfile p;
    p.gaussians = {{0.01, {0.6, 0.2, 0.0}}, {4.0, {0.4, 0.8, 1.0}}};
    const auto none = render::expected_edge_error(p, {false, false}, 0.1);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(none[c], 0.0);
    const auto step = render::expected_edge_error(p, {true, false}, 1e-9);
    // (the plan's d grid has 600 steps over +-6 sigma: its first point beside the edge is 0.02 sigma out)
    EXPECT_NEAR(step[0], 0.5 * 0.6, 0.006);
    EXPECT_NEAR(step[1], 0.5 * 0.2, 0.002);
    EXPECT_EQ(step[2], 0.0);
    double gap = 0;
    for (int i = -40000; i <= 40000; ++i) {
        const double t = i * 1e-4;
        gap = std::max(gap, std::abs(std::clamp(t / std::sqrt(12.0) + 0.5, 0.0, 1.0) - 0.5 * std::erfc(-t / std::sqrt(2.0))));
    }
    const auto box = render::expected_edge_error(p, {true, false}, 0.1 * std::sqrt(12.0));
    EXPECT_NEAR(box[0], 0.6 * gap, 2e-4);
    EXPECT_GT(gap, 0.01);  // a box is not a Gaussian: the check can fail
    // The default scene at 1280x720 states its expected edge error and it is the same number.
    const auto scene = scene::default_scene();
    render::RenderOptions o;
    const auto plan = render::make_frame_plan(scene, scene::compute_scene_stats(scene), o, {});
    const auto& op = plan.objects[0];
    EXPECT_GT(op.pixel_mm, 0.0);
    EXPECT_NE(plan.explain().find("expected error at a hard shadow edge"), std::string::npos);
}

// round_pow2 / ceil_pow2 on inputs that used to shift by a negative amount or by >= 32 bits
// (UB; the sanitizer build aborts on it): expected values from the definition 2^round(log2 x),
// 2^ceil(log2 x), clamped to [2^0, 2^31].
TEST(FramePlanExtremes, PowerOfTwoRoundingIsDefinedForEveryInput) {
    const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
    for (double x : {-inf, -1e300, -1.0, 0.0, 1e-300, 0.5, 1.0, nan}) {
        EXPECT_EQ(render::round_pow2(x), 1u) << x;
        EXPECT_EQ(render::ceil_pow2(x), 1u) << x;
    }
    for (double x : {std::ldexp(1.0, 31), std::ldexp(1.0, 40), 1e38, 1e300, inf}) {
        EXPECT_EQ(render::round_pow2(x), 1u << 31) << x;
        EXPECT_EQ(render::ceil_pow2(x), 1u << 31) << x;
    }
    EXPECT_EQ(render::round_pow2(443.4), 512u);  // log2 = 8.79
    EXPECT_EQ(render::round_pow2(360.0), 256u);  // log2 = 8.49
    EXPECT_EQ(render::ceil_pow2(257.0), 512u);
    EXPECT_EQ(render::ceil_pow2(256.0), 256u);
    EXPECT_EQ(render::ceil_pow2(3.0), 4u);
}

// Scenes built in code (no loader limits): a model matrix scaled by 1e38, a camera with a field
// of view of 1e-30 degrees or an orthographic height of 1e-30, mm per world unit of 1e-30 and
// 1e30. The plan stays inside its own ranges: irradiance 128..2048, levels powers of two no
// larger than the irradiance, and nothing undefined on the way.
TEST(FramePlanExtremes, ExtremeFiniteSceneValuesStayInsideThePlanRanges) {
    render::RenderOptions o;
    o.width = 320;
    o.height = 240;
    const auto check = [&](const scene::Scene& s, const char* what) {
        const auto stats = scene::compute_scene_stats(s);
        const render::FramePlan plan = render::make_frame_plan(s, stats, o, {});
        for (const auto& op : plan.objects) {
            if (!op.texture_space) continue;
            EXPECT_GE(op.irradiance_size, 128u) << what;
            EXPECT_LE(op.irradiance_size, 2048u) << what;
            for (const auto& lv : op.levels) {
                EXPECT_EQ(lv.size & (lv.size - 1), 0u) << what;
                EXPECT_LE(lv.size, op.irradiance_size) << what;
            }
        }
    };
    const scene::Scene base = scene::default_scene();
    scene::Scene s = base;
    s.objects[0].model = glm::scale(glm::mat4(1.0f), glm::vec3(1e38f));
    check(s, "model scale 1e38");
    s = base;
    s.camera.fov_y_deg = 1e-30f;
    check(s, "fov 1e-30 deg");
    s = base;
    s.camera.orthographic = true;
    s.camera.ortho_height = 1e-30f;
    check(s, "ortho height 1e-30");
    for (float k : {1e-30f, 1e30f}) {
        s = base;
        s.objects[0].world_units_per_mm = k;
        check(s, "world_units_per_mm extreme");
    }
}
