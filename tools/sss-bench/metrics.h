// Error metrics of a frame against a reference frame, and heat maps of the per-pixel error.
//
// Per pixel p and channel c the relative error is
//   e_c(p) = |test_c(p) - ref_c(p)| / max(ref_c(p), g * mean_c)
// where mean_c is the reference's mean over the compared pixels and g the guard fraction (0.1 by
// default): a pixel darker than g times the object's mean radiance (deep shadow, a dark texel) is
// measured against g * mean_c instead of its own near-zero value, so it cannot dominate the
// percentiles with a meaningless ratio. Over the compared pixels, per channel:
//   relative RMS = sqrt(mean_p e_c(p)^2),  p95 = 95th percentile of e_c,  max = max_p e_c(p).
// The scalar figures (rel_rms(), p95(), max()) are the worst channel.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "scene/image_io.h"

namespace bench {

struct ChannelError {
    double rel_rms = 0, p95 = 0, max = 0;
};

struct ErrorStats {
    std::array<ChannelError, 3> channel{};
    size_t pixels = 0;
    double rel_rms() const;
    double p95() const;
    double max() const;
    bool finite() const;
};

// Per-pixel error for heat maps: max over channels of e_c, or a negative marker.
struct ErrorImage {
    static constexpr float kBackground = -1.0f;  // no object (or an object without a profile)
    static constexpr float kExcluded = -2.0f;    // object pixel left out (silhouette)
    int width = 0, height = 0;
    std::vector<float> error;
};

// What a comparison covers: compare[p] = the pixel is counted; object[p] = it shows an object that
// is measured (for the heat map's background / excluded colours).
struct PixelMask {
    std::vector<bool> compare, object;
    size_t count() const;
};

// test and ref: RGBA float images of the same size (alpha ignored). Throws std::runtime_error on
// a size mismatch or an empty mask.
ErrorStats compare_images(const scene::ImageRgba32f& test, const scene::ImageRgba32f& ref, const PixelMask& mask,
                          double guard_fraction, ErrorImage* image = nullptr);

// The heat map: log10 of the error from 1e-4 (0.01 %) to 1e-1 (10 %) through a colour map made here
// (dark violet -> red -> yellow -> pale yellow, after matplotlib's "inferno"), errors above 10 %
// cyan; background dark grey, excluded silhouette pixels mid grey. A 10-pixel colour bar along
// the bottom with white ticks at 0.01 %, 0.1 %, 1 % and 10 %.
scene::ImageRgba8 heat_map(const ErrorImage& image);

}  // namespace bench
