// Irradiance entering the medium at one atlas texel, times the pre-scatter albedo: what both
// irradiance passes write (irradiance.frag rasterises the mesh into the atlas, irradiance_atlas.frag
// reads the baked surface), so the two differ only in where P, N, T and the footprint come from.
// The texel is premultiplied by its surface area: alpha is coverage times J = |dP/du x dP/dv| /
// J_typ (times the plan's row weight). Empty texels stay (0, 0, 0, 0) and every later lookup
// divides by alpha, so blurs near chart borders renormalise instead of pulling in black, and each
// tap of a blur counts with the surface area it reads (energy-conserving stretch correction,
// frame_plan.cpp).
#ifndef TEXEL_IRRADIANCE_GLSL
#define TEXEL_IRRADIANCE_GLSL
#define SHADOW_TAPS 2
#include "common.glsl"

// Surface area per unit uv area relative to the atlas' typical one (object.misc.y = 1 / J_typ; 0:
// stretch correction off, unit area), times the plan's row weight (s_u / s_u_typ)^e_u
// (s_v / s_v_typ)^e_v (object.area_weight, frame_plan.cpp). fx, fy are one texel of an atlas of
// `size` texels, so dP/du = fx width and dP/dv = fy height (mm: times object.misc.x); P is affine
// over a triangle, so they are exact per triangle.
float relative_area(vec3 fx, vec3 fy, vec2 size) {
    if (object.misc.y <= 0.0) return 1.0;
    vec3 du = fx * object.misc.x * size.x, dv = fy * object.misc.x * size.y;
    vec2 rel = max(vec2(length(du), length(dv)) * object.area_weight.xy, vec2(1e-6));
    return length(cross(du, dv)) * object.misc.y * pow(rel.x, object.area_weight.z) * pow(rel.y, object.area_weight.w);
}

// P: world position; n, t: interpolated (unnormalised) world normal and tangent (w: handedness);
// fx, fy: world step of P to the next texel along u and v (the shadow filter's footprint) of an
// atlas of `size` texels.
vec4 texel_irradiance(vec3 P, vec3 n, vec4 t, vec2 uv, vec3 fx, vec3 fy, vec2 size) {
    vec3 Ng = normalize(n);
    prepare_shadows(P, Ng, fx, fy);  // filtered over one irradiance texel
    vec3 N = shading_normal(n, t, uv);
    float s = specular_scale(uv);
    vec3 I = transmitted_irradiance(P, N, Ng, s) * pre_scatter_albedo(uv);
    // Light through thin parts, made by the transmission pass at this very texel (same size).
    if (TRANSMISSION != 0) I += texelFetch(transmitted_tex, ivec2(gl_FragCoord.xy), 0).rgb;
    return vec4(I, 1.0) * relative_area(fx, fy, size);
}
#endif
