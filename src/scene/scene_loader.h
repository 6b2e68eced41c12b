// Loading scenes (JSON), meshes (glTF via tinygltf) and textures (OpenImageIO). Every failure is a
// scene::SceneError with one line naming the file, the field and the problem.
#pragma once

#include <filesystem>
#include <string_view>

#include "scene/scene.h"

namespace scene {

Scene load_scene_file(const std::filesystem::path& path);
// Relative paths in the JSON resolve against base_dir; "embedded:" paths against the embedded assets.
Scene parse_scene_json(std::string_view text, const std::filesystem::path& base_dir, std::string_view origin);
// The embedded default scene (assets/scenes/default.json compiled into the binary, procedural meshes).
Scene default_scene();

// All triangle primitives of the glTF's default scene merged into one mesh (node transforms applied);
// tangents generated when the file has none. flip_v: v' = 1 - v (textures with v = 0 at the bottom).
Mesh load_gltf_mesh(const std::filesystem::path& path, bool flip_v);
// The same from the file's bytes (`path` names it in messages; external buffers resolve against
// base_dir). What the glTF fuzz target drives.
Mesh parse_gltf_mesh(std::string_view bytes, const std::filesystem::path& path, const std::filesystem::path& base_dir,
                     bool flip_v);
Image8 load_image8(const std::filesystem::path& path, bool srgb);
// Per-vertex tangents from positions and UVs (Lengyel's method, Gram-Schmidt against the normal).
void generate_tangents(Mesh& mesh);
void compute_bounds(Mesh& mesh);
// Area-weighted vertex normals, averaged over vertices that share a position (smooth across UV seams).
void compute_smooth_normals(Mesh& mesh);
// v' = 1 - v for every vertex; tangents must be regenerated afterwards.
void flip_uv_v(Mesh& mesh);
// Texture-space diffusion needs a UV atlas: throws SceneError naming the first zero-area UV triangle
// when such triangles cover more than 0.1 % of the surface (scans collapse a few tiny patches).
void validate_uv_atlas(const Mesh& mesh, std::string_view origin);

}  // namespace scene
