#version 450
#extension GL_GOOGLE_include_directive : require
// Stretch map: mm of surface per unit of u and of v, |dP/du| and |dP/dv|. In UV-space
// rasterisation screen x follows u, so dP/du = dFdx(P) * width (one pixel is 1/width of u).
#include "common.glsl"

layout(location = 0) in vec3 in_world;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec4 in_tangent;
layout(location = 3) in vec2 in_uv;
layout(location = 0) out vec4 out_stretch;

layout(push_constant) uniform Push { vec2 target_size; } pc;

void main() {
    vec3 P_mm = in_world * object.misc.x;
    out_stretch = vec4(length(dFdx(P_mm)) * pc.target_size.x, length(dFdy(P_mm)) * pc.target_size.y, 0.0, 1.0);
}
