#version 450
#extension GL_GOOGLE_include_directive : require
// Screen-space composite of one object (additive over the camera pass' HDR, which holds its
// specular layer): radiance = exit(x) * (w_0 E(x) + sum_k w_k level_k(x)), each level
// unpremultiplied (rgb / a: the weights its taps kept). Background and other objects' pixels are
// not touched.
#include "screen_common.glsl"

layout(constant_id = 0) const int LEVEL_COUNT = 0;

layout(location = 0) out vec4 out_color;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    if (texelFetch(depth_tex, p, 0).y != pc.object_id) discard;
    vec3 M = constants.v[0].rgb * texelFetch(source_tex, p, 0).rgb;
    for (int k = 0; k < LEVEL_COUNT; ++k) {
        vec4 l = texelFetch(level_tex[k], p, 0);
        M += constants.v[1 + k].rgb * l.rgb / max(l.a, 1e-6);
    }
    out_color = vec4(texelFetch(exit_tex, p, 0).rgb * M, 0.0);
}
