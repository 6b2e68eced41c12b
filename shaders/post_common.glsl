// Bindings of the full-screen passes (blur, dilate, tonemap, floor copy).
#ifndef POST_COMMON_GLSL
#define POST_COMMON_GLSL
#define MAX_TAPS 31

layout(set = 0, binding = 0) uniform sampler2D source_tex;
layout(set = 0, binding = 1) uniform sampler2D stretch_tex;
layout(set = 0, binding = 2) uniform TapBlock { vec4 taps[MAX_TAPS]; } kernel;  // x offset mm, y weight
// Blur: the object's seam map (src/scene/uv_seams.h), nearest, clamped: (alpha, beta) of the
// similarity p -> alpha p + beta (complex) taking a tap outside a chart across its nearest seam.
layout(set = 0, binding = 3) uniform sampler2D seam_tex;
// Blur: UV distance from each texel to the nearest seam edge (capped): taps that reach less than
// that need no seam lookup.
layout(set = 0, binding = 4) uniform sampler2D seam_distance_tex;

layout(push_constant) uniform Push {
    vec2 target_size;
    vec2 direction;          // (1, 0): along u; (0, 1): along v
    vec2 constant_stretch;   // mm per unit uv when the stretch map is not used
    int use_stretch_map;
    float exposure;
    vec2 area_exponent;      // blur: output times (s_u / s_u_typ)^x (s_v / s_v_typ)^y (frame_plan.cpp)
    vec2 curvature_axis;     // blur, second pass: the first pass' axis
    float curvature_variance;  // blur, second pass: v_k + v_{k-1} in mm^2 (0: no curvature widening)
    float tap_reach_mm;        // blur: the farthest tap's offset, mm
    vec2 chord_variance;       // blur: (v_{k-1}, v_k) in mm^2 for the normal-curvature terms (0: none)
    float lookup_compensation; // blur: PlannedPass::lookup_compensation (uv^2 per mm^2 of the kernel's variance)
    float lookup_scale;        // blur: PlannedPass::lookup_scale (the level's increment over the kernel's variance)
} pc;
#endif
