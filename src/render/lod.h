// Method auto (issue 9): per object and frame, the cheapest of local diffuse, screen-space and
// texture-space diffusion whose predicted error stays under RenderOptions::error_budget.
#pragma once

#include <string>
#include <vector>

#include "render/frame_plan.h"

namespace render {

// One row of the measured error table (lod.cpp cites how it was measured): at a pixel footprint
// of `pixel_over_sigma` (the object's mm per pixel over its profile's reflectance-weighted RMS
// Gaussian width, see profile_sigma_mm), the relative RMS difference of local diffuse's and
// screen space's diffuse radiance from texture space's.
struct LodSample {
    double pixel_over_sigma;
    double local_error, screen_error;
};
const std::vector<LodSample>& lod_error_table();

// sqrt(max_c sum_k w_kc v_k / sum_k w_kc): the profile's width in mm (the widest channel).
double profile_sigma_mm(const sss::DiffusionProfile& profile);

// Predicted error of a method at a footprint: the larger of the two measured rows around it (so
// no footprint between two rows is taken for better than either; a switch never happens where a
// measured row exceeds the budget), the end rows beyond the table; 0 for texture space (what the
// others are measured against).
double predicted_lod_error(ObjectMethod method, double pixel_over_sigma);

struct LodChoice {
    ObjectMethod method = ObjectMethod::TextureSpace;
    double predicted_error = 0;  // relative RMS, of the chosen method
    double predicted_cost = 0;   // GPU ms per frame of the chosen method's passes (lod.cpp's fitted ms per fetch)
    std::string why;             // every candidate's predicted error and cost
};

// Texel and pixel fetches a planned pass costs per frame: its output pixels (the scissor rectangle
// for screen-space passes) times its taps (a screen-space tap reads depth and the image: two), at
// least one per pixel. Passes every method pays (shadow maps, the camera pass, the tone map) and
// those made once for a static mesh (stretch, surface bake) count 0.
double pass_fetches(const PlannedPass& pass);
// Fetches the camera pass makes for an object's levels beyond one bilinear lookup each: 3 per
// pixel of its screen rectangle for every level looked up as a cubic B-spline (4 fetches). The
// per-fetch times below were fitted on plans without them.
double camera_lookup_fetches(const ObjectPlan& op);

// The cheapest candidate whose predicted error is within options.error_budget; texture space
// (error 0 by definition) always qualifies. Costs: the fetches of the object's passes in a plan
// of the whole frame made with that method (make_frame_plan plans all three when the method is auto).
LodChoice choose_lod(const Scene& scene, const ObjectStats& stats, const RenderOptions& options, int object,
                     double screen_cost, double texture_cost);

}  // namespace render
