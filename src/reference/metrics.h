// Error of an image against a reference over the objects' interior pixels (interior_mask), per
// channel. A pixel's relative error is (a − b) / max(b, guard), guard = 5 % of the channel's mean
// reference value over those pixels, so pixels the reference shows nearly black (shadow, terminator)
// count by their error relative to the object's typical radiance instead of dividing by ~0.
#pragma once

#include <array>
#include <vector>

#include "scene/image_io.h"

namespace reference {

struct ChannelError {
    double relative_rms = 0, p95 = 0, max = 0;  // of |a − b| / max(b, guard)
    double relative_rms_99 = 0;                 // RMS without the worst 1 % of pixels (edges, rims)
    double mean_ratio = 0;                      // Σ a / Σ b over the pixels (energy)
};
struct ImageError {
    std::array<ChannelError, 3> channel;
    size_t pixels = 0;
    double worst_relative_rms() const;
};

// Per pixel and channel, |a − b| / max(b, guard) where the mask holds (NaN stays NaN), 0 elsewhere;
// the guard as above. compare_images summarises these; sss-bench draws them as heat maps.
std::array<std::vector<double>, 3> pixel_relative_errors(const scene::ImageRgba32f& a, const scene::ImageRgba32f& b,
                                                         const std::vector<bool>& mask);

ImageError compare_images(const scene::ImageRgba32f& a, const scene::ImageRgba32f& b, const std::vector<bool>& mask);

// Pixels that both depth images (the renderer's "depth", 1 where nothing was drawn) cover, together
// with their four neighbours: a frame's surface without its silhouette (method auto's measurements).
std::vector<bool> covered_interior(const scene::ImageRgba32f& depth_a, const scene::ImageRgba32f& depth_b);

}  // namespace reference
