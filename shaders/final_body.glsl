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

// Cubic B-spline lookup in 4 bilinear fetches (Sigg & Hadwiger 2005, GPU Gems 2 ch. 20): along
// each axis the 4 weights w0..w3 of the texels around uv become two linear fetches, at
// c - 1 + w1 / (w0 + w1) and c + 1 + w3 / (w2 + w3) texels, weighted w0 + w1 and w2 + w3. The
// weights are positive, so premultiplied (E a, a) texels stay premultiplied. It adds variance
// h^2/3 (h the texel) at every phase, which the level's blur left out (frame_plan.cpp).
vec4 texture_bspline(sampler2D tex, vec2 uv) {
    vec2 size = vec2(textureSize(tex, 0));
    vec2 p = uv * size - 0.5;
    vec2 c = floor(p), t = p - c;
    vec2 t2 = t * t, t3 = t2 * t;
    vec2 w0 = (1.0 - 3.0 * t + 3.0 * t2 - t3) / 6.0, w1 = (4.0 - 6.0 * t2 + 3.0 * t3) / 6.0;
    vec2 w2 = (1.0 + 3.0 * t + 3.0 * t2 - 3.0 * t3) / 6.0, w3 = t3 / 6.0;
    vec2 g0 = w0 + w1, g1 = w2 + w3;
    vec2 p0 = (c - 1.0 + w1 / g0 + 0.5) / size, p1 = (c + 1.0 + w3 / g1 + 0.5) / size;
    return g0.y * (g0.x * texture(tex, vec2(p0.x, p0.y)) + g1.x * texture(tex, vec2(p1.x, p0.y))) +
           g1.y * (g0.x * texture(tex, vec2(p0.x, p1.y)) + g1.x * texture(tex, vec2(p1.x, p1.y)));
}

// Diffuse exitance M at the pixel (texture space, or local diffuse with unblurred_weight = R).
vec3 camera_exitance(vec3 N, vec3 Ng, float s) {
    vec3 M = pre_scatter_albedo(in_uv) * (NARROW_COUNT > 0 ? narrow_exitance(in_world, N, Ng, s)
                                                           : object.unblurred_weight.rgb * transmitted_irradiance(in_world, N, Ng, s));
    // Transmitted light (already times the pre-scatter albedo) for the unblurred weight, read from
    // the transmission pass's texture; the levels carry it through the irradiance texture.
    if (TRANSMISSION != 0) M += object.unblurred_weight.rgb * unpremultiply(texture(transmitted_tex, in_uv));
    if (DIFFUSE_TEXTURE_SPACE != 0)
        for (int k = 0; k < LEVEL_COUNT; ++k)
            M += object.level_weight[k].rgb * unpremultiply(((LEVEL_BSPLINE >> k) & 1) != 0 ? texture_bspline(level_tex[k], in_uv)
                                                                                            : texture(level_tex[k], in_uv));
    return M;
}
