// Per-object facts measured once from the mesh on the CPU: what the frame plan sizes textures
// from, and what the CPU reference and benchmarks report. No Vulkan.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace scene {

struct ObjectStats {
    double mm_per_uv_u = 0, mm_per_uv_v = 0;  // area-weighted median of |dP/du|, |dP/dv| in mm
    double uv_coverage = 0;                   // fraction of [0,1]^2 covered by the atlas
    double surface_area_mm2 = 0;
    glm::vec3 center{0.0f};                   // world bounding sphere
    float radius = 0.0f;
};
std::vector<ObjectStats> compute_scene_stats(const Scene& scene);

}  // namespace scene
