// Scene description: what the renderer draws. Pure CPU data (no Vulkan); loaded from JSON
// (scene_loader.h) or built in code by tests. Units: world units for geometry, with each object's
// `world_units_per_mm` converting to the mm of its diffusion profile.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "sss/profile.h"

namespace scene {

// One-line, user-facing error about the scene or its inputs ("file: field: problem").
// The text is folded onto one line (sss::one_line): file contents may hold newlines.
struct SceneError : std::runtime_error {
    explicit SceneError(const std::string& what) : std::runtime_error(sss::one_line(what)) {}
};

struct Vertex {
    glm::vec3 position{0.0f};
    glm::vec3 normal{0.0f, 0.0f, 1.0f};
    glm::vec4 tangent{1.0f, 0.0f, 0.0f, 1.0f};  // xyz tangent along +u, w = bitangent sign
    glm::vec2 uv{0.0f};
};

struct Mesh {
    std::string name;
    std::vector<Vertex> vertices;
    std::vector<uint32_t> indices;  // triangle list
    glm::vec3 bounds_min{0.0f}, bounds_max{0.0f};
};

// 8-bit RGBA image as decoded from a file (OpenImageIO). `srgb` says how to interpret it.
struct Image8 {
    int width = 0, height = 0;
    std::vector<uint8_t> rgba;  // width * height * 4
    bool srgb = true;
    std::string origin;         // file it came from, for messages
};

struct Material {
    glm::vec3 albedo{0.8f};                 // linear, used when no albedo texture
    std::optional<Image8> albedo_texture;   // sRGB
    std::optional<Image8> normal_texture;   // tangent space, linear, +Y = +v (OpenGL convention)
    std::optional<Image8> specular_texture; // scales specular intensity (grey, linear)
    float roughness = 0.35f;                // GGX alpha = roughness^2
    float specular_intensity = 1.0f;        // 0 disables the specular layer
    float eta = 1.4f;                       // index of refraction for the Fresnel terms
    float pre_scatter_mix = 0.5f;           // albedo^mix before the blur, albedo^(1-mix) after
    std::optional<sss::DiffusionProfile> profile;  // absent: no subsurface diffusion (local diffuse)
    std::string profile_origin;             // path or "embedded:..." the profile came from
};

struct Object {
    std::string name;
    Mesh mesh;
    glm::mat4 model{1.0f};          // object -> world
    float world_units_per_mm = 1.0f;
    bool is_static = true;          // static meshes get their stretch map made once
    Material material;
};

enum class LightType { Directional, Point, Spot };

struct Light {
    LightType type = LightType::Directional;
    glm::vec3 direction{0.0f, -1.0f, 0.0f};  // direction light travels (directional, spot)
    glm::vec3 position{0.0f};               // point, spot (world units)
    glm::vec3 color{1.0f};                  // linear RGB
    float intensity = 1.0f;                 // directional: irradiance at normal incidence;
                                            // point/spot: radiant intensity (per world unit^2)
    float inner_cone_deg = 20.0f, outer_cone_deg = 30.0f;  // spot only
    bool cast_shadows = false;
    int shadow_map_size = 1024;
};

struct Camera {
    glm::vec3 position{0.0f, 0.0f, 5.0f};
    glm::vec3 target{0.0f};
    glm::vec3 up{0.0f, 1.0f, 0.0f};
    bool orthographic = false;
    float fov_y_deg = 30.0f;        // perspective
    float ortho_height = 2.0f;      // orthographic: world units across the image height
    float near_plane = 0.0f, far_plane = 0.0f;  // 0 = fit to the scene bounds
};

struct Scene {
    std::string origin;             // file or "embedded:default"
    Camera camera;
    std::vector<Light> lights;
    std::vector<Object> objects;
    glm::vec3 ambient{0.0f};        // uniform irradiance from all directions, unshadowed
    glm::vec3 background{0.0f};     // linear radiance behind the objects
};

}  // namespace scene
