#version 450
#extension GL_GOOGLE_include_directive : require
// Camera pass: diffuse radiance from the blurred levels plus the unblurred term, post-scatter
// albedo and Fresnel at exit, plus the specular layer, into linear HDR.
//   M(x) = w_0 E(x) + sum_k w_k (G(v_k) * E)(x)       exitance from the Gaussian sum
// w_0 collects the Gaussians narrower than a texel; its E(x) is evaluated here, at the pixel, so
// the finest detail is not limited by the irradiance texture (which only feeds the blur chain).
#include "common.glsl"

layout(location = 0) in vec3 in_world;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec4 in_tangent;
layout(location = 3) in vec2 in_uv;
layout(location = 0) out vec4 out_color;

vec3 unpremultiply(vec4 v) { return v.rgb / max(v.a, 1e-6); }

void main() {
    vec3 Ng = normalize(in_normal);
    PREPARE_SHADOWS(in_world, Ng);  // filtered over one pixel (one texel in the exitance pass)
    vec3 N = shading_normal(in_normal, in_tangent, in_uv);
    vec3 V = view_vector(in_world);
    float s = specular_scale(in_uv);
    vec3 M = object.unblurred_weight.rgb * pre_scatter_albedo(in_uv) * transmitted_irradiance(in_world, N, Ng, s);
    // Transmitted light (already times the pre-scatter albedo) for the unblurred weight, read from
    // the transmission pass's texture; the levels carry it through the irradiance texture.
    if (TRANSMISSION != 0) M += object.unblurred_weight.rgb * unpremultiply(texture(transmitted_tex, in_uv));
    if (DIFFUSE_TEXTURE_SPACE != 0)
        for (int k = 0; k < LEVEL_COUNT; ++k)
            M += object.level_weight[k].rgb * unpremultiply(texture(level_tex[k], in_uv));
    if (OUTPUT_EXITANCE != 0) {  // texture-space exitance leaving the surface, for energy checks
        out_color = vec4(post_scatter_albedo(in_uv) * M, 1.0);
        return;
    }
    vec3 color = post_scatter_albedo(in_uv) * diffuse_radiance(M, dot(N, V), s);
    color += specular_radiance(in_world, N, Ng, V, s);
    out_color = vec4(color, 1.0);
}
