#version 450
#extension GL_GOOGLE_include_directive : require
// Irradiance entering the medium, in texture space, times the pre-scatter albedo, premultiplied
// by the texel's surface area. Alpha is coverage times area, J = |dP/du x dP/dv| / J_typ: empty
// texels stay (0, 0, 0, 0) and every later lookup divides by alpha, so blurs near chart borders
// renormalise instead of pulling in black, and each tap of a blur counts with the surface area it
// reads (energy-conserving stretch correction, frame_plan.cpp).
#define SHADOW_TAPS 2
#include "common.glsl"

layout(location = 0) in vec3 in_world;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec4 in_tangent;
layout(location = 3) in vec2 in_uv;
layout(location = 0) out vec4 out_irradiance;

layout(push_constant) uniform Push { vec2 target_size; } pc;

// Surface area per unit uv area relative to the atlas' typical one (object.misc.y = 1 / J_typ; 0:
// stretch correction off, unit area), times the plan's row weight (s_u / s_u_typ)^e_u
// (s_v / s_v_typ)^e_v (object.area_weight, frame_plan.cpp). In UV-space rasterisation one pixel is
// 1/width of u and 1/height of v, so dP/du = dFdx(P) width, dP/dv = dFdy(P) height; P is linear
// over a triangle, so the derivatives are exact per triangle.
float relative_area() {
    if (object.misc.y <= 0.0) return 1.0;
    vec3 du = dFdx(in_world) * object.misc.x * pc.target_size.x, dv = dFdy(in_world) * object.misc.x * pc.target_size.y;
    vec2 rel = max(vec2(length(du), length(dv)) * object.area_weight.xy, vec2(1e-6));
    return length(cross(du, dv)) * object.misc.y * pow(rel.x, object.area_weight.z) * pow(rel.y, object.area_weight.w);
}

void main() {
    vec3 Ng = normalize(in_normal);
    PREPARE_SHADOWS(in_world, Ng);  // filtered over one irradiance texel
    vec3 N = shading_normal(in_normal, in_tangent, in_uv);
    float s = specular_scale(in_uv);
    vec3 E = transmitted_irradiance(in_world, N, Ng, s);
    out_irradiance = vec4(E * pre_scatter_albedo(in_uv), 1.0) * relative_area();
}
