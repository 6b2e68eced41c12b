// Light through thin parts (issue 10) against the physics: a slab of the skin medium lit from
// behind gives on its front the multipole's total transmittance [DJ05], computed here in
// closed form (sss::Slab, independent of the table the renderer reads); a wedge is monotonic in
// thickness; a thick sphere shows nothing on its dark side; the lit side is not counted twice;
// the frame plan includes the pass exactly where thin parts are lit from behind.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "render_test_util.h"
#include "scene/scene_loader.h"
#include "sss/diffusion.h"
#include "sss/fresnel.h"
#include "sss/model.h"
#include "sss/profile.h"

using namespace skin_test;

namespace {

// The shipped transport-fitted Jensen skin1 profile; the table is made here from its medium.
sss::DiffusionProfile skin1() {
    auto p = sss::load_profile(std::string(SKIN_SOURCE_DIR) + "/assets/profiles/skin1.json");
    const auto medium = sss::profile_medium(p, sss::ModelKind::Multipole, "skin1");
    EXPECT_TRUE(medium.has_value());
    p.transmittance = sss::make_transmittance_table(*medium, p.weight_sum());
    return p;
}

// [DJ05] multipole slab of the profile's medium, both faces at its eta: total transmittance, the
// diffuse part and the uncollided beam (closed form, k = 0 of the frequency-space pole sum).
double multipole_T(const sss::DiffusionProfile& p, int c, double d_mm) {
    const double sps = p.source["sigma_s_prime"][c].get<double>(), sa = p.source["sigma_a"][c].get<double>();
    return sss::Slab(sps, sa, d_mm, p.eta, p.eta).total_T();
}

// A closed box of `thickness` mm under the 100 x 100 mm top face, lit by a unit directional light
// from below (through the box) and seen from above.
scene::Scene backlit_slab(const sss::DiffusionProfile& profile, float thickness) {
    auto s = slab_scene(profile, {1, 1}, 100.0f);
    s.objects[0].mesh = scene::make_slab(100, 100, thickness, {1, 1}, 8);
    s.lights[0].direction = {0, 0, 1};
    s.lights[0].cast_shadows = true;
    s.lights[0].shadow_map_size = 1024;
    return s;
}

render::RenderOptions small_options(uint32_t size = 128) {
    render::RenderOptions o;
    o.width = o.height = size;
    o.irradiance_size = 256;
    o.specular = false;
    return o;
}

glm::dvec3 centre_average(const scene::ImageRgba32f& img, int cx, int cy, int half) {
    glm::dvec3 sum(0);
    int n = 0;
    for (int y = cy - half; y < cy + half; ++y)
        for (int x = cx - half; x < cx + half; ++x, ++n) sum += glm::dvec3(pixel(img, x, y));
    return sum / double(n);
}

bool has_pass(const render::FramePlan& p, const std::string& prefix) {
    return std::any_of(p.passes.begin(), p.passes.end(), [&](const auto& x) { return x.name.rfind(prefix, 0) == 0; });
}
std::string left_out_why(const render::FramePlan& p, const std::string& name) {
    for (const auto& l : p.left_out)
        if (l.name == name) return l.why;
    return "";
}

// No transmission pass in the plan, and --explain's reason for leaving `pass` out names `because`.
void expect_left_out_because(const render::FramePlan& plan, const char* label, const std::string& pass,
                             const std::string& because) {
    EXPECT_FALSE(has_pass(plan, "transmission")) << plan.explain();
    const std::string why = left_out_why(plan, pass);
    std::printf("[transmission] %s: skip %s -- %s\n", label, pass.c_str(), why.c_str());
    EXPECT_NE(why.find(because), std::string::npos) << why;
}

}  // namespace

// Front radiance of a back-lit slab at normal incidence and normal view:
//   L_c = E (1 - F(eta, 1)) T_c(d) X_c(1),
// Fresnel transmission into the back face, the multipole's total transmittance, and the exit
// distribution of the profile (the same X as every diffuse term of the renderer).
TEST_F(GpuTest, BackLitSlabGivesTheMultipoleTransmittance) {
    const auto profile = skin1();
    const double Tin = 1.0 - sss::fresnel_dielectric(profile.eta, 1.0);
    const auto R = profile.weight_sum();
    for (float d : {1.0f, 2.0f, 4.0f, 8.0f}) {
        auto scene = backlit_slab(profile, d);
        render::Renderer r(context(), scene);
        const auto plan = r.plan(small_options());
        ASSERT_TRUE(has_pass(plan, "transmission[slab]")) << plan.explain();
        r.render(plan);
        const auto hdr = r.read_hdr();
        ASSERT_TRUE(all_finite(hdr));
        const glm::dvec3 L = centre_average(hdr, 64, 64, 2);
        for (int c = 0; c < 3; ++c) {
            const double T = multipole_T(profile, c, d);
            const double expected = Tin * T * sss::exit_radiance_factor(profile, c, 1.0);
            const bool in_table = T >= profile.transmittance->cutoff * R[c];
            std::printf("[transmission] slab d = %.0f mm channel %d: render %.6e, multipole %.6e (T = %.4e, T/R = %.4e), "
                        "ratio %.4f%s\n", d, c, L[c], expected, T, T / R[c], expected > 0 ? L[c] / expected : 0.0,
                        in_table ? "" : " (below the table's 0.1 % of R: left out)");
            if (d < 2.0f) continue;  // printed only (acceptance: d >= 2 mm)
            if (in_table)
                EXPECT_NEAR(L[c] / expected, 1.0, 0.05) << "d = " << d << " channel " << c;
            else  // left out by design: what is missing is below the cutoff
                EXPECT_LE(std::abs(L[c] - expected), Tin * profile.transmittance->cutoff * R[c] *
                                                         sss::exit_radiance_factor(profile, c, 1.0))
                    << "d = " << d << " channel " << c;
        }
    }
}

// Bottom face tilted: thickness 2 mm at x = -50 to 8 mm at x = +50. Along the image row the
// transmitted radiance must fall with thickness, as the multipole's T does there.
TEST_F(GpuTest, WedgeTransmissionDecreasesWithThickness) {
    const auto profile = skin1();
    auto scene = backlit_slab(profile, 2.0f);
    for (auto& v : scene.objects[0].mesh.vertices)
        if (v.position.z < -1e-3f) v.position.z = -(2.0f + 6.0f * (v.position.x + 50.0f) / 100.0f);
    for (int c = 0; c < 3; ++c)  // the fixture: the physics itself is monotonic over 2..8 mm
        ASSERT_GT(multipole_T(profile, c, 2.0), multipole_T(profile, c, 3.0));
    scene.camera.ortho_height = 25.0f;  // 256 x 64 px: 100 mm across
    render::Renderer r(context(), scene);
    auto o = small_options(256);
    o.height = 64;
    o.irradiance_size = 512;
    const auto plan = r.plan(o);
    ASSERT_TRUE(has_pass(plan, "transmission[slab]")) << plan.explain();
    r.render(plan);
    const auto hdr = r.read_hdr();
    ASSERT_TRUE(all_finite(hdr));
    // Columns 16 px apart across the middle 80 % (x from -40 to +40 mm), the red channel (the one
    // that reaches 8 mm) and green.
    for (int c = 0; c < 2; ++c) {
        double previous = 1e30;
        int steps = 0;
        for (int x = 26; x <= 230; x += 12, ++steps) {
            const double v = centre_average(hdr, x, 32, 2)[c];
            const double mm = (x + 0.5) / 256.0 * 100.0 - 50.0;
            std::printf("[transmission] wedge x %+.1f mm (d %.2f mm) channel %d: %.6e (multipole %.6e)\n", mm,
                        2.0 + 6.0 * (mm + 50.0) / 100.0, c, v,
                        (1 - sss::fresnel_dielectric(profile.eta, 1.0)) * multipole_T(profile, c, 2.0 + 6.0 * (mm + 50.0) / 100.0) *
                            sss::exit_radiance_factor(profile, c, 1.0));
            EXPECT_LT(v, previous) << "channel " << c << " at x = " << mm << " mm";
            EXPECT_GT(v, 0.0) << "channel " << c << " at x = " << mm << " mm";
            previous = v;
        }
        EXPECT_GE(steps, 15);
    }
}

// A sphere of 50 mm diameter lit from straight behind, transmission forced on: the middle of its
// dark side (chords >= 43 mm, the red table ends at ~28 mm) shows < 1e-4 of the front-lit centre.
TEST_F(GpuTest, ThickSphereLitFromBehindStaysDarkOnItsFront) {
    const auto profile = skin1();
    auto scene = slab_scene(profile, {1, 1}, 60.0f);
    scene.objects[0].name = "sphere";
    scene.objects[0].mesh = scene::make_sphere(25.0f, 96);
    scene.camera.position = {0, 0, 200};
    scene.lights[0].cast_shadows = true;
    scene.lights[0].shadow_map_size = 1024;
    auto o = small_options(128);
    o.irradiance_size = 512;
    glm::dvec3 front(0), back(0);
    for (bool behind : {false, true}) {
        scene.lights[0].direction = behind ? glm::vec3(0, 0, 1) : glm::vec3(0, 0, -1);
        render::Renderer r(context(), scene);
        o.transmission = render::Transmission::On;
        const auto plan = r.plan(o);
        ASSERT_TRUE(has_pass(plan, "transmission[sphere]"));
        r.render(plan);
        const auto hdr = r.read_hdr();
        ASSERT_TRUE(all_finite(hdr));
        // The disc is 50 / 60 of the frame's height; its middle half in radius: 26 px around the centre.
        glm::dvec3 worst(0), centre = centre_average(hdr, 64, 64, 4);
        for (int y = 64 - 26; y < 64 + 26; ++y)
            for (int x = 64 - 26; x < 64 + 26; ++x)
                if ((x + 0.5 - 64) * (x + 0.5 - 64) + (y + 0.5 - 64) * (y + 0.5 - 64) < 26.0 * 26.0)
                    worst = glm::max(worst, glm::dvec3(pixel(hdr, x, y)));
        (behind ? back : front) = behind ? worst : centre;
    }
    for (int c = 0; c < 3; ++c) {
        std::printf("[transmission] 50 mm sphere channel %d: dark side (worst pixel, middle half) / lit front centre = %.3e\n", c,
                    back[c] / front[c]);
        ASSERT_GT(front[c], 0.0);
        EXPECT_LT(back[c] / front[c], 1e-4) << "channel " << c;
    }
}

// No double counting on the lit side: a 4 mm box lit from the front with transmission forced on
// keeps the plateau E (1 - F(eta, 1)) R_c X_c(1) (X: the profile's exit factor at normal view).
TEST_F(GpuTest, FrontLitThinSlabKeepsThePlateauWithTransmissionOn) {
    const auto profile = skin1();
    auto scene = backlit_slab(profile, 4.0f);
    scene.lights[0].direction = {0, 0, -1};
    render::Renderer r(context(), scene);
    auto o = small_options();
    o.transmission = render::Transmission::On;
    const auto plan = r.plan(o);
    ASSERT_TRUE(has_pass(plan, "transmission[slab]"));
    r.render(plan);
    const auto hdr = r.read_hdr();
    const glm::dvec3 L = centre_average(hdr, 64, 64, 2);
    const double Tin = 1.0 - sss::fresnel_dielectric(profile.eta, 1.0);
    const auto R = profile.weight_sum();
    for (int c = 0; c < 3; ++c) {
        const double expected = R[c] * Tin * sss::exit_radiance_factor(profile, c, 1.0);
        std::printf("[transmission] front-lit 4 mm slab, transmission on, channel %d: plateau ratio %.5f\n", c, L[c] / expected);
        EXPECT_NEAR(L[c] / expected, 1.0, 0.01) << "channel " << c;
    }
}

// The plan: present for the back-lit bust, absent for the default scene's front lighting and for
// an object without thin parts; --explain says why either way.
TEST_F(GpuTest, TransmissionPlannedOnlyWhereThinPartsAreLitFromBehind) {
    render::RenderOptions o;
    o.width = 320;
    o.height = 180;
    {
        const auto scene = scene::load_scene_file(std::string(SKIN_SOURCE_DIR) + "/assets/scenes/backlit.json");
        render::Renderer r(context(), scene);
        const auto plan = r.plan(o);
        std::printf("[transmission] backlit plan:\n%s", plan.explain().c_str());
        EXPECT_TRUE(has_pass(plan, "transmission[bust]")) << plan.explain();
        EXPECT_TRUE(plan.objects[0].transmission());
        const auto result = r.render(plan);
        if (context().timestamps_supported()) {
            std::vector<std::string> ran;
            for (const auto& t : result.timings) ran.push_back(t.name);
            EXPECT_EQ(ran, plan.pass_names());
        }
        EXPECT_TRUE(all_finite(r.read_hdr()));
    }
    {
        const auto scene = scene::default_scene();
        render::Renderer r(context(), scene);
        expect_left_out_because(r.plan(o), "default scene", "transmission[bust]", "no shadowed light reaches");
    }
    {
        auto scene = slab_scene(skin1(), {1, 1}, 120.0f);  // thick: a sphere of 100 mm diameter, back-lit
        scene.objects[0].name = "sphere";
        scene.objects[0].mesh = scene::make_sphere(50.0f, 64);
        scene.lights[0].direction = {0, 0, 1};
        scene.lights[0].cast_shadows = true;
        render::Renderer r(context(), scene);
        expect_left_out_because(r.plan(o), "thick sphere", "transmission[sphere]", "no part thinner than");
    }
}

// The head scan's ears under a back light (assets/scenes/lee-perry-smith-backlit.json, skin1; the
// scan from ../shared, skipped when absent). The plan runs the pass, and the light it adds
//   - is red first: skin1's slab transmittance orders T_r > T_g > T_b at every thickness,
//   - is visible: at its brightest pixel it at least doubles the red that pixel has without it,
//   - lands on thin parts: that pixel lies within 3 pixels of a camera-facing vertex thinner than
//     10 mm (the mesh thickness the plan measures, independent of the shadow-map depths the pass uses).
TEST_F(GpuTest, HeadScanEarsGlowUnderABackLight) {
    SKIP_WITHOUT_HEAD_SCAN();
    const auto scene = scene::load_scene_file(std::string(SKIN_SOURCE_DIR) + "/assets/scenes/lee-perry-smith-backlit.json");
    render::Renderer r(context(), scene);
    render::RenderOptions o;
    o.width = 480;
    o.height = 270;
    const auto plan = r.plan(o);
    std::printf("[transmission] back-lit head scan: %s\n", plan.explain().c_str());
    ASSERT_TRUE(has_pass(plan, "transmission[lee-perry-smith]")) << plan.explain();
    r.render(plan);
    const auto on = r.read_hdr();
    o.transmission = render::Transmission::Off;
    r.render(r.plan(o));
    const auto off = r.read_hdr();
    ASSERT_TRUE(all_finite(on));
    glm::dvec3 added{0};
    int bx = 0, by = 0;
    double best = -1;
    for (int y = 0; y < on.height; ++y)
        for (int x = 0; x < on.width; ++x) {
            const glm::vec4 d = pixel(on, x, y) - pixel(off, x, y);
            for (int c = 0; c < 3; ++c) EXPECT_GE(d[c], -1e-6f) << "transmission takes light away at " << x << "," << y;
            added += glm::dvec3(d);
            if (d.r > best) best = d.r, bx = x, by = y;
        }
    std::printf("[transmission] head scan: added light (sum over the frame) %.4g %.4g %.4g; brightest at (%d, %d): "
                "red %.4g without, +%.4g with\n",
                added.r, added.g, added.b, bx, by, pixel(off, bx, by).r, best);
    EXPECT_GT(added.r, added.g);
    EXPECT_GT(added.g, added.b);
    EXPECT_GE(best, pixel(off, bx, by).r);
    const glm::mat4 clip = scene::camera_view_proj(scene.camera, scene::scene_bounds(r.stats()), o.width, o.height);
    double nearest = 1e9;
    for (const auto& v : r.stats()[0].thickness.samples) {
        if (!(v.thickness_mm < 10.0f) || glm::dot(v.normal, scene.camera.position - v.position) <= 0) continue;
        const glm::vec4 p = clip * glm::vec4(v.position, 1.0f);
        if (p.w <= 0) continue;
        const double px = (p.x / p.w * 0.5 + 0.5) * o.width - 0.5, py = (p.y / p.w * 0.5 + 0.5) * o.height - 0.5;
        nearest = std::min(nearest, std::hypot(px - bx, py - by));
    }
    std::printf("[transmission] head scan: nearest camera-facing vertex thinner than 10 mm is %.2f px from it\n", nearest);
    EXPECT_LE(nearest, 3.0);
}

// The plan's transmission rule casts two rays per camera-facing vertex; with a memo they are cast
// once per camera and light placement, and the plan is the same as without one.
TEST(TransmissionPlan, RaysAreCastOncePerCameraAndLightPlacement) {
    auto scene = scene::load_scene_file(std::string(SKIN_SOURCE_DIR) + "/assets/scenes/backlit.json");
    const auto stats = scene::compute_scene_stats(scene);
    render::RenderOptions o;
    o.width = 320;
    o.height = 180;
    render::ThinPartsMemo memo;
    render::PlanState kept;
    kept.thin_parts = &memo;
    const std::string fresh = render::make_frame_plan(scene, stats, o, {}).explain();
    EXPECT_EQ(render::make_frame_plan(scene, stats, o, kept).explain(), fresh);
    EXPECT_EQ(render::make_frame_plan(scene, stats, o, kept).explain(), fresh);
    EXPECT_EQ(memo.computed, 1);
    scene.camera.position.x += 40.0f;  // the camera moves: the answer is computed again
    EXPECT_EQ(render::make_frame_plan(scene, stats, o, kept).explain(), render::make_frame_plan(scene, stats, o, {}).explain());
    EXPECT_EQ(memo.computed, 2);
    scene.lights[0].direction = -scene.lights[0].direction;  // so does a light that turns (front-lit now)
    const auto front = render::make_frame_plan(scene, stats, o, kept);
    EXPECT_EQ(memo.computed, 3);
    EXPECT_FALSE(has_pass(front, "transmission")) << front.explain();
}
