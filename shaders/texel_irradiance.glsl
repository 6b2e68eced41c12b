// Irradiance entering the medium at one atlas texel, times the pre-scatter albedo: what both
// irradiance passes write (irradiance.frag rasterises the mesh into the atlas, irradiance_atlas.frag
// reads the baked surface), so the two differ only in where P, N, T and the footprint come from.
// Alpha is coverage: empty texels stay (0, 0, 0, 0) and every later lookup divides by alpha, so
// blurs near chart borders renormalise instead of pulling in black.
#ifndef TEXEL_IRRADIANCE_GLSL
#define TEXEL_IRRADIANCE_GLSL
#define SHADOW_TAPS 2
#include "common.glsl"

// P: world position; n, t: interpolated (unnormalised) world normal and tangent (w: handedness);
// fx, fy: world step of P to the next texel along u and v (the shadow filter's footprint).
vec4 texel_irradiance(vec3 P, vec3 n, vec4 t, vec2 uv, vec3 fx, vec3 fy) {
    vec3 Ng = normalize(n);
    prepare_shadows(P, Ng, fx, fy);  // filtered over one irradiance texel
    vec3 N = shading_normal(n, t, uv);
    float s = specular_scale(uv);
    vec3 I = transmitted_irradiance(P, N, Ng, s) * pre_scatter_albedo(uv);
    // Light through thin parts, made by the transmission pass at this very texel (same size).
    if (TRANSMISSION != 0) I += texelFetch(transmitted_tex, ivec2(gl_FragCoord.xy), 0).rgb;
    return vec4(I, 1.0);
}
#endif
