#version 450
#extension GL_GOOGLE_include_directive : require
// Screen-space composite of one object (additive over the camera pass' HDR, which holds its
// specular layer): radiance = exit(x) * (w_0 E(x) + sum_k w_k level_k(x)), each level looked up
// from its grid (level_lookup: only pixels of the same surface) and unpremultiplied (rgb / a: the
// weights its taps kept); with two or more levels, their sum from the accumulate pass. Where none
// of a level's pixels around x shows x's surface (a part thinner than the grid), x's own
// irradiance stands in for it. Background and other objects' pixels are not touched.
#include "screen_common.glsl"

layout(constant_id = 0) const int LEVEL_COUNT = 0;

layout(location = 0) out vec4 out_color;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 centre = texelFetch(depth_tex, p, 0);
    if (centre.y != pc.object_id) discard;
    vec3 E = texelFetch(source_tex, p, 0).rgb;
    vec3 M = constants.v[0].rgb * E;
    for (int k = 0; k < LEVEL_COUNT; ++k) {
        vec4 l = level_lookup(k, vec2(p) + 0.5, centre.x);
        M += l.a > 1e-5 ? constants.v[1 + k].rgb * l.rgb / l.a : constants.v[1 + 2 * MAX_LEVELS + k].yzw * E;
    }
    out_color = vec4(texelFetch(exit_tex, p, 0).rgb * M, 0.0);
}
