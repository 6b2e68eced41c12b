#version 450
#extension GL_GOOGLE_include_directive : require
// Transmission pass, in texture space: light through thin parts that leaves at this texel, per unit
// of the profile's total reflectance, times the pre-scatter albedo (transmitted_back_irradiance in
// common.glsl). The irradiance pass adds it to its texel, the camera pass to the unblurred term.
#include "common.glsl"

layout(location = 0) in vec3 in_world;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec4 in_tangent;
layout(location = 3) in vec2 in_uv;
layout(location = 4) in float in_thickness_mm;  // along the inward normal, measured once on the CPU
layout(location = 0) out vec4 out_transmitted;

void main() {
    vec3 Ng = normalize(in_normal);
    vec3 T = transmitted_back_irradiance(in_world, Ng, specular_scale(in_uv), in_thickness_mm);
    out_transmitted = vec4(T * pre_scatter_albedo(in_uv), 1.0);
}
