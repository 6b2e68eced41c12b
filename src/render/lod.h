// Method auto (issue 9): per object and frame, the cheapest of local diffuse, screen-space and
// texture-space diffusion whose predicted error stays under RenderOptions::error_budget.
#pragma once

#include <string>
#include <vector>

#include "render/frame_plan.h"

namespace render {

// One row of the measured error table (lod.cpp cites how it was measured): at a pixel footprint
// of `pixel_over_sigma` (the object's mm per pixel over its profile's reflectance-weighted RMS
// Gaussian width, see profile_sigma_mm), the relative RMS error of the diffuse radiance that
// local diffuse and screen space add to texture space's.
struct LodSample {
    double pixel_over_sigma;
    double local_error, screen_error;
};
const std::vector<LodSample>& lod_error_table();

// sqrt(max_c sum_k w_kc v_k / sum_k w_kc): the profile's width in mm (the widest channel).
double profile_sigma_mm(const sss::DiffusionProfile& profile);

// Predicted added error of a method at a footprint: the table's rows interpolated linearly in
// log(pixel_over_sigma), held constant beyond its ends; 0 for texture space (the reference the
// others are measured against).
double predicted_lod_error(ObjectMethod method, double pixel_over_sigma);

struct LodChoice {
    ObjectMethod method = ObjectMethod::TextureSpace;
    double predicted_error = 0;  // relative RMS, of the chosen method
    double predicted_cost = 0;   // texel and pixel fetches per frame, of the chosen method
    std::string why;             // every candidate's predicted error and cost
};

// Fetches per frame each method would cost for the object: local diffuse 0 (its shading is the
// camera pass, which every method pays); screen space: the pixels it covers (pi r_px^2, at most
// its rectangle) times the 1-D taps of its planned chain plus the composite's level reads;
// texture space: the irradiance texels at the plan's size times (1 + the paired 1-D taps of its
// chain at full resolution), an upper bound (levels may run at reduced size).
LodChoice choose_lod(const Scene& scene, const ObjectStats& stats, const RenderOptions& options, int object);

}  // namespace render
