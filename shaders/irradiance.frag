#version 450
#extension GL_GOOGLE_include_directive : require
// Irradiance entering the medium, in texture space, times the pre-scatter albedo. Alpha is
// coverage: empty texels stay (0, 0, 0, 0) and every later lookup divides by alpha, so blurs
// near chart borders renormalise instead of pulling in black.
#define SHADOW_TAPS 2
#include "common.glsl"

layout(location = 0) in vec3 in_world;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec4 in_tangent;
layout(location = 3) in vec2 in_uv;
layout(location = 0) out vec4 out_irradiance;

void main() {
    vec3 Ng = normalize(in_normal);
    PREPARE_SHADOWS(in_world, Ng);  // filtered over one irradiance texel
    vec3 N = shading_normal(in_normal, in_tangent, in_uv);
    float s = specular_scale(in_uv);
    vec3 E = transmitted_irradiance(in_world, N, Ng, s);
    vec3 I = E * pre_scatter_albedo(in_uv);
    // Light through thin parts, made by the transmission pass at this very texel (same size).
    if (TRANSMISSION != 0) I += texelFetch(transmitted_tex, ivec2(gl_FragCoord.xy), 0).rgb;
    out_irradiance = vec4(I, 1.0);
}
