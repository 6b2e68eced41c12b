// How thick an object is, measured once from its mesh on the CPU (like the stretch map): the
// distance from each vertex along its inward normal to the opposite surface, and a ray caster the
// frame plan asks whether light reaches a thin part's far face and whether the camera sees it
// (issue 10: the transmission pass runs only where both hold). No Vulkan.
#pragma once

#include <cstdint>
#include <limits>
#include <utility>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace scene {

// Nearest-hit ray casts against one object's triangles in world space, through a uniform grid
// (about one cell per triangle, Amanatides & Woo 1987 traversal, Moller & Trumbore 1997 tests).
class MeshRayCaster {
public:
    explicit MeshRayCaster(const Object& object);
    // Distance (world units) to the nearest triangle hit along the unit direction `dir` from
    // `origin` within (t_min, t_max); +infinity when none.
    double hit(const glm::dvec3& origin, const glm::dvec3& dir, double t_min, double t_max) const;

private:
    std::vector<glm::dvec3> v0_, e1_, e2_;
    glm::dvec3 lo_{0}, cell_{1};
    glm::ivec3 dims_{1};
    std::vector<uint32_t> cell_start_, cell_items_;  // CSR: triangles of cell i at [start_i, start_{i+1})
};

// One vertex of the mesh: world position and unit normal, the distance in mm along -normal to the
// next surface (+infinity when the ray leaves the mesh: open sheets, or beyond its bounding
// diameter), and the vertex's share of the surface (a third of each adjacent triangle), mm^2.
struct ThicknessSample {
    glm::vec3 position{0}, normal{0, 0, 1};
    float thickness_mm = std::numeric_limits<float>::infinity();
    float area_mm2 = 0;
};

struct MeshThickness {
    std::vector<ThicknessSample> samples;
    double min_thickness_mm = std::numeric_limits<double>::infinity();
    std::shared_ptr<const MeshRayCaster> caster;  // for the plan's visibility tests
};
MeshThickness measure_thickness(const Object& object);

// Edges used by exactly one triangle, vertices welded by position (UV seams split vertices without
// opening the surface): empty for a closed mesh. At most `limit` are listed (object space).
std::vector<std::pair<glm::vec3, glm::vec3>> open_edges(const Mesh& mesh, size_t limit = 8);

// Where a mesh made of closed parts pushed into each other (the bust's ear plates enter its head)
// has surface inside another part: that surface is not on the boundary of the object's volume (the
// union of its parts), so no light enters there, whatever the ambient term says. A vertex is
// inside when the ray from it along its outward normal crosses the mesh an odd number of times.
// Per triangle, how many of its three vertices are inside (0 .. 3): a triangle with 3 is buried
// (the renderer leaves it out of the irradiance atlas); one with 1 or 2 straddles the parts'
// intersection (the CPU reference tests each of its points). Empty for a mesh that is not closed
// (parity means nothing there) or with no vertex inside another part.
std::vector<uint8_t> buried_vertex_counts(const Object& object);

}  // namespace scene
