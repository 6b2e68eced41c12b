// The GPU renderer's shading, evaluated on the CPU with exact ray-traced visibility, so that a
// reference frame differs from a GPU frame only by what the methods approximate (diffusion and
// shadow maps). Every function mirrors one of shaders/common.glsl and names it.
#pragma once

#include <glm/glm.hpp>

#include "reference/geometry.h"
#include "scene/scene.h"
#include "sss/profile.h"

namespace reference {

// Material inputs at a surface point (textures sampled bilinearly with wrap, as the GPU's
// linear_repeat sampler; albedo decoded from sRGB before filtering, as an _SRGB format is).
struct SurfaceMaterial {
    glm::vec3 shading_normal{0, 0, 1};  // normal map applied (common.glsl shading_normal)
    glm::vec3 pre_albedo{1};            // albedo^mix (pre_scatter_albedo)
    glm::vec3 post_albedo{1};           // albedo^(1 - mix) (post_scatter_albedo)
    float specular_scale = 1;           // specular_intensity x specular map (specular_scale)
};

class Shading {
public:
    explicit Shading(const SceneGeometry& geometry);

    SurfaceMaterial material_at(const SurfaceHit& hit) const;

    // common.glsl transmitted_irradiance: sum_l E_l V_l cos(theta_l) (1 - s F(eta, cos theta_l)) +
    // ambient (1 - s F_dr), with V_l from a shadow ray instead of a shadow map.
    glm::vec3 transmitted_irradiance(const SurfaceHit& hit, const SurfaceMaterial& m) const;
    // What the irradiance pass stores: transmitted irradiance x pre-scatter albedo (per unit area).
    glm::vec3 entering_irradiance(const SurfaceHit& hit) const;

    // common.glsl diffuse_radiance x post-scatter albedo: M mix(1/π, f_c(cos_o), s), f_c the
    // material's exit distribution (sss::exit_radiance_factor of sss::exit_source), evaluated
    // exactly (the GPU samples it at 16 bin centres).
    glm::vec3 diffuse_radiance(glm::vec3 exitance, const SurfaceHit& hit, const SurfaceMaterial& m,
                               glm::vec3 to_eye) const;
    // common.glsl specular_radiance (GGX, height-correlated Smith, exact Fresnel), exact visibility.
    glm::vec3 specular_radiance(const SurfaceHit& hit, const SurfaceMaterial& m, glm::vec3 to_eye) const;

    // Irradiance at normal incidence from light l at P and the unit direction towards it, with
    // exact visibility for lights that cast shadows (common.glsl light_irradiance; a light with
    // cast_shadows false is unshadowed in both renderers, as the scene defines it).
    glm::vec3 light_irradiance(int light, const SurfaceHit& hit, glm::vec3& to_light) const;

    float diffuse_fresnel(int object) const { return diffuse_fresnel_[object]; }
    const SceneGeometry& geometry() const { return geometry_; }

private:
    const SceneGeometry& geometry_;
    std::vector<float> diffuse_fresnel_;  // F_dr(eta) per object (sss::diffuse_fresnel_reflectance)
    std::vector<sss::DiffusionProfile> exit_source_;  // per object (sss::exit_source)
    std::vector<std::vector<uint8_t>> buried_;          // per object with a profile (scene::buried_vertex_counts)
};

// A spot light's cone falloff (common.glsl light_irradiance: smoothstep from the outer to the inner
// cone) along the unit direction from the light; 1 for other lights.
float spot_falloff(const scene::Light& light, glm::vec3 from_light);

// Pixel rays of the scene's camera through the same matrix the GPU draws with (pixel centres).
class CameraRays {
public:
    CameraRays(const scene::Scene& scene, uint32_t width, uint32_t height);
    void ray(uint32_t x, uint32_t y, glm::vec3& origin, glm::vec3& dir) const { ray_at(x + 0.5, y + 0.5, origin, dir); }
    // Through the image-plane point (px, py) in pixels from the top-left corner.
    void ray_at(double px, double py, glm::vec3& origin, glm::vec3& dir) const;
    // Unit vector from a surface point towards the eye: the camera's view direction reversed for an
    // orthographic camera, towards the camera position for a perspective one.
    glm::vec3 to_eye(glm::vec3 p) const;
    uint32_t width() const { return width_; }
    uint32_t height() const { return height_; }

private:
    glm::mat4 inverse_view_proj_{1.0f};
    const scene::Camera camera_;
    uint32_t width_, height_;
};

// shaders/tonemap.frag: exposure, ACES fit (Narkowicz 2015), sRGB encoding; 8-bit, rounded.
glm::u8vec3 tonemap_srgb8(glm::vec3 hdr, float exposure);

}  // namespace reference
