// Mesh utilities shared by the glTF loader and the procedural meshes.
#include <cmath>
#include <cstdio>
#include <map>
#include <string>


#include "scene/scene_loader.h"

namespace scene {

namespace {

// Twice the signed area of a UV triangle (uv^2 units).
double uv_area2(const glm::vec2& a, const glm::vec2& b, const glm::vec2& c) {
    const glm::dvec2 e1 = glm::dvec2(b) - glm::dvec2(a), e2 = glm::dvec2(c) - glm::dvec2(a);
    return e1.x * e2.y - e1.y * e2.x;
}

struct PosLess {
    bool operator()(const glm::vec3& a, const glm::vec3& b) const {
        if (a.x != b.x) return a.x < b.x;
        if (a.y != b.y) return a.y < b.y;
        return a.z < b.z;
    }
};

}  // namespace

void compute_bounds(Mesh& mesh) {
    if (mesh.vertices.empty()) {
        mesh.bounds_min = mesh.bounds_max = glm::vec3(0.0f);
        return;
    }
    mesh.bounds_min = mesh.bounds_max = mesh.vertices[0].position;
    for (const Vertex& v : mesh.vertices) {
        mesh.bounds_min = glm::min(mesh.bounds_min, v.position);
        mesh.bounds_max = glm::max(mesh.bounds_max, v.position);
    }
}

void compute_smooth_normals(Mesh& mesh) {
    std::map<glm::vec3, glm::dvec3, PosLess> sum;
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const glm::dvec3 p0 = mesh.vertices[mesh.indices[t]].position;
        const glm::dvec3 p1 = mesh.vertices[mesh.indices[t + 1]].position;
        const glm::dvec3 p2 = mesh.vertices[mesh.indices[t + 2]].position;
        const glm::dvec3 n = glm::cross(p1 - p0, p2 - p0);  // length = 2 * area: area weighting
        for (int k = 0; k < 3; ++k) sum[mesh.vertices[mesh.indices[t + k]].position] += n;
    }
    for (Vertex& v : mesh.vertices) {
        const auto it = sum.find(v.position);
        const double len = it == sum.end() ? 0.0 : glm::length(it->second);
        v.normal = len > 0.0 ? glm::vec3(it->second / len) : glm::vec3(0.0f, 0.0f, 1.0f);
    }
}

void flip_uv_v(Mesh& mesh) {
    for (Vertex& v : mesh.vertices) v.uv.y = 1.0f - v.uv.y;
}

void generate_tangents(Mesh& mesh) {
    std::vector<glm::dvec3> tan(mesh.vertices.size(), glm::dvec3(0.0)), bit(mesh.vertices.size(), glm::dvec3(0.0));
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const uint32_t i0 = mesh.indices[t], i1 = mesh.indices[t + 1], i2 = mesh.indices[t + 2];
        const Vertex &a = mesh.vertices[i0], &b = mesh.vertices[i1], &c = mesh.vertices[i2];
        const glm::dvec3 e1 = glm::dvec3(b.position) - glm::dvec3(a.position);
        const glm::dvec3 e2 = glm::dvec3(c.position) - glm::dvec3(a.position);
        const glm::dvec2 d1 = glm::dvec2(b.uv) - glm::dvec2(a.uv), d2 = glm::dvec2(c.uv) - glm::dvec2(a.uv);
        const double det = d1.x * d2.y - d2.x * d1.y;
        if (det == 0.0) continue;  // degenerate in UV: contributes no direction
        // Unnormalised by |det| on purpose: larger UV triangles weigh more, sign kept via 1/det.
        const glm::dvec3 sdir = (e1 * d2.y - e2 * d1.y) / det;
        const glm::dvec3 tdir = (e2 * d1.x - e1 * d2.x) / det;
        for (uint32_t i : {i0, i1, i2}) {
            tan[i] += sdir;
            bit[i] += tdir;
        }
    }
    for (size_t i = 0; i < mesh.vertices.size(); ++i) {
        Vertex& v = mesh.vertices[i];
        const glm::dvec3 n = glm::dvec3(v.normal);
        glm::dvec3 t = tan[i] - n * glm::dot(n, tan[i]);  // Gram-Schmidt
        if (glm::length(t) < 1e-20) {
            // No UV gradient: any direction perpendicular to n keeps the frame orthonormal.
            t = std::abs(n.x) < 0.9 ? glm::cross(n, glm::dvec3(1, 0, 0)) : glm::cross(n, glm::dvec3(0, 1, 0));
        }
        t = glm::normalize(t);
        const double w = glm::dot(glm::cross(n, t), bit[i]) < 0.0 ? -1.0 : 1.0;
        v.tangent = glm::vec4(glm::vec3(t), float(w));
    }
}

void validate_uv_atlas(const Mesh& mesh, std::string_view origin) {
    // 1e-10 uv^2 is about 1e-4 of a texel at 1024^2: only truly collapsed triangles count.
    constexpr double kMinArea2 = 1e-10;
    // Scans collapse small patches in UV (the Lee Perry-Smith eyes: 19 triangles, 0.004 % of the
    // surface); such a patch just takes the irradiance of the texel it maps to. Beyond 0.1 % of
    // the surface the atlas is broken.
    constexpr double kMaxCollapsedFraction = 1e-3;
    if (mesh.indices.size() % 3 != 0)
        throw SceneError(std::string(origin) + ": index count " + std::to_string(mesh.indices.size()) +
                         " is not a multiple of 3");
    double total_area = 0.0, collapsed_area = 0.0;
    size_t collapsed = 0, first = 0;
    for (size_t t = 0; t < mesh.indices.size() / 3; ++t) {
        const Vertex &a = mesh.vertices[mesh.indices[3 * t]], &b = mesh.vertices[mesh.indices[3 * t + 1]],
                     &c = mesh.vertices[mesh.indices[3 * t + 2]];
        for (const Vertex* v : {&a, &b, &c})
            if (!std::isfinite(v->uv.x) || !std::isfinite(v->uv.y))
                throw SceneError(std::string(origin) + ": triangle " + std::to_string(t) + " has a non-finite UV coordinate");
        const double area = 0.5 * glm::length(glm::cross(glm::dvec3(b.position) - glm::dvec3(a.position),
                                                          glm::dvec3(c.position) - glm::dvec3(a.position)));
        total_area += area;
        if (std::abs(uv_area2(a.uv, b.uv, c.uv)) < kMinArea2) {
            if (collapsed++ == 0) first = t;
            collapsed_area += area;
        }
    }
    if (collapsed > 0 && collapsed_area > kMaxCollapsedFraction * total_area) {
        char share[32];
        std::snprintf(share, sizeof share, "%.3g", 100.0 * collapsed_area / total_area);
        throw SceneError(std::string(origin) + ": triangle " + std::to_string(first) + " has zero UV area (" +
                         std::to_string(collapsed) + " such triangles, " + share +
                         " % of the surface; texture-space diffusion needs a UV atlas)");
    }
}

}  // namespace scene
