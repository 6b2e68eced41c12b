// Bindings of the screen-space diffusion passes (issue 9; frame_plan.cpp, plan_screen_object).
#ifndef SCREEN_COMMON_GLSL
#define SCREEN_COMMON_GLSL
#define MAX_TAPS 31
#define MAX_LEVELS 8

layout(set = 0, binding = 0) uniform sampler2D source_tex;   // blur: the level it blurs; composite: E(x) a
layout(set = 0, binding = 1) uniform sampler2D depth_tex;    // x depth mm, y object index + 1, zw surface mm per pixel
// Blur: taps (x offset mm, y weight); composite: [0] the unblurred weight, [1 + k] level k's (rgb).
layout(set = 0, binding = 2) uniform Constants { vec4 v[MAX_TAPS]; } constants;
layout(set = 0, binding = 3) uniform sampler2D exit_tex;     // composite: the exit factor
layout(set = 0, binding = 4) uniform sampler2D level_tex[MAX_LEVELS];

layout(push_constant) uniform Push {
    ivec2 direction;       // blur: (1, 0) along x, (0, 1) along y
    float object_id;       // index + 1 of the object the pass draws
    float tolerance_mm;    // blur: largest depth difference of a tap from the centre
} pc;
#endif
