// The scene's triangles in world space for exact ray casting (Embree 3), shared by every CPU
// reference method. One Embree geometry per object (geomID = object index), so a hit names the
// object; attributes are interpolated with the hit's barycentrics exactly as the rasteriser
// interpolates them at a pixel centre (perspective-correct = barycentric of the 3-D hit).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace reference {

// What a ray hit: the object, the point and the interpolated vertex attributes (world space).
struct SurfaceHit {
    int object = -1;
    uint32_t triangle = 0;
    float t = 0;                    // ray parameter (world units)
    glm::vec3 position{0};          // world
    glm::vec3 geometric_normal{0};  // unit, world, outward (the mesh's winding/normals agree)
    glm::vec3 normal{0};            // interpolated vertex normal, unit, world
    glm::vec4 tangent{1, 0, 0, 1};  // world xyz (not normalised), w = bitangent sign
    glm::vec2 uv{0};
    // Where shadow rays start: the point moved onto the smooth surface that the vertex normals
    // describe (Hanika 2021, "Hacking the shadow terminator", Ray Tracing Gems II ch. 4): each
    // vertex's tangent plane lifts the point when it lies below it, p' = p - sum_i b_i min(0,
    // (p - p_i).n_i) n_i. A faceted mesh's flat triangle otherwise shadows itself near the
    // terminator where its interpolated normal still faces the light (a jagged, facet-shaped
    // terminator); the shading, the GPU's shadow map (normal offset) and the diffusion all treat the
    // surface as smooth. 0 lift on flat or concave parts.
    glm::vec3 shadow_origin{0};
};

// A point on an object's surface drawn uniformly by area.
struct SurfacePoint {
    SurfaceHit hit;
    double area_mm2 = 0;  // the share of the surface this point stands for
};

class SceneGeometry {
public:
    explicit SceneGeometry(const scene::Scene& scene);
    ~SceneGeometry();
    SceneGeometry(const SceneGeometry&) = delete;
    SceneGeometry& operator=(const SceneGeometry&) = delete;

    const scene::Scene& scene() const { return scene_; }

    // Nearest hit along origin + t dir, t in (t_min, t_max). Thread-safe.
    std::optional<SurfaceHit> intersect(glm::vec3 origin, glm::vec3 dir, float t_min = 0.0f,
                                        float t_max = 1e30f) const;
    // Nearest hit on one object only (other objects are transparent to this ray).
    std::optional<SurfaceHit> intersect_object(int object, glm::vec3 origin, glm::vec3 dir, float t_min = 0.0f,
                                               float t_max = 1e30f) const;
    // True when anything blocks the open segment origin + t dir, t in (t_min, t_max).
    bool occluded(glm::vec3 origin, glm::vec3 dir, float t_min, float t_max) const;

    // Attributes of a point given by triangle and barycentrics (b1, b2) of vertices 1 and 2.
    SurfaceHit surface_at(int object, uint32_t triangle, float b1, float b2) const;

    // Exactly n area-uniform points: point i lands in the triangle whose cumulative-area interval
    // holds (i + xi_i) / n, then uniformly inside it. Random numbers come from a hash of seed and
    // index, so the set is the same for any thread count.
    std::vector<SurfacePoint> sample_surface(int object, size_t n, uint64_t seed) const;
    // About n points, better stratified: each triangle gets its share (rounded at random), placed
    // by a low-discrepancy sequence; the points' areas add up to the surface area exactly.
    std::vector<SurfacePoint> stratified_surface_points(int object, size_t n, uint64_t seed) const;

    double surface_area_mm2(int object) const { return objects_[object].area_mm2; }
    double mm_per_world_unit(int object) const { return objects_[object].mm_per_unit; }
    size_t triangle_count(int object) const { return objects_[object].indices.size() / 3; }
    // Scale of the floating-point error of positions (world units): offsets for secondary rays.
    float ray_epsilon() const { return ray_epsilon_; }

    // For a point of a closed mesh: whether it lies inside the mesh's volume, that is inside
    // another of its closed parts (an odd number of crossings along the outward normal).
    bool inside_closed_mesh(const SurfaceHit& hit) const;

    // Edges of the object's mesh used by exactly one triangle (by position, so UV seams with split
    // vertices do not count): empty for a closed mesh. At most `limit` are listed.
    std::vector<std::pair<glm::vec3, glm::vec3>> open_edges(int object, size_t limit = 8) const;

private:
    struct ObjectData {
        std::vector<glm::vec3> positions, normals;  // world
        std::vector<glm::vec4> tangents;            // world xyz, w sign
        std::vector<glm::vec2> uvs;
        std::vector<uint32_t> indices;
        std::vector<double> area_cdf;  // cumulative triangle area, mm^2
        double area_mm2 = 0;
        double mm_per_unit = 1;
    };
    struct Embree;

    const scene::Scene& scene_;
    std::vector<ObjectData> objects_;
    std::unique_ptr<Embree> embree_;
    float ray_epsilon_ = 1e-4f;
};

// Deterministic hash-based random numbers in [0, 1): the reference never depends on thread order.
double hash_uniform(uint64_t seed, uint64_t index, uint64_t dimension);

}  // namespace reference
