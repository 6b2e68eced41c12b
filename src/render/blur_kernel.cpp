#include "render/blur_kernel.h"

#include <algorithm>
#include <cmath>

namespace render {

namespace {

// Discrete variance of weights exp(-x_i^2 / 2 s^2) at x_i = i h, |i| <= n.
double sampled_variance(double s, double h, int n) {
    double sw = 0, swx2 = 0;
    for (int i = -n; i <= n; ++i) {
        const double x = i * h;
        const double w = std::exp(-x * x / (2 * s * s));
        sw += w;
        swx2 += w * x * x;
    }
    return swx2 / sw;
}

}  // namespace

std::vector<BlurTap> make_blur_taps(double variance_mm2, double spacing_mm, int max_half_taps) {
    const double sigma = std::sqrt(variance_mm2);
    const int n = std::clamp(int(std::ceil(3.0 * sigma / spacing_mm)), 1, max_half_taps);
    // The discrete variance grows monotonically with s from 0 (s -> 0) towards the variance of
    // uniform weights (s -> inf); bisect on log s for the target.
    const double reachable = sampled_variance(1e6 * (n * spacing_mm + sigma), spacing_mm, n);
    const double target = std::min(variance_mm2, 0.999 * reachable);
    double lo = 1e-6 * spacing_mm, hi = 1e6 * (n * spacing_mm + sigma);
    for (int it = 0; it < 200; ++it) {
        const double mid = std::sqrt(lo * hi);
        (sampled_variance(mid, spacing_mm, n) < target ? lo : hi) = mid;
    }
    const double s = std::sqrt(lo * hi);
    std::vector<BlurTap> taps;
    double sum = 0;
    for (int i = -n; i <= n; ++i) {
        const double x = i * spacing_mm;
        const double w = std::exp(-x * x / (2 * s * s));
        taps.push_back({float(x), float(w)});
        sum += w;
    }
    for (auto& t : taps) t.weight = float(t.weight / sum);
    return taps;
}

std::vector<BlurTap> pair_for_bilinear(const std::vector<BlurTap>& taps) {
    const int n = int(taps.size()) / 2;  // taps[n] is the centre
    std::vector<BlurTap> out;
    auto pair = [&](int a, int b) {
        const float w = taps[a].weight + taps[b].weight;
        if (w <= 0) return;
        out.push_back({(taps[a].offset_mm * taps[a].weight + taps[b].offset_mm * taps[b].weight) / w, w});
    };
    out.push_back(taps[n]);
    for (int side : {-1, 1})
        for (int j = 1; j <= n; j += 2) {
            if (j + 1 <= n)
                pair(n + side * j, n + side * (j + 1));
            else
                out.push_back(taps[n + side * j]);  // odd half-width: the outermost tap stays alone
        }
    return out;
}

double tap_variance(const std::vector<BlurTap>& taps) {
    double sw = 0, swx2 = 0;
    for (const auto& t : taps) {
        sw += t.weight;
        swx2 += double(t.weight) * t.offset_mm * t.offset_mm;
    }
    return swx2 / sw;
}

}  // namespace render
