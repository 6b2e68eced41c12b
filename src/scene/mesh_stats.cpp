#include "scene/mesh_stats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <glm/gtc/matrix_transform.hpp>

namespace scene {

namespace {

double weighted_median(std::vector<std::pair<double, double>> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    double total = 0;
    for (auto& p : v) total += p.second;
    double acc = 0;
    for (auto& p : v) {
        acc += p.second;
        if (acc >= 0.5 * total) return p.first;
    }
    return v.back().first;
}

// Area-weighted standard deviation of ln(x) over (x, weight) pairs with x > 0.
double weighted_log_spread(const std::vector<std::pair<double, double>>& v) {
    double w = 0, m = 0, m2 = 0;
    for (const auto& [x, a] : v) {
        if (!(x > 0)) continue;
        const double l = std::log(x);
        w += a, m += a * l, m2 += a * l * l;
    }
    if (!(w > 0)) return 0;
    m /= w;
    return std::sqrt(std::max(0.0, m2 / w - m * m));
}

}  // namespace

std::vector<ObjectStats> compute_scene_stats(const Scene& scene) {
    std::vector<ObjectStats> out;
    for (const auto& obj : scene.objects) {
        ObjectStats s;
        std::vector<std::pair<double, double>> su, sv;
        glm::vec3 lo(1e30f), hi(-1e30f);
        std::vector<glm::dvec3> world(obj.mesh.vertices.size());
        s.object_lo = glm::vec3(std::numeric_limits<float>::max());
        s.object_hi = glm::vec3(-std::numeric_limits<float>::max());
        for (size_t i = 0; i < world.size(); ++i) {
            const glm::vec3 p = obj.mesh.vertices[i].position;
            s.object_lo = glm::min(s.object_lo, p), s.object_hi = glm::max(s.object_hi, p);
            world[i] = glm::dvec3(obj.model * glm::vec4(p, 1.0f));
            lo = glm::min(lo, glm::vec3(world[i]));
            hi = glm::max(hi, glm::vec3(world[i]));
        }
        const double mm_per_unit = 1.0 / obj.world_units_per_mm;
        for (size_t t = 0; t + 2 < obj.mesh.indices.size(); t += 3) {
            const auto& i = obj.mesh.indices;
            const glm::dvec3 e1 = (world[i[t + 1]] - world[i[t]]) * mm_per_unit;
            const glm::dvec3 e2 = (world[i[t + 2]] - world[i[t]]) * mm_per_unit;
            const glm::dvec2 d1 = glm::dvec2(obj.mesh.vertices[i[t + 1]].uv - obj.mesh.vertices[i[t]].uv);
            const glm::dvec2 d2 = glm::dvec2(obj.mesh.vertices[i[t + 2]].uv - obj.mesh.vertices[i[t]].uv);
            const double area = 0.5 * glm::length(glm::cross(e1, e2));
            const double det = d1.x * d2.y - d1.y * d2.x;  // twice the signed UV area
            s.surface_area_mm2 += area;
            s.uv_coverage += 0.5 * std::abs(det);
            if (std::abs(det) < 1e-14) continue;
            // [dP/du dP/dv] = [e1 e2] * inverse([d1 d2]): the UV Jacobian of the triangle.
            const glm::dvec3 dpdu = (e1 * d2.y - e2 * d1.y) / det;
            const glm::dvec3 dpdv = (e2 * d1.x - e1 * d2.x) / det;
            su.emplace_back(glm::length(dpdu), area);
            sv.emplace_back(glm::length(dpdv), area);
        }
        s.mm_per_uv_u = weighted_median(su);
        s.mm_per_uv_v = weighted_median(sv);
        s.ln_stretch_spread_u = weighted_log_spread(su);
        s.ln_stretch_spread_v = weighted_log_spread(sv);
        // Thickness (ray casts from every vertex) serves only transmission, which needs the
        // profile's transmittance table: objects without one do not pay for it at start-up.
        if (obj.material.profile && obj.material.profile->transmittance) s.thickness = measure_thickness(obj);
        if (obj.material.profile) s.uv_seams = find_uv_seams(obj.mesh), s.buried_vertices = buried_vertex_counts(obj);
        s.center = 0.5f * (lo + hi);
        s.radius = 0.5f * glm::length(hi - lo);
        out.push_back(s);
    }
    return out;
}

size_t ObjectStats::buried_triangle_count() const {
    return size_t(std::count(buried_vertices.begin(), buried_vertices.end(), uint8_t(3)));
}

SceneBounds scene_bounds(const std::vector<ObjectStats>& stats) {
    if (stats.empty()) return {};
    // Centre: the middle of the box around the objects' spheres. Radius: the farthest point of any
    // object's sphere from it, max_i (|c_i - C| + r_i), so every sphere lies inside (the smallest
    // enclosing sphere only for one object, where it is that object's own). Half the box's
    // diagonal over sqrt(3), used before, is r for one object but undersizes a row of objects:
    // 16 busts along 20 m got a sphere of 6 m, and the shadow map left out the nearest and
    // farthest busts (lit where the reference shows them shadowed).
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const auto& s : stats) {
        lo = glm::min(lo, s.center - glm::vec3(s.radius));
        hi = glm::max(hi, s.center + glm::vec3(s.radius));
    }
    const glm::vec3 center = 0.5f * (lo + hi);
    float radius = 1e-6f;
    for (const auto& s : stats) radius = std::max(radius, glm::length(s.center - center) + s.radius);
    return {center, radius};
}

glm::mat4 camera_view_proj(const Camera& cam, const SceneBounds& b, uint32_t width, uint32_t height) {
    // The clip planes are perpendicular to the view axis: the scene's sphere spans view depths
    // dist +- R with dist its centre's depth along the axis (not its distance from the camera,
    // which is larger off the axis: a bust 20 m away and 15 deg aside has its near side 0.7 m in
    // front of a plane at distance - 2R, and was clipped away whole when alone in the scene).
    const float dist = glm::dot(b.center - cam.position, glm::normalize(cam.target - cam.position));
    const float far = cam.far_plane > 0 ? cam.far_plane : std::max(dist + 2.0f * b.radius, 1e-6f);
    const float near = cam.near_plane > 0 ? cam.near_plane : std::max(far * 1e-4f, dist - 2.0f * b.radius);
    const float aspect = float(width) / float(height);
    glm::mat4 proj = cam.orthographic ? glm::ortho(-0.5f * cam.ortho_height * aspect, 0.5f * cam.ortho_height * aspect,
                                                   -0.5f * cam.ortho_height, 0.5f * cam.ortho_height, near, far)
                                      : glm::perspective(glm::radians(cam.fov_y_deg), aspect, near, far);
    proj[1][1] *= -1.0f;  // Vulkan's framebuffer y points down
    return proj * glm::lookAt(cam.position, cam.target, cam.up);
}

}  // namespace scene
