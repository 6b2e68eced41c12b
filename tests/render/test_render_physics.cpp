// Physics of the texture-space path against closed forms: plateau (profile weights and Fresnel
// terms), the 1-D edge response of the Gaussian sum (erf terms), stretch-correction invariance,
// and energy conservation on a sphere.
#include <algorithm>
#include <cstdio>
#include <functional>
#include <cmath>
#include <numbers>

#include "render_test_util.h"
#include "sss/fresnel.h"
#include "sss/montecarlo.h"
#include "sss/profile.h"

using namespace skin_test;

namespace {

double Phi(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

// Radiance expected at the centre of a uniformly lit slab at normal incidence and normal view:
//   L = R_c (1 - F(eta, 1)) (1 - F(eta, 1)) / (pi (1 - F_dr(eta)))
// (Fresnel transmission in, total reflectance of the profile, normalised Fresnel transmission out).
double plateau_radiance(double total_reflectance, double eta) {
    const double T = 1.0 - sss::fresnel_dielectric(eta, 1.0);
    return total_reflectance * T * T / (std::numbers::pi * (1.0 - sss::diffuse_fresnel_reflectance_exact(eta)));
}

// An albedo texture (sRGB 0 or 255, so exactly 0 or 1 in linear) lit where the texel index along
// `across_v ? v : u` is >= edge_texel. With pre-scatter mix 1 this is a sharp irradiance edge.
scene::Image8 edge_texture(int size, bool across_v, int edge_texel) {
    scene::Image8 img;
    img.width = img.height = size;
    img.srgb = true;
    img.origin = "test:edge";
    img.rgba.resize(size_t(size) * size * 4);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const uint8_t v = (across_v ? y : x) >= edge_texel ? 255 : 0;
            uint8_t* p = &img.rgba[(size_t(y) * size + x) * 4];
            p[0] = p[1] = p[2] = v;
            p[3] = 255;
        }
    return img;
}

struct EdgeSample {
    double d_mm;                       // signed distance into the lit side
    std::array<double, 3> measured;    // L / L_plateau per channel
    std::array<double, 3> analytic;    // sum_k w_k Phi(d / sigma_k) / sum_k w_k
};

std::vector<EdgeSample> edge_response(glm::vec2 uv_scale, bool across_v, bool stretch_correction, int edge_texel,
                                      const sss::DiffusionProfile& profile = test_profile(), int kTex = 512,
                                      const std::function<void(render::RenderOptions&)>& adjust = {},
                                      std::vector<render::PlannedLevel>* levels = nullptr) {
    auto scene = slab_scene(profile, uv_scale, across_v ? 100.0f : 25.0f);
    auto& mat = scene.objects[0].material;
    mat.albedo_texture = edge_texture(kTex, across_v, edge_texel);
    mat.pre_scatter_mix = 1.0f;
    render::Renderer r(context(), scene);
    render::RenderOptions o;
    o.width = across_v ? 128 : 512;
    o.height = across_v ? 512 : 128;
    o.irradiance_size = kTex;
    o.specular = false;
    o.stretch_correction = stretch_correction;
    if (adjust) adjust(o);
    const auto plan = r.plan(o);
    if (levels) *levels = plan.objects.at(0).levels;
    r.render(plan);
    const auto hdr = r.read_hdr();
    EXPECT_TRUE(all_finite(hdr));
    // Slab top: u = s_u (x/100 + 1/2), v = s_v (1/2 - y/100); image row 0 is +y.
    const double edge_uv = double(edge_texel) / kTex;
    const double edge_mm = across_v ? 100.0 * (0.5 - edge_uv / uv_scale.y) : 100.0 * (edge_uv / uv_scale.x - 0.5);
    auto sample_at = [&](int i) {
        const double coord = across_v ? 50.0 - (i + 0.5) / o.height * 100.0 : (i + 0.5) / o.width * 100.0 - 50.0;
        const glm::vec4 L = across_v ? pixel(hdr, 64, i) : pixel(hdr, i, 64);
        return std::pair{across_v ? edge_mm - coord : coord - edge_mm, L};
    };
    // Plateau 30 mm into the lit side (7.5 sigma of the widest Gaussian).
    glm::vec4 plateau(0.0f);
    const int n = across_v ? int(o.height) : int(o.width);
    for (int i = 0; i < n; ++i) {
        auto [d, L] = sample_at(i);
        if (std::abs(d - 30.0) < 0.3) plateau = L;
    }
    EXPECT_GT(plateau.r, 0.0f);
    std::vector<EdgeSample> out;
    const double sigma_max = std::sqrt(profile.gaussians.back().variance_mm2);
    for (int i = 0; i < n; ++i) {
        auto [d, L] = sample_at(i);
        if (std::abs(d) > 3 * sigma_max) continue;
        EdgeSample s{d, {}, {}};
        for (int c = 0; c < 3; ++c) {
            double num = 0, den = 0;
            for (const auto& g : profile.gaussians) {
                num += g.weights[c] * Phi(d / std::sqrt(g.variance_mm2));
                den += g.weights[c];
            }
            s.analytic[c] = num / den;
            s.measured[c] = L[c] / plateau[c];
        }
        out.push_back(s);
    }
    return out;
}

double max_error(const std::vector<EdgeSample>& v) {
    double e = 0;
    for (const auto& s : v)
        for (int c = 0; c < 3; ++c) e = std::max(e, std::abs(s.measured[c] - s.analytic[c]));
    return e;
}

}  // namespace

TEST_F(GpuTest, PlateauEqualsProfileWeightsAndFresnel) {
    const auto profile = test_profile();
    auto scene = slab_scene(profile, {1, 1}, 100.0f);
    render::Renderer r(context(), scene);
    render::RenderOptions o;
    o.width = o.height = 128;
    o.irradiance_size = 256;
    o.specular = false;
    r.render(r.plan(o));
    const auto hdr = r.read_hdr();
    ASSERT_TRUE(all_finite(hdr));
    const auto R = profile.weight_sum();
    for (int c = 0; c < 3; ++c) {
        double sum = 0;
        for (int y = 62; y < 66; ++y)
            for (int x = 62; x < 66; ++x) sum += pixel(hdr, x, y)[c];
        const double measured = sum / 16, expected = plateau_radiance(R[c], profile.eta);
        std::printf("plateau channel %d: measured/expected = %.5f\n", c, measured / expected);
        EXPECT_NEAR(measured / expected, 1.0, 0.01) << "channel " << c << ": " << measured << " vs " << expected;
    }
}

TEST_F(GpuTest, EdgeResponseMatchesErfSumAlongU) {
    const auto samples = edge_response({1, 1}, false, true, 256);
    ASSERT_GT(samples.size(), 100u);
    std::printf("edge along u: %zu samples, max |error| = %.4f of the plateau\n", samples.size(), max_error(samples));
    EXPECT_LE(max_error(samples), 0.02);
}

TEST_F(GpuTest, EdgeResponseMatchesErfSumAlongV) {
    const auto samples = edge_response({1, 1}, true, true, 256);
    ASSERT_GT(samples.size(), 100u);
    std::printf("edge along v: %zu samples, max |error| = %.4f of the plateau\n", samples.size(), max_error(samples));
    EXPECT_LE(max_error(samples), 0.02);
}

// One wide Gaussian (sigma 2 mm) on a fine atlas (1024^2 over 100 mm: 2.5 sigma is 51 texels): the
// kernel needs more taps than a pass has, so they go every 4th texel. The taps were clamped to 15
// a side before, which cut the kernel at 0.73 sigma and left it 0.19 of its variance (an 8 mm
// sphere with skin1 at 1024^2 had a level at 0.82 of its variance). Before: 17.6 % of the plateau.
TEST_F(GpuTest, EdgeResponseOfAWideGaussianOnAFineAtlasMatchesErf) {
    sss::DiffusionProfile wide;
    wide.eta = 1.4;
    wide.gaussians = {{4.0, {0.5, 0.5, 0.5}}};
    const auto samples = edge_response({1, 1}, false, true, 512, wide, 1024);
    ASSERT_GT(samples.size(), 50u);
    std::printf("wide Gaussian, edge along u at 1024^2: %zu samples, max |error| = %.4f of the plateau\n", samples.size(),
                max_error(samples));
    EXPECT_LE(max_error(samples), 0.02);
}

// A reduced level looked up as a cubic B-spline (frame_plan.cpp, lookup_edge_error): one Gaussian
// (sigma 2 mm) on a 512^2 atlas over 100 mm runs at 64^2 (texel 1.56 mm = 0.78 sigma), the level
// blurred by sigma^2 - h^2/3 and the lookup adding the rest. Against Phi(d / sigma) it may err by
// the chain's own error (the same level at full resolution, a budget of 1e-5) plus the 0.5 %
// lookup budget; the same 64^2 level looked up bilinearly (allowed by a 2 % budget) errs by about
// 0.242 (h / sigma)^2 / 8 = 1.8 % more.
TEST_F(GpuTest, ReducedLevelLookedUpAsCubicBSplineMatchesErf) {
    sss::DiffusionProfile wide;
    wide.eta = 1.4;
    wide.gaussians = {{4.0, {0.5, 0.5, 0.5}}};
    struct Run {
        const char* name;
        double budget;
        bool bspline;
        std::vector<render::PlannedLevel> levels;
        double error = 0;
    };
    Run runs[] = {{"full resolution", 1e-5, false, {}}, {"cubic B-spline", 0.005, true, {}}, {"bilinear", 0.02, false, {}}};
    for (Run& run : runs) {
        const auto samples = edge_response({1, 1}, false, true, 261, wide, 512, [&](render::RenderOptions& o) {
            o.bspline_levels = run.bspline;
            o.level_error_budget = run.budget;
        }, &run.levels);
        ASSERT_GT(samples.size(), 50u);
        ASSERT_EQ(run.levels.size(), 1u);
        run.error = max_error(samples);
        std::printf("sigma 2 mm, %s: level %ux%u, edge max |error| %.4f of the plateau\n", run.name, run.levels[0].width,
                    run.levels[0].height, run.error);
    }
    EXPECT_EQ(runs[0].levels[0].width, 512u);
    EXPECT_FALSE(runs[0].levels[0].bspline);
    EXPECT_TRUE(runs[1].levels[0].bspline);
    EXPECT_EQ(runs[1].levels[0].width, 64u);
    EXPECT_EQ(runs[1].levels[0].height, 64u);
    EXPECT_FALSE(runs[2].levels[0].bspline);
    EXPECT_EQ(runs[2].levels[0].width, 64u);
    EXPECT_LE(runs[1].error, runs[0].error + 0.005);
    EXPECT_GT(runs[2].error, runs[0].error + 0.01);

    // The level leaves out s^2 h_uv^2 / 3 at each texel's own stretch s: with v squeezed 1:3 (300 mm
    // per unit v), the edge across v sees three times the mm per texel of the unsqueezed slab.
    std::vector<render::PlannedLevel> squeezed_levels;
    const auto squeezed = edge_response({1, 1.0f / 3.0f}, true, true, 85, wide, 512, {}, &squeezed_levels);
    const auto squeezed_full = edge_response({1, 1.0f / 3.0f}, true, true, 85, wide, 512,
                                             [](render::RenderOptions& o) { o.level_error_budget = 1e-5, o.bspline_levels = false; });
    ASSERT_EQ(squeezed_levels.size(), 1u);
    std::printf("sigma 2 mm, v squeezed 1:3: level %ux%u (%s), edge across v max |error| %.4f; at full resolution %.4f\n",
                squeezed_levels[0].width, squeezed_levels[0].height, squeezed_levels[0].bspline ? "cubic B-spline" : "bilinear", max_error(squeezed),
                max_error(squeezed_full));
    EXPECT_TRUE(squeezed_levels[0].bspline);
    EXPECT_EQ(squeezed_levels[0].height, 4 * squeezed_levels[0].width);  // each axis' texel from its own mm per uv
    EXPECT_LE(max_error(squeezed), max_error(squeezed_full) + 0.005);
}

TEST_F(GpuTest, StretchCorrectionMakesEdgeResponseInvariantToUvScale) {
    // Same slab, v squeezed 1:3 (each texel covers 3x the mm along v). The edge sits on texel 85
    // of 512, 0.2 mm from the centre; the analytic response accounts for that.
    const auto reference = edge_response({1, 1}, true, true, 256);
    const auto stretched = edge_response({1, 1.0f / 3.0f}, true, true, 85);
    ASSERT_GT(stretched.size(), 30u);
    EXPECT_LE(max_error(stretched), 0.03);
    // Direct comparison with the unstretched response, interpolated at the same distance.
    double worst = 0;
    for (const auto& s : stretched) {
        auto it = std::lower_bound(reference.begin(), reference.end(), s.d_mm,
                                   [](const EdgeSample& a, double d) { return a.d_mm < d; });
        if (it == reference.begin() || it == reference.end()) continue;
        const auto& a = *(it - 1);
        const auto& b = *it;
        const double t = (s.d_mm - a.d_mm) / (b.d_mm - a.d_mm);
        for (int c = 0; c < 3; ++c)
            worst = std::max(worst, std::abs(s.measured[c] - (a.measured[c] + t * (b.measured[c] - a.measured[c]))));
    }
    std::printf("stretched 1:3: max |error| vs erf sum = %.4f, vs unstretched response = %.4f\n", max_error(stretched), worst);
    EXPECT_LE(worst, 0.03);

    // Without stretch correction the same setup must fail clearly: the test is sensitive.
    const auto uncorrected = edge_response({1, 1.0f / 3.0f}, true, false, 85);
    std::printf("stretched 1:3 without correction: max |error| = %.4f\n", max_error(uncorrected));
    EXPECT_GT(max_error(uncorrected), 0.06);
}

TEST_F(GpuTest, SphereConservesEnergyThroughTheGaussianChain) {
    const auto profile = test_profile();
    scene::Scene scene = slab_scene(profile, {1, 1}, 120.0f);
    scene.objects[0].name = "sphere";
    scene.objects[0].mesh = scene::make_sphere(50.0f, 128);
    scene.objects[0].material.pre_scatter_mix = 1.0f;
    scene.lights[0].direction = glm::normalize(glm::vec3(-0.3f, -0.4f, -1.0f));
    render::Renderer r(context(), scene);
    render::RenderOptions o;
    o.width = o.height = 64;
    o.irradiance_size = 512;
    o.specular = false;
    o.exitance_pass = true;
    const auto plan = r.plan(o);
    r.render(plan);
    const auto irr = r.read_resource("irradiance[sphere]");
    const auto exitance = r.read_resource("exitance[sphere]");
    const auto stretch = r.read_resource("stretch[sphere]");
    ASSERT_TRUE(all_finite(irr));
    ASSERT_TRUE(all_finite(exitance));
    ASSERT_TRUE(all_finite(r.read_hdr()));
    ASSERT_GE(plan.objects[0].levels.size(), 2u);
    for (size_t l = 0; l < plan.objects[0].levels.size(); ++l)
        ASSERT_TRUE(all_finite(r.read_resource("level[sphere][" + std::to_string(l) + "]")));
    ASSERT_EQ(stretch.width % irr.width, 0);
    const int k = stretch.width / irr.width;
    // dA = |dP/du| |dP/dv| du dv: the latitude-longitude atlas is orthogonal.
    std::array<double, 3> in{0, 0, 0}, out{0, 0, 0};
    double surface = 0;
    for (int y = 0; y < irr.height; ++y)
        for (int x = 0; x < irr.width; ++x) {
            const glm::vec4 e = pixel(irr, x, y);  // area-premultiplied: (E J, J), J the texel's relative area
            if (e.a <= 0.0f) continue;
            double area = 0;
            for (int j = 0; j < k; ++j)
                for (int i = 0; i < k; ++i) {
                    const glm::vec4 s = pixel(stretch, k * x + i, k * y + j);
                    area += double(s.x) * s.y;
                }
            area /= double(k * k) * irr.width * irr.height;
            surface += area;
            for (int c = 0; c < 3; ++c) {
                in[c] += e[c] / e.a * area;
                out[c] += pixel(exitance, x, y)[c] * area;
            }
        }
    const auto R = profile.weight_sum();
    for (int c = 0; c < 3; ++c) {
        ASSERT_GT(in[c], 0.0);
        std::printf("sphere energy channel %d: out / (in * R) = %.5f\n", c, out[c] / (in[c] * R[c]));
        EXPECT_NEAR(out[c] / (in[c] * R[c]), 1.0, 0.02) << "channel " << c;
    }
    // The stretch map measures the sphere's area: sum |dP/du||dP/dv| du dv against 4 pi r^2.
    std::printf("sphere area from the stretch map / (4 pi r^2) = %.5f\n", surface / (4.0 * std::numbers::pi * 50.0 * 50.0));
    EXPECT_NEAR(surface / (4.0 * std::numbers::pi * 50.0 * 50.0), 1.0, 0.02);
}

// The stretch map's z, w: the normal curvature of the u- and v-lines (the blur's chord terms). On a
// sphere every line bends with 1 / r (closed form, outward normals: +1 / r); on a flat slab 0.
// Texels within 20 degrees of a pole are left out (the lines' own geodesic curvature there is
// large and the interpolated normal's derivative across one texel is a chord of a small circle).
TEST_F(GpuTest, StretchMapHoldsTheNormalCurvatureOfTheUvLines) {
    const auto profile = test_profile();
    auto stretch_map = [](const scene::Scene& scene) {  // one small frame makes the object's stretch map
        render::Renderer r(context(), scene);
        render::RenderOptions o;
        o.width = o.height = 64;
        o.irradiance_size = 256;
        r.render(r.plan(o));
        return r.read_resource("stretch[" + scene.objects[0].name + "]");
    };
    for (const float radius : {8.0f, 50.0f}) {
        scene::Scene scene = slab_scene(profile, {1, 1}, 120.0f);
        scene.objects[0].mesh = scene::make_sphere(radius, 128);
        const auto stretch = stretch_map(scene);
        std::vector<double> ku, kv;
        for (int y = 0; y < stretch.height; ++y) {
            const double polar = std::numbers::pi * (y + 0.5) / stretch.height;  // v runs pole to pole
            if (polar < 0.35 || polar > std::numbers::pi - 0.35) continue;
            for (int x = 0; x < stretch.width; ++x) {
                const glm::vec4 s = pixel(stretch, x, y);
                if (s.x <= 0.0f) continue;
                ku.push_back(s.z * radius);
                kv.push_back(s.w * radius);
            }
        }
        ASSERT_GT(ku.size(), 1000u);
        for (auto* k : {&ku, &kv}) std::sort(k->begin(), k->end());
        auto q = [](const std::vector<double>& v, double f) { return v[size_t(f * double(v.size() - 1))]; };
        std::printf("sphere r = %.0f mm: kappa_u r 5/50/95 %% = %.4f / %.4f / %.4f, kappa_v r = %.4f / %.4f / %.4f (%zu texels)\n",
                    radius, q(ku, 0.05), q(ku, 0.5), q(ku, 0.95), q(kv, 0.05), q(kv, 0.5), q(kv, 0.95), ku.size());
        for (auto* k : {&ku, &kv}) {
            EXPECT_NEAR(q(*k, 0.05), 1.0, 0.01);
            EXPECT_NEAR(q(*k, 0.95), 1.0, 0.01);
        }
    }
    // A flat slab: no normal curvature anywhere.
    const auto stretch = stretch_map(slab_scene(profile, {1, 1}, 100.0f));
    double worst = 0;
    for (int y = 0; y < stretch.height; ++y)
        for (int x = 0; x < stretch.width; ++x) {
            const glm::vec4 s = pixel(stretch, x, y);
            if (s.x > 0.0f) worst = std::max({worst, double(std::abs(s.z)), double(std::abs(s.w))});
        }
    std::printf("flat slab: largest |kappa_n| = %.3g 1/mm\n", worst);
    EXPECT_LT(worst, 1e-4);
}

// The shipped transport-fitted skin1 profile on a flat slab lit at normal incidence: the rendered
// radiance at normal view and at 60 degrees must match the project's Monte Carlo radiance in those
// directions within 3 % (the MC tallies exit directions; the reference run here is independent of
// the one the profile was made from: another seed). MC radiance for unit irradiance:
//   L(mu) = (1 - F(eta, 1)) R_mc (L/M)_mc(mu),  (L/M)_mc = bin average over mu in [0.98, 1] and [0.48, 0.52].
TEST_F(GpuTest, TransportSkin1SlabRadianceMatchesMonteCarloAtNormalAnd60DegreeView) {
    const auto profile = sss::load_profile(std::string(SKIN_SOURCE_DIR) + "/assets/profiles/skin1.json");
    ASSERT_TRUE(profile.has_exit_table());
    ASSERT_TRUE(profile.source.contains("sigma_s_prime"));
    // Reference: the project's MC, 50 exit-direction bins of width 0.02 in mu_o.
    std::array<double, 3> mc_normal{}, mc_60{}, mc_se_normal{}, R_mc{};
    for (int c = 0; c < 3; ++c) {
        sss::McOptions o = sss::half_space(profile.source["sigma_s_prime"][c].get<double>(), profile.source["sigma_a"][c].get<double>(), 0.0, profile.eta);
        o.samples = 1000000;
        o.seed = 424242 + c;
        o.angle_bins = 50;
        const sss::McResult r = sss::run_monte_carlo(o);
        R_mc[c] = r.total_reflectance;
        mc_normal[c] = r.exit_radiance[49];
        mc_se_normal[c] = r.exit_radiance_error[49];
        // [0.48, 0.50) and [0.50, 0.52): projected-solid-angle weighted average
        const double w24 = 0.50 * 0.50 - 0.48 * 0.48, w25 = 0.52 * 0.52 - 0.50 * 0.50;
        mc_60[c] = (r.exit_radiance[24] * w24 + r.exit_radiance[25] * w25) / (w24 + w25);
    }
    const double Tin = 1.0 - sss::fresnel_dielectric(profile.eta, 1.0);
    double legacy_worst_normal = 0;  // the test must see the difference the table makes
    for (double view_deg : {0.0, 60.0}) {
        auto scene = slab_scene(profile, {1, 1}, 100.0f);
        const double th = view_deg * std::numbers::pi / 180.0;
        scene.camera.position = {0.0f, float(-100.0 * std::sin(th)), float(100.0 * std::cos(th))};
        scene.camera.up = {0, 1, 0};
        render::Renderer r(context(), scene);
        render::RenderOptions o;
        o.width = o.height = 128;
        o.irradiance_size = 512;
        o.specular = false;
        r.render(r.plan(o));
        const auto hdr = r.read_hdr();
        ASSERT_TRUE(all_finite(hdr));
        for (int c = 0; c < 3; ++c) {
            double sum = 0;
            for (int y = 62; y < 66; ++y)
                for (int x = 62; x < 66; ++x) sum += pixel(hdr, x, y)[c];
            const double measured = sum / 16;
            const double mc = Tin * R_mc[c] * (view_deg == 0.0 ? mc_normal[c] : mc_60[c]);
            // The diffusion exit assumption for comparison (what the renderer did before).
            sss::DiffusionProfile legacy;
            legacy.eta = profile.eta;
            const double old = Tin * R_mc[c] * sss::exit_radiance_factor(legacy, c, std::cos(th));
            std::printf("[transport] skin1 view %2.0f deg channel %d: render %.6f, MC %.6f (L/M s.e. %.2f %%), ratio %.4f; "
                        "diffusion exit formula / MC %.4f\n", view_deg, c, measured, mc, 100 * mc_se_normal[c] / mc_normal[c],
                        measured / mc, old / mc);
            EXPECT_NEAR(measured / mc, 1.0, 0.03) << "view " << view_deg << " channel " << c;
            if (view_deg == 0.0) legacy_worst_normal = std::max(legacy_worst_normal, old / mc - 1.0);
        }
    }
    EXPECT_GT(legacy_worst_normal, 0.03);  // the diffusion exit formula alone would fail this test
}

// Energy-conserving stretch correction where the stretch varies inside the kernel: a small lit
// spot 20 degrees from a latitude-longitude sphere's pole (r = 50 mm, 17 mm from the pole), one
// Gaussian of variance 9 mm^2 (2.5 sigma = 7.5 mm: the kernel stays on this side of the pole,
// where |dP/du| = 2 pi r sin(theta) runs from 0.58x to 1.4x its value at the spot). Physically
// the exitance is the spot convolved with the isotropic Gaussian on the surface, so its moments,
// measured on the sphere itself (closed-form positions and area r^2 sin(theta) dtheta dphi of each
// texel, not the renderer's stretch map) in the tangent plane at the spot (azimuthal equidistant
// coordinates: east = along u, south = along v), are those of the spot plus the profile's:
//   var_M = var_E + v along each axis, centroid_M = centroid_E, sum M dA = w sum E dA.
// (Closer to the pole the separable chain's rows, circles of radius rho around it, limit it: at
// 10 degrees, sigma / rho = 0.34, the u variance is 14 % short.)
TEST_F(GpuTest, StretchWeightsKeepTheKernelsWidthCentroidAndEnergyNearThePole) {
    constexpr int kTex = 256, kSegments = 256;
    constexpr double kRadius = 50.0, kVariance = 9.0, kThetaDeg = 20.0, kSpotMm = 0.8;
    const double g = 4.0 / 1024.0;  // make_sphere's gutter: u = g + (1 - 2g) phi / 2pi, v = g + (1 - 2g) theta / pi
    sss::DiffusionProfile profile;
    profile.eta = 1.4;
    profile.gaussians = {{kVariance, {0.5, 0.7, 0.9}}};
    const double th0 = kThetaDeg * std::numbers::pi / 180.0, ph0 = std::numbers::pi;
    auto position = [&](double th, double ph) {  // procedural_meshes.cpp direction(), times r
        return kRadius * glm::dvec3(-std::sin(th) * std::sin(ph), std::cos(th), -std::sin(th) * std::cos(ph));
    };
    auto angles = [&](int x, int y) {  // texel centre -> (theta, phi)
        return std::pair{std::numbers::pi * (((y + 0.5) / kTex) - g) / (1 - 2 * g),
                         2 * std::numbers::pi * (((x + 0.5) / kTex) - g) / (1 - 2 * g)};
    };
    const glm::dvec3 c = position(th0, ph0), n = glm::normalize(c);
    const glm::dvec3 east = glm::normalize(glm::dvec3(-std::cos(ph0), 0, std::sin(ph0)));  // dP/dphi
    const glm::dvec3 south = glm::cross(east, n);                                            // dP/dtheta
    ASSERT_GT(glm::dot(south, position(th0 + 0.01, ph0) - c), 0.0);
    // Tangent-plane coordinates (mm) of a surface point: geodesic distance along the direction.
    auto coords = [&](const glm::dvec3& p) {
        const glm::dvec3 q = glm::normalize(p);
        const double d = kRadius * std::acos(std::clamp(glm::dot(q, n), -1.0, 1.0));
        glm::dvec3 t = q - glm::dot(q, n) * n;
        const double len = glm::length(t);
        if (len < 1e-12) return glm::dvec2(0);
        t /= len;
        return glm::dvec2(d * glm::dot(t, east), d * glm::dot(t, south));
    };

    scene::Image8 spot;
    spot.width = spot.height = kTex;
    spot.srgb = true;
    spot.origin = "test:spot";
    spot.rgba.assign(size_t(kTex) * kTex * 4, 0);
    for (int y = 0; y < kTex; ++y)
        for (int x = 0; x < kTex; ++x) {
            const auto [th, ph] = angles(x, y);
            uint8_t* p = &spot.rgba[(size_t(y) * kTex + x) * 4];
            p[3] = 255;
            if (th > 0 && th < std::numbers::pi && glm::length(coords(position(th, ph))) < kSpotMm) p[0] = p[1] = p[2] = 255;
        }
    scene::Scene scene = slab_scene(profile, {1, 1}, 120.0f);
    scene.objects[0].name = "sphere";
    scene.objects[0].mesh = scene::make_sphere(float(kRadius), kSegments);
    scene.objects[0].material.pre_scatter_mix = 1.0f;
    scene.objects[0].material.albedo_texture = spot;
    scene.lights[0].direction = glm::vec3(-n);
    render::Renderer r(context(), scene);
    render::RenderOptions o;
    o.width = o.height = 64;
    o.irradiance_size = kTex;
    o.specular = false;
    o.exitance_pass = true;
    const auto plan = r.plan(o);
    ASSERT_EQ(plan.objects[0].levels.size(), 1u);
    r.render(plan);
    const auto irr = r.read_resource("irradiance[sphere]");
    const auto exitance = r.read_resource("exitance[sphere]");
    ASSERT_TRUE(all_finite(irr));
    ASSERT_TRUE(all_finite(exitance));

    struct Moments {
        double m0 = 0;
        glm::dvec2 m1{0}, m2{0};
        glm::dvec2 mean() const { return m1 / m0; }
        glm::dvec2 var() const { return m2 / m0 - mean() * mean(); }
    };
    std::array<Moments, 3> in, out;
    const double cell = (std::numbers::pi / ((1 - 2 * g) * kTex)) * (2 * std::numbers::pi / ((1 - 2 * g) * kTex));
    for (int y = 0; y < kTex; ++y)
        for (int x = 0; x < kTex; ++x) {
            const auto [th, ph] = angles(x, y);
            if (!(th > 0 && th < std::numbers::pi && ph > 0 && ph < 2 * std::numbers::pi)) continue;
            const glm::dvec3 p = position(th, ph);
            if (glm::dot(glm::normalize(p), n) < std::cos(0.5)) continue;  // 25 mm around the spot: 8 sigma
            const double dA = kRadius * kRadius * std::sin(th) * cell;
            const glm::dvec2 q = coords(p);
            const glm::vec4 e = pixel(irr, x, y), m = pixel(exitance, x, y);
            for (int ch = 0; ch < 3; ++ch) {
                if (e.a > 0.0f) {
                    const double E = e[ch] / e.a * dA;
                    in[ch].m0 += E, in[ch].m1 += E * q, in[ch].m2 += E * q * q;
                }
                if (m.a > 0.0f) {
                    const double M = m[ch] * dA;
                    out[ch].m0 += M, out[ch].m1 += M * q, out[ch].m2 += M * q * q;
                }
            }
        }
    for (int ch = 0; ch < 3; ++ch) {
        ASSERT_GT(in[ch].m0, 0.0);
        const double energy = out[ch].m0 / (in[ch].m0 * profile.gaussians[0].weights[ch]);
        const glm::dvec2 var = out[ch].var() - in[ch].var(), shift = out[ch].mean() - in[ch].mean();
        std::printf("pole spot channel %d: variance along u %.3f, along v %.3f mm^2 (profile %.1f), centroid shift (%.3f, %.3f) mm, "
                    "energy out / (in w) = %.4f\n", ch, var.x, var.y, kVariance, shift.x, shift.y, energy);
        EXPECT_NEAR(var.x / kVariance, 1.0, 0.05) << "channel " << ch;
        EXPECT_NEAR(var.y / kVariance, 1.0, 0.05) << "channel " << ch;
        EXPECT_NEAR(energy, 1.0, 0.02) << "channel " << ch;
        EXPECT_LT(glm::length(shift), 0.05 * std::sqrt(kVariance)) << "channel " << ch;
    }
}
