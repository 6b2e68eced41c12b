// Heat maps of the per-pixel error of a frame against a reference. The figures themselves (relative
// RMS, p95, max per channel) come from reference::compare_images (src/reference/metrics.h), the
// same function the GPU-against-reference tests use:
//   e_c(p) = |test_c(p) - ref_c(p)| / max(ref_c(p), g_c),  g_c = 5 % of mean_c,
// mean_c the reference's mean over the compared pixels, so a pixel the reference shows nearly black
// (deep shadow, the terminator) counts by its error relative to the object's typical radiance.
#pragma once

#include <vector>

#include "reference/metrics.h"
#include "scene/image_io.h"

namespace bench {

// Per-pixel error for heat maps: max over channels of e_c(p), or a negative marker.
struct ErrorImage {
    static constexpr float kBackground = -1.0f;  // no measured object
    static constexpr float kExcluded = -2.0f;    // object pixel left out (silhouette)
    int width = 0, height = 0;
    std::vector<float> error;
};

// compare[p]: the pixel is counted; object[p]: it shows a measured object (for the heat map's
// background / excluded colours).
struct PixelMask {
    std::vector<bool> compare, object;
    size_t count() const;
};

// e_c(p) with reference::compare_images' guard. Throws std::runtime_error on a size mismatch.
// (A copy of that function's per-pixel formula: reference::compare_images could return it.)
ErrorImage error_image(const scene::ImageRgba32f& test, const scene::ImageRgba32f& ref, const PixelMask& mask);

// True when every figure is finite and some pixel was compared.
bool finite(const reference::ImageError& e);

// The heat map: log10 of the error from 1e-4 (0.01 %) to 1e-1 (10 %) through a colour map made here
// (dark violet -> red -> yellow -> pale yellow, after matplotlib's "inferno"), errors above 10 %
// (and NaN) cyan; background dark grey, excluded silhouette pixels mid grey. A 10-pixel colour bar
// along the bottom with white ticks at 0.01 %, 0.1 %, 1 % and 10 %.
scene::ImageRgba8 heat_map(const ErrorImage& image);

}  // namespace bench
