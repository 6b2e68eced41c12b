#include "reference/shading.h"

#include "scene/mesh_thickness.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "scene/mesh_stats.h"
#include "sss/fresnel.h"

namespace reference {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

float srgb_to_linear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

// Bilinear lookup with wrap addressing at texel centres (u, v in [0, 1] map to the image's extent,
// v = 0 at the first row), as a VK_FILTER_LINEAR / REPEAT sampler does.
glm::vec4 sample_bilinear(const scene::Image8& img, glm::vec2 uv, bool decode_srgb) {
    const float x = uv.x * float(img.width) - 0.5f, y = uv.y * float(img.height) - 0.5f;
    const float fx = std::floor(x), fy = std::floor(y);
    const float tx = x - fx, ty = y - fy;
    auto texel = [&](int ix, int iy) {
        ix = ((ix % img.width) + img.width) % img.width;
        iy = ((iy % img.height) + img.height) % img.height;
        const uint8_t* p = &img.rgba[4 * (size_t(iy) * img.width + ix)];
        glm::vec4 c(p[0] / 255.0f, p[1] / 255.0f, p[2] / 255.0f, p[3] / 255.0f);
        if (decode_srgb) c = glm::vec4(srgb_to_linear(c.r), srgb_to_linear(c.g), srgb_to_linear(c.b), c.a);
        return c;
    };
    const int ix = int(fx), iy = int(fy);
    return (1 - ty) * ((1 - tx) * texel(ix, iy) + tx * texel(ix + 1, iy)) +
           ty * ((1 - tx) * texel(ix, iy + 1) + tx * texel(ix + 1, iy + 1));
}

glm::vec3 pow_safe(glm::vec3 x, float e) { return e == 0.0f ? glm::vec3(1.0f) : glm::pow(glm::max(x, glm::vec3(0.0f)), glm::vec3(e)); }

float fresnel(float eta, float cos_i) { return float(sss::fresnel_dielectric(eta, std::clamp(cos_i, 0.0f, 1.0f))); }

}  // namespace

Shading::Shading(const SceneGeometry& geometry) : geometry_(geometry) {
    for (const auto& o : geometry.scene().objects) {
        diffuse_fresnel_.push_back(float(sss::diffuse_fresnel_reflectance_exact(o.material.eta)));
        exit_source_.push_back(sss::exit_source(o.material.profile, o.material.eta));
        // Light enters only through the boundary of the object's volume; only the diffusion
        // integral reads E away from the visible point (scene::buried_triangles).
        buried_.push_back(o.material.profile ? scene::buried_vertex_counts(o) : std::vector<uint8_t>{});
    }
}

SurfaceMaterial Shading::material_at(const SurfaceHit& hit) const {
    const scene::Material& mat = geometry_.scene().objects[hit.object].material;
    SurfaceMaterial m;
    // Without a profile all albedo is applied at once (Renderer::update_uniforms: mix 0).
    const float mix = mat.profile ? mat.pre_scatter_mix : 0.0f;
    const glm::vec3 albedo = mat.albedo_texture ? glm::vec3(sample_bilinear(*mat.albedo_texture, hit.uv, true)) : mat.albedo;
    m.pre_albedo = pow_safe(albedo, mix);
    m.post_albedo = pow_safe(albedo, 1.0f - mix);
    m.specular_scale = mat.specular_intensity;
    if (mat.specular_texture) m.specular_scale *= sample_bilinear(*mat.specular_texture, hit.uv, false).r;
    glm::vec3 N = hit.normal;
    if (mat.normal_texture) {
        const glm::vec3 t(hit.tangent);
        const glm::vec3 T = glm::normalize(t - N * glm::dot(N, t));
        const glm::vec3 B = glm::cross(N, T) * hit.tangent.w;
        const glm::vec3 n = glm::vec3(sample_bilinear(*mat.normal_texture, hit.uv, false)) * 2.0f - 1.0f;
        N = glm::normalize(T * n.x + B * n.y + N * n.z);
    }
    m.shading_normal = N;
    return m;
}

float spot_falloff(const scene::Light& light, glm::vec3 from_light) {
    if (light.type != scene::LightType::Spot) return 1.0f;
    const float c = glm::dot(from_light, glm::normalize(light.direction));
    const float c_outer = std::cos(glm::radians(light.outer_cone_deg));
    const float c_inner = std::cos(glm::radians(light.inner_cone_deg));
    if (c_inner > c_outer) {
        const float t = std::clamp((c - c_outer) / (c_inner - c_outer), 0.0f, 1.0f);
        return t * t * (3.0f - 2.0f * t);  // GLSL smoothstep
    }
    return c >= c_outer ? 1.0f : 0.0f;
}

glm::vec3 Shading::light_irradiance(int li, const SurfaceHit& hit, glm::vec3& L) const {
    const scene::Light& light = geometry_.scene().lights[li];
    glm::vec3 E = light.color * light.intensity;
    float t_max = 1e30f;
    if (light.type == scene::LightType::Directional) {
        L = -glm::normalize(light.direction);
    } else {
        const glm::vec3 d = light.position - hit.position;
        const float dist2 = std::max(glm::dot(d, d), 1e-12f);
        const float dist = std::sqrt(dist2);
        L = d / dist;
        E /= dist2;
        t_max = dist;
        E *= spot_falloff(light, -L);
    }
    // A light the scene marks as casting no shadows is unshadowed by definition (the GPU gives it
    // no shadow map); every other light gets exact visibility instead of a shadow map.
    if (E == glm::vec3(0.0f) || !light.cast_shadows) return E;
    // Exact visibility: a shadow ray from just above the smooth surface (SurfaceHit::shadow_origin;
    // geometric normal side facing L).
    const float eps = geometry_.ray_epsilon();
    const glm::vec3 ng = glm::dot(hit.geometric_normal, L) >= 0 ? hit.geometric_normal : -hit.geometric_normal;
    const glm::vec3 o = hit.shadow_origin + ng * (8.0f * eps);
    if (geometry_.occluded(o, L, 0.0f, t_max)) return glm::vec3(0.0f);
    return E;
}

glm::vec3 Shading::transmitted_irradiance(const SurfaceHit& hit, const SurfaceMaterial& m) const {
    const scene::Scene& sc = geometry_.scene();
    const float eta = sc.objects[hit.object].material.eta;
    const float s = m.specular_scale;
    glm::vec3 sum = sc.ambient * (1.0f - s * diffuse_fresnel_[hit.object]);
    for (int l = 0; l < int(sc.lights.size()); ++l) {
        glm::vec3 L;
        const glm::vec3 E = light_irradiance(l, hit, L);
        const float c = glm::dot(m.shading_normal, L);
        if (c > 0.0f && E != glm::vec3(0.0f)) sum += E * c * (1.0f - s * fresnel(eta, c));
    }
    return sum;
}

glm::vec3 Shading::entering_irradiance(const SurfaceHit& hit) const {
    // A triangle inside another closed part, or the part of one straddling the parts' intersection
    // that is, receives nothing.
    const auto& buried = buried_[hit.object];
    if (hit.triangle < buried.size() && buried[hit.triangle] > 0 &&
        (buried[hit.triangle] == 3 || geometry_.inside_closed_mesh(hit)))
        return glm::vec3(0.0f);
    const SurfaceMaterial m = material_at(hit);
    return transmitted_irradiance(hit, m) * m.pre_albedo;
}

glm::vec3 Shading::diffuse_radiance(glm::vec3 M, const SurfaceHit& hit, const SurfaceMaterial& m, glm::vec3 V) const {
    const float cos_o = glm::dot(m.shading_normal, V);
    const float s = m.specular_scale;
    glm::vec3 f;
    for (int c = 0; c < 3; ++c)
        f[c] = std::max(float(sss::exit_radiance_factor(exit_source_[hit.object], c, std::clamp(cos_o, 0.0f, 1.0f))), 0.0f);
    return m.post_albedo * M * ((1.0f - s) / kPi + s * f);
}

glm::vec3 Shading::specular_radiance(const SurfaceHit& hit, const SurfaceMaterial& m, glm::vec3 V) const {
    const scene::Scene& sc = geometry_.scene();
    const scene::Material& mat = sc.objects[hit.object].material;
    glm::vec3 sum(0.0f);
    const float s = m.specular_scale;
    if (s <= 0.0f) return sum;
    const float a = std::max(mat.roughness * mat.roughness, 1e-4f);
    const float a2 = a * a;
    const glm::vec3 N = m.shading_normal;
    const float NoV = std::max(glm::dot(N, V), 1e-4f);
    for (int l = 0; l < int(sc.lights.size()); ++l) {
        glm::vec3 L;
        const glm::vec3 E = light_irradiance(l, hit, L);
        const float NoL = glm::dot(N, L);
        if (NoL <= 0.0f || E == glm::vec3(0.0f)) continue;
        const glm::vec3 H = glm::normalize(L + V);
        const float NoH = std::max(glm::dot(N, H), 0.0f);
        const float d = NoH * NoH * (a2 - 1.0f) + 1.0f;
        const float D = a2 / (kPi * d * d);
        const float vis = 0.5f / (NoL * std::sqrt(NoV * NoV * (1.0f - a2) + a2) + NoV * std::sqrt(NoL * NoL * (1.0f - a2) + a2));
        const float F = fresnel(mat.eta, std::max(glm::dot(V, H), 0.0f));
        sum += E * NoL * D * vis * F * s;
    }
    return sum;
}

CameraRays::CameraRays(const scene::Scene& scene, uint32_t width, uint32_t height)
    : camera_(scene.camera), width_(width), height_(height) {
    const glm::mat4 vp = scene::camera_view_proj(scene.camera, scene::scene_bounds(scene::compute_scene_stats(scene)),
                                                 width, height);
    inverse_view_proj_ = glm::inverse(glm::dmat4(vp));
}

void CameraRays::ray_at(double px, double py, glm::vec3& origin, glm::vec3& dir) const {
    // The point in Vulkan NDC (y down, as the viewport maps it), unprojected at depth 0 and 1.
    const double nx = 2.0 * px / width_ - 1.0, ny = 2.0 * py / height_ - 1.0;
    const glm::dmat4 inv(inverse_view_proj_);
    glm::dvec4 a = inv * glm::dvec4(nx, ny, 0.0, 1.0), b = inv * glm::dvec4(nx, ny, 1.0, 1.0);
    a /= a.w;
    b /= b.w;
    origin = glm::vec3(a);
    dir = glm::vec3(glm::normalize(glm::dvec3(b - a)));
}

glm::vec3 CameraRays::to_eye(glm::vec3 p) const {
    if (camera_.orthographic) return glm::normalize(camera_.position - camera_.target);
    return glm::normalize(camera_.position - p);
}

glm::u8vec3 tonemap_srgb8(glm::vec3 hdr, float exposure) {
    glm::u8vec3 out;
    for (int c = 0; c < 3; ++c) {
        const float x = std::max(hdr[c] * exposure, 0.0f);
        const float t = std::clamp(x * (2.51f * x + 0.03f) / (x * (2.43f * x + 0.59f) + 0.14f), 0.0f, 1.0f);
        const float s = t < 0.0031308f ? 12.92f * t : 1.055f * std::pow(t, 1.0f / 2.4f) - 0.055f;
        out[c] = uint8_t(std::clamp(std::lround(s * 255.0f), 0l, 255l));
    }
    return out;
}

}  // namespace reference
