#include "metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace bench {

size_t PixelMask::count() const { return size_t(std::count(compare.begin(), compare.end(), true)); }

double ErrorStats::rel_rms() const {
    return std::max({channel[0].rel_rms, channel[1].rel_rms, channel[2].rel_rms});
}
double ErrorStats::p95() const { return std::max({channel[0].p95, channel[1].p95, channel[2].p95}); }
double ErrorStats::max() const { return std::max({channel[0].max, channel[1].max, channel[2].max}); }
bool ErrorStats::finite() const {
    for (const auto& c : channel)
        if (!std::isfinite(c.rel_rms) || !std::isfinite(c.p95) || !std::isfinite(c.max)) return false;
    return pixels > 0;
}

ErrorStats compare_images(const scene::ImageRgba32f& test, const scene::ImageRgba32f& ref, const PixelMask& mask,
                          double guard_fraction, ErrorImage* image) {
    if (test.width != ref.width || test.height != ref.height)
        throw std::runtime_error("compare: image sizes differ (" + std::to_string(test.width) + "x" +
                                 std::to_string(test.height) + " vs " + std::to_string(ref.width) + "x" +
                                 std::to_string(ref.height) + ")");
    const size_t n = size_t(ref.width) * ref.height;
    if (mask.compare.size() != n || mask.object.size() != n) throw std::runtime_error("compare: mask size differs from the image");
    ErrorStats out;
    out.pixels = mask.count();
    if (out.pixels == 0) throw std::runtime_error("compare: no object pixel to compare");

    // mean_c over the compared pixels: the guard's scale.
    double mean[3] = {0, 0, 0};
    for (size_t p = 0; p < n; ++p)
        if (mask.compare[p])
            for (int c = 0; c < 3; ++c) mean[c] += ref.rgba[p * 4 + c];
    for (double& m : mean) m /= double(out.pixels);

    if (image) {
        image->width = ref.width;
        image->height = ref.height;
        image->error.assign(n, ErrorImage::kBackground);
    }
    std::vector<double> e[3];
    for (auto& v : e) v.reserve(out.pixels);
    for (size_t p = 0; p < n; ++p) {
        if (!mask.compare[p]) {
            if (image && mask.object[p]) image->error[p] = ErrorImage::kExcluded;
            continue;
        }
        float worst = 0;
        for (int c = 0; c < 3; ++c) {
            const double r = ref.rgba[p * 4 + c], t = test.rgba[p * 4 + c];
            // A NaN in either frame stays NaN: the sweep reports it instead of hiding it.
            const double d = std::abs(t - r) / std::max(r, guard_fraction * mean[c]);
            e[c].push_back(d);
            worst = std::isnan(d) || std::isnan(worst) ? std::numeric_limits<float>::quiet_NaN() : std::max(worst, float(d));
        }
        if (image) image->error[p] = worst;
    }
    for (int c = 0; c < 3; ++c) {
        auto& v = e[c];
        double sum2 = 0, mx = 0;
        bool nan = false;
        for (double d : v) {
            if (std::isnan(d)) nan = true;
            sum2 += d * d;
            mx = std::max(mx, d);
        }
        ChannelError& ce = out.channel[c];
        if (nan) {
            ce.rel_rms = ce.p95 = ce.max = std::numeric_limits<double>::quiet_NaN();
            continue;
        }
        ce.rel_rms = std::sqrt(sum2 / double(v.size()));
        ce.max = mx;
        // Nearest-rank 95th percentile: the smallest e with at least 95 % of the pixels at or below it.
        const size_t rank = size_t(std::ceil(0.95 * double(v.size()))) - 1;
        std::nth_element(v.begin(), v.begin() + long(rank), v.end());
        ce.p95 = v[rank];
    }
    return out;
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
