// Screen-space diffusion (issue 9) against closed forms: the plateau of a uniform slab, the edge
// response of the Gaussian sum sum_k w_k Phi(d / sigma_k) / sum_k w_k along x, y and at 45 degrees
// (orthographic), the edge width in mm on a slab seen at 45 degrees (perspective), no light across a
// depth discontinuity or onto the background, two profiles side by side each with its own, and no
// trace of an earlier frame in the screen-space targets.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <glm/gtc/matrix_transform.hpp>

#include "render_test_util.h"
#include "sss/fresnel.h"

using namespace skin_test;

namespace {

double Phi(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

// sum_k w_kc Phi(d / sigma_k) / sum_k w_kc: a straight edge of irradiance convolved with the profile.
double erf_sum(const sss::DiffusionProfile& p, int c, double d) {
    double num = 0, den = 0;
    for (const auto& g : p.gaussians) {
        num += g.weights[c] * Phi(d / std::sqrt(g.variance_mm2));
        den += g.weights[c];
    }
    return num / den;
}

double sigma_max(const sss::DiffusionProfile& p) { return std::sqrt(p.gaussians.back().variance_mm2); }

// A size^2 albedo texture (linear UNORM: 0 or 1) over a slab of side_mm centred at the origin with
// uv = (x / side + 1/2, 1/2 - y / side): lit where n . (x, y) > 0, texels centred on the edge half
// lit (128/255; at 45 degrees a whole row of them: counted fully they would move the edge by a
// texel / (2 sqrt 2)).
scene::Image8 edge_texture(int size, double side_mm, glm::dvec2 n) {
    scene::Image8 img;
    img.width = img.height = size;
    img.srgb = false;
    img.origin = "test:edge";
    img.rgba.resize(size_t(size) * size * 4);
    for (int j = 0; j < size; ++j)
        for (int i = 0; i < size; ++i) {
            const glm::dvec2 p(((i + 0.5) / size - 0.5) * side_mm, (0.5 - (j + 0.5) / size) * side_mm);
            const double d = glm::dot(n, p);
            const uint8_t v = std::abs(d) < 1e-9 * side_mm ? 128 : d > 0 ? 255 : 0;
            uint8_t* q = &img.rgba[(size_t(j) * size + i) * 4];
            q[0] = q[1] = q[2] = v;
            q[3] = 255;
        }
    return img;
}

// No specular layer and s = 0: the radiance is M / pi whatever the view angle (diffuse_radiance),
// and the light entering is E cos (no Fresnel), so L / L_plateau is M / M_plateau exactly.
void lambertian(scene::Object& o) {
    o.material.specular_intensity = 0.0f;
    o.material.pre_scatter_mix = 1.0f;  // the albedo texture is the irradiance edge; post-scatter albedo 1
}

render::RenderOptions screen_options(uint32_t w, uint32_t h) {
    render::RenderOptions o;
    o.width = w;
    o.height = h;
    o.method = render::Method::Screen;
    o.specular = false;
    return o;
}

struct Edge {
    double max_error = 0;  // max |L / L_plateau - erf sum| over |d| <= 3 sigma_max, all channels
    int samples = 0;
};

// Orthographic top view (80 mm, 256^2, 0.3125 mm per pixel) of a 100 mm slab whose albedo has an
// edge through the centre with normal n: every pixel within 3 sigma_max of the edge (and at least
// that far from the frame's border) against the erf sum at its distance d = n . (x, y); plateau =
// the mean at d in [25, 35] mm.
Edge orthographic_edge(glm::dvec2 n) {
    const auto profile = test_profile();
    auto scene = slab_scene(profile, {1, 1}, 80.0f);
    lambertian(scene.objects[0]);
    scene.objects[0].material.albedo_texture = edge_texture(512, 100.0, n);
    render::Renderer r(context(), scene);
    const auto o = screen_options(256, 256);
    const auto plan = r.plan(o);
    EXPECT_TRUE(plan.objects[0].screen_space());
    EXPECT_EQ(plan.objects[0].levels.size(), 3u);  // sigma 1, 2, 4 mm, all wider than a pixel
    r.render(plan);
    const auto hdr = r.read_hdr();
    EXPECT_TRUE(all_finite(hdr));
    auto d_at = [&](int x, int y) { return glm::dot(n, glm::dvec2((x + 0.5) / 256 * 80 - 40, 40 - (y + 0.5) / 256 * 80)); };
    glm::dvec3 plateau(0);
    int count = 0;
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 256; ++x)
            if (std::abs(d_at(x, y) - 30.0) <= 5.0) plateau += glm::dvec3(pixel(hdr, x, y)), ++count;
    EXPECT_GT(count, 0);
    plateau /= double(count);
    Edge e;
    const double reach = 3 * sigma_max(profile);
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 256; ++x) {
            const double d = d_at(x, y);
            // Pixels whose kernels reach past the frame's border (no surface is seen there) are left out.
            const double wx = (x + 0.5) / 256 * 80 - 40, wy = 40 - (y + 0.5) / 256 * 80;
            if (std::abs(d) > reach || std::max(std::abs(wx), std::abs(wy)) > 40 - reach) continue;
            ++e.samples;
            for (int c = 0; c < 3; ++c) {
                const double err = std::abs(pixel(hdr, x, y)[c] / plateau[c] - erf_sum(profile, c, d));
                e.max_error = std::max(e.max_error, err);
            }
        }
    return e;
}

}  // namespace

TEST_F(GpuTest, ScreenSpacePlateauEqualsProfileWeightsAndFresnel) {
    const auto profile = test_profile();
    auto scene = slab_scene(profile, {1, 1}, 100.0f);
    render::Renderer r(context(), scene);
    const auto plan = r.plan(screen_options(128, 128));
    ASSERT_TRUE(plan.objects[0].screen_space());
    r.render(plan);
    const auto hdr = r.read_hdr();
    ASSERT_TRUE(all_finite(hdr));
    const auto R = profile.weight_sum();
    const double T = 1.0 - sss::fresnel_dielectric(profile.eta, 1.0);
    for (int c = 0; c < 3; ++c) {
        // R_c (1 - F(eta, 1))^2 / (pi (1 - F_dr)): in through Fresnel, total reflectance, out normalised.
        const double expected = R[c] * T * T / (std::numbers::pi * (1.0 - sss::diffuse_fresnel_reflectance_exact(profile.eta)));
        double sum = 0;
        for (int y = 60; y < 68; ++y)
            for (int x = 60; x < 68; ++x) sum += pixel(hdr, x, y)[c];
        std::printf("screen plateau channel %d: measured/expected = %.5f\n", c, sum / 64 / expected);
        EXPECT_NEAR(sum / 64 / expected, 1.0, 0.01) << "channel " << c;
    }
}

TEST_F(GpuTest, ScreenSpaceEdgeMatchesErfSumAlongXYAndAt45Degrees) {
    const double s = std::numbers::sqrt2 / 2;
    for (glm::dvec2 n : {glm::dvec2(1, 0), glm::dvec2(0, 1), glm::dvec2(s, s)}) {
        const Edge e = orthographic_edge(n);
        std::printf("screen edge, normal (%.3f, %.3f): %d pixels within 3 sigma_max, max |error| = %.4f of the plateau\n",
                    n.x, n.y, e.samples, e.max_error);
        EXPECT_GT(e.samples, 1000);
        EXPECT_LE(e.max_error, 0.03) << "edge normal (" << n.x << ", " << n.y << ")";
    }
}

// The slab seen at 45 degrees to its normal through a perspective camera: along the image's
// vertical axis the surface is foreshortened by cos 45. An edge of the albedo along x (lit where
// y >= 0) must keep its width in mm on the surface: the distance between the 25 % and 75 % points
// of the response, found on the centre column by casting each pixel's ray onto the slab, against
// the same points of the erf sum.
TEST_F(GpuTest, ScreenSpaceEdgeSeenAt45DegreesKeepsItsWidthInMm) {
    const auto profile = test_profile();
    auto scene = slab_scene(profile, {1, 1}, 80.0f);
    lambertian(scene.objects[0]);
    // 1024^2 texels and 512^2 pixels: the albedo's step, filtered by the texture's mip chain over the
    // foreshortened footprint (about 0.2 mm here), stays far narrower than the narrowest Gaussian.
    scene.objects[0].material.albedo_texture = edge_texture(1024, 100.0, {0, 1});
    scene.camera.orthographic = false;
    scene.camera.fov_y_deg = 30.0f;
    const float D = 150.0f, s = float(std::numbers::sqrt2 / 2);
    scene.camera.position = {0, -D * s, D * s};
    scene.camera.target = {0, 0, 0};
    scene.camera.up = {0, 1, 0};
    render::Renderer r(context(), scene);
    const auto o = screen_options(512, 512);
    r.render(r.plan(o));
    const auto hdr = r.read_hdr();
    ASSERT_TRUE(all_finite(hdr));
    // Each pixel centre's ray, through the inverse of the renderer's own camera matrix, onto z = 0.
    const glm::mat4 inv = glm::inverse(scene::camera_view_proj(scene.camera, scene::scene_bounds(r.stats()), o.width, o.height));
    auto surface_y = [&](int x, int y) {
        const glm::vec2 ndc((x + 0.5f) / o.width * 2 - 1, (y + 0.5f) / o.height * 2 - 1);
        glm::vec4 a = inv * glm::vec4(ndc, 0.0f, 1.0f), b = inv * glm::vec4(ndc, 1.0f, 1.0f);
        const glm::vec3 p = glm::vec3(a) / a.w, q = glm::vec3(b) / b.w;
        return double(p.y + (q.y - p.y) * (-p.z / (q.z - p.z)));
    };
    const int cx = int(o.width) / 2;
    std::vector<std::pair<double, glm::vec4>> column;  // (surface y in mm, radiance), y increasing
    for (int y = int(o.height) - 1; y >= 0; --y) column.push_back({surface_y(cx, y), pixel(hdr, cx, y)});
    ASSERT_LT(column.front().first, -20.0);
    ASSERT_GT(column.back().first, 35.0);
    glm::dvec3 plateau(0);
    int n = 0;
    for (const auto& [d, L] : column)
        if (std::abs(d - 30.0) <= 5.0) plateau += glm::dvec3(L), ++n;
    ASSERT_GT(n, 0);
    plateau /= double(n);
    // First d where a monotone response crosses `level`, linearly interpolated between samples.
    auto crossing = [](const std::vector<std::pair<double, double>>& f, double level) {
        for (size_t i = 1; i < f.size(); ++i)
            if (f[i - 1].second < level && f[i].second >= level)
                return f[i - 1].first + (level - f[i - 1].second) / (f[i].second - f[i - 1].second) * (f[i].first - f[i - 1].first);
        return std::nan("");
    };
    for (int c = 0; c < 3; ++c) {
        std::vector<std::pair<double, double>> measured, analytic;
        for (double d = -20; d <= 20; d += 0.01) analytic.push_back({d, erf_sum(profile, c, d)});
        for (const auto& [d, L] : column) measured.push_back({d, L[c] / plateau[c]});
        const double w_measured = crossing(measured, 0.75) - crossing(measured, 0.25);
        const double w_analytic = crossing(analytic, 0.75) - crossing(analytic, 0.25);
        std::printf("screen edge at 45 degrees, channel %d: 25-75 %% width %.3f mm, erf sum %.3f mm, ratio %.4f\n", c,
                    w_measured, w_analytic, w_measured / w_analytic);
        EXPECT_NEAR(w_measured / w_analytic, 1.0, 0.05) << "channel " << c;
    }
}

namespace {

// One object with two parts seen from straight above (orthographic, 120 mm, 240^2): a lit 40 x 100 mm
// slab (x in [-40, 0], z = 0, white albedo) in front of a dark 100 x 100 mm one `gap` mm behind it
// (z = -gap; albedo black with pre-scatter mix 1: no light enters it, but its post-scatter albedo
// is 1, so any light that the blur carries onto it shows). Returns the largest radiance on the far
// part's pixels within 3 sigma_max of the near part's silhouette over the near part's plateau, and
// whether every background pixel is exactly the background.
struct Halo {
    double leak = 0;
    bool background_clean = true;
};
Halo depth_step(float gap) {
    const auto profile = test_profile();
    auto scene = slab_scene(profile, {1, 1}, 120.0f);
    scene::Object& o = scene.objects[0];
    lambertian(o);
    scene.background = {0.25f, 0.5f, 0.75f};
    scene::Mesh near = scene::make_slab(40, 100, 0, {1, 1}, 8), far = scene::make_slab(100, 100, 0, {1, 1}, 8);
    scene::Mesh m;
    for (auto* part : {&near, &far}) {
        const bool is_near = part == &near;
        const uint32_t base = uint32_t(m.vertices.size());
        for (scene::Vertex v : part->vertices) {
            v.position += is_near ? glm::vec3(-20, 0, 0) : glm::vec3(0, 0, -gap);
            v.uv.x = is_near ? 0.05f + 0.3f * v.uv.x : 0.65f + 0.3f * v.uv.x;  // white / black halves of the texture
            m.vertices.push_back(v);
        }
        for (uint32_t i : part->indices) m.indices.push_back(base + i);
    }
    m.bounds_min = {-50, -50, -gap};
    m.bounds_max = {50, 50, 0};
    o.mesh = m;
    scene::Image8 tex;
    tex.width = tex.height = 64;
    tex.srgb = true;
    tex.origin = "test:halves";
    tex.rgba.resize(64 * 64 * 4);
    for (int j = 0; j < 64; ++j)
        for (int i = 0; i < 64; ++i) {
            uint8_t* q = &tex.rgba[(size_t(j) * 64 + i) * 4];
            q[0] = q[1] = q[2] = i < 32 ? 255 : 0;
            q[3] = 255;
        }
    o.material.albedo_texture = tex;
    render::Renderer r(context(), scene);
    r.render(r.plan(screen_options(240, 240)));
    const auto hdr = r.read_hdr();
    EXPECT_TRUE(all_finite(hdr));
    auto world_x = [](int x) { return (x + 0.5) / 240 * 120 - 60; };
    auto world_y = [](int y) { return 60 - (y + 0.5) / 240 * 120; };
    glm::dvec3 plateau(0);
    int n = 0;
    for (int y = 100; y < 140; ++y)
        for (int x = 0; x < 240; ++x)
            if (world_x(x) > -30 && world_x(x) < -10) plateau += glm::dvec3(pixel(hdr, x, y)), ++n;
    plateau /= double(n);
    EXPECT_GT(plateau.r, 0.0);
    Halo h;
    for (int y = 0; y < 240; ++y)
        for (int x = 0; x < 240; ++x) {
            const double wx = world_x(x), wy = world_y(y);
            const glm::vec4 L = pixel(hdr, x, y);
            if (std::abs(wx) > 50 || std::abs(wy) > 50) {  // background
                if (L.r != scene.background.r || L.g != scene.background.g || L.b != scene.background.b) h.background_clean = false;
                continue;
            }
            if (wx > 0.5 && wx < 3 * sigma_max(profile) && std::abs(wy) < 40)  // far part next to the silhouette
                for (int c = 0; c < 3; ++c) h.leak = std::max(h.leak, L[c] / plateau[c]);
        }
    return h;
}

}  // namespace

TEST_F(GpuTest, ScreenSpaceLightDoesNotCrossADepthDiscontinuityNorReachTheBackground) {
    const Halo far = depth_step(50.0f);
    std::printf("halo, far part 50 mm behind: largest radiance next to the silhouette %.5f of the near plateau\n", far.leak);
    EXPECT_LT(far.leak, 0.01);
    EXPECT_TRUE(far.background_clean);
    // The test can fail: 0.5 mm behind, within the kernels' reach, the surface counts as one and the
    // light spreads across the step (a quarter of the plateau at the step for sigma 1..4 mm).
    const Halo near = depth_step(0.5f);
    std::printf("halo control, far part 0.5 mm behind: %.5f of the near plateau\n", near.leak);
    EXPECT_GT(near.leak, 0.05);
    EXPECT_TRUE(near.background_clean);
}

// A lit slab seen through a 0.5 x 0.5 mm hole (one pixel) in another slab 50 mm in front of it, both
// of one object, lit uniformly from above without shadows (orthographic, 120 mm, 240^2): the far
// slab's pixels in the hole must show its plateau, R_c / pi (Lambertian, no specular layer, E = 1:
// uniform irradiance on a surface much wider than the profile). The hole is narrower than a pixel
// of the coarser grids, whose pixels there show the near slab (the nearest surface of each block),
// so the lookups there find no pixel of the far slab and fall back to the pixel's own irradiance,
// which must carry the level's weight (one level alone in the composite, and the accumulated sum).
TEST_F(GpuTest, ScreenSpaceSurfaceSeenThroughAHoleNarrowerThanTheGridKeepsItsPlateau) {
    auto one = test_profile();
    one.gaussians = {{16.0, {0.4, 0.3, 0.2}}};  // one level
    for (const auto& profile : {one, test_profile()}) {
        auto scene = slab_scene(profile, {1, 1}, 120.0f);
        scene::Object& o = scene.objects[0];
        lambertian(o);
        scene.lights[0].cast_shadows = false;
        scene::Mesh m;
        auto add = [&](float w, float h, glm::vec3 at) {
            const scene::Mesh part = scene::make_slab(w, h, 0, {1, 1}, 4);
            const uint32_t base = uint32_t(m.vertices.size());
            for (scene::Vertex v : part.vertices) {
                v.position += at;
                m.vertices.push_back(v);
            }
            for (uint32_t i : part.indices) m.indices.push_back(base + i);
        };
        add(100, 100, {0, 0, -50});          // the far slab
        add(50, 100, {-25, 0, 0});           // the near slab around the hole 0 < x, y < 0.5: pixel (120, 119)
        add(49.5f, 100, {25.25f, 0, 0});
        add(0.5f, 49.5f, {0.25f, 25.25f, 0});
        add(0.5f, 50, {0.25f, -25, 0});
        m.bounds_min = {-50, -50, -50};
        m.bounds_max = {50, 50, 0};
        o.mesh = m;
        render::Renderer r(context(), scene);
        const auto plan = r.plan(screen_options(240, 240));
        ASSERT_TRUE(plan.objects[0].screen_space());
        uint32_t coarsest = 1;
        for (const auto& lv : plan.objects[0].levels) coarsest = std::max(coarsest, lv.screen_scale);
        EXPECT_GE(coarsest, 2u);  // a grid pixel wider than the hole: the fallback is exercised
        r.render(plan);
        const auto hdr = r.read_hdr();
        ASSERT_TRUE(all_finite(hdr));
        const auto R = profile.weight_sum();
        for (int c = 0; c < 3; ++c) {
            const double v = pixel(hdr, 120, 119)[c] / (R[c] / std::numbers::pi);
            const double near = pixel(hdr, 100, 100)[c] / (R[c] / std::numbers::pi);  // the near slab, 10 mm away
            std::printf("hole, %zu level(s), coarsest grid %u pixels, channel %d: far slab in the hole / plateau %.4f "
                        "(near slab %.4f)\n", plan.objects[0].levels.size(), coarsest, c, v, near);
            EXPECT_NEAR(v, 1.0, 0.01);
            EXPECT_NEAR(near, 1.0, 0.01);
        }
    }
}

// The camera pass clears screen space's targets (irradiance, exit factor, depth/id) only within
// the screen-space objects' rectangles (PlannedPass::clear_rects). Pixels there that no object
// covers must hold no trace of an earlier frame: a sphere (whose rectangle has background in its
// corners) seen after the camera moved 8 mm must give the frame a fresh renderer gives. With the
// targets left uncleared, the pixels the sphere covered a frame before keep its id and depth, the
// downsample takes them for its surface and the blur spreads their light onto its silhouette.
TEST_F(GpuTest, ScreenSpaceTargetsKeepNothingOfThePreviousFrame) {
    auto scene = slab_scene(test_profile(), {1, 1}, 80.0f);
    scene.objects[0].mesh = scene::make_sphere(30.0f, 48);
    scene::Camera moved = scene.camera;
    moved.position.x += 8.0f;
    moved.target.x += 8.0f;
    const auto o = screen_options(160, 160);
    render::Renderer fresh(context(), scene);
    const auto plan = fresh.plan(o);
    ASSERT_TRUE(plan.objects[0].screen_space());
    fresh.render(plan);
    const auto expected = fresh.read_hdr();
    render::Renderer reused(context(), scene);
    reused.set_camera(moved);
    reused.render(reused.plan(o));
    reused.set_camera(scene.camera);
    reused.render(reused.plan(o));
    const auto actual = reused.read_hdr();
    ASSERT_TRUE(all_finite(actual));
    double peak = 0, diff = 0;
    for (size_t i = 0; i < expected.rgba.size(); ++i) {
        peak = std::max(peak, double(expected.rgba[i]));
        diff = std::max(diff, std::abs(double(actual.rgba[i]) - double(expected.rgba[i])));
    }
    std::printf("after a frame with the camera 8 mm aside: max |difference| from a fresh renderer %.3g of the peak %.3g\n",
                diff, peak);
    EXPECT_GT(peak, 0.0);
    EXPECT_LE(diff, 1e-6 * peak);
}

// Two slabs side by side at the same depth, each its own profile (the test profile and one 3x
// narrower): an edge of the albedo along x crosses both; each column's response matches its own
// profile's erf sum within 3 % and misses the other's by more. 512^2 (0.156 mm pixels): screen
// space blurs the Gaussians at least as wide as its cell (texture space's texel at its plan size
// for the footprint, here 0.28 mm, 1.8 pixels), here all six. One narrower than that is drawn at
// the pixel, as a step at an albedo edge: at 256^2 a 4x narrower profile's 0.5 mm Gaussian (cell
// 0.55 mm; half the green weight) errs by 7.3 % of the plateau (README, "Screen space").
TEST_F(GpuTest, ScreenSpaceTwoProfilesSideBySideEachBlurredByItsOwn) {
    auto wide = test_profile(), narrow = test_profile();
    for (auto& g : narrow.gaussians) g.variance_mm2 /= 9.0;
    auto scene = slab_scene(wide, {1, 1}, 80.0f);
    scene::Object a = scene.objects[0];
    lambertian(a);
    a.mesh = scene::make_slab(50, 100, 0, {1, 1}, 8);
    a.material.albedo_texture = edge_texture(256, 100.0, {0, 1});  // uv.y spans the 100 mm side
    scene::Object b = a;
    a.name = "wide";
    a.model = glm::translate(glm::mat4(1.0f), glm::vec3(-25, 0, 0));
    b.name = "narrow";
    b.model = glm::translate(glm::mat4(1.0f), glm::vec3(25, 0, 0));
    b.material.profile = narrow;
    scene.objects = {a, b};
    render::Renderer r(context(), scene);
    const auto o = screen_options(512, 512);
    const auto plan = r.plan(o);
    ASSERT_TRUE(plan.objects[0].screen_space() && plan.objects[1].screen_space());
    EXPECT_EQ(plan.objects[0].levels.size(), 3u);
    EXPECT_EQ(plan.objects[1].levels.size(), 3u);  // sigma 1/3, 2/3 and 4/3 mm, all wider than the 0.28 mm cell
    r.render(plan);
    const auto hdr = r.read_hdr();
    ASSERT_TRUE(all_finite(hdr));
    const sss::DiffusionProfile* profiles[2] = {&wide, &narrow};
    for (int obj = 0; obj < 2; ++obj) {
        const int x = obj == 0 ? 128 : 384;  // x = -20 and +20 mm, 20 mm from the objects' shared border
        auto d_at = [](int y) { return 40 - (y + 0.5) / 512 * 80; };
        glm::dvec3 plateau(0);
        int n = 0;
        for (int y = 0; y < 512; ++y)
            if (std::abs(d_at(y) - 30) <= 5) plateau += glm::dvec3(pixel(hdr, x, y)), ++n;
        plateau /= double(n);
        double own = 0, other = 0;
        for (int y = 0; y < 512; ++y) {
            const double d = d_at(y);
            if (std::abs(d) > 3 * sigma_max(wide)) continue;
            for (int c = 0; c < 3; ++c) {
                const double m = pixel(hdr, x, y)[c] / plateau[c];
                own = std::max(own, std::abs(m - erf_sum(*profiles[obj], c, d)));
                other = std::max(other, std::abs(m - erf_sum(*profiles[1 - obj], c, d)));
            }
        }
        std::printf("two profiles, object %d: max |error| vs its own erf sum %.4f, vs the other's %.4f\n", obj, own, other);
        EXPECT_LE(own, 0.03);
        EXPECT_GT(other, 0.06);
    }
}
