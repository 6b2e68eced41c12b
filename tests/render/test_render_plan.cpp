// The frame plan leaves out what a scene does not need, and the renderer runs exactly the
// passes the plan lists (the GPU timer records one scope per executed pass).
#include <algorithm>

#include "scene/scene_loader.h"
#include "render_test_util.h"
#include "sss/profile.h"

using namespace skin_test;

namespace {

bool has_pass(const render::FramePlan& p, const std::string& prefix) {
    return std::any_of(p.passes.begin(), p.passes.end(), [&](const auto& x) { return x.name.rfind(prefix, 0) == 0; });
}

bool left_out(const render::FramePlan& p, const std::string& prefix) {
    return std::any_of(p.left_out.begin(), p.left_out.end(), [&](const auto& x) { return x.name.rfind(prefix, 0) == 0; });
}

// Renders the plan and checks the executed passes are exactly the planned ones, in order.
void expect_runs_exactly_the_plan(render::Renderer& r, const render::FramePlan& plan) {
    const auto result = r.render(plan);
    if (!context().timestamps_supported()) GTEST_SKIP() << "device has no timestamps";
    std::vector<std::string> ran;
    for (const auto& t : result.timings) ran.push_back(t.name);
    EXPECT_EQ(ran, plan.pass_names());
}

render::RenderOptions small() {
    render::RenderOptions o;
    o.width = 160;
    o.height = 120;
    return o;
}

}  // namespace

TEST_F(GpuTest, SceneWithoutProfilesRunsNoTextureSpacePass) {
    const auto scene = scene::load_scene_file(std::string(SKIN_SOURCE_DIR) + "/assets/scenes/no-profile.json");
    for (const auto& o : scene.objects) ASSERT_FALSE(o.material.profile) << "fixture must have no profile";
    render::Renderer r(context(), scene);
    const auto plan = r.plan(small());
    for (const char* k : {"stretch", "irradiance", "blur"}) {
        EXPECT_FALSE(has_pass(plan, k)) << k;
        EXPECT_TRUE(left_out(plan, k)) << k;
    }
    EXPECT_TRUE(has_pass(plan, "final"));
    expect_runs_exactly_the_plan(r, plan);
    for (const auto& name : r.resource_names()) EXPECT_EQ(name.find("irradiance"), std::string::npos) << name;
}

TEST_F(GpuTest, SceneWithoutShadowsRunsNoShadowPass) {
    const auto scene = scene::load_scene_file(std::string(SKIN_SOURCE_DIR) + "/assets/scenes/no-shadows.json");
    for (const auto& l : scene.lights) ASSERT_FALSE(l.cast_shadows) << "fixture must cast no shadows";
    render::Renderer r(context(), scene);
    auto o = small();
    o.irradiance_size = 512;  // a small frame alone would make every Gaussian sub-texel
    const auto plan = r.plan(o);
    EXPECT_FALSE(has_pass(plan, "shadow"));
    EXPECT_TRUE(left_out(plan, "shadow"));
    EXPECT_TRUE(has_pass(plan, "irradiance"));
    EXPECT_TRUE(plan.shadowed_lights.empty());
    expect_runs_exactly_the_plan(r, plan);
}

TEST_F(GpuTest, SubTexelGaussianIsNotBlurredAndItsWeightJoinsTheUnblurredTerms) {
    auto scene = scene::default_scene();
    const auto& profile = *scene.objects[0].material.profile;
    render::Renderer r(context(), scene);
    auto o = small();
    o.irradiance_size = 1024;
    const auto plan = r.plan(o);
    const auto& op = plan.objects[0];
    ASSERT_TRUE(op.texture_space);
    const double sigma0 = std::sqrt(profile.gaussians[0].variance_mm2);
    ASSERT_LT(sigma0, op.texel_mm) << "fixture: the narrowest Gaussian must be sub-texel at 1024^2";
    EXPECT_TRUE(left_out(plan, "blur[bust][g0]"));
    // The bust's irradiance varies only by its lights (no texture, no spot light): the pixel term
    // also takes the Gaussians whose edge search reach, 3 sigma, is within 4 mm (frame_plan.cpp).
    EXPECT_DOUBLE_EQ(op.pixel_term_sigma_mm, std::max(op.texel_mm, 4.0 / 3.0));
    {  // a pre-scatter albedo texture varies the irradiance on every scale: sub-texel Gaussians only
        auto textured = scene;
        scene::Image8 img;
        img.width = img.height = 2;
        img.srgb = true;
        img.origin = "test:grey";
        img.rgba.assign(16, 200);
        textured.objects[0].material.albedo_texture = img;
        textured.objects[0].material.pre_scatter_mix = 0.5f;
        render::Renderer rt(context(), textured);
        EXPECT_DOUBLE_EQ(rt.plan(o).objects[0].pixel_term_sigma_mm, op.texel_mm);
    }
    sss::Rgb expected{0, 0, 0};
    int blurred = 0;
    for (const auto& g : profile.gaussians) {
        if (std::sqrt(g.variance_mm2) < op.pixel_term_sigma_mm) {
            for (int c = 0; c < 3; ++c) expected[c] += g.weights[c];
        } else {
            ++blurred;
        }
    }
    // Their weight is drawn at the pixel, each Gaussian with its own shadow (ObjectPlan::narrow).
    sss::Rgb narrow_sum{0, 0, 0};
    for (const auto& t : op.narrow)
        for (int c = 0; c < 3; ++c) narrow_sum[c] += t.weight[c];
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(op.unblurred_weight[c], expected[c], 1e-12);
        EXPECT_NEAR(narrow_sum[c], expected[c], 1e-12);
    }
    for (size_t k = 0; k < op.narrow.size(); ++k) {
        EXPECT_LT(op.narrow[k].sigma_mm, op.pixel_term_sigma_mm);
        if (k) {
            EXPECT_GE(op.narrow[k].sigma_mm, op.narrow[k - 1].sigma_mm);
        }
    }
    EXPECT_EQ(int(op.levels.size()), blurred);
    for (const auto& lv : op.levels) EXPECT_NE(lv.gaussian, 0);
    const auto blur_passes = std::count_if(plan.passes.begin(), plan.passes.end(),
                                           [](const auto& p) { return p.name.rfind("blur-", 0) == 0; });
    EXPECT_EQ(blur_passes, 2 * blurred);
    // Wide Gaussians run at reduced resolution, never above the irradiance size.
    EXPECT_LT(op.levels.back().width * op.levels.back().height, op.irradiance_size * op.irradiance_size);
    expect_runs_exactly_the_plan(r, plan);
}

TEST_F(GpuTest, StaticStretchMapIsMadeOnceAndMethodOffSkipsTheChain) {
    const auto scene = scene::default_scene();
    render::Renderer r(context(), scene);
    const auto first = r.plan(small());
    EXPECT_TRUE(has_pass(first, "stretch[bust]"));
    r.render(first);
    const auto second = r.plan(small());
    EXPECT_FALSE(has_pass(second, "stretch"));
    EXPECT_TRUE(left_out(second, "stretch[bust]"));
    expect_runs_exactly_the_plan(r, second);

    auto off = small();
    off.method = render::Method::Off;
    const auto plan_off = r.plan(off);
    for (const char* k : {"stretch", "irradiance", "blur"}) EXPECT_FALSE(has_pass(plan_off, k)) << k;
    expect_runs_exactly_the_plan(r, plan_off);
}

TEST_F(GpuTest, AllSubTexelProfileRunsNoIrradiancePass) {
    // At a tiny footprint every Gaussian of the skin profile is narrower than a texel: the whole
    // diffuse term is evaluated at the pixel, and no texture-space pass but the stretch map runs.
    // The narrow, white GPU Gems 3 profile (sum of weights 1), not the default scene's skin1.
    auto scene = scene::default_scene();
    scene.objects[0].material.profile = sss::load_profile(std::string(SKIN_SOURCE_DIR) + "/assets/profiles/skin-gpugems3.json");
    render::Renderer r(context(), scene);
    auto o = small();
    o.width = 64;
    o.height = 48;
    const auto plan = r.plan(o);
    ASSERT_TRUE(plan.objects[0].texture_space);
    EXPECT_TRUE(plan.objects[0].levels.empty());
    EXPECT_FALSE(has_pass(plan, "irradiance"));
    EXPECT_FALSE(has_pass(plan, "blur"));
    EXPECT_TRUE(left_out(plan, "irradiance[bust]"));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(plan.objects[0].unblurred_weight[c], 1.0, 1e-9);
    expect_runs_exactly_the_plan(r, plan);
}

TEST_F(GpuTest, IrradianceSizeFollowsScreenFootprintUnlessPinned) {
    const auto scene = scene::default_scene();
    render::Renderer r(context(), scene);
    auto o = small();
    const uint32_t small_size = r.plan(o).objects[0].irradiance_size;
    o.width = 1280;
    o.height = 960;
    const uint32_t big_size = r.plan(o).objects[0].irradiance_size;
    EXPECT_GT(big_size, small_size);
    o.irradiance_size = 512;
    EXPECT_EQ(r.plan(o).objects[0].irradiance_size, 512u);
}

// A texture wider than the device's maxImageDimension2D is refused when the renderer is made,
// with one line naming the texture, its size and the limit (it used to render without
// --validation and fail with it). The scene is built in code, past the loader's own limits.
TEST_F(GpuTest, TextureWiderThanTheDeviceLimitIsRefused) {
    scene::Scene s = scene::default_scene();
    const uint32_t limit = context().properties().limits.maxImageDimension2D;
    scene::Image8 wide;
    wide.width = int(limit) + 1;
    wide.height = 1;
    wide.rgba.assign(size_t(wide.width) * 4, 128);
    wide.origin = "wide.png";
    s.objects[0].material.albedo_texture = wide;
    try {
        render::Renderer r(context(), s);
        FAIL() << "a " << wide.width << "x1 texture was accepted (device limit " << limit << ")";
    } catch (const scene::SceneError& e) {
        const std::string m = e.what();
        EXPECT_EQ(m.find('\n'), std::string::npos) << m;
        EXPECT_NE(m.find("wide.png: texture is " + std::to_string(limit + 1) + "x1, larger than the device's limit of " +
                         std::to_string(limit)),
                  std::string::npos)
            << m;
    }
}

// Two objects of one name (a scene built in code, past the loader's check) would share atlases.
TEST_F(GpuTest, DuplicateObjectNamesAreRefusedByTheRenderer) {
    scene::Scene s = scene::default_scene();
    s.objects.push_back(s.objects[0]);
    EXPECT_THROW(render::Renderer(context(), s), scene::SceneError);
}

// The irradiance feeds only the blur chain (the Gaussians below pixel_term_sigma_mm are drawn at
// the pixel), so it is rendered at the size the chain's first level needs, not at the footprint's:
// the default bust at 2560x1440 asks 1024^2 by its footprint; its first blurred Gaussian (skin1's
// sigma 2.37 mm) needs texels of at most 1.59 mm: 512 along u (640 mm per unit u), 256 along v
// (338 mm per unit v), each axis at its own size. Against brute
// the two frames are equally far (README, "How a frame is made", step 6: the bust at 0.35 x the
// distance, 640x360, stop 23: 7.43 / 3.36 / 3.25 % with a square 512^2 against 7.44 / 3.36 / 3.25 % pinned at
// 1024^2).
TEST(FramePlanSizes, IrradianceIsRenderedAtTheFirstLevelsSize) {
    const auto scene = scene::default_scene();
    const auto stats = scene::compute_scene_stats(scene);
    render::RenderOptions o;
    o.width = 2560;
    o.height = 1440;
    const auto plan = render::make_frame_plan(scene, stats, o, {});
    const auto& op = plan.objects.at(0);
    ASSERT_TRUE(op.texture_space);
    EXPECT_NE(op.size_why.find("1024^2"), std::string::npos) << op.size_why;  // what the footprint asked
    EXPECT_EQ(op.irradiance_width, 512u) << op.size_why;
    EXPECT_EQ(op.irradiance_height, 256u) << op.size_why;
    EXPECT_EQ(op.irradiance_size, 512u) << op.size_why;  // the larger side
    ASSERT_FALSE(op.levels.empty());
    // The first level runs at the irradiance's own resolution along both axes: no texel of the
    // irradiance is rendered only to be averaged away by the first blur pass.
    EXPECT_EQ(op.levels.front().width, op.irradiance_width);
    EXPECT_EQ(op.levels.front().height, op.irradiance_height);
    // The pixel term takes skin1's sigma 1.03 mm: max(texel, 4/3 mm) = 4/3 mm at either texel.
    EXPECT_DOUBLE_EQ(op.pixel_term_sigma_mm, 4.0 / 3.0);
    // Pinned, the size is what was asked for, square.
    o.irradiance_size = 1024;
    const auto pinned_plan = render::make_frame_plan(scene, stats, o, {});
    const auto& pinned = pinned_plan.objects.at(0);
    EXPECT_EQ(pinned.irradiance_size, 1024u);
    EXPECT_EQ(pinned.irradiance_width, 1024u);
    EXPECT_EQ(pinned.irradiance_height, 1024u);
}
