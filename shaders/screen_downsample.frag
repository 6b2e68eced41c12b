#version 450
#extension GL_GOOGLE_include_directive : require
// Halves a screen-space grid (frame_plan.cpp, plan_screen_object: one pass per halving, so a level
// on a grid 4x coarser than the previous one gets two): each output pixel covers 2 x 2 source
// pixels and keeps those of the object's nearest surface there (the object's id, depth within
// tolerance_mm of the nearest of them), so a block across a silhouette does not mix a near and a
// far surface:
//   colour  sum (E a) / 4   premultiplied: a carries the coverage, every lookup divides by it
//   depth   the mean of the kept pixels' depths; id the object, or 0 where none is kept
//   mm/px   the kept pixels' mean times 2 (the grid's pixel on the surface)
//   mask    depth 0 where a pixel is kept, else 1: the level's blur passes run only where it is 0
//           (their depth test; llvmpipe skips the fragments that fail it)
#include "screen_common.glsl"

layout(location = 0) out vec4 out_color;
layout(location = 1) out vec4 out_depth;

// The block's depths, ids and mm per pixel in four gathers, its colours in four fetches, no arrays
// (llvmpipe keeps those in memory: a loop over the block with them cost 1.5x on the 5 % bust).
// Values of pixels not kept are selected away, never multiplied by 0: off the source's rectangle
// a coarser grid's images may hold anything.
void main() {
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
    bvec4 kb = greaterThan(keep, vec4(0.0));
    depths = mix(vec4(0.0), depths, kb), dx = mix(vec4(0.0), dx, kb), dy = mix(vec4(0.0), dy, kb);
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
