#version 450
#extension GL_GOOGLE_include_directive : require
// The weighted sum of one object's screen-space levels on the finest of their grids (frame_plan.cpp,
// plan_screen_object), for the composite to look up once: at each grid pixel of the object,
//   S = sum_k w_k level_k (level_lookup, only pixels of the same surface; rgb / a),
// premultiplied by the finest level's own a (the weight a lookup of S renormalises by). A level
// with none of its pixels around of this surface contributes the finest level's value.
#include "screen_common.glsl"

layout(constant_id = 0) const int LEVEL_COUNT = 0;

layout(location = 0) out vec4 out_color;

void main() {
    ivec2 t = ivec2(gl_FragCoord.xy);
    vec4 centre = texelFetch(depth_tex, t, 0);
    if (centre.y != pc.object_id) discard;
    vec2 x = (vec2(t) + 0.5) * pc.scale;  // the grid pixel's centre in frame pixels
    vec4 own = texelFetch(level_tex[0], t, 0);  // level 0 is on this grid
    vec3 finest = own.rgb / max(own.a, 1e-6);
    vec3 M = constants.v[1].rgb * finest;
    for (int k = 1; k < LEVEL_COUNT; ++k) {
        vec4 l = level_lookup(k, x, centre.x);
        M += constants.v[1 + k].rgb * (l.a > 1e-5 ? l.rgb / l.a : finest);
    }
    out_color = vec4(M * own.a, own.a);
}
