// The CPU reference's diffusion integral against closed forms (a straight shadow edge on a flat
// slab), its convergence, the hierarchical method against brute force, and bad input.
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include <algorithm>
#include <sys/wait.h>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "reference/diffusion_integral.h"
#include "reference/frame.h"
#include "reference/metrics.h"
#include "scene/procedural_meshes.h"
#include "scene/scene_loader.h"

namespace {

// GPU Gems 3 skin (d'Eon & Luebke 2007): six Gaussians, sigma 0.08 ... 2.72 mm.
sss::DiffusionProfile gpugems_profile() {
    return sss::load_profile(std::string(SKIN_SOURCE_DIR) + "/assets/profiles/skin-gpugems3.json");
}

// A 100 x 100 mm slab in z = 0 under collimated light at normal incidence, with an opaque plate at
// z = 10 mm over x < 0: a straight, perfectly sharp shadow edge along x = 0. No specular layer, so
// the irradiance entering is exactly 1 (x > 0) or 0 (x < 0).
scene::Scene edge_scene(const sss::DiffusionProfile& profile) {
    scene::Scene s;
    s.origin = "test:edge";
    s.camera.position = {0, 0, 100};
    s.camera.orthographic = true;
    s.camera.ortho_height = 110;
    scene::Light l;
    l.direction = {0, 0, -1};
    l.cast_shadows = true;
    s.lights.push_back(l);
    scene::Object slab;
    slab.name = "slab";
    slab.mesh = scene::make_slab(100, 100, 0, {1, 1}, 8);
    slab.material.albedo = glm::vec3(1.0f);
    slab.material.specular_intensity = 0.0f;
    slab.material.profile = profile;
    s.objects.push_back(slab);
    scene::Object plate;
    plate.name = "plate";
    plate.mesh = scene::make_slab(60, 120, 0, {1, 1}, 2);
    plate.model = glm::translate(glm::mat4(1.0f), glm::vec3(-30, 0, 10));
    plate.material.specular_intensity = 0.0f;
    s.objects.push_back(plate);
    return s;
}

double phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// The profile's response to a straight edge at signed distance d mm (into the lit side), channel c:
// sum_k w_k Phi(d / sigma_k) / sum_k w_k.
double erf_sum(const sss::DiffusionProfile& p, double d, int c) {
    double r = 0;
    for (const auto& g : p.gaussians) r += g.weights[c] * phi(d / std::sqrt(g.variance_mm2));
    return r / p.weight_sum()[c];
}

// Largest |M/ΣW − Σ w Φ(d/σ)/Σ w| over 61 points in ±3 σ_max and the three channels.
double edge_error(const scene::Scene& s, const sss::DiffusionProfile& p, int samples) {
    reference::SceneGeometry geo(s);
    reference::Shading shading(geo);
    reference::DiffusionSettings ds;
    ds.brute_samples = samples;
    const auto est = reference::make_diffusion_estimator(shading, ds);
    const double smax = std::sqrt(p.gaussians.back().variance_mm2);
    const sss::Rgb total = p.weight_sum();
    double worst = 0;
    for (int i = 0; i <= 60; ++i) {
        const double d = -3.0 * smax + 6.0 * smax * i / 60.0;
        const auto hit = geo.intersect({float(d), 0.5f, 5.0f}, {0, 0, -1});
        EXPECT_TRUE(hit && hit->object == 0);
        glm::vec3 se;
        const glm::vec3 M = est->exitance(*hit, se);
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(M[c] / total[c] - erf_sum(p, d, c)));
    }
    return worst;
}

// Runs a command line; its exit status and everything it printed (stderr folded in).
std::pair<int, std::string> run(const std::string& cmd) {
    FILE* p = popen((cmd + " 2>&1").c_str(), "r");
    std::string out;
    char buf[512];
    while (fgets(buf, sizeof buf, p)) out += buf;
    const int rc = pclose(p);
    return {WEXITSTATUS(rc), out};
}

reference::ImageError frame_error(const reference::ReferenceFrame& a, const reference::ReferenceFrame& b) {
    return reference::compare_images(a.diffuse, b.diffuse, reference::interior_mask(b.object_id, b.width, b.height));
}

}  // namespace

TEST(ReferenceBrute, ShadowEdgeMatchesTheErfSumOfEveryGaussian) {
    const auto p = gpugems_profile();
    const double err = edge_error(edge_scene(p), p, 4096);
    std::printf("brute edge, GPU Gems 3 skin, 4096 samples: max error %.4f %% of the plateau\n", 100 * err);
    EXPECT_LT(err, 0.005);
}

TEST(ReferenceVisibility, ACoarseConvexBodyDoesNotShadowItselfWhereItsNormalsFaceTheLight) {
    // A smooth convex body cannot shadow itself: every point whose normal faces the light is lit.
    // A 16-segment sphere's flat triangles do shadow themselves near the terminator, where the
    // interpolated normal still faces the light but the facet (or its neighbour) does not: the
    // shadow ray must start on the smooth surface the normals describe (SurfaceHit::shadow_origin).
    scene::Scene s;
    s.origin = "test:coarse-sphere";
    scene::Light l;
    l.direction = glm::normalize(glm::vec3(0.9f, -0.3f, -0.3f));
    l.cast_shadows = true;
    s.lights.push_back(l);
    scene::Object ball;
    ball.name = "ball";
    ball.mesh = scene::make_sphere(10.0f, 16);
    ball.material.profile = gpugems_profile();
    s.objects.push_back(ball);
    reference::SceneGeometry geo(s);
    reference::Shading shading(geo);
    const glm::vec3 L = -l.direction;
    size_t facing = 0, shadowed = 0, flat_shadowed = 0;
    for (const reference::SurfacePoint& p : geo.sample_surface(0, 40000, 7)) {
        if (glm::dot(p.hit.normal, L) < 0.01f) continue;
        ++facing;
        glm::vec3 to_light;
        if (shading.light_irradiance(0, p.hit, to_light) == glm::vec3(0.0f)) ++shadowed;
        // The same shadow ray from the flat triangle, as before the smooth origin.
        reference::SurfaceHit flat = p.hit;
        flat.shadow_origin = flat.position;
        if (shading.light_irradiance(0, flat, to_light) == glm::vec3(0.0f)) ++flat_shadowed;
    }
    std::printf("16-segment sphere: %zu points facing the light, shadowed from the smooth surface %zu, from the flat "
                "triangles %zu\n", facing, shadowed, flat_shadowed);
    EXPECT_GT(facing, 15000u);
    EXPECT_GT(flat_shadowed, facing / 200);  // the facet terminator the test is about exists
    EXPECT_EQ(shadowed, 0u);
}

TEST(ReferenceBrute, APixelGridAveragesTheEdgeResponseOverThePixel) {
    // A straight shadow edge along y at x = 0 on the slab, seen from above through a 3 x 9 frame of
    // 12.2 mm pixels whose middle column spans x = -9.11 ... 3.11 mm. The plate casting it sits
    // out of view (x = -100 ... -40 mm, 10 mm up) under a light 76 degrees from the normal, so the
    // camera sees only the slab. At the pixel centre (x = -3 mm) the exitance is
    // E sum w Phi(-3/sigma) / sum w; with a 4 x 4 grid it is the mean of that response at the four
    // sub-pixel columns (x = -7.58, -4.53, -1.47, 1.58 mm), rows alike. The two differ by more
    // than a tenth of the plateau.
    const auto p = gpugems_profile();
    scene::Scene s = edge_scene(p);
    s.lights[0].direction = glm::normalize(glm::vec3(4, 0, -1));
    s.objects[1].model = glm::translate(glm::mat4(1.0f), glm::vec3(-70, 0, 10));
    s.camera.position = {-3, 0, 100};
    s.camera.target = {-3, 0, 0};
    const double E = 1.0 / std::sqrt(17.0);  // cos theta of the lit side
    const double pixel = s.camera.ortho_height / 9.0, left = -3.0 - 1.5 * pixel;
    auto response = [&](double x, int c) { return erf_sum(p, x, c); };
    reference::ReferenceOptions o;
    o.width = 3, o.height = 9;
    o.pixel_grid = 0;  // the library refuses a grid without points (no division by zero samples)
    EXPECT_THROW(reference::render_reference(s, o), sss::Error);
    o.brute_samples = 16384;  // 1024 per sub-pixel point with the 4 x 4 grid
    for (int n : {1, 4}) {
        o.pixel_grid = n;
        const auto f = reference::render_reference(s, o);
        for (int c = 0; c < 3; ++c) {
            double expected = 0;
            for (int i = 0; i < n; ++i) expected += response(left + pixel * (1 + (i + 0.5) / n), c) / n;
            // The middle column's rows (all on the slab, away from its ends).
            for (int y = 2; y <= 6; ++y) {
                const size_t px = size_t(y) * 3 + 1;
                ASSERT_EQ(f.object_id[px], 0);
                const double M = f.exitance.rgba[4 * px + c] / (E * p.weight_sum()[c]);
                if (y == 4)
                    std::printf("pixel grid %d, channel %d: M / (E sum w) = %.4f, expected %.4f (at the pixel centre %.4f)\n",
                                n, c, M, expected, response(-3.0, c));
                EXPECT_NEAR(M, expected, 0.005) << "grid " << n << ", row " << y << ", channel " << c;
            }
            if (n == 4) {
                EXPECT_GT(expected - response(-3.0, c), 0.1);  // the grid matters here
            }
        }
    }
}

TEST(ReferenceBrute, ConvergesAsSamplesRise) {
    const auto p = gpugems_profile();
    const scene::Scene s = edge_scene(p);
    std::array<double, 4> err{};
    const std::array<int, 4> n{16, 64, 256, 1024};
    for (int i = 0; i < 4; ++i) {
        err[i] = edge_error(s, p, n[i]);
        std::printf("brute edge: %4d samples per point -> max error %.4f %%\n", n[i], 100 * err[i]);
    }
    for (int i = 1; i < 4; ++i) EXPECT_LT(err[i], err[i - 1]);
    EXPECT_LT(err[3], err[0] / 8);  // stratified: faster than 1/sqrt(N) (which would give /8)
}

TEST(ReferenceHierarchical, WithinOnePercentOfBruteOnSphereAndBust) {
    const scene::Scene sphere = scene::load_scene_file(std::string(SKIN_SOURCE_DIR) + "/assets/scenes/sphere.json");
    const scene::Scene bust = scene::default_scene();
    struct Case {
        const char* name;
        const scene::Scene* s;
        uint32_t w, h;
        int samples;
    };
    for (const Case& c : {Case{"sphere", &sphere, 96, 96, 2048}, Case{"bust", &bust, 128, 72, 4096}}) {
        reference::ReferenceOptions o;
        o.width = c.w, o.height = c.h;
        o.brute_samples = c.samples;  // brute's own noise well below the 1 % tested
        const auto brute = reference::render_reference(*c.s, o);
        o.method = reference::Method::Hierarchical;
        const auto hier = reference::render_reference(*c.s, o);
        const auto e = frame_error(hier, brute);
        std::printf("%s %ux%u: hierarchical (eps %.3g sr) vs brute: relative RMS %.3f / %.3f / %.3f %%, energy %.4f / %.4f / %.4f; "
                    "brute %.2f s, hierarchical %.2f s, brute's own s.e. %.3f %%\n",
                    c.name, c.w, c.h, o.epsilon, 100 * e.channel[0].relative_rms, 100 * e.channel[1].relative_rms,
                    100 * e.channel[2].relative_rms, e.channel[0].mean_ratio, e.channel[1].mean_ratio, e.channel[2].mean_ratio,
                    brute.stats["seconds_total"].get<double>(), hier.stats["seconds_total"].get<double>(),
                    100 * brute.stats["mean_relative_standard_error"].get<double>());
        EXPECT_GT(e.pixels, 500u);
        EXPECT_LT(e.worst_relative_rms(), 0.01) << c.name;
    }
}

TEST(ReferenceBadInput, ProfileWithoutMediumForProfileModel) {
    // The GPU Gems 3 Gaussians are published numbers with no medium behind them.
    const auto [rc, out] = run(std::string(SSS_REFERENCE) + " --scene " + SKIN_SOURCE_DIR +
                               "/assets/scenes/sphere.json --size 16x16 --profile-model dipole --json");
    EXPECT_EQ(rc, 1);
    EXPECT_NE(out.find("names no medium"), std::string::npos) << out;
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
}

TEST(ReferenceBadInput, TimeLimitTooShort) {
    const auto [rc, out] = run(std::string(SSS_REFERENCE) + " --method brute --size 64x36 --time-limit 0.000001 --json");
    EXPECT_EQ(rc, 1);
    EXPECT_NE(out.find("--time-limit"), std::string::npos) << out;
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
}

TEST(ReferenceProfileModel, DipoleOfAMediumIntegratesToItsTotalReflectance) {
    // Uniform light on the slab: the exact dipole profile must give M = R_d (its total reflectance).
    sss::DiffusionProfile p = gpugems_profile();
    p.eta = 1.3;
    p.source = {{"sigma_a", {0.032, 0.17, 0.48}}, {"sigma_s_prime", {0.74, 0.88, 1.01}}, {"eta", 1.3}};  // skin1, 1/mm
    scene::Scene s = edge_scene(p);
    s.objects.pop_back();  // no plate: uniform irradiance
    reference::SceneGeometry geo(s);
    reference::Shading shading(geo);
    reference::DiffusionSettings ds;
    ds.brute_samples = 1024;
    ds.profile_model = sss::ModelKind::Dipole;
    const auto est = reference::make_diffusion_estimator(shading, ds);
    sss::MaterialSpec m;
    m.model = sss::ModelKind::Dipole;
    m.sigma_a = {0.032, 0.17, 0.48};
    m.sigma_s_prime = {0.74, 0.88, 1.01};
    m.eta = 1.3;
    const sss::Rgb R = sss::model_total_reflectance(m);
    const auto hit = geo.intersect({0, 0, 5}, {0, 0, -1});
    glm::vec3 se;
    const glm::vec3 M = est->exitance(*hit, se);
    for (int c = 0; c < 3; ++c) {
        std::printf("dipole skin1 channel %d: M %.5f, R_d %.5f (s.e. %.5f)\n", c, M[c], R[c], se[c]);
        EXPECT_NEAR(M[c], R[c], 0.003 * R[c] + 3 * se[c]);  // the 1e-5 tail cut-off and the table
    }
}

TEST(ReferenceBadInput, ArgumentErrorsAreOneLineExitOne) {
    for (const char* args : {"--bogus", "--method foo --json", "--size", "--size 0x10 --json", "--exposure nan --json",
                             "--samples abc --json", "--profile-model nope --json", "--seed -1 --json",
                             "--pixel-grid 0 --json"}) {
        const auto [rc, out] = run(std::string(SSS_REFERENCE) + " " + args);
        EXPECT_EQ(rc, 1) << args;
        EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << args << ": " << out;
        EXPECT_EQ(out.rfind("sss-reference: error: ", 0), 0u) << args << ": " << out;
    }
}
