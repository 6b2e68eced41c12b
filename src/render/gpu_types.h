// Host mirrors of the std140 uniform blocks in shaders/common.glsl and post_common.glsl.
#pragma once

#include <glm/glm.hpp>

namespace render {

constexpr int kMaxLights = 4;   // MAX_LIGHTS
constexpr int kMaxLevels = 8;   // MAX_LEVELS
constexpr int kMaxNarrow = 4;   // MAX_NARROW: unblurred Gaussians with their own shadow (ObjectPlan::narrow)
constexpr int kExitBins = 16;   // EXIT_BINS: exit-radiance table entries at mu_o = (j + 1/2)/16
constexpr int kMaxTaps = 31;    // MAX_TAPS
constexpr int kTransmitEntries = 64;  // TRANSMIT_ENTRIES: transmittance table entries per channel

struct alignas(16) LightData {
    glm::vec4 color;
    glm::vec4 position;
    glm::vec4 direction;
    glm::vec4 params;
    glm::mat4 shadow_matrix;
    glm::mat4 shadow_inverse;  // light clip -> world (thickness from the depth map)
};

struct alignas(16) FrameBlock {
    glm::mat4 view_proj;
    glm::vec4 camera_position;
    glm::vec4 ambient;
    glm::ivec4 counts;
    LightData lights[kMaxLights];
    glm::vec4 camera_forward;  // xyz: unit view direction (screen-space depth along it)
};

struct alignas(16) ObjectBlock {
    glm::mat4 model;
    glm::mat4 normal_matrix;
    glm::vec4 pre_albedo;
    glm::vec4 post_albedo;
    glm::vec4 material;
    glm::vec4 misc;
    glm::vec4 unblurred_weight;
    glm::vec4 level_weight[kMaxLevels];
    glm::vec4 exit_factor[kExitBins];  // rgb: sss::exit_radiance_factor at the bin centres, 1/sr
    glm::vec4 transmit_step;           // rgb: mm between table entries (0: none)
    glm::vec4 transmit_lights;         // per light: 1 when its transmission is planned
    glm::vec4 transmit_table[kTransmitEntries];  // rgb: T_c(j step_c) / R_c
    glm::vec4 area_weight;             // xy: 1 / typical mm per uv (u, v); zw: ObjectPlan::irradiance_area_exponent
    glm::vec4 narrow_term[kMaxNarrow]; // rgb: weight, a: sigma (mm) of ObjectPlan::narrow
};

struct TapBlock {
    glm::vec4 taps[kMaxTaps];
};

struct PostPush {
    glm::vec2 target_size;
    glm::vec2 direction;
    glm::vec2 constant_stretch;
    int use_stretch_map;
    float exposure;
    glm::vec2 area_exponent;  // PlannedPass::area_exponent
    glm::vec2 curvature_axis; // the first pass' axis (the second pass measures its lines' curvature along it)
    float curvature_variance; // PlannedPass::curvature_variance_mm2 (0: none)
    float tap_reach_mm;       // blur: the farthest tap's offset (the seam test, blur.frag)
    glm::vec2 chord_variance; // PlannedPass::chord_variance_mm2 (0: none)
    float lookup_compensation;  // PlannedPass::lookup_compensation
    float lookup_scale;         // PlannedPass::lookup_scale
};

// shaders/screen_common.glsl's push block.
struct ScreenPush {
    glm::ivec2 direction;
    float object_id;
    float tolerance_mm;
    glm::ivec4 bounds;  // x0, y0, x1, y1
    float scale;
    float lookup_scale;
    float lookup_compensation;
};

}  // namespace render
