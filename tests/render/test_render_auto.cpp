// Method auto (issue 9): per object the cheapest of local diffuse, screen space and texture space
// whose error predicted from the sss-bench table (src/render/lod.cpp) stays under the budget. The
// bust at three distances gets three methods, and at a switch distance the two methods' frames
// differ by no more than the budget (no pop).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "reference/metrics.h"
#include "render/lod.h"
#include "render_test_util.h"
#include "scene/scene_loader.h"

using namespace skin_test;

namespace {

// The default scene (the bust, skin1) with its camera moved along its line of sight to
// `factor` times its distance from the target.
scene::Scene bust_at(double factor) {
    scene::Scene s = scene::default_scene();
    s.camera.position = s.camera.target + float(factor) * (s.camera.position - s.camera.target);
    return s;
}

render::RenderOptions auto_options(double budget) {
    render::RenderOptions o;
    o.width = o.height = 256;
    o.method = render::Method::Auto;
    o.error_budget = budget;
    o.specular = false;  // errors are measured on diffuse radiance, as sss-bench does
    return o;
}

render::ObjectMethod chosen(double factor, double budget) {
    const auto scene = bust_at(factor);
    const auto stats = scene::compute_scene_stats(scene);
    const auto plan = render::make_frame_plan(scene, stats, auto_options(budget), {});
    return plan.objects.at(0).method;
}

// The distance factor in [a, b] where the choice changes from what it is at a (bisection on the plan).
double switch_factor(double a, double b, double budget) {
    const auto at_a = chosen(a, budget);
    for (int i = 0; i < 40; ++i) {
        const double m = std::sqrt(a * b);
        (chosen(m, budget) == at_a ? a : b) = m;
    }
    return std::sqrt(a * b);
}

// Relative RMS difference (worst channel, sss-bench's measure: |a - b| / max(b, guard)) of the bust
// rendered with method a from the same frame in texture space (b), over the pixels both cover away
// from the silhouette (sss-bench leaves out the silhouette too): what lod.cpp's table holds.
double frame_difference(double factor, render::Method a) {
    const render::Method b = render::Method::TextureSpace;
    auto render_with = [&](render::Method m, scene::ImageRgba32f& depth) {
        const auto scene = bust_at(factor);
        render::Renderer r(context(), scene);
        auto o = auto_options(0.02);
        o.method = m;
        r.render(r.plan(o));
        depth = r.read_resource("depth");
        return r.read_hdr();
    };
    scene::ImageRgba32f da, db;
    const auto ia = render_with(a, da), ib = render_with(b, db);
    EXPECT_TRUE(all_finite(ia) && all_finite(ib));
    const auto mask = reference::covered_interior(da, db);
    EXPECT_GT(std::count(mask.begin(), mask.end(), true), 20);
    return reference::compare_images(ia, ib, mask).worst_relative_rms();
}

}  // namespace

TEST(LodTable, PredictionFollowsTheMeasuredRows) {
    const auto& t = render::lod_error_table();
    ASSERT_GE(t.size(), 5u);
    for (size_t i = 1; i < t.size(); ++i) EXPECT_LT(t[i - 1].pixel_over_sigma, t[i].pixel_over_sigma);
    for (const auto& row : t) {
        EXPECT_DOUBLE_EQ(render::predicted_lod_error(render::ObjectMethod::Local, row.pixel_over_sigma), row.local_error);
        EXPECT_DOUBLE_EQ(render::predicted_lod_error(render::ObjectMethod::ScreenSpace, row.pixel_over_sigma), row.screen_error);
        EXPECT_EQ(render::predicted_lod_error(render::ObjectMethod::TextureSpace, row.pixel_over_sigma), 0.0);
    }
    // Between rows: the larger of the two.
    const double x = std::sqrt(t[1].pixel_over_sigma * t[2].pixel_over_sigma);
    EXPECT_EQ(render::predicted_lod_error(render::ObjectMethod::Local, x), std::max(t[1].local_error, t[2].local_error));
}

// The bust at a half, one and two times the default scene's distance (256^2 frames): with a 7.7 %
// budget the plan picks screen space close up (texture space would need a 1024^2 atlas and costs
// more), texture space at the default distance (a 128^2 atlas; local diffuse differs by 7.8 %) and
// local diffuse beyond. With the table measured after the pixel term's terminator ramp and its
// reach to sigma 4/3 mm (lod.cpp: local diffuse is 6.9-7.8 % from texture space from 1 to 2.8 times
// the distance, as the ramp carries light past the terminator that local diffuse leaves dark) the
// budgets that give three methods are 7.61-7.77 %; before, with the blur's normal-curvature terms,
// 6.5-6.7 %, and before those 5.6-5.9 %. At the default 2 % budget neither cheaper method
// qualifies on the bust (screen space is 1.6-7.5 % from texture space at every footprint
// measured, local diffuse 6.2-12 %, lod.cpp): all three distances get texture space.
TEST(LodChoice, BustAtThreeDistancesGetsThreeMethods) {
    using M = render::ObjectMethod;
    EXPECT_EQ(chosen(0.5, 0.077), M::ScreenSpace);
    EXPECT_EQ(chosen(1.0, 0.077), M::TextureSpace);
    EXPECT_EQ(chosen(2.0, 0.077), M::Local);
    for (double f : {0.5, 1.0, 2.0}) EXPECT_EQ(chosen(f, 0.02), M::TextureSpace);
    // --explain states the choice, the predicted error and the cost.
    const auto scene = bust_at(2.0);
    const auto plan = render::make_frame_plan(scene, scene::compute_scene_stats(scene), auto_options(0.077), {});
    const std::string text = plan.explain();
    EXPECT_NE(text.find("auto chose local diffuse: predicted error"), std::string::npos) << text;
    EXPECT_NE(text.find("predicted cost"), std::string::npos);
    EXPECT_NE(text.find("screen-space"), std::string::npos);  // every candidate is listed
}

// No pop: at each switch distance the two methods' frames differ by at most the budget.
TEST_F(GpuTest, LodSwitchDoesNotPopBeyondTheBudget) {
    struct Case {
        double a, b, budget;
        render::Method near_method, far_method;
    };
    const Case cases[] = {
        {0.5, 1.0, 0.077, render::Method::Screen, render::Method::TextureSpace},  // a switch by cost
        {1.0, 2.0, 0.077, render::Method::TextureSpace, render::Method::Off},     // a switch by error
    };
    for (const auto& c : cases) {
        const double f = switch_factor(c.a, c.b, c.budget);
        const double diff = frame_difference(f, c.near_method == render::Method::TextureSpace ? c.far_method : c.near_method);
        std::printf("switch %s -> %s at %.3f x the default distance (budget %.1f %%): frames differ by %.2f %% (relative RMS)\n",
                    render::method_name(c.near_method), render::method_name(c.far_method), f, 100 * c.budget, 100 * diff);
        EXPECT_LE(diff, c.budget);
    }
}
