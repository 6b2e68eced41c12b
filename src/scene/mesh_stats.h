// Per-object facts measured once from the mesh on the CPU: what the frame plan sizes textures
// from, and what the CPU reference and benchmarks report. No Vulkan.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "scene/mesh_thickness.h"
#include "scene/scene.h"
#include "scene/uv_seams.h"

namespace scene {

struct ObjectStats {
    double mm_per_uv_u = 0, mm_per_uv_v = 0;  // area-weighted median of |dP/du|, |dP/dv| in mm
    // Area-weighted standard deviation of ln |dP/du| and ln |dP/dv| over the surface: how much
    // each axis' stretch varies across the atlas (0 for a uniform chart; |dP/dv| of a
    // latitude-longitude sphere is constant while |dP/du| goes as sin(theta)). The plan runs the
    // blur along the steadier axis first (make_frame_plan).
    double ln_stretch_spread_u = 0, ln_stretch_spread_v = 0;
    double uv_coverage = 0;                   // fraction of [0,1]^2 covered by the atlas
    double surface_area_mm2 = 0;
    glm::vec3 center{0.0f};                   // world bounding sphere
    float radius = 0.0f;
    glm::vec3 object_lo{0.0f}, object_hi{0.0f};  // the mesh's bounding box in object space (screen rectangles)
    MeshThickness thickness;                  // along inward normals, and a ray caster (transmission)
    std::vector<SeamSide> uv_seams;           // both sides of each UV seam edge (uv_seams.h), objects with a profile
    // Per triangle, how many of its vertices lie inside another closed part of the mesh
    // (buried_vertex_counts in mesh_thickness.h; 3: buried, no light enters there). Objects with
    // a profile; empty when no vertex is inside another part.
    std::vector<uint8_t> buried_vertices;
    size_t buried_triangle_count() const;
    int uv_seam_edges() const { return int(uv_seams.size() / 2); }
};
std::vector<ObjectStats> compute_scene_stats(const Scene& scene);

// Bounding sphere of all objects (world units): what the camera's automatic near/far planes and
// the shadow maps are fitted to.
struct SceneBounds {
    glm::vec3 center{0};
    float radius = 1;
};
SceneBounds scene_bounds(const std::vector<ObjectStats>& stats);

// World -> Vulkan clip space of the scene's camera for a width x height frame (depth in [0, 1],
// y down). The GPU renderer draws with it and the CPU reference casts its pixel rays through its
// inverse, so both see the same pixel centres.
glm::mat4 camera_view_proj(const Camera& cam, const SceneBounds& bounds, uint32_t width, uint32_t height);

}  // namespace scene
