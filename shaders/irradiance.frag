#version 450
#extension GL_GOOGLE_include_directive : require
// Irradiance in texture space with the mesh rasterised into its atlas (mesh_uv.vert): deforming
// meshes, or the baked surface switched off. Static meshes use irradiance_atlas.frag.
#include "texel_irradiance.glsl"

layout(location = 0) in vec3 in_world;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec4 in_tangent;
layout(location = 3) in vec2 in_uv;
layout(location = 0) out vec4 out_irradiance;

layout(push_constant) uniform Push { vec2 target_size; } pc;

void main() {
    out_irradiance = texel_irradiance(in_world, in_normal, in_tangent, in_uv, dFdx(in_world), dFdy(in_world), pc.target_size);
}
