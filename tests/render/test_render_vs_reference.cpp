// GPU frames against the CPU reference (src/reference/: exact ray-traced visibility, brute-force
// Monte Carlo of the whole diffusion integral M(x_o) = ∫ R(|x_i - x_o|) E(x_i) dA with the profile's
// Gaussians, fixed seed). Diffuse only (the specular layers are the same code on both sides).
// Relative RMS over interior pixels, per channel, and the same without the worst 1 % of pixels.
#include <cstdio>

#include "reference/frame.h"
#include "reference/metrics.h"
#include "render_test_util.h"
#include "scene/scene_loader.h"

using namespace skin_test;

namespace {

reference::ImageError against_reference(const scene::Scene& scene, uint32_t w, uint32_t h, uint32_t irradiance_size,
                                        int samples) {
    render::Renderer r(context(), scene);
    render::RenderOptions o;
    o.width = w;
    o.height = h;
    o.irradiance_size = irradiance_size;
    o.specular = false;
    r.render(r.plan(o));
    const auto gpu = r.read_hdr();
    EXPECT_TRUE(all_finite(gpu));
    reference::ReferenceOptions ro;
    ro.width = w;
    ro.height = h;
    ro.method = reference::Method::Brute;
    ro.brute_samples = samples;
    ro.seed = 1;
    const auto ref = reference::render_reference(scene, ro);
    const auto err = reference::compare_images(gpu, ref.diffuse, reference::interior_mask(ref.object_id, w, h));
    for (int c = 0; c < 3; ++c)
        std::printf("%s, channel %d: relative RMS %.4f, without the worst 1 %% %.4f, p95 %.4f, energy ratio %.4f\n",
                    scene.origin.c_str(), c, err.channel[c].relative_rms, err.channel[c].relative_rms_99,
                    err.channel[c].p95, err.channel[c].mean_ratio);
    return err;
}

}  // namespace

TEST_F(GpuTest, SphereMatchesTheReference) {
    const auto scene = scene::load_scene_file(std::string(SKIN_SOURCE_DIR) + "/assets/scenes/sphere.json");
    const auto err = against_reference(scene, 192, 192, 0, 256);
    for (int c = 0; c < 3; ++c) EXPECT_LT(err.channel[c].relative_rms, 0.02) << "channel " << c;
}

TEST_F(GpuTest, BustMatchesTheReferenceAwayFromEdges) {
    // Shadow edges and the ear's rim (light through the thin ear, not modelled) are the worst 1 %.
    const auto scene = scene::default_scene();
    const auto err = against_reference(scene, 320, 180, 1024, 512);
    for (int c = 0; c < 3; ++c) {
        EXPECT_LT(err.channel[c].relative_rms_99, 0.02) << "channel " << c;
        EXPECT_NEAR(err.channel[c].mean_ratio, 1.0, 0.01) << "channel " << c;
    }
}
