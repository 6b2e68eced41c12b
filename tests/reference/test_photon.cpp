// Photon tracing (src/reference/photon.cpp) against exact transport: a thick slab lit at normal
// incidence is a half-space in its centre, so M / E there is the total diffuse reflectance, known
// exactly for an index-matched isotropic medium (Chandrasekhar's H-function) and, with a Fresnel
// boundary, from the physics library's own 1-D Monte Carlo. Plus determinism and bad input.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "reference/photon.h"
#include "scene/procedural_meshes.h"
#include "sss/fresnel.h"
#include "sss/media.h"
#include "sss/montecarlo.h"
#include "tests/sss/h_function.h"

namespace {

using reference::PhotonOptions;
using reference::SceneGeometry;
using reference::Shading;

// A profile whose `source` names a homogeneous medium (1/mm); one Gaussian so it is a valid profile.
sss::DiffusionProfile medium_profile(sss::Rgb sigma_s_prime, sss::Rgb sigma_a, double eta) {
    sss::DiffusionProfile p;
    p.eta = eta;
    p.gaussians = {{1.0, {0.5, 0.5, 0.5}}};
    p.source = {{"sigma_s_prime", sigma_s_prime}, {"sigma_a", sigma_a}, {"eta", eta}};
    return p;
}

// One object (world units = mm), white, lit straight down by a directional light of irradiance 1.
scene::Scene one_object_scene(scene::Mesh mesh, sss::DiffusionProfile profile, float specular_intensity) {
    scene::Scene sc;
    sc.origin = "test";
    scene::Object obj;
    obj.name = "probe";
    obj.mesh = std::move(mesh);
    obj.material.albedo = glm::vec3(1.0f);
    obj.material.specular_intensity = specular_intensity;
    obj.material.eta = float(profile.eta);
    obj.material.profile = std::move(profile);
    obj.material.profile_origin = "test-profile";
    sc.objects.push_back(std::move(obj));
    scene::Light light;
    light.type = scene::LightType::Directional;
    light.direction = {0.0f, 0.0f, -1.0f};
    light.intensity = 1.0f;
    sc.lights.push_back(light);
    sc.camera.position = {0.0f, 0.0f, 200.0f};
    return sc;
}

// The thick slab: 80 x 80 mm top face at z = 0, 20 mm deep (a closed box). Its centre is a
// half-space for these media: the sides are >= 15 mm (>= 8 diffusion lengths 1/sigma_tr at
// albedo 0.9, sigma_t 1/mm) beyond the gather ball, the bottom 20 mm (transmission ~ exp(-11)).
scene::Mesh thick_slab() { return scene::make_slab(80.0f, 80.0f, 20.0f, {1.0f, 1.0f}, 2); }

// The surface point straight below (x, y) on the top face.
reference::SurfaceHit top_point(const SceneGeometry& g, float x, float y) {
    const auto h = g.intersect({x, y, 1000.0f}, {0.0f, 0.0f, -1.0f});
    EXPECT_TRUE(h.has_value());
    return *h;
}

std::string error_of(const Shading& shading, const PhotonOptions& o) {
    try {
        reference::make_photon_estimator(shading, o);
    } catch (const sss::Error& e) {
        return e.what();
    }
    return "";
}

void expect_one_line_naming(const std::string& message, std::initializer_list<std::string> parts) {
    EXPECT_FALSE(message.empty()) << "expected an sss::Error";
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    for (const auto& p : parts) EXPECT_NE(message.find(p), std::string::npos) << "expected \"" << p << "\" in: " << message;
}

// Gather radius of the slab tests: the central disc of radius 25 mm, where M is flat.
constexpr double kCentralRadiusMm = 25.0;

// M and its standard error over the central disc of the slab's top face, the GPU's irradiance E
// there (the shading code's entering_irradiance) and the tracer's stats.
struct CentreEstimate {
    glm::vec3 M{0}, se{0}, E{0};
    nlohmann::json stats;
};

CentreEstimate estimate_at_centre(const scene::Scene& sc, uint64_t photons, uint64_t seed) {
    const SceneGeometry geometry(sc);
    const Shading shading(geometry);
    PhotonOptions o;
    o.photons_per_light = photons;
    o.gather_radius_mm = kCentralRadiusMm;
    o.seed = seed;
    const auto est = reference::make_photon_estimator(shading, o);
    CentreEstimate r;
    const reference::SurfaceHit centre = top_point(geometry, 0, 0);
    r.M = est->exitance(centre, r.se);
    r.E = shading.entering_irradiance(centre);
    r.stats = est->stats();
    return r;
}

}  // namespace

TEST(Photon, IndexMatchedThickSlabMatchesChandrasekhar) {
    // Channels: albedo 0.5 (sigma_t 1/mm), 0.9 (sigma_t 1/mm) and 0.9 again at sigma_t 2/mm (the
    // reflectance of a half-space depends on the albedo only: a check of the mm bookkeeping).
    // specular_intensity 0: no Fresnel at entry or exit, the boundary is index matched (eta = 1).
    const sss::Rgb ss{0.5, 0.9, 1.8}, sa{0.5, 0.1, 0.2};
    const CentreEstimate r = estimate_at_centre(one_object_scene(thick_slab(), medium_profile(ss, sa, 1.0), 0.0f),
                                                300'000, 20260101);
    const glm::vec3 M = r.M, se = r.se;
    const nlohmann::json& st = r.stats;
    const double E = 1.0;  // irradiance x (1 - 0 F) x albedo^mix = 1 at normal incidence
    EXPECT_EQ(r.E, glm::vec3(1.0f));
    for (int c = 0; c < 3; ++c) {
        const double albedo = ss[c] / (ss[c] + sa[c]);
        const double exact = sss_test::half_space_reflectance(albedo, 1.0);
        const double z = (M[c] / E - exact) / (se[c] / E);
        std::printf("[photon] eta 1, albedo %.2f, sigma_t %.1f/mm: M/E %.5f +- %.5f, H-function %.5f, z = %+.2f\n",
                    albedo, ss[c] + sa[c], M[c] / E, se[c] / E, exact, z);
        EXPECT_LT(std::abs(z), 3.0) << "channel " << c;
        EXPECT_GT(se[c], 0.0f);
        EXPECT_LT(se[c] / M[c], 0.01) << "the test must be able to see a 3 % error";
    }
    std::printf("[photon] %s photons in %.2f s: %.3g photons/s, %.3g walks/s\n",
                st["photons"].dump().c_str(), st["trace_seconds"].get<double>(),
                st["photons_per_second"].get<double>(), st["walks_per_second"].get<double>());
    EXPECT_EQ(st["counters"]["leaked"].get<uint64_t>(), 0u);
    EXPECT_EQ(st["counters"]["truncated"].get<uint64_t>(), 0u);
    // Every photon that hits the top face enters: none is blocked (one object, convex).
    EXPECT_EQ(st["counters"]["blocked"].get<uint64_t>(), 0u);
}

TEST(Photon, FresnelThickSlabMatchesOneDimensionalMonteCarlo) {
    // eta = 1.3, specular_intensity 1: Fresnel transmission at entry (the GPU's E holds 1 - F), internal
    // reflection at exit. The 1-D Monte Carlo's total_reflectance is per unit power entering, the
    // same normalisation as M / E.
    const double eta = 1.3;
    const sss::Rgb ss{0.5, 0.9, 0.9}, sa{0.5, 0.1, 0.1};
    const CentreEstimate r = estimate_at_centre(one_object_scene(thick_slab(), medium_profile(ss, sa, eta), 1.0f),
                                                400'000, 777);
    const glm::vec3 M = r.M, se = r.se;
    // The GPU's irradiance at normal incidence, from the shading code: 1 x (1 - F(1.3, 1)).
    const glm::vec3 E = r.E;
    EXPECT_NEAR(E.x, 1.0 - sss::fresnel_dielectric(eta, 1.0), 1e-6);
    for (int c = 0; c < 2; ++c) {
        sss::McOptions mo = sss::half_space(ss[c], sa[c], 0.0, eta);
        mo.samples = 400'000;
        mo.seed = 99 + c;
        const sss::McResult mc = sss::run_monte_carlo(mo);
        const double R = M[c] / E[c], se_R = se[c] / E[c];
        const double z = (R - mc.total_reflectance) / std::hypot(se_R, mc.standard_error);
        std::printf("[photon] eta 1.3, albedo %.2f: M/E %.5f +- %.5f, 1-D MC %.5f +- %.5f, z = %+.2f\n",
                    ss[c] / (ss[c] + sa[c]), R, se_R, mc.total_reflectance, mc.standard_error, z);
        EXPECT_LT(std::abs(z), 3.0) << "channel " << c;
        EXPECT_LT(se_R / R, 0.01);
    }
    // Channels 1 and 2 trace the same medium with independent walks: they agree within their errors.
    EXPECT_LT(std::abs(M[1] - M[2]) / std::hypot(se[1], se[2]), 3.0);
    EXPECT_GT(r.stats["counters"]["boundary_reflections"].get<uint64_t>(), 0u);
}

TEST(Photon, PointLightAndAmbientMatchTheHalfSpace) {
    // The other two ways photons are emitted, on the index-matched thick slab (albedo 0.5, 0.9, 0.9):
    //  - a point light of intensity I at height h above the centre: E(rho) = I h / (h^2 + rho^2)^1.5,
    //    whose mean over the gather disc is (I / h^2) (2 h^2 / r^2) (1 - 1 / sqrt(1 + r^2 / h^2));
    //    incidence within 3 degrees of the normal, where R(mu0) differs from R(1) by < 1e-4;
    //  - ambient irradiance A (uniform radiance from every direction): M = A x the half-space's
    //    diffuse-illumination reflectance 1 - 2 sqrt(1 - albedo) int H mu dmu.
    const sss::Rgb ss{0.5, 0.9, 1.8}, sa{0.5, 0.1, 0.2};
    const double h = 500.0, r = kCentralRadiusMm, I = 250000.0, A = 0.7;
    for (bool ambient : {false, true}) {
        scene::Scene sc = one_object_scene(thick_slab(), medium_profile(ss, sa, 1.0), 0.0f);
        if (ambient) {
            sc.lights.clear();
            sc.ambient = glm::vec3(float(A));
        } else {
            sc.lights[0].type = scene::LightType::Point;
            sc.lights[0].position = {0.0f, 0.0f, float(h)};
            sc.lights[0].intensity = float(I);
        }
        const CentreEstimate est = estimate_at_centre(sc, ambient ? 150'000 : 100'000, 4242);
        const glm::vec3 M = est.M, se = est.se;
        const double E_mean = I / (h * h) * (2.0 * h * h / (r * r)) * (1.0 - 1.0 / std::sqrt(1.0 + r * r / (h * h)));
        for (int c = 0; c < 3; ++c) {
            const double albedo = ss[c] / (ss[c] + sa[c]);
            const double expected = ambient ? A * sss_test::half_space_diffuse_reflectance(albedo)
                                            : E_mean * sss_test::half_space_reflectance(albedo, 1.0);
            const double z = (M[c] - expected) / se[c];
            std::printf("[photon] %s, albedo %.2f: M %.5f +- %.5f, expected %.5f, z = %+.2f\n",
                        ambient ? "ambient" : "point light", albedo, M[c], se[c], expected, z);
            EXPECT_LT(std::abs(z), 3.0) << (ambient ? "ambient" : "point light") << " channel " << c;
            EXPECT_LT(se[c] / M[c], 0.015);
        }
    }
}

TEST(Photon, SpotLightFalloffMatchesTheGpuIrradiance) {
    // A spot light 500 mm above the slab's centre, its axis tilted 10 degrees so the gather disc sits
    // on the falloff ramp between the inner (5 deg) and outer (15 deg) cones: expected M = R(1) x the
    // mean over the disc of the GPU's irradiance (Shading::entering_irradiance, equal-area polar
    // quadrature). R is narrow (1 / sigma_tr < 2 mm) against the ramp (~90 mm), so convolving E with
    // R changes its disc mean by < 0.1 %.
    const sss::Rgb ss{0.5, 0.9, 1.8}, sa{0.5, 0.1, 0.2};
    const double r = kCentralRadiusMm;
    scene::Scene sc = one_object_scene(thick_slab(), medium_profile(ss, sa, 1.0), 0.0f);
    scene::Light& spot = sc.lights[0];
    spot.type = scene::LightType::Spot;
    spot.position = {0.0f, 0.0f, 500.0f};
    const float tilt = glm::radians(10.0f);
    spot.direction = {std::sin(tilt), 0.0f, -std::cos(tilt)};
    spot.inner_cone_deg = 5.0f;
    spot.outer_cone_deg = 15.0f;
    spot.intensity = 250000.0f;
    const CentreEstimate est = estimate_at_centre(sc, 100'000, 99);
    const SceneGeometry geometry(sc);
    const Shading shading(geometry);
    double E_mean = 0;
    const int rings = 40, sectors = 64;
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < sectors; ++j) {
            const double rho = r * std::sqrt((i + 0.5) / rings), phi = 2.0 * M_PI * (j + 0.5) / sectors;
            E_mean += shading.entering_irradiance(top_point(geometry, float(rho * std::cos(phi)), float(rho * std::sin(phi)))).x;
        }
    E_mean /= rings * sectors;
    const double E_centre = shading.entering_irradiance(top_point(geometry, 0, 0)).x;
    EXPECT_LT(E_centre, 0.9 * 250000.0 / (500.0 * 500.0)) << "the disc must lie on the falloff ramp";
    for (int c = 0; c < 3; ++c) {
        const double expected = E_mean * sss_test::half_space_reflectance(ss[c] / (ss[c] + sa[c]), 1.0);
        const double z = (est.M[c] - expected) / est.se[c];
        std::printf("[photon] spot light (falloff %.3f at the centre), channel %d: M %.5f +- %.5f, expected %.5f, z = %+.2f\n",
                    E_centre / (250000.0 / (500.0 * 500.0)), c, est.M[c], est.se[c], expected, z);
        EXPECT_LT(std::abs(z), 3.0) << "channel " << c;
        EXPECT_LT(est.se[c] / est.M[c], 0.015);
    }
}

TEST(Photon, NonAbsorbingSphereReturnsAllPowerThroughItsSurface) {
    // sigma_a = 0: a photon that enters can only leave (implicit capture keeps weight 1, so Russian
    // roulette never fires), with Fresnel internal reflection at a curved tessellated surface: the
    // power leaving equals the power entering, and no walk leaks through the mesh or is truncated.
    const scene::Scene sc = one_object_scene(scene::make_sphere(15.0f, 48), medium_profile({1.0, 2.0, 0.5}, {0, 0, 0}, 1.4), 1.0f);
    const SceneGeometry geometry(sc);
    const Shading shading(geometry);
    PhotonOptions o;
    o.photons_per_light = 4'000;
    const nlohmann::json c = reference::make_photon_estimator(shading, o)->stats()["counters"];
    for (int ch = 0; ch < 3; ++ch) {
        const double in = c["entered_power"][ch].get<double>(), out = c["exit_power"][ch].get<double>();
        EXPECT_GT(in, 0.0);
        EXPECT_NEAR(out / in, 1.0, 1e-9) << "channel " << ch;
    }
    EXPECT_EQ(c["leaked"].get<uint64_t>(), 0u);
    EXPECT_EQ(c["truncated"].get<uint64_t>(), 0u);
    EXPECT_EQ(c["absorbed"].get<uint64_t>(), 0u);
    EXPECT_EQ(c["exited"].get<uint64_t>(), c["walks"].get<uint64_t>());
    EXPECT_GT(c["boundary_reflections"].get<uint64_t>(), 0u);
}

TEST(Photon, OverlappingClosedPartsAreOneVolume) {
    // The procedural bust's ears are closed plates whose front edge is buried in the closed head:
    // the volume is their union. With sigma_a = 0 every walk must leave through the outer surface
    // (exit power = entered power) and none may count as leaked; ambient photons are not started
    // on the buried parts of the ears (counted as blocked). mfp 20 mm keeps the walks short.
    scene::Scene sc = one_object_scene(scene::make_bust(32), medium_profile({0.05, 0.05, 0.05}, {0, 0, 0}, 1.4), 1.0f);
    sc.lights[0].direction = {0.6f, -0.3f, -0.2f};  // onto the ear side
    sc.ambient = glm::vec3(0.2f);
    const SceneGeometry geometry(sc);
    ASSERT_TRUE(geometry.open_edges(0).empty());
    const Shading shading(geometry);
    PhotonOptions o;
    o.photons_per_light = 3'000;
    const nlohmann::json c = reference::make_photon_estimator(shading, o)->stats()["counters"];
    // A walk that slips out through rounding is caught (leaked) rather than walking on outside; the
    // walks of an earlier version that offset points along the normal did so 2-3 times in 1e4.
    for (int ch = 0; ch < 3; ++ch)
        EXPECT_NEAR((c["exit_power"][ch].get<double>() + c["leaked_power"][ch].get<double>()) /
                        c["entered_power"][ch].get<double>(),
                    1.0, 1e-9);
    std::printf("[photon] bust, sigma_a 0: %s of %s walks leaked\n", c["leaked"].dump().c_str(), c["walks"].dump().c_str());
    EXPECT_LE(double(c["leaked"].get<uint64_t>()), 1e-4 * c["walks"].get<double>()) << c.dump();
    EXPECT_EQ(c["exited"].get<uint64_t>() + c["leaked"].get<uint64_t>(), c["walks"].get<uint64_t>()) << c.dump();
    EXPECT_EQ(c["truncated"].get<uint64_t>(), 0u);
    EXPECT_GT(c["blocked"].get<uint64_t>(), 0u);
}

TEST(Photon, DeterministicForSeedAndIndependentOfThreadCount) {
    // Two emitters (the light and ambient), so the order in which their chunks are gathered counts.
    scene::Scene sc = one_object_scene(scene::make_sphere(30.0f, 48), medium_profile({1.0, 1.2, 1.5}, {0.1, 0.2, 0.3}, 1.4), 1.0f);
    sc.ambient = glm::vec3(0.3f);
    const SceneGeometry geometry(sc);
    const Shading shading(geometry);
    PhotonOptions o;
    o.photons_per_light = 6'000;
    o.seed = 5;
    auto sample = [&](const reference::ExitanceEstimator& est) {
        std::vector<float> v;
        for (float x : {-20.0f, 0.0f, 7.0f})
            for (float y : {-10.0f, 0.0f, 15.0f}) {
                glm::vec3 se;
                const glm::vec3 M = est.exitance(top_point(geometry, x, y), se);
                v.insert(v.end(), {M.x, M.y, M.z, se.x, se.y, se.z});
            }
        return v;
    };
    const auto a = sample(*reference::make_photon_estimator(shading, o));
    const auto b = sample(*reference::make_photon_estimator(shading, o));
    std::vector<float> one;
    {
        tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
        one = sample(*reference::make_photon_estimator(shading, o));
    }
    EXPECT_EQ(a, b);
    EXPECT_EQ(a, one);
    EXPECT_GT(a[0], 0.0f);
    o.seed = 6;
    EXPECT_NE(sample(*reference::make_photon_estimator(shading, o)), a);
}

TEST(Photon, ErrorsAreOneLineNamingTheProblem) {
    // A profile whose source names no medium (published Gaussians).
    {
        sss::DiffusionProfile p = medium_profile({1, 1, 1}, {0.1, 0.1, 0.1}, 1.3);
        p.source = nlohmann::json::object();
        const scene::Scene sc = one_object_scene(thick_slab(), p, 1.0f);
        const SceneGeometry g(sc);
        const Shading sh(g);
        expect_one_line_naming(error_of(sh, {}), {"probe", "source", "medium"});
    }
    // An open mesh: a single quad grid (no box below); the message gives edges with coordinates.
    {
        const scene::Scene sc = one_object_scene(scene::make_slab(10.0f, 10.0f, 0.0f, {1, 1}, 1),
                                                 medium_profile({1, 1, 1}, {0.1, 0.1, 0.1}, 1.3), 1.0f);
        const SceneGeometry g(sc);
        const Shading sh(g);
        expect_one_line_naming(error_of(sh, {}), {"probe", "closed", "open edges", "(-5, -5, 0)"});
    }
    // A layered source.
    {
        sss::DiffusionProfile p = medium_profile({1, 1, 1}, {0.1, 0.1, 0.1}, 1.3);
        p.source = {{"layers",
                     {{{"sigma_a", {0.1, 0.1, 0.1}}, {"sigma_s_prime", {1, 1, 1}}, {"thickness_mm", 0.5}},
                      {{"sigma_a", {0.1, 0.1, 0.1}}, {"sigma_s_prime", {2, 2, 2}}, {"semi_infinite", true}}}}};
        const scene::Scene sc = one_object_scene(thick_slab(), p, 1.0f);
        const SceneGeometry g(sc);
        const Shading sh(g);
        expect_one_line_naming(error_of(sh, {}), {"probe", "layered"});
    }
    // A time limit too short to trace any photon, no photons, a negative radius.
    {
        const scene::Scene sc = one_object_scene(thick_slab(), medium_profile({1, 1, 1}, {0.1, 0.1, 0.1}, 1.3), 1.0f);
        const SceneGeometry g(sc);
        const Shading sh(g);
        PhotonOptions o;
        o.time_limit_s = 1e-9;  // spent while setting up
        expect_one_line_naming(error_of(sh, o), {"time limit", "too short", "no photon"});
        // A limit past the set-up but inside the first batch (1024 photons per emitter take
        // milliseconds). The set-up's own time varies with the machine (0.3 ms under the sanitizers),
        // so the limit doubles from 0.1 ms until the set-up fits in it.
        std::string message;
        for (o.time_limit_s = 1e-4; o.time_limit_s < 0.1; o.time_limit_s *= 2) {
            message = error_of(sh, o);
            if (message.find("setting up took") == std::string::npos) break;
        }
        expect_one_line_naming(message, {"time limit", "too short", "first 1024 photons"});
        o = {};
        o.photons_per_light = 0;
        expect_one_line_naming(error_of(sh, o), {"photons"});
        o = {};
        o.gather_radius_mm = -1;
        expect_one_line_naming(error_of(sh, o), {"gather radius"});
    }
}

TEST(Photon, TimeLimitStopsTracingWithAnEstimate) {
    // Albedo 0.9: the first batch (1024 photons) takes a few ms, far below the limit.
    const scene::Scene sc = one_object_scene(thick_slab(), medium_profile({0.9, 0.9, 0.9}, {0.1, 0.1, 0.1}, 1.3), 1.0f);
    const SceneGeometry g(sc);
    const Shading sh(g);
    PhotonOptions o;
    o.photons_per_light = 1'000'000'000;
    o.time_limit_s = 0.5;
    int calls = 0;
    double last = 0;
    o.progress = [&](double done, const std::string& what) {
        ++calls;
        EXPECT_GE(done, last);
        EXPECT_EQ(what, "photons");
        last = done;
    };
    const auto t0 = std::chrono::steady_clock::now();
    const auto est = reference::make_photon_estimator(sh, o);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const nlohmann::json st = est->stats();
    EXPECT_TRUE(st["stopped_by_time_limit"].get<bool>());
    EXPECT_GT(st["photons"].get<uint64_t>(), 0u);
    EXPECT_GT(st["batches"].get<uint64_t>(), 1u);
    EXPECT_LT(st["photons"].get<uint64_t>(), o.photons_per_light);
    EXPECT_GT(calls, 0);
    EXPECT_LT(s, 5.0) << "stops within a batch of the limit";
    glm::vec3 se;
    EXPECT_GT(est->exitance(top_point(g, 0, 0), se).x, 0.0f);
}

// Benchmark, not a test (disabled; run with --gtest_also_run_disabled_tests --gtest_filter='*Benchmark*'):
// photons per second on a head-sized sphere of Jensen's skin1 (radius 80 mm, eta 1.3, specular
// on), and the seconds to a 1 % standard error of M over a face-sized region (the cap cut by a
// ball of radius 75 mm around the lit pole: area pi 75^2 = 17 671 mm^2 on a sphere, exactly) and
// per pixel (a 1 mm gather ball at the pole). Standard errors fall as 1 / sqrt(time).
TEST(Photon, DISABLED_SphereFaceBenchmark) {
    const sss::Medium& skin = sss::find_medium("skin1");
    const scene::Scene sc = one_object_scene(scene::make_sphere(80.0f, 96), medium_profile(skin.sigma_s_prime, skin.sigma_a, 1.3), 1.0f);
    const SceneGeometry geometry(sc);
    const Shading shading(geometry);
    PhotonOptions o;
    o.photons_per_light = 300'000;
    o.seed = 3;
    for (double r : {75.0, 1.0}) {
        o.gather_radius_mm = r;
        const auto est = reference::make_photon_estimator(shading, o);
        const nlohmann::json st = est->stats();
        const double s = st["trace_seconds"].get<double>();
        glm::vec3 se;
        const glm::vec3 M = est->exitance(top_point(geometry, 0, 0), se);
        double worst = 0;
        for (int c = 0; c < 3; ++c) worst = std::max(worst, double(se[c] / M[c]));
        std::printf("[photon bench] skin1 sphere r 80 mm, %s photons, %d threads: %.3g photons/s, %.3g walks/s, "
                    "%.3g collisions/s; gather ball %.0f mm: M (%.4f %.4f %.4f) +- (%.2f %.2f %.2f) %%; "
                    "seconds to 1 %% (worst channel): %.3g\n",
                    st["photons"].dump().c_str(), st["threads"].get<int>(), st["photons_per_second"].get<double>(),
                    st["walks_per_second"].get<double>(), st["counters"]["collisions"].get<double>() / s, r, M.x, M.y,
                    M.z, 100 * se.x / M.x, 100 * se.y / M.y, 100 * se.z / M.z, s * (worst / 0.01) * (worst / 0.01));
    }
}
