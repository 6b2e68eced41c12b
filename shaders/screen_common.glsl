// Bindings of the screen-space diffusion passes (issue 9; frame_plan.cpp, plan_screen_object).
#ifndef SCREEN_COMMON_GLSL
#define SCREEN_COMMON_GLSL
#define MAX_TAPS 31
#define MAX_LEVELS 8

layout(set = 0, binding = 0) uniform sampler2D source_tex;   // blur: the level it blurs; composite: E(x) a
layout(set = 0, binding = 1) uniform sampler2D depth_tex;    // x depth mm, y object index + 1, zw surface mm per pixel
// Blur: taps (x offset mm, y weight); composite: [0] the unblurred weight, [1 + k] level k's (rgb).
// Accumulate and composite, for the k-th level looked up (frame_plan.h, ScreenLookup): [1 + k] its
// weight (rgb) and grid scale (w), [1 + MAX_LEVELS + k] its pixels (x0, y0, x1, y1: the object's
// rectangle on that grid), [1 + 2 MAX_LEVELS + k] its depth tolerance in mm (x) and the weight of
// the pixel's own irradiance where none of the level's pixels around shows its surface (yzw).
layout(set = 0, binding = 2) uniform Constants { vec4 v[MAX_TAPS]; } constants;
layout(set = 0, binding = 3) uniform sampler2D exit_tex;     // composite: the exit factor
layout(set = 0, binding = 4) uniform sampler2D level_tex[MAX_LEVELS];
layout(set = 0, binding = 5) uniform sampler2D level_depth_tex[MAX_LEVELS];  // composite: depth and id on level k's grid

layout(push_constant) uniform Push {
    ivec2 direction;       // blur: (1, 0) along x, (0, 1) along y
    float object_id;       // index + 1 of the object the pass draws
    float tolerance_mm;    // blur: largest depth difference of a tap from the centre; downsample: of a pixel from the nearest
    ivec4 bounds;          // blur, downsample: the pixels (x0, y0, x1, y1) of the images read that hold fresh values
    float scale;           // frame pixels per pixel of the images read
    float lookup_scale;        // blur: PlannedPass::lookup_scale (the level's increment over the kernel's variance)
    float lookup_compensation; // blur: PlannedPass::lookup_compensation (frame pixel^2 per mm^2 of the kernel's variance)
} pc;

bool in_bounds(ivec2 q, ivec4 b) { return all(greaterThanEqual(q, b.xy)) && all(lessThan(q, b.zw)); }

// The k-th level looked up at frame position x (in frame pixels) on a surface at `depth`: bilinear
// from its four grid pixels around x, each only if it shows the same surface (the object's id,
// depth within the level's tolerance of x's), so a pixel next to a silhouette takes nothing from
// the other side. Premultiplied (rgb, a): a = 0 where none of the four does.
vec4 level_lookup(int k, vec2 x, float depth) {
    float scale = constants.v[1 + k].w;
    ivec4 b = ivec4(constants.v[1 + MAX_LEVELS + k]);
    float tolerance = constants.v[1 + 2 * MAX_LEVELS + k].x;
    vec2 q = x / scale - 0.5;
    ivec2 c = ivec2(floor(q));
    vec2 f = q - vec2(c);
    // The four pixels' depths and ids in two gathers (order: (c.x, c.y + 1), (c.x + 1, c.y + 1),
    // (c.x + 1, c.y), (c.x, c.y)), at the corner they share.
    vec2 corner = (vec2(c) + 1.0) / vec2(textureSize(level_depth_tex[k], 0));
    vec4 depths = textureGather(level_depth_tex[k], corner, 0), ids = textureGather(level_depth_tex[k], corner, 1);
    const ivec2 offsets[4] = ivec2[4](ivec2(0, 1), ivec2(1, 1), ivec2(1, 0), ivec2(0, 0));
    vec4 sum = vec4(0.0);
    for (int n = 0; n < 4; ++n) {
        ivec2 t = c + offsets[n];
        bool same = in_bounds(t, b) && ids[n] == pc.object_id && abs(depths[n] - depth) <= tolerance;
        float w = (offsets[n].x == 0 ? 1.0 - f.x : f.x) * (offsets[n].y == 0 ? 1.0 - f.y : f.y);
        // a select, not a product with 0: pixels the level's passes did not write may hold anything
        vec4 l = texelFetch(level_tex[k], clamp(t, b.xy, b.zw - 1), 0);
        sum += same ? w * l : vec4(0.0);
    }
    return sum;
}
#endif
