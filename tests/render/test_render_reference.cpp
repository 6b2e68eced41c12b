// GPU texture-space frames against the CPU reference (brute force: probe-ray Monte Carlo of the
// diffusion integral with exact visibility and the same profile), diffuse radiance over the
// objects' interior pixels (reference::interior_mask, reference::compare_images).
#include <cmath>
#include <cstdio>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "reference/frame.h"
#include "reference/metrics.h"
#include "render_test_util.h"
#include "scene/scene_loader.h"

using namespace skin_test;

namespace {

scene::ImageRgba32f gpu_diffuse(const scene::Scene& s, uint32_t w, uint32_t h,
                                render::Transmission transmission = render::Transmission::Auto) {
    render::Renderer r(context(), s);
    render::RenderOptions o;
    o.width = w, o.height = h;
    o.irradiance_size = 1024;
    o.specular = false;  // diffuse only: the reference's diffuse image
    o.transmission = transmission;
    r.render(r.plan(o));
    return r.read_hdr();
}

reference::ReferenceFrame brute(const scene::Scene& s, uint32_t w, uint32_t h, int samples) {
    reference::ReferenceOptions ro;
    ro.width = w, ro.height = h;
    ro.brute_samples = samples;
    return reference::render_reference(s, ro);
}

reference::ImageError compare(const scene::ImageRgba32f& gpu, const reference::ReferenceFrame& ref, uint32_t w, uint32_t h) {
    return reference::compare_images(gpu, ref.diffuse, reference::interior_mask(ref.object_id, w, h));
}

reference::ImageError gpu_against_brute(const scene::Scene& s, uint32_t w, uint32_t h, int samples) {
    return compare(gpu_diffuse(s, w, h), brute(s, w, h, samples), w, h);
}

void print(const char* name, const reference::ImageError& c) {
    std::printf("%s: GPU texture-space (1024^2, K = 6) vs brute: relative RMS %.3f / %.3f / %.3f %%, p95 %.3f / %.3f / %.3f %%, "
                "worst 1 %% of pixels left out: %.3f / %.3f / %.3f %%, energy %.4f / %.4f / %.4f (%zu pixels)\n",
                name, 100 * c.channel[0].relative_rms, 100 * c.channel[1].relative_rms,
                100 * c.channel[2].relative_rms, 100 * c.channel[0].p95, 100 * c.channel[1].p95,
                100 * c.channel[2].p95, 100 * c.channel[0].relative_rms_99, 100 * c.channel[1].relative_rms_99,
                100 * c.channel[2].relative_rms_99, c.channel[0].mean_ratio, c.channel[1].mean_ratio,
                c.channel[2].mean_ratio, c.pixels);
}

}  // namespace

class ReferenceComparison : public GpuTest {};

TEST_F(ReferenceComparison, SphereWithinTwoPercentOfBrute) {
    const scene::Scene s = scene::load_scene_file(std::string(SKIN_SOURCE_DIR) + "/assets/scenes/sphere.json");
    const reference::ImageError c = gpu_against_brute(s, 128, 128, 2048);
    print("sphere 128x128", c);
    EXPECT_GT(c.pixels, 5000u);
    EXPECT_LT(c.worst_relative_rms(), 0.02);
}

// The bust is NOT within 2 % relative RMS of brute (default scene, transport-fitted skin1: 4.95 /
// 3.02 / 3.71 %, p95 8.1 / 3.5 / 1.7 % at 320x180; README, "How far a frame is from the physics",
// has the heat map and the account region by region): the nose's shadowed side, where the reference
// carries red light through the nose by 3-D distance (skin1's red reaches 25 mm) and texture space,
// which spreads light only along the surface, cannot; and pixels at shadow-map edges. (The ear was
// the reference's own error, light integrated over the head's surface buried inside the ear plate;
// with that surface excluded, scene::buried_vertex_counts, the frame went from 6.39 / 4.21 / 4.23 %.)
// What is asserted is the energy balance over the frame, which those local errors move by under 2 %.
TEST_F(ReferenceComparison, BustEnergyWithinTwoPercentOfBrute) {
    const scene::Scene s = scene::default_scene();
    const reference::ReferenceFrame ref = brute(s, 320, 180, 1024);
    const reference::ImageError c = compare(gpu_diffuse(s, 320, 180), ref, 320, 180);
    print("bust 320x180", c);
    // Measured for issue 7, not asserted: the same frame with transmission through thin parts forced
    // on (the plan leaves it out here: the key light adds < 0.1 % through thin parts the camera sees).
    print("bust 320x180, transmission forced on", compare(gpu_diffuse(s, 320, 180, render::Transmission::On), ref, 320, 180));
    EXPECT_GT(c.pixels, 5000u);
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(c.channel[ch].mean_ratio, 1.0, 0.02) << "channel " << ch;
}

// Curvature: the profile is a function of 3-D distance, and over a sphere of radius 8 mm (a nose's
// curvature; skin1's red reaches 25 mm) the chord is much shorter than the way along the surface
// that texture space blurs: light crosses the terminator farther, and less stays on the lit side.
// The blur's normal-curvature terms (frame_plan.cpp, "Normal curvature") widen each Gaussian by
// 1 + v kappa^2 / 2. Asserted against brute, red (the wide channel), energy over the pixels whose
// surface is well into the shadow (n.l < -0.3: 2.4 mm or more past the terminator, where only
// the wide Gaussians reach) and over the lit side (n.l > 0.3), from the sphere's closed-form
// intersection with each pixel's ray. Without the terms: 0.902 and 1.0085 (this test); with them
// 1.026 and 1.0009 (192^2, brute 4096 samples: 0.916, 1.0075 against 1.035, 1.0001). Transmission is off: the plan turns it on for a sphere this
// thin, and it adds light from the back that brute's integral, over the whole surface by 3-D
// distance, already holds (left as a note in the README). The band between (the terminator) has an
// excess of its own in every channel, blue too (GPU 1.075 of brute at n.l in -0.3..-0.1), not the
// blur's: not asserted.
TEST_F(ReferenceComparison, SmallSphereCarriesLightAcrossTheTerminatorByChordDistance) {
    const scene::Scene s = scene::load_scene_file(std::string(SKIN_SOURCE_DIR) + "/assets/scenes/small-sphere.json");
    const uint32_t n = 128;
    const reference::ReferenceFrame ref = brute(s, n, n, 2048);
    const scene::ImageRgba32f gpu = gpu_diffuse(s, n, n, render::Transmission::Off);
    const std::vector<bool> interior = reference::interior_mask(ref.object_id, n, n);
    const glm::vec3 eye = s.camera.position, to_light = -glm::normalize(s.lights[0].direction);
    const float radius = 8.0f, t = std::tan(glm::radians(0.5f * s.camera.fov_y_deg));
    double gpu_sum[2] = {0, 0}, ref_sum[2] = {0, 0};
    int count[2] = {0, 0};
    for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x) {
            const size_t i = size_t(y) * n + x;
            if (!interior[i]) continue;
            // The camera looks down -z from (0, 0, 64) with a square frame.
            const glm::vec3 d = glm::normalize(glm::vec3((2.0f * (float(x) + 0.5f) / float(n) - 1.0f) * t,
                                                         (1.0f - 2.0f * (float(y) + 0.5f) / float(n)) * t, -1.0f));
            const float b = glm::dot(eye, d), disc = b * b - (glm::dot(eye, eye) - radius * radius);
            if (disc <= 0) continue;
            const float n_dot_l = glm::dot((eye + (-b - std::sqrt(disc)) * d) / radius, to_light);
            const int band = n_dot_l < -0.3f ? 0 : n_dot_l > 0.3f ? 1 : -1;
            if (band < 0) continue;
            gpu_sum[band] += gpu.rgba[4 * i];
            ref_sum[band] += ref.diffuse.rgba[4 * i];
            ++count[band];
        }
    const double shadow = gpu_sum[0] / ref_sum[0], lit = gpu_sum[1] / ref_sum[1];
    std::printf("small sphere %ux%u, red GPU / brute: shadowed side (n.l < -0.3, %d pixels) %.4f, lit side (n.l > 0.3, %d pixels) %.4f\n",
                n, n, count[0], shadow, count[1], lit);
    EXPECT_GT(count[0], 300);
    EXPECT_GT(count[1], 1500);
    EXPECT_NEAR(shadow, 1.0, 0.05);
    EXPECT_NEAR(lit, 1.0, 0.004);
}

// Several objects far apart: the shadow map must cover every one of them. Issue 9's crowd (16
// busts from 0.5 to 20 m, a first layout of tools/sss-bench/scenes/crowd.json) measured 1 677 %
// relative RMS against brute for every GPU method alike: the scene's bounding sphere (scene_bounds)
// was half the box's diagonal over sqrt(3), 5.8 m for the 20 m row, so the nearest busts lay outside
// the shadow map and were lit where the bust in front of them shadows them. Here three busts of that
// layout: the nearest two (0.5 and 0.64 m; the first shadows the second) and one 5.8 m away, which
// stretches the scene (shadow-map texel 2.1 R / 2048, about 3 mm; with a bust at 20 m instead,
// 10 mm, and the first bust's energy 1.019 / 1.022 / 1.023, at the bound: coarse shadow edges).
// Asserted: the energy over each near bust's interior pixels within 2 %, as for the bust alone
// (BustEnergyWithinTwoPercentOfBrute). Before the fix the second bust's shadowed side was lit:
// energy 2.76 / 2.72 / 2.63.
TEST_F(ReferenceComparison, RowOfBustsShadowsLikeBrute) {
    scene::Scene s = scene::load_scene_file(std::string(SKIN_SOURCE_DIR) + "/tools/sss-bench/scenes/crowd.json");
    s.camera.position = {0, 15, 0}, s.camera.target = {0, 15, -1000}, s.camera.up = {0, 1, 0};
    const glm::vec3 places[] = {{-171.01f, 0, -469.846f}, {-14.878f, 0, -639.229f}, {-407.938f, 0, -5833.79f}};
    s.objects.resize(3);
    for (int i = 0; i < 3; ++i)  // the scene file's transform: T R_y(35 deg)
        s.objects[i].model = glm::rotate(glm::translate(glm::mat4(1.0f), places[i]), glm::radians(35.0f), {0, 1, 0});
    constexpr uint32_t w = 192, h = 108;
    const reference::ReferenceFrame ref = brute(s, w, h, 256);
    const scene::ImageRgba32f gpu = gpu_diffuse(s, w, h);
    const std::vector<bool> interior = reference::interior_mask(ref.object_id, w, h);
    for (int object = 0; object < 2; ++object) {  // the third covers a few pixels
        std::vector<bool> mask = interior;
        for (size_t p = 0; p < mask.size(); ++p) mask[p] = mask[p] && ref.object_id[p] == object;
        const reference::ImageError c = reference::compare_images(gpu, ref.diffuse, mask);
        print(("row of busts, " + s.objects[object].name).c_str(), c);
        EXPECT_GT(c.pixels, 1000u);
        for (int ch = 0; ch < 3; ++ch)
            EXPECT_NEAR(c.channel[ch].mean_ratio, 1.0, 0.02) << s.objects[object].name << " channel " << ch;
    }
}
