#include "reference/metrics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace reference {

double ImageError::worst_relative_rms() const {
    return std::max({channel[0].relative_rms, channel[1].relative_rms, channel[2].relative_rms});
}

ImageError compare_images(const scene::ImageRgba32f& a, const scene::ImageRgba32f& b, const std::vector<bool>& mask) {
    if (a.width != b.width || a.height != b.height || mask.size() != size_t(a.width) * a.height)
        throw std::runtime_error("compare_images: images and mask differ in size");
    ImageError out;
    for (size_t i = 0; i < mask.size(); ++i) out.pixels += mask[i];
    if (out.pixels == 0) return out;
    for (int c = 0; c < 3; ++c) {
        double mean_b = 0, sum_a = 0;
        for (size_t i = 0; i < mask.size(); ++i)
            if (mask[i]) mean_b += b.rgba[4 * i + c], sum_a += a.rgba[4 * i + c];
        const double guard = std::max(0.05 * mean_b / double(out.pixels), 1e-30);
        std::vector<double> rel;
        rel.reserve(out.pixels);
        double sq = 0;
        for (size_t i = 0; i < mask.size(); ++i) {
            if (!mask[i]) continue;
            const double r = std::abs(double(a.rgba[4 * i + c]) - b.rgba[4 * i + c]) / std::max(double(b.rgba[4 * i + c]), guard);
            rel.push_back(r);
            sq += r * r;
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
        e.mean_ratio = mean_b > 0 ? sum_a / mean_b : 0.0;
    }
    return out;
}

}  // namespace reference
