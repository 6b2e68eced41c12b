// The camera pass' shading (final.frag, and final_screen.frag when the frame has screen-space
// objects): diffuse radiance from the blurred levels plus the unblurred term, post-scatter
// albedo and Fresnel at exit, plus the specular layer, into linear HDR.
//   M(x) = w_0 E(x) + sum_k w_k (G(v_k) * E)(x)       exitance from the Gaussian sum
// w_0 collects the Gaussians narrower than a texel; its E(x) is evaluated here, at the pixel, so
// the finest detail is not limited by the irradiance texture (which only feeds the blur chain);
// in texture space each of them sees the lights through its own edge-resolved shadow
// (narrow_exitance in common.glsl), so their sum follows sum_k w_k Phi(d / sigma_k) at an edge.
#include "common.glsl"

layout(location = 0) in vec3 in_world;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec4 in_tangent;
layout(location = 3) in vec2 in_uv;
layout(location = 0) out vec4 out_color;

vec3 unpremultiply(vec4 v) { return v.rgb / max(v.a, 1e-6); }

// Diffuse exitance M at the pixel (texture space, or local diffuse with unblurred_weight = R).
vec3 camera_exitance(vec3 N, vec3 Ng, float s) {
    vec3 M = pre_scatter_albedo(in_uv) * (NARROW_COUNT > 0 ? narrow_exitance(in_world, N, Ng, s)
                                                           : object.unblurred_weight.rgb * transmitted_irradiance(in_world, N, Ng, s));
    // Transmitted light (already times the pre-scatter albedo) for the unblurred weight, read from
    // the transmission pass's texture; the levels carry it through the irradiance texture.
    if (TRANSMISSION != 0) M += object.unblurred_weight.rgb * unpremultiply(texture(transmitted_tex, in_uv));
    if (DIFFUSE_TEXTURE_SPACE != 0)
        for (int k = 0; k < LEVEL_COUNT; ++k)
            M += object.level_weight[k].rgb * unpremultiply(texture(level_tex[k], in_uv));
    return M;
}
