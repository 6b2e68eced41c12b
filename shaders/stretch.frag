#version 450
#extension GL_GOOGLE_include_directive : require
// Stretch map: mm of surface per unit of u and of v, |dP/du| and |dP/dv|. In UV-space
// rasterisation screen x follows u, so dP/du = dFdx(P) * width (one pixel is 1/width of u).
// z, w: the normal curvature of the u- and of the v-line, kappa_n = (dN . dP) / (dP . dP) in 1/mm
// (the shape operator along the line; with outward normals positive where the surface is convex,
// 1 / r on a sphere), from the interpolated vertex normal: the mesh's own bending, not the normal
// map's. The blur widens and weights its kernel by it (blur.frag).
// A covered texel has x > 0 (dilate.frag); empty ones stay cleared to 0.
#include "common.glsl"

layout(location = 0) in vec3 in_world;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec4 in_tangent;
layout(location = 3) in vec2 in_uv;
layout(location = 0) out vec4 out_stretch;

layout(push_constant) uniform Push { vec2 target_size; } pc;

void main() {
    vec3 P_mm = in_world * object.misc.x;
    vec3 dPu = dFdx(P_mm), dPv = dFdy(P_mm);
    vec3 N = normalize(in_normal);
    float kappa_u = dot(dFdx(N), dPu) / max(dot(dPu, dPu), 1e-30);
    float kappa_v = dot(dFdy(N), dPv) / max(dot(dPv, dPv), 1e-30);
    out_stretch = vec4(length(dPu) * pc.target_size.x, length(dPv) * pc.target_size.y, kappa_u, kappa_v);
}
