// 1-D blur kernels for the Gaussian chain, computed on the CPU (shaders only sum weighted taps).
#pragma once

#include <vector>

namespace render {

struct BlurTap {
    float offset_mm;  // along the blur axis, on the surface
    float weight;
};

// Symmetric taps at offsets i * spacing_mm, |i| <= n, whose weights are a sampled Gaussian
// exp(-x^2 / 2s^2) normalised to 1, with s chosen so the kernel's discrete variance
// sum_i w_i x_i^2 equals `variance_mm2` exactly. Because variances add under convolution
// (G(v1) * G(v2) = G(v1 + v2)), a chain of such kernels reaches each Gaussian's variance
// exactly, whatever the spacing and the truncation, as long as the taps can hold it: n =
// ceil(half_width_sigmas * sigma / spacing), at least 1, at most max_half_taps, and a variance
// beyond that of uniform weights on n taps is clamped to it. Callers space the taps so that n
// need not be clamped (frame_plan.cpp: every m-th texel when 2.5 sigma is more taps than a pass has).
// half_offset: taps at (i + 1/2) * spacing_mm instead (an even count, no centre tap), for passes
// whose output samples lie on the source's texel boundaries (a pass that halves the resolution).
std::vector<BlurTap> make_blur_taps(double variance_mm2, double spacing_mm, int max_half_taps,
                                    double half_width_sigmas = 3.0, bool half_offset = false);

// Halves the fetches of a kernel whose taps sit on texel centres: each pair of neighbouring taps
// on one side of the centre becomes one bilinear fetch at their weighted centroid with their
// summed weight, which returns exactly w_j t_j + w_{j+1} t_{j+1} since the fetch lands between
// the two texel centres (Rakos 2010, "Efficient Gaussian blur with linear sampling"). A centre
// tap stays alone, and so does the outermost tap of an odd count per side. Under stretch correction the positions are scaled per texel, so the identity
// holds where the local stretch equals the atlas' typical one and approximately elsewhere.
std::vector<BlurTap> pair_for_bilinear(const std::vector<BlurTap>& taps);

// Variance of a tap set (sum w x^2 / sum w), for tests and --explain.
double tap_variance(const std::vector<BlurTap>& taps);

}  // namespace render
