#version 450
#extension GL_GOOGLE_include_directive : require
// Exposure, the ACES filmic fit of Narkowicz (2015) and the sRGB transfer function.
#include "post_common.glsl"
layout(location = 0) out vec4 out_color;

vec3 aces(vec3 x) { return clamp(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0); }
vec3 srgb_encode(vec3 c) {
    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

void main() {
    vec3 hdr = texelFetch(source_tex, ivec2(gl_FragCoord.xy), 0).rgb * pc.exposure;
    out_color = vec4(srgb_encode(aces(max(hdr, vec3(0.0)))), 1.0);
}
