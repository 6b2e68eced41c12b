#version 450
#extension GL_GOOGLE_include_directive : require
// Camera pass of a frame with screen-space objects (issue 9): four targets. A screen-space
// object writes only its specular layer (never blurred) and its sub-pixel Gaussians' diffuse light
// (edge-resolved shadows, narrow_exitance) into HDR, and into the other targets what the
// screen-space chain and its composite need:
//   1: E(x) times the pre-scatter albedo, alpha 1 (the coverage that every blur renormalises by),
//   2: the exit factor post_scatter_albedo(x) * L/M(cos theta_o) (1/sr), so radiance = exit * M,
//   3: depth along the view axis (mm), object index + 1, surface mm per pixel along x and y
//      (|dP/dx|, |dP/dy| in mm: the step between neighbouring pixels' surface points, so tap
//      offsets in mm become pixels with perspective, orthographic and foreshortening alike).
// Any other object is shaded as in final.frag and writes id 0, so it hides what it covers.
#include "final_body.glsl"

layout(constant_id = 14) const int SCREEN_OBJECT = 0;

layout(location = 1) out vec4 out_irradiance;
layout(location = 2) out vec4 out_exit;
layout(location = 3) out vec4 out_depth;

void main() {
    vec3 Ng = normalize(in_normal);
    PREPARE_SHADOWS(in_world, Ng);
    vec3 N = shading_normal(in_normal, in_tangent, in_uv);
    vec3 V = view_vector(in_world);
    float s = specular_scale(in_uv);
    float mm = object.misc.x;
    out_depth = vec4(dot(in_world, frame.camera_forward.xyz) * mm, SCREEN_OBJECT != 0 ? object.misc.z : 0.0,
                     length(dFdx(in_world)) * mm, length(dFdy(in_world)) * mm);
    vec3 specular = specular_radiance(in_world, N, Ng, V, s);
    if (SCREEN_OBJECT != 0) {
        out_irradiance = vec4(pre_scatter_albedo(in_uv) * transmitted_irradiance(in_world, N, Ng, s), 1.0);
        out_exit = vec4(post_scatter_albedo(in_uv) * diffuse_radiance(vec3(1.0), dot(N, V), s), 1.0);
        // The sub-pixel Gaussians with their edge-resolved shadows (as in texture space); the
        // composite adds the blurred levels.
        vec3 unblurred = NARROW_COUNT > 0 ? post_scatter_albedo(in_uv) * diffuse_radiance(pre_scatter_albedo(in_uv) *
                                                narrow_exitance(in_world, N, Ng, s), dot(N, V), s)
                                          : vec3(0.0);
        out_color = vec4(specular + unblurred, 1.0);
    } else {
        out_irradiance = vec4(0.0);
        out_exit = vec4(0.0);
        vec3 M = camera_exitance(N, Ng, s);
        out_color = vec4(post_scatter_albedo(in_uv) * diffuse_radiance(M, dot(N, V), s) + specular, 1.0);
    }
}
