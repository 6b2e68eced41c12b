#include "metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace bench {

size_t PixelMask::count() const { return size_t(std::count(compare.begin(), compare.end(), true)); }

bool finite(const reference::ImageError& e) {
    for (const auto& c : e.channel)
        if (!std::isfinite(c.relative_rms) || !std::isfinite(c.p95) || !std::isfinite(c.max)) return false;
    return e.pixels > 0;
}

ErrorImage error_image(const scene::ImageRgba32f& test, const scene::ImageRgba32f& ref, const PixelMask& mask) {
    const size_t n = size_t(ref.width) * ref.height;
    if (test.width != ref.width || test.height != ref.height || mask.compare.size() != n || mask.object.size() != n)
        throw std::runtime_error("error_image: images and mask differ in size");
    // The same per-pixel error compare_images summarises.
    const auto errors = reference::pixel_relative_errors(test, ref, mask.compare);
    ErrorImage img;
    img.width = ref.width, img.height = ref.height;
    img.error.assign(n, ErrorImage::kBackground);
    for (size_t p = 0; p < n; ++p) {
        if (!mask.compare[p]) {
            if (mask.object[p]) img.error[p] = ErrorImage::kExcluded;
            continue;
        }
        double worst = 0;
        for (int c = 0; c < 3; ++c) {
            const double e = errors[c][p];
            worst = std::isnan(e) || std::isnan(worst) ? std::numeric_limits<double>::quiet_NaN() : std::max(worst, e);
        }
        img.error[p] = float(worst);
    }
    return img;
}

namespace {

// The colour map: five stops after matplotlib's "inferno", linear in between.
std::array<uint8_t, 3> colour(double t) {
    static const double stops[5][3] = {{0, 0, 4}, {87, 16, 110}, {188, 55, 84}, {249, 142, 9}, {252, 255, 164}};
    t = std::clamp(t, 0.0, 1.0) * 4.0;
    const int i = std::min(int(t), 3);
    const double f = t - i;
    std::array<uint8_t, 3> rgb;
    for (int c = 0; c < 3; ++c) rgb[c] = uint8_t(std::lround(stops[i][c] * (1 - f) + stops[i + 1][c] * f));
    return rgb;
}

constexpr double kLogMin = -4.0, kLogMax = -1.0;  // 0.01 % .. 10 %

}  // namespace

scene::ImageRgba8 heat_map(const ErrorImage& image) {
    constexpr int kBar = 10;
    scene::ImageRgba8 out;
    out.width = image.width;
    out.height = image.height + kBar;
    out.rgba.assign(size_t(out.width) * out.height * 4, 255);
    auto put = [&](int x, int y, std::array<uint8_t, 3> rgb) {
        uint8_t* p = &out.rgba[(size_t(y) * out.width + x) * 4];
        p[0] = rgb[0], p[1] = rgb[1], p[2] = rgb[2], p[3] = 255;
    };
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            const float e = image.error[size_t(y) * image.width + x];
            if (e == ErrorImage::kBackground) put(x, y, {48, 48, 48});
            else if (e == ErrorImage::kExcluded) put(x, y, {128, 128, 128});
            else if (!(e <= std::pow(10.0, kLogMax))) put(x, y, {0, 255, 255});  // above 10 %, or NaN
            else put(x, y, colour((std::log10(std::max(double(e), 1e-12)) - kLogMin) / (kLogMax - kLogMin)));
        }
    // Colour bar: x maps linearly to log10 e in [kLogMin, kLogMax]; a tick at every decade.
    for (int x = 0; x < out.width; ++x) {
        const double t = out.width > 1 ? double(x) / (out.width - 1) : 0.0;
        for (int y = image.height; y < out.height; ++y) put(x, y, colour(t));
    }
    for (int d = 0; d <= int(kLogMax - kLogMin); ++d) {
        const int x = std::min(out.width - 1, int(std::lround(double(d) / (kLogMax - kLogMin) * (out.width - 1))));
        for (int y = image.height; y < out.height; ++y) put(x, y, {255, 255, 255});
    }
    return out;
}

}  // namespace bench
