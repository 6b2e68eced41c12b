#include "render/blur_kernel.h"

#include <algorithm>
#include <cmath>

namespace render {

namespace {

// Tap positions x_i = (i + shift) h for the symmetric kernel: shift 0 (centre tap, |i| <= n) or
// 1/2 (i = -n .. n-1).
std::vector<double> positions(double h, int n, bool half_offset) {
    std::vector<double> x;
    if (half_offset)
        for (int i = -n; i < n; ++i) x.push_back((i + 0.5) * h);
    else
        for (int i = -n; i <= n; ++i) x.push_back(i * h);
    return x;
}

// Discrete variance of weights exp(-x^2 / 2 s^2) at the positions.
double sampled_variance(double s, const std::vector<double>& x) {
    double sw = 0, swx2 = 0;
    for (double xi : x) {
        const double w = std::exp(-xi * xi / (2 * s * s));
        sw += w;
        swx2 += w * xi * xi;
    }
    return swx2 / sw;
}

}  // namespace

std::vector<BlurTap> make_blur_taps(double variance_mm2, double spacing_mm, int max_half_taps,
                                    double half_width_sigmas, bool half_offset) {
    const double sigma = std::sqrt(variance_mm2);
    // Clamped as a double first: a huge or NaN ratio must not reach the int conversion (UB).
    const double want = std::ceil(half_width_sigmas * sigma / spacing_mm - (half_offset ? 0.5 : 0.0));
    int n = want >= double(max_half_taps) ? max_half_taps : want >= 1.0 ? int(want) : 1;
    // Widen until uniform weights (the most spread-out kernel on these taps) exceed the target.
    while (n < max_half_taps && sampled_variance(1e6 * (n * spacing_mm + sigma), positions(spacing_mm, n, half_offset)) <
                                    1.2 * variance_mm2)
        ++n;
    const auto x = positions(spacing_mm, n, half_offset);
    // The discrete variance grows monotonically with s, from its smallest value (0, or h^2/4 with
    // half offsets) as s -> 0 to that of uniform weights as s -> inf; bisect on log s. A target
    // outside that range is clamped (the explain text reports the kernel's actual variance).
    // Without a centre tap every weight underflows for s << h; 0.05 h already reaches the limit h^2/4.
    const double big = 1e6 * (n * spacing_mm + sigma), small = (half_offset ? 0.05 : 1e-6) * spacing_mm;
    const double least = half_offset ? 0.25 * spacing_mm * spacing_mm : 0.0;  // limit s -> 0 (no underflow)
    const double target = std::clamp(variance_mm2, 1.001 * least, 0.999 * sampled_variance(big, x));
    double lo = small, hi = big;
    for (int it = 0; it < 200; ++it) {
        const double mid = std::sqrt(lo * hi);
        const double v = sampled_variance(mid, x);
        (std::isfinite(v) && v >= target ? hi : lo) = mid;
    }
    const double s = std::sqrt(lo * hi);
    std::vector<BlurTap> taps;
    double sum = 0;
    for (double xi : x) {
        const double w = std::exp(-xi * xi / (2 * s * s));
        taps.push_back({float(xi), float(w)});
        sum += w;
    }
    for (auto& t : taps) t.weight = float(t.weight / sum);
    return taps;
}

std::vector<BlurTap> pair_for_bilinear(const std::vector<BlurTap>& taps) {
    std::vector<BlurTap> out, negative, positive;
    for (const auto& t : taps) {
        if (t.offset_mm == 0.0f)
            out.push_back(t);
        else
            (t.offset_mm < 0 ? negative : positive).push_back(t);
    }
    std::reverse(negative.begin(), negative.end());  // both sides from the inside out
    for (const auto* side : {&negative, &positive})
        for (size_t j = 0; j < side->size(); j += 2) {
            const BlurTap& a = (*side)[j];
            if (j + 1 == side->size()) {
                out.push_back(a);
                break;
            }
            const BlurTap& b = (*side)[j + 1];
            const float w = a.weight + b.weight;
            if (w > 0) out.push_back({(a.offset_mm * a.weight + b.offset_mm * b.weight) / w, w});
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
