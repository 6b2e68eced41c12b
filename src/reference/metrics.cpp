#include "reference/metrics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace reference {

double ImageError::worst_relative_rms() const {
    return std::max({channel[0].relative_rms, channel[1].relative_rms, channel[2].relative_rms});
}

std::array<std::vector<double>, 3> pixel_relative_errors(const scene::ImageRgba32f& a, const scene::ImageRgba32f& b,
                                                         const std::vector<bool>& mask) {
    if (a.width != b.width || a.height != b.height || mask.size() != size_t(a.width) * a.height)
        throw std::runtime_error("compare_images: images and mask differ in size");
    const size_t pixels = size_t(std::count(mask.begin(), mask.end(), true));
    std::array<std::vector<double>, 3> out;
    for (int c = 0; c < 3; ++c) {
        double mean_b = 0;
        for (size_t i = 0; i < mask.size(); ++i)
            if (mask[i]) mean_b += b.rgba[4 * i + c];
        const double guard = std::max(0.05 * mean_b / double(std::max<size_t>(pixels, 1)), 1e-30);
        out[c].assign(mask.size(), 0.0);
        for (size_t i = 0; i < mask.size(); ++i)
            if (mask[i])
                out[c][i] = std::abs(double(a.rgba[4 * i + c]) - b.rgba[4 * i + c]) / std::max(double(b.rgba[4 * i + c]), guard);
    }
    return out;
}

ImageError compare_images(const scene::ImageRgba32f& a, const scene::ImageRgba32f& b, const std::vector<bool>& mask) {
    const auto errors = pixel_relative_errors(a, b, mask);
    ImageError out;
    for (size_t i = 0; i < mask.size(); ++i) out.pixels += mask[i];
    if (out.pixels == 0) return out;
    for (int c = 0; c < 3; ++c) {
        double sum_a = 0, sum_b = 0, sq = 0;
        std::vector<double> rel;
        rel.reserve(out.pixels);
        for (size_t i = 0; i < mask.size(); ++i) {
            if (!mask[i]) continue;
            sum_a += a.rgba[4 * i + c], sum_b += b.rgba[4 * i + c];
            rel.push_back(errors[c][i]);
            sq += errors[c][i] * errors[c][i];
        }
        std::sort(rel.begin(), rel.end());
        ChannelError& e = out.channel[c];
        e.relative_rms = std::sqrt(sq / double(rel.size()));
        e.p95 = rel[std::min(rel.size() - 1, size_t(0.95 * double(rel.size())))];
        e.max = rel.back();
        const size_t kept = std::max<size_t>(1, size_t(0.99 * double(rel.size())));
        double sq99 = 0;
        for (size_t i = 0; i < kept; ++i) sq99 += rel[i] * rel[i];
        e.relative_rms_99 = std::sqrt(sq99 / double(kept));
        e.mean_ratio = sum_b > 0 ? sum_a / sum_b : 0.0;
    }
    return out;
}

std::vector<bool> covered_interior(const scene::ImageRgba32f& da, const scene::ImageRgba32f& db) {
    if (da.width != db.width || da.height != db.height) throw std::runtime_error("covered_interior: images differ in size");
    const int w = da.width, h = da.height;
    auto covered = [&](int x, int y) {
        const size_t i = 4 * (size_t(y) * w + x);
        return x >= 0 && y >= 0 && x < w && y < h && da.rgba[i] < 1.0f && db.rgba[i] < 1.0f;
    };
    std::vector<bool> mask(size_t(w) * h, false);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            mask[size_t(y) * w + x] = covered(x, y) && covered(x - 1, y) && covered(x + 1, y) && covered(x, y - 1) && covered(x, y + 1);
    return mask;
}

}  // namespace reference
