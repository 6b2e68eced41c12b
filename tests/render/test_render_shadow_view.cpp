// Filtered shadows and the orthographic view vector, against the physics.
//  - A straight, hard shadow edge (a plate above a slab, a directional light: no penumbra) at 30°
//    to the UV axes and to the shadow map's texel grid. Physically the radiance depends on the
//    distance d to the edge only: L(d) ∝ Σ_k w_k Φ(d/σ_k) / Σ w. Ripple = what varies *along* the
//    edge at the same d (the map's staircase); it must stay below 1 % of the plateau after the blur.
//    The edge must sit where the geometry puts it (no shift by a normal offset), and the shadowed
//    side keeps its ambient light (no black pixels).
//  - An orthographic camera sees parallel rays: moving it from 200 mm to 20 m along its axis
//    changes nothing in the image.
#include <algorithm>
#include <cstdio>
#include <cmath>
#include <numbers>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "render_test_util.h"
#include "sss/fresnel.h"

using namespace skin_test;

namespace {

double Phi(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

struct EdgeSample {
    double d_mm;                 // signed distance from the shadow edge into the lit side
    std::array<double, 3> s;     // (L - L_shadow) / (L_plateau - L_shadow) per channel
    std::array<double, 3> phys;  // Σ_k w_k Φ(d/σ_k) / Σ_k w_k
};

struct ShadowEdge {
    std::vector<EdgeSample> samples;
    std::array<double, 3> shadow_over_ambient{0, 0, 0};  // darkest shadowed pixel / ambient-only radiance
};

// Slab in z = 0 seen from above (orthographic, 40 mm across 256 px); a plate 10 mm above it,
// facing down (so the camera pass culls it; the shadow pass draws both faces), whose edge runs at
// `edge_deg` to the u axis. The light is tilted by `light_deg` across the edge, so a normal offset
// would shift the shadow edge on the slab by offset * tan(light_deg).
struct EdgeView {
    uint32_t width = 256, height = 256;
    float ortho_height_mm = 40;
    int shadow_map_size = 2048;
    render::Method method = render::Method::TextureSpace;
};

ShadowEdge shadow_edge(const sss::DiffusionProfile& profile, double edge_deg, double light_deg, glm::vec3 ambient,
                       const EdgeView& view = {}, render::ObjectPlan* slab_plan = nullptr) {
    auto scene = slab_scene(profile, {1, 1}, view.ortho_height_mm);
    scene.ambient = ambient;
    const double a = glm::radians(edge_deg), t = glm::radians(light_deg);
    const glm::vec3 n(float(-std::sin(a)), float(std::cos(a)), 0.0f);  // in-plane normal of the edge, towards the plate
    const float H = 10.0f;
    scene.lights[0].direction = glm::normalize(glm::vec3(n * float(std::sin(t))) + glm::vec3(0, 0, -float(std::cos(t))));
    scene.lights[0].cast_shadows = true;
    scene.lights[0].shadow_map_size = view.shadow_map_size;
    // The plate's edge sits at n·p = -H tan(t), so its shadow edge on the slab is n·p = 0.
    scene::Object plate;
    plate.name = "plate";
    plate.mesh = scene::make_slab(120, 60, 0, {1, 1}, 2);
    plate.world_units_per_mm = 1.0f;
    glm::mat4 m(1.0f);
    m = glm::translate(m, glm::vec3(-n * float(H * std::tan(t))) + glm::vec3(0, 0, H));
    m = glm::rotate(m, float(a), glm::vec3(0, 0, 1));
    m = glm::translate(m, glm::vec3(0, 30, 0));
    m = glm::rotate(m, float(std::numbers::pi), glm::vec3(1, 0, 0));
    plate.model = m;
    scene.objects.push_back(plate);

    render::Renderer r(context(), scene);
    render::RenderOptions o;
    o.width = view.width;
    o.height = view.height;
    o.specular = false;
    o.method = view.method;
    const auto plan = r.plan(o);
    if (slab_plan) *slab_plan = plan.objects[0];
    r.render(plan);
    const auto hdr = r.read_hdr();
    EXPECT_TRUE(all_finite(hdr));

    // Pixel (x, y) centre on the slab: image row 0 is +y, square pixels.
    const double px_mm = view.ortho_height_mm / double(o.height);
    auto pos = [&](int x, int y) {
        return glm::dvec2((x + 0.5 - 0.5 * o.width) * px_mm, (0.5 * o.height - y - 0.5) * px_mm);
    };
    // Wide frames see past the 100 mm slab: a disc 10 mm inside its border, which also stays
    // 20 mm (> 3 sigma_max) from the plate's ends, 60 mm along the edge from the centre.
    auto on_slab = [&](int x, int y) { return glm::length(pos(x, y)) < 40.0; };
    glm::dvec3 plateau(0), shadow(0);
    int np = 0, ns = 0;
    for (int y = 0; y < int(o.height); ++y)
        for (int x = 0; x < int(o.width); ++x) {
            if (!on_slab(x, y)) continue;
            const double d = -glm::dot(glm::dvec2(n), pos(x, y));
            const glm::vec4 L = pixel(hdr, x, y);
            if (d > 12 && d < 18) plateau += glm::dvec3(L), ++np;
            if (d < -12 && d > -18) shadow += glm::dvec3(L), ++ns;
        }
    EXPECT_GT(np, 100);
    EXPECT_GT(ns, 100);
    plateau /= double(np);
    shadow /= double(ns);
    ShadowEdge out;
    // Ambient-only radiance: ambient (1 - F_dr) enters (no specular reflection of it is subtracted
    // when the specular layer is on; here specular_intensity = 1 still sets s = 1 in the Fresnel
    // terms), the profile's total reflectance scatters it, exit Fresnel at normal view.
    const double T0 = 1.0 - sss::fresnel_dielectric(profile.eta, 1.0);
    const double Fdr = sss::diffuse_fresnel_reflectance_exact(profile.eta);
    const auto R = profile.weight_sum();
    out.shadow_over_ambient = {1e9, 1e9, 1e9};
    const double sigma_max = std::sqrt(profile.gaussians.back().variance_mm2);
    for (int y = 0; y < int(o.height); ++y)
        for (int x = 0; x < int(o.width); ++x) {
            if (!on_slab(x, y)) continue;
            const double d = -glm::dot(glm::dvec2(n), pos(x, y));
            const glm::vec4 L = pixel(hdr, x, y);
            for (int c = 0; c < 3; ++c)
                if (d < 0 && ambient[c] > 0) {
                    const double amb = ambient[c] * (1 - Fdr) * R[c] * T0 / (std::numbers::pi * (1 - Fdr));
                    out.shadow_over_ambient[c] = std::min(out.shadow_over_ambient[c], L[c] / amb);
                }
            if (std::abs(d) > 3 * sigma_max) continue;
            EdgeSample s{d, {}, {}};
            for (int c = 0; c < 3; ++c) {
                s.s[c] = (L[c] - shadow[c]) / (plateau[c] - shadow[c]);
                double num = 0, den = 0;
                for (const auto& g : profile.gaussians) {
                    num += g.weights[c] * Phi(d / std::sqrt(g.variance_mm2));
                    den += g.weights[c];
                }
                s.phys[c] = num / den;
            }
            out.samples.push_back(s);
        }
    std::sort(out.samples.begin(), out.samples.end(), [](auto& p, auto& q) { return p.d_mm < q.d_mm; });
    return out;
}

// Variation along the edge: each sample against a straight line fitted (least squares) to the
// samples within ±0.02 mm of its d. A straight line follows the response's slope; its curvature
// leaves f''·w²/6 (0.2 % of the plateau for a 0.08 mm Gaussian of weight 0.65).
double ripple(const std::vector<EdgeSample>& v, int c) {
    double worst = 0;
    size_t lo = 0, hi = 0;
    for (size_t i = 0; i < v.size(); ++i) {
        while (v[lo].d_mm < v[i].d_mm - 0.02) ++lo;
        while (hi < v.size() && v[hi].d_mm <= v[i].d_mm + 0.02) ++hi;
        if (hi - lo < 8) continue;
        double sx = 0, sy = 0, sxx = 0, sxy = 0;
        for (size_t j = lo; j < hi; ++j) {
            const double x = v[j].d_mm - v[i].d_mm, y = v[j].s[c];
            sx += x, sy += y, sxx += x * x, sxy += x * y;
        }
        const double n = double(hi - lo), det = n * sxx - sx * sx;
        const double intercept = det > 0 ? (sy * sxx - sx * sxy) / det : sy / n;
        worst = std::max(worst, std::abs(v[i].s[c] - intercept));
    }
    return worst;
}

// Shift of the edge (mm, + = into the lit side): ∫ (phys - measured) dd over the window, from
// means in 0.1 mm bins (the two responses are steps of the same height; their difference
// integrates to the distance between their centres).
double edge_shift_mm(const std::vector<EdgeSample>& v, int c, double half_width) {
    const double bin = 0.1;
    const int n = int(std::lround(2 * half_width / bin));
    std::vector<double> sum(n, 0.0);
    std::vector<int> count(n, 0);
    for (const auto& s : v) {
        const int b = int(std::floor((s.d_mm + half_width) / bin));
        if (b < 0 || b >= n) continue;
        sum[b] += s.phys[c] - s.s[c];
        ++count[b];
    }
    double shift = 0;
    for (int b = 0; b < n; ++b)
        if (count[b]) shift += sum[b] / count[b] * bin;
    return shift;
}

}  // namespace

// Prints and returns the worst ripple over the channels; checks the edge's place and the ambient.
double check_shadow_edge(const sss::DiffusionProfile& profile, const char* name) {
    const auto e = shadow_edge(profile, 30.0, 45.0, glm::vec3(0.05f));
    EXPECT_GT(e.samples.size(), 1000u);
    const double sigma_min = std::sqrt(profile.gaussians.front().variance_mm2);
    double worst = 0;
    for (int c = 0; c < 3; ++c) {
        double phys = 0;
        for (const auto& s : e.samples) phys = std::max(phys, std::abs(s.s[c] - s.phys[c]));
        const double shift = edge_shift_mm(e.samples, c, 6.0), rip = ripple(e.samples, c);
        std::printf("30° shadow edge, %s, channel %d: ripple along the edge %.4f of the plateau, edge shift %+.4f mm, "
                    "max |response - erf sum| %.4f, darkest shadow / ambient-only %.4f\n",
                    name, c, rip, shift, phys, e.shadow_over_ambient[c]);
        worst = std::max(worst, rip);
        // The edge stays within a quarter of the narrowest Gaussian of where the geometry puts it.
        EXPECT_LT(std::abs(shift), 0.25 * sigma_min) << name << ", channel " << c;
        // Shadowed pixels keep the ambient light (within half-float rounding).
        EXPECT_GT(e.shadow_over_ambient[c], 0.99) << name << ", channel " << c;
    }
    return worst;
}

TEST_F(GpuTest, ShadowEdgeAt30DegreesHasNoRippleAfterTheBlur) {
    // Gaussians of 1, 2 and 4 mm: everything is blurred, so the ripple measures the shadow
    // filter in the irradiance pass (and the camera pass's share, none here).
    EXPECT_LT(check_shadow_edge(test_profile(), "sigma 1-4 mm"), 0.01);
}

TEST_F(GpuTest, ShadowEdgeAt30DegreesWithSkinKeepsItsPlace) {
    // GPU Gems 3 skin: 99 % of blue is in Gaussians of 0.08 and 0.22 mm, narrower than a texel,
    // drawn in the camera pass from a 0.073 mm shadow map (texel/sigma 0.9), whose staircase the
    // edge-resolved shadow averages over 3 map texels along the edge only: the ripple is printed,
    // not bounded: 4.2 / 8.9 / 11.5 % of the plateau (5.6 / 12.7 / 15.6 % with the one-pixel
    // footprint filter before).
    check_shadow_edge(gpugems3_profile(), "GPU Gems 3 skin");
}

TEST_F(GpuTest, OrthographicImageDoesNotDependOnCameraDistance) {
    // A sphere (Fresnel and specular vary with the angle to V everywhere, and its silhouette is
    // where a V towards the camera position goes wrong first).
    auto scene = slab_scene(gpugems3_profile(), {1, 1}, 120.0f);
    scene.objects[0].name = "sphere";
    scene.objects[0].mesh = scene::make_sphere(50.0f, 96);
    scene.lights[0].direction = glm::normalize(glm::vec3(-0.5f, -0.3f, -1.0f));
    scene.ambient = glm::vec3(0.05f);
    render::RenderOptions o;
    o.width = o.height = 128;
    o.irradiance_size = 256;
    auto render_at = [&](float distance_mm) {
        scene.camera.position = glm::vec3(0, 0, distance_mm);
        render::Renderer r(context(), scene);
        r.render(r.plan(o));
        return r.read_ldr();
    };
    const auto near = render_at(200.0f), far = render_at(20000.0f);
    ASSERT_EQ(near.rgba.size(), far.rgba.size());
    int worst = 0, lit = 0;
    for (size_t i = 0; i < near.rgba.size(); ++i) {
        if (i % 4 == 3) continue;
        worst = std::max(worst, std::abs(int(near.rgba[i]) - int(far.rgba[i])));
        lit += near.rgba[i] > 20;
    }
    std::printf("orthographic camera at 200 mm vs 20 m: largest difference %d/255 (%d lit channel values)\n", worst, lit);
    EXPECT_GT(lit, 3000);  // the sphere is in the image
    EXPECT_LE(worst, 1);
}

namespace {

// Largest |response - erf sum| within ±3 sigma_max, per channel, for a shadow edge at `edge_deg`
// to the u axis, in a 1280x720 frame at the irradiance size the plan picks (slab 100 mm high in
// the frame: pixel 0.139 mm), with a shadow map of `map_size`^2 (texel 0.038 mm at the slab at
// 4096^2, 0.019 mm at 8192^2). Also the error the plan expects (--explain).
std::array<double, 3> physical_edge_error(const sss::DiffusionProfile& profile, double edge_deg, const char* name,
                                          sss::Rgb& expected, int map_size,
                                          render::Method method = render::Method::TextureSpace) {
    render::ObjectPlan op;
    const EdgeView view{1280, 720, 100.0f, map_size, method};
    const auto e = shadow_edge(profile, edge_deg, 0.0, glm::vec3(0.0f), view, &op);
    expected = op.edge_error;
    std::array<double, 3> err{0, 0, 0};
    for (const auto& s : e.samples)
        for (int c = 0; c < 3; ++c) err[c] = std::max(err[c], std::abs(s.s[c] - s.phys[c]));
    std::printf("%s, edge at %.0f deg, %d^2 shadow map, irradiance %u^2 (texel %.3f mm, pixel %.3f mm, unblurred weight (%.3f, %.3f, %.3f)): "
                "max |response - erf sum| = (%.4f, %.4f, %.4f), plan expects (%.4f, %.4f, %.4f), ripple (%.4f, %.4f, %.4f)\n",
                name, edge_deg, map_size, op.irradiance_size, op.texel_mm, op.pixel_mm, op.unblurred_weight[0],
                op.unblurred_weight[1], op.unblurred_weight[2], err[0], err[1], err[2], expected[0], expected[1],
                expected[2], ripple(e.samples, 0), ripple(e.samples, 1), ripple(e.samples, 2));
    return err;
}

// The GPU Gems 3 skin weights on Gaussians whose narrowest is 0.1 mm (variances scaled by 1.5625).
sss::DiffusionProfile narrowest_01mm_profile() {
    auto p = gpugems3_profile();
    const double scale = 0.01 / p.gaussians.front().variance_mm2;
    for (auto& g : p.gaussians) g.variance_mm2 *= scale;
    return p;
}

}  // namespace

// Issue 8: within 3 % of the plateau of the physical response, per channel, at the plan's size.
// The Gaussians narrower than a texel are drawn at the pixel, each through its own edge-resolved
// shadow (common.glsl narrow_visibility), so what is left is where the shadow map places the edge:
// within half a map texel. GPU Gems 3 skin puts 65 % of blue in a Gaussian of 0.08 mm, whose
// response moves by 2.8 % of the plateau per 0.01 mm: at 4096^2 (texel 0.038 mm) the worst
// placement costs 7.5 % (the plan says so) and this slab's measures 3.0 % (0 deg) to 3.9 % (30
// deg); an 8192^2 map keeps it within 3 %. So: 8192^2, 3 %; and the plan's figure is an upper
// bound at both sizes (plus 1.5 % for the blurred levels' shadow filter, which it does not model:
// sigma 1-4 mm, all blurred, measures 0.6-0.8 %).
TEST_F(GpuTest, ShadowEdgesAgainstThePhysicalErfSumAtThePlansSize) {
    for (const auto& [profile, name] : {std::pair{gpugems3_profile(), "GPU Gems 3"},
                                        std::pair{narrowest_01mm_profile(), "narrowest 0.1 mm"},
                                        std::pair{test_profile(), "sigma 1-4 mm"}})
        for (double deg : {0.0, 90.0, 30.0, 45.0}) {
            sss::Rgb expected;
            const auto err = physical_edge_error(profile, deg, name, expected, 8192);
            for (int c = 0; c < 3; ++c) {
                EXPECT_LT(err[c], 0.03) << name << ", edge at " << deg << " deg, channel " << c;
                EXPECT_LT(err[c], expected[c] + 0.015) << name << ", edge at " << deg << " deg, channel " << c;
            }
        }
    for (double deg : {0.0, 30.0, 45.0}) {
        sss::Rgb expected;
        const auto err = physical_edge_error(gpugems3_profile(), deg, "GPU Gems 3", expected, 4096);
        for (int c = 0; c < 3; ++c) EXPECT_LT(err[c], expected[c] + 0.015) << "4096^2 map, edge at " << deg << " deg, channel " << c;
    }
}

// The screen-space method draws its sub-pixel Gaussians as texture space draws its sub-texel ones
// (edge-resolved shadows in the camera pass) and blurs the rest from the camera pass' irradiance
// (GPU Gems 3: 65 % of blue in a Gaussian of 0.08 mm, below the 0.139 mm pixel). Its error at a
// hard shadow edge is the map's edge placement again, within what the plan states (+1.5 %, as
// above): measured (1.3, 2.5, 3.0) % at 0 deg, (0.6, 1.2, 1.7) % at 30, (1.1, 2.1, 2.6) % at 45
// with the 8192^2 map.
TEST_F(GpuTest, ScreenSpaceShadowEdgesAgainstThePhysicalErfSum) {
    for (double deg : {0.0, 30.0, 45.0}) {
        sss::Rgb expected;
        const auto err = physical_edge_error(gpugems3_profile(), deg, "GPU Gems 3, screen space", expected, 8192,
                                             render::Method::Screen);
        for (int c = 0; c < 3; ++c) EXPECT_LT(err[c], expected[c] + 0.015) << "edge at " << deg << " deg, channel " << c;
    }
}
