#version 450
#extension GL_GOOGLE_include_directive : require
// Starts a screen-space level on a coarser grid (frame_plan.cpp, plan_screen_object): each output
// pixel covers RATIO x RATIO source pixels and keeps those of the object's nearest surface there
// (the object's id, depth within tolerance_mm of the nearest of them), so a block across a
// silhouette does not mix a near and a far surface:
//   colour  sum (E a) / RATIO^2   premultiplied: a carries the coverage, every lookup divides by it
//   depth   the mean of the kept pixels' depths; id the object, or 0 where none is kept
//   mm/px   the kept pixels' mean times RATIO (the grid's pixel on the surface)
//   mask    depth 0 where a pixel is kept, else 1: the level's blur passes run only where it is 0
//           (their depth test; llvmpipe skips the fragments that fail it)
#include "screen_common.glsl"

layout(constant_id = 0) const int RATIO = 2;  // source pixels per output pixel along each axis

layout(location = 0) out vec4 out_color;
layout(location = 1) out vec4 out_depth;

// RATIO 2 (every step of the plan's grids but a jump): the block's depths and ids in two gathers
// and its colours in four fetches, no arrays (llvmpipe keeps those in memory).
void main_2x2() {
    ivec2 base = ivec2(gl_FragCoord.xy) * 2;
    vec2 corner = (vec2(base) + 1.0) / vec2(textureSize(depth_tex, 0));
    vec4 depths = textureGather(depth_tex, corner, 0), ids = textureGather(depth_tex, corner, 1);
    vec4 dx = textureGather(depth_tex, corner, 2), dy = textureGather(depth_tex, corner, 3);
    const ivec2 offsets[4] = ivec2[4](ivec2(0, 1), ivec2(1, 1), ivec2(1, 0), ivec2(0, 0));
    bvec4 ours;
    for (int n = 0; n < 4; ++n) ours[n] = in_bounds(base + offsets[n], pc.bounds) && ids[n] == pc.object_id;
    vec4 masked = mix(vec4(1e30), depths, ours);
    float nearest = min(min(masked.x, masked.y), min(masked.z, masked.w));
    vec4 keep = vec4(ours) * vec4(lessThanEqual(depths, vec4(nearest + pc.tolerance_mm)));
    float kept = dot(keep, vec4(1.0));
    ivec2 last = textureSize(source_tex, 0) - 1;
    vec4 sum = vec4(0.0);
    for (int n = 0; n < 4; ++n) {
        vec4 c = texelFetch(source_tex, min(base + offsets[n], last), 0);
        sum += keep[n] > 0.0 ? c : vec4(0.0);  // a select: unwritten pixels may hold anything
    }
    out_color = sum * 0.25;
    out_depth = kept > 0.0 ? vec4(dot(keep, depths) / kept, pc.object_id, 2.0 * dot(keep, dx) / kept, 2.0 * dot(keep, dy) / kept)
                           : vec4(0.0);
    gl_FragDepth = kept > 0.0 ? 0.0 : 1.0;
}

void main() {
    if (RATIO == 2) {
        main_2x2();
        return;
    }
    ivec2 base = ivec2(gl_FragCoord.xy) * RATIO;
    vec4 d[RATIO * RATIO];
    bool ours[RATIO * RATIO];
    float nearest = 1e30;
    ivec2 last = textureSize(depth_tex, 0) - 1;  // fetches stay on the image; in_bounds decides
    for (int n = 0; n < RATIO * RATIO; ++n) {
        ivec2 q = base + ivec2(n % RATIO, n / RATIO);
        d[n] = texelFetch(depth_tex, min(q, last), 0);
        ours[n] = in_bounds(q, pc.bounds) && d[n].y == pc.object_id;
        if (ours[n]) nearest = min(nearest, d[n].x);
    }
    vec4 sum = vec4(0.0);
    vec3 depth = vec3(0.0);  // depth, mm per pixel along x and y
    float kept = 0.0;
    for (int n = 0; n < RATIO * RATIO; ++n) {
        if (!ours[n] || d[n].x > nearest + pc.tolerance_mm) continue;
        sum += texelFetch(source_tex, min(base + ivec2(n % RATIO, n / RATIO), last), 0);
        depth += d[n].xzw;
        kept += 1.0;
    }
    out_color = sum / float(RATIO * RATIO);
    out_depth = kept > 0.0 ? vec4(depth.x / kept, pc.object_id, depth.yz / kept * float(RATIO)) : vec4(0.0);
    gl_FragDepth = kept > 0.0 ? 0.0 : 1.0;
}
