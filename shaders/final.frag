#version 450
#extension GL_GOOGLE_include_directive : require
// Camera pass (final_body.glsl): diffuse + specular into linear HDR.
#include "final_body.glsl"

void main() {
    vec3 Ng = normalize(in_normal);
    PREPARE_SHADOWS(in_world, Ng);  // filtered over one pixel (one texel in the exitance pass)
    vec3 N = shading_normal(in_normal, in_tangent, in_uv);
    vec3 V = view_vector(in_world);
    float s = specular_scale(in_uv);
    vec3 M = camera_exitance(N, Ng, s);
    if (OUTPUT_EXITANCE != 0) {  // texture-space exitance leaving the surface, for energy checks
        out_color = vec4(post_scatter_albedo(in_uv) * M, 1.0);
        return;
    }
    vec3 color = post_scatter_albedo(in_uv) * diffuse_radiance(M, dot(N, V), s);
    color += specular_radiance(in_world, N, Ng, V, s);
    out_color = vec4(color, 1.0);
}
