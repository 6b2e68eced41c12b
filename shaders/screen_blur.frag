#version 450
#extension GL_GOOGLE_include_directive : require
// One 1-D pass of the screen-space Gaussian chain over one object's pixels (frame_plan.cpp,
// plan_screen_object), on the frame's pixels or a coarser grid's. Offsets come in mm on the surface;
// each pixel turns them into pixels with its own surface mm per pixel along the axis. A tap counts only on the same object and
// within tolerance_mm of the centre's depth (and on the frame); the images hold (E a, a), so what is left out is
// renormalised by every later lookup (rgb / a), as in texture space. Pixels of other objects are
// not written (discard), so objects sharing these images each keep their own chain.
#include "screen_common.glsl"

layout(constant_id = 0) const int TAP_COUNT = 1;

layout(location = 0) out vec4 out_color;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 centre = texelFetch(depth_tex, p, 0);
    if (centre.y != pc.object_id) discard;
    float mm_per_px = max(pc.direction.x != 0 ? centre.z : centre.w, 1e-9);
    // The variance the grid adds here (frame_plan.cpp: downsample and lookup, in frame pixels^2 at
    // this pixel's mm per frame pixel) is left out of the kernel: its offsets are rescaled.
    float frame_px = mm_per_px / pc.scale;
    mm_per_px /= sqrt(max(pc.lookup_scale - frame_px * frame_px * pc.lookup_compensation, 0.05));
    vec4 sum = vec4(0.0);
    for (int i = 0; i < TAP_COUNT; ++i) {
        // The tap lies t pixels away: linear interpolation between the two pixels either side,
        // each tested on its own (a pixel of another surface never contributes).
        float t = constants.v[i].x / mm_per_px, k = floor(t), f = t - k;
        for (int j = 0; j < 2; ++j) {
            float w = constants.v[i].y * (j == 0 ? 1.0 - f : f);
            if (w <= 0.0) continue;
            ivec2 q = p + pc.direction * (int(k) + j);
            // Taps off the object's rectangle (or the frame) see none of its surface: left out like
            // any other (renormalised); beyond it the images of a coarser grid hold nothing fresh.
            if (!in_bounds(q, pc.bounds)) continue;
            vec4 d = texelFetch(depth_tex, q, 0);
            if (d.y == pc.object_id && abs(d.x - centre.x) <= pc.tolerance_mm) sum += w * texelFetch(source_tex, q, 0);
        }
    }
    out_color = sum;
}
