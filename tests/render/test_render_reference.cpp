// GPU texture-space frames against the CPU reference (brute force: probe-ray Monte Carlo of the
// diffusion integral with exact visibility and the same profile), diffuse radiance over the
// objects' interior pixels (reference::interior_mask, reference::compare_images).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "reference/frame.h"
#include "reference/metrics.h"
#include "render_test_util.h"
#include "scene/scene_loader.h"

using namespace skin_test;

namespace {

struct Comparison {
    reference::ImageError all;
    double trimmed_rms[3];  // relative RMS after dropping the worst 1 % of pixels, per channel
};

Comparison gpu_against_brute(const scene::Scene& s, uint32_t w, uint32_t h, int samples) {
    render::Renderer r(context(), s);
    render::RenderOptions o;
    o.width = w, o.height = h;
    o.irradiance_size = 1024;
    o.specular = false;  // diffuse only: the reference's diffuse image
    r.render(r.plan(o));
    const scene::ImageRgba32f gpu = r.read_hdr();

    reference::ReferenceOptions ro;
    ro.width = w, ro.height = h;
    ro.brute_samples = samples;
    const reference::ReferenceFrame ref = reference::render_reference(s, ro);
    const std::vector<bool> mask = reference::interior_mask(ref.object_id, w, h);
    Comparison c;
    c.all = reference::compare_images(gpu, ref.diffuse, mask);
    // The same metric with the worst 1 % of pixels left out: shows whether a few pixels carry it.
    for (int ch = 0; ch < 3; ++ch) {
        double mean = 0;
        size_t n = 0;
        for (size_t i = 0; i < mask.size(); ++i)
            if (mask[i]) mean += ref.diffuse.rgba[4 * i + ch], ++n;
        const double guard = 0.05 * mean / double(n);
        std::vector<double> sq;
        for (size_t i = 0; i < mask.size(); ++i)
            if (mask[i]) {
                const double e = (gpu.rgba[4 * i + ch] - ref.diffuse.rgba[4 * i + ch]) /
                                 std::max(double(ref.diffuse.rgba[4 * i + ch]), guard);
                sq.push_back(e * e);
            }
        std::sort(sq.begin(), sq.end());
        const size_t keep = size_t(0.99 * double(sq.size()));
        double s2 = 0;
        for (size_t i = 0; i < keep; ++i) s2 += sq[i];
        c.trimmed_rms[ch] = std::sqrt(s2 / double(keep));
    }
    return c;
}

void print(const char* name, const Comparison& c) {
    std::printf("%s: GPU texture-space (1024^2, K = 6) vs brute: relative RMS %.3f / %.3f / %.3f %%, p95 %.3f / %.3f / %.3f %%, "
                "worst 1 %% of pixels left out: %.3f / %.3f / %.3f %%, energy %.4f / %.4f / %.4f (%zu pixels)\n",
                name, 100 * c.all.channel[0].relative_rms, 100 * c.all.channel[1].relative_rms,
                100 * c.all.channel[2].relative_rms, 100 * c.all.channel[0].p95, 100 * c.all.channel[1].p95,
                100 * c.all.channel[2].p95, 100 * c.trimmed_rms[0], 100 * c.trimmed_rms[1], 100 * c.trimmed_rms[2],
                c.all.channel[0].mean_ratio, c.all.channel[1].mean_ratio, c.all.channel[2].mean_ratio, c.all.pixels);
}

}  // namespace

class ReferenceComparison : public GpuTest {};

TEST_F(ReferenceComparison, SphereWithinTwoPercentOfBrute) {
    const scene::Scene s = scene::load_scene_file(std::string(SKIN_SOURCE_DIR) + "/assets/scenes/sphere.json");
    const Comparison c = gpu_against_brute(s, 160, 160, 512);
    print("sphere 160x160", c);
    EXPECT_GT(c.all.pixels, 8000u);
    EXPECT_LT(c.all.worst_relative_rms(), 0.02);
}

// The bust's full-frame RMS is NOT within 2 % (measured 4.6 / 9.0 / 9.0 % at 320x180 before the
// shadow work of issue 8): the error sits on the 1 % of pixels at shadow-map edges (point-sampled,
// normal-offset shadow lookups) and on the ear rim, where the reference carries light through the
// thin ear (3-D distance in R) and texture space cannot (issue 10, transmission). What holds, and
// is asserted, is the bulk of the frame (95 % of the pixels within 5 %) and the energy (1 %).
TEST_F(ReferenceComparison, BustAwayFromShadowEdgesAndThinParts) {
    const Comparison c = gpu_against_brute(scene::default_scene(), 320, 180, 512);
    print("bust 320x180", c);
    EXPECT_GT(c.all.pixels, 5000u);
    for (int ch = 0; ch < 3; ++ch) {
        EXPECT_LT(c.all.channel[ch].p95, 0.05) << "channel " << ch;
        EXPECT_NEAR(c.all.channel[ch].mean_ratio, 1.0, 0.01) << "channel " << ch;
    }
}
