// sss-bench's pieces on their own: the error metrics against closed forms, the heat map's colour
// bar, the sweep table's size, and the reference cache (a second request is read back bit-exact,
// a changed option misses).
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "metrics.h"
#include "reference_cache.h"
#include "scene/procedural_meshes.h"
#include "sweep.h"

namespace fs = std::filesystem;

namespace {

scene::ImageRgba32f image(int w, int h, float v) {
    scene::ImageRgba32f img;
    img.width = w, img.height = h;
    img.rgba.assign(size_t(w) * h * 4, v);
    return img;
}

bench::PixelMask all_pixels(int w, int h) {
    bench::PixelMask m;
    m.compare.assign(size_t(w) * h, true);
    m.object.assign(size_t(w) * h, true);
    return m;
}

}  // namespace

// The figures sss-bench reports come from reference::compare_images; its heat maps from
// bench::error_image, which must be the same per-pixel error. test = (1 + a_c) ref on every pixel:
// every error is a_c, so RMS = p95 = max = a_c, and the heat map shows the worst channel's a.
TEST(BenchMetrics, UniformRelativeErrorIsExact) {
    auto ref = image(20, 10, 0.0f), test = image(20, 10, 0.0f);
    for (size_t p = 0; p < 200; ++p)
        for (int c = 0; c < 3; ++c) {
            ref.rgba[p * 4 + c] = 0.5f + 0.01f * float(p % 17) + 0.1f * float(c);
            test.rgba[p * 4 + c] = ref.rgba[p * 4 + c] * (1.0f + 0.02f * float(c + 1));
        }
    const auto m = all_pixels(20, 10);
    const auto e = reference::compare_images(test, ref, m.compare);
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(e.channel[c].relative_rms, 0.02 * (c + 1), 1e-6);
        EXPECT_NEAR(e.channel[c].p95, 0.02 * (c + 1), 1e-6);
        EXPECT_NEAR(e.channel[c].max, 0.02 * (c + 1), 1e-6);
    }
    const auto img = bench::error_image(test, ref, m);
    for (float v : img.error) EXPECT_NEAR(v, 0.06, 1e-6);
    EXPECT_TRUE(bench::finite(e));
}

// A reference pixel at 0 beside one at 2 (mean 1): both measure against the guard, 5 % of the mean,
// so an absolute error of 0.01 on the dark pixel is 20 %, in the figures and in the heat map alike.
// Masked-out pixels do not count, even when they hold NaN; a NaN that is counted shows.
TEST(BenchMetrics, GuardAndMaskAgreeWithTheLibrary) {
    auto ref = image(3, 1, 0.0f), test = image(3, 1, 0.0f);
    for (int c = 0; c < 3; ++c) {
        ref.rgba[c] = 2.0f, test.rgba[c] = 2.0f;
        test.rgba[4 + c] = 0.01f;
        ref.rgba[8 + c] = NAN, test.rgba[8 + c] = 1.0f;
    }
    bench::PixelMask m = all_pixels(3, 1);
    m.compare[2] = false;
    const auto e = reference::compare_images(test, ref, m.compare);
    const auto img = bench::error_image(test, ref, m);
    EXPECT_TRUE(bench::finite(e));
    EXPECT_NEAR(e.channel[1].max, 0.01 / 0.05, 1e-6);
    EXPECT_NEAR(img.error[1], e.channel[1].max, 1e-6);
    EXPECT_FLOAT_EQ(img.error[0], 0.0f);
    EXPECT_FLOAT_EQ(img.error[2], bench::ErrorImage::kExcluded);
    m.compare[2] = true;
    EXPECT_FALSE(bench::finite(reference::compare_images(test, ref, m.compare)));
    EXPECT_TRUE(std::isnan(bench::error_image(test, ref, m).error[2]));
    EXPECT_THROW(bench::error_image(image(2, 1, 1), ref, m), std::runtime_error);
}

// The colour bar maps x linearly to log10 e in [-4, -1]: a pixel with 10^-2.5 error has the colour
// at the middle of the bar, the map's middle stop; ticks mark the decades.
TEST(BenchMetrics, HeatMapColourBar) {
    bench::ErrorImage img;
    img.width = 31, img.height = 2;
    img.error.assign(62, float(std::pow(10.0, -2.5)));
    img.error[1] = bench::ErrorImage::kBackground;
    img.error[2] = 0.5f;
    const auto png = bench::heat_map(img);
    ASSERT_EQ(png.height, 12);
    auto px = [&](int x, int y) { return std::array<int, 3>{png.rgba[(y * 31 + x) * 4], png.rgba[(y * 31 + x) * 4 + 1], png.rgba[(y * 31 + x) * 4 + 2]}; };
    EXPECT_EQ(px(0, 0), px(15, 5));
    EXPECT_EQ(px(0, 0), (std::array<int, 3>{188, 55, 84}));
    EXPECT_EQ(px(1, 0), (std::array<int, 3>{48, 48, 48}));
    EXPECT_EQ(px(2, 0), (std::array<int, 3>{0, 255, 255}));
    EXPECT_EQ(px(10, 5), (std::array<int, 3>{255, 255, 255})) << "tick at 0.1 %";
}

// The full sweep of a six-Gaussian profile: texture K (6) x irradiance (6) grid, two more budgets,
// stretch off, transmission off, and local diffuse: 36 + 2 + 1 + 1 + 1 settings. The quick one:
// 2 x 2 + 1 + 1 + 1 + 1. Then screen space per K and auto at error budgets 2 % and 6 %.
TEST(BenchSweep, SettingCounts) {
    bench::SweepScope s;
    s.max_gaussians = 6;
    const auto full = bench::gpu_settings(s, {});
    // texture 40, off 1, screen K = 6..1 (issue 9), auto at 2 % and 6 %.
    EXPECT_EQ(full.size(), 49u);
    EXPECT_EQ(full.front().label, "K=6 irr=plan budget=0.5% stretch=on transmission=auto");
    EXPECT_EQ(full.front().config.gaussians, 6);
    EXPECT_FALSE(full.front().config.options.specular);
    EXPECT_EQ(full[40].method, "off");
    EXPECT_EQ(full[41].method, "screen");
    EXPECT_EQ(full[41].config.options.method, render::Method::Screen);
    EXPECT_EQ(full.back().method, "auto");
    EXPECT_EQ(full.back().config.options.method, render::Method::Auto);
    EXPECT_EQ(full[full.size() - 2].label, "error-budget=2%");
    EXPECT_DOUBLE_EQ(full[full.size() - 2].config.options.error_budget, 0.02);
    EXPECT_EQ(full.back().label, "error-budget=6%");
    EXPECT_DOUBLE_EQ(full.back().config.options.error_budget, 0.06);
    s.quick = true;
    EXPECT_EQ(bench::gpu_settings(s, {}).size(), 12u);  // texture 7, off, screen K in {6, 1}, auto 2 %, 6 %
    EXPECT_EQ(bench::gpu_settings(s, {"off"}).size(), 1u);
    EXPECT_EQ(bench::gpu_settings(s, {"screen"}).size(), 2u);
    int budget = 0, stretch_off = 0, transmission_off = 0;
    for (const auto& g : full) {
        budget += g.config.options.level_error_budget == 0.001;
        stretch_off += !g.config.options.stretch_correction;
        transmission_off += g.config.options.transmission == render::Transmission::Off;
    }
    EXPECT_EQ(budget, 1);
    EXPECT_EQ(stretch_off, 1);
    EXPECT_EQ(transmission_off, 1);
}

TEST(BenchCache, SecondRequestIsReadBackExactly) {
    const fs::path dir = fs::path(SKIN_TEST_OUTPUT) / "bench-cache-unit";
    fs::remove_all(dir);
    scene::Scene s;
    s.camera.position = {0, 0, 100};
    s.camera.orthographic = true;
    s.camera.ortho_height = 60;
    scene::Light l;
    l.direction = {0, 0, -1};
    s.lights.push_back(l);
    scene::Object o;
    o.name = "slab";
    o.mesh = scene::make_slab(100, 100, 0, {1, 1}, 2);
    sss::DiffusionProfile p;
    p.gaussians = {{1.0, {0.5, 0.5, 0.5}}, {4.0, {0.3, 0.3, 0.3}}};
    o.material.profile = p;
    s.objects.push_back(o);

    reference::ReferenceOptions opt;
    opt.width = 16, opt.height = 9;
    bench::ReferenceCache cache(dir);
    const auto a = cache.get(s, "slab", opt);
    const auto b = cache.get(s, "slab", opt);
    EXPECT_FALSE(a.from_cache);
    EXPECT_TRUE(b.from_cache);
    EXPECT_EQ(a.frame.diffuse.rgba, b.frame.diffuse.rgba);
    EXPECT_EQ(a.frame.object_id, b.frame.object_id);
    EXPECT_DOUBLE_EQ(a.seconds, b.seconds);
    opt.seed = 2;
    EXPECT_FALSE(cache.get(s, "slab", opt).from_cache);
    opt.seed = 1;
    opt.pixel_grid = 2;  // pixel areas, not centres: another reference
    EXPECT_FALSE(cache.get(s, "slab", opt).from_cache);
    opt.pixel_grid = 1;
    s.lights[0].intensity = 2;  // the scene's content is part of the key
    opt.seed = 1;
    EXPECT_NE(bench::scene_hash(s), bench::scene_hash(scene::Scene{}));
    EXPECT_FALSE(cache.get(s, "slab", opt).from_cache);
}
