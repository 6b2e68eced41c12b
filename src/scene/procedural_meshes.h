// The project's own meshes: made by code, so the default scene needs no external asset.
#pragma once

#include <filesystem>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace scene {

// Flat slab in the z = 0 plane, centred at the origin, normal +z, size_x by size_y world units,
// with a closed box of `thickness` below it (thickness 0: a single quad grid). The top face maps
// to UV [0, uv_scale.x] x [0, uv_scale.y] (uv_scale 1:3 gives non-uniform stretch).
Mesh make_slab(float size_x, float size_y, float thickness, glm::vec2 uv_scale, int subdivisions);
// UV sphere (latitude-longitude atlas with one seam and strong stretch near the poles).
Mesh make_sphere(float radius, int segments);
// Head-like closed bust: a deformed sphere with a nose, ears and a neck, a UV atlas with several
// charts (so at least one seam) and non-uniform stretch. Roughly 230 world units tall if
// world units are mm.
Mesh make_bust(int resolution);

// Writes a mesh as glTF 2.0 binary (.glb) with POSITION, NORMAL, TANGENT, TEXCOORD_0.
void write_glb(const Mesh& mesh, const std::filesystem::path& path);
// The same as a text .gltf with the buffer embedded as a base64 data: URI.
void write_gltf_text(const Mesh& mesh, const std::filesystem::path& path);

}  // namespace scene
