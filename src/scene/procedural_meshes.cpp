// Procedural meshes (slab, sphere, head-like bust). Closed surfaces are built from latitude-
// longitude parts whose seam and pole vertices repeat bit-identical positions, so they weld shut.
#include "scene/procedural_meshes.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>

#include "scene/scene_loader.h"

namespace scene {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

struct UvRect {
    glm::vec2 min, max;
    glm::vec2 at(float s, float t) const { return min + (max - min) * glm::vec2(s, t); }
};

// Gutter between UV charts and around the atlas: 8 texels at 1024^2, so dilation and blurs of one
// chart do not reach another.
constexpr float kGutter = 8.0f / 1024.0f;

using SurfaceFn = std::function<glm::vec3(float theta, float phi)>;

// Appends a closed surface parametrised by theta in [0, pi] (pole to pole) and phi in [0, 2 pi)
// as one UV chart in `rect` (u along phi, v along theta). Poles are fans, one pole vertex per
// segment, so no UV triangle collapses. `theta_of` / `phi_of` warp the uniform grid parameter
// t in [0, 1] (to spend vertices where detail is).
void add_closed_latlong(Mesh& mesh, int n_lon, int n_lat, const SurfaceFn& surface, UvRect rect,
                        const std::function<float(float)>& theta_of = nullptr,
                        const std::function<float(float)>& phi_of = nullptr) {
    const auto theta_at = [&](int j) { const float t = float(j) / float(n_lat); return theta_of ? theta_of(t) : kPi * t; };
    const auto phi_at = [&](int i) { const float t = float(i) / float(n_lon); return phi_of ? phi_of(t) : 2.0f * kPi * t; };
    const uint32_t first_vertex = uint32_t(mesh.vertices.size());
    const size_t first_index = mesh.indices.size();

    const auto push = [&](glm::vec3 p, glm::vec2 uv) {
        Vertex v;
        v.position = p;
        v.uv = uv;
        mesh.vertices.push_back(v);
        return uint32_t(mesh.vertices.size() - 1);
    };
    const glm::vec3 top = surface(0.0f, 0.0f), bottom = surface(kPi, 0.0f);
    std::vector<uint32_t> top_fan, bottom_fan;
    for (int i = 0; i < n_lon; ++i) top_fan.push_back(push(top, rect.at((i + 0.5f) / n_lon, 0.0f)));
    std::vector<std::vector<uint32_t>> rings;  // interior rings j = 1 .. n_lat - 1, n_lon + 1 vertices
    for (int j = 1; j < n_lat; ++j) {
        std::vector<glm::vec3> ring(n_lon);
        for (int i = 0; i < n_lon; ++i) ring[i] = surface(theta_at(j), phi_at(i));
        std::vector<uint32_t> ids;
        for (int i = 0; i <= n_lon; ++i)  // i = n_lon repeats i = 0: the seam
            ids.push_back(push(ring[i % n_lon], rect.at(float(i) / n_lon, float(j) / n_lat)));
        rings.push_back(std::move(ids));
    }
    for (int i = 0; i < n_lon; ++i) bottom_fan.push_back(push(bottom, rect.at((i + 0.5f) / n_lon, 1.0f)));

    auto& ix = mesh.indices;
    for (int i = 0; i < n_lon; ++i) ix.insert(ix.end(), {top_fan[i], rings.front()[i], rings.front()[i + 1]});
    for (size_t j = 0; j + 1 < rings.size(); ++j)
        for (int i = 0; i < n_lon; ++i) {
            const uint32_t a = rings[j][i], b = rings[j][i + 1], c = rings[j + 1][i + 1], d = rings[j + 1][i];
            ix.insert(ix.end(), {a, d, c, a, c, b});
        }
    for (int i = 0; i < n_lon; ++i) ix.insert(ix.end(), {rings.back()[i], bottom_fan[i], rings.back()[i + 1]});

    // Counter-clockwise seen from outside: positive enclosed volume.
    double volume6 = 0.0;
    for (size_t t = first_index; t < ix.size(); t += 3)
        volume6 += glm::dot(glm::dvec3(mesh.vertices[ix[t]].position),
                            glm::cross(glm::dvec3(mesh.vertices[ix[t + 1]].position),
                                       glm::dvec3(mesh.vertices[ix[t + 2]].position)));
    if (volume6 < 0.0)
        for (size_t t = first_index; t < ix.size(); t += 3) std::swap(ix[t + 1], ix[t + 2]);
    (void)first_vertex;
}

void finish(Mesh& mesh) {
    compute_smooth_normals(mesh);
    generate_tangents(mesh);
    compute_bounds(mesh);
}

// Unit direction for latitude theta (from +y) and longitude phi (phi = 0 at -z, the back;
// phi = pi at +z, the front), so a head's face lies in the middle of its chart.
glm::vec3 direction(float theta, float phi) {
    return {-std::sin(theta) * std::sin(phi), std::cos(theta), -std::sin(theta) * std::cos(phi)};
}

// ---- Signed distance pieces for the bust (mm) ----
float sd_ellipsoid(glm::vec3 p, glm::vec3 c, glm::vec3 r) {  // Quilez's bound, exact on the surface
    const glm::vec3 q = p - c;
    const float k0 = glm::length(q / r), k1 = glm::length(q / (r * r));
    return k1 > 0.0f ? k0 * (k0 - 1.0f) / k1 : -std::min(r.x, std::min(r.y, r.z));
}
float smin(float a, float b, float k) {
    const float h = std::max(k - std::abs(a - b), 0.0f) / k;
    return std::min(a, b) - h * h * k * 0.25f;
}
float smax(float a, float b, float k) { return -smin(-a, -b, k); }

// Head and neck (without ears): y up, face toward +z, crown at y ~ 123, neck cut at y = -115.
float sd_head(glm::vec3 p) {
    const glm::vec3 m(std::abs(p.x), p.y, p.z);  // left-right symmetric features
    float d = sd_ellipsoid(p, {0, 35, -10}, {72, 88, 95});              // cranium
    d = smin(d, sd_ellipsoid(p, {0, -20, 18}, {56, 62, 68}), 18.0f);    // face and jaw
    d = smin(d, sd_ellipsoid(p, {0, -64, 52}, {22, 17, 20}), 10.0f);    // chin
    d = smin(d, sd_ellipsoid(m, {42, 4, 52}, {22, 16, 22}), 10.0f);     // cheekbones
    d = smin(d, sd_ellipsoid(p, {0, 34, 70}, {48, 9, 14}), 10.0f);      // brow ridge
    d = smax(d, -sd_ellipsoid(m, {30, 20, 82}, {15, 8, 10}), 6.0f);     // eye sockets
    d = smin(d, sd_ellipsoid(m, {30, 20, 69}, {12, 10, 10}), 3.0f);     // eyeballs under the lids
    d = smin(d, sd_ellipsoid(p, {0, 16, 87}, {6, 20, 7}), 4.0f);        // nose bridge: ~12 mm wide
    d = smin(d, sd_ellipsoid(p, {0, -6, 96}, {8, 9, 9}), 4.0f);         // nose tip
    d = smin(d, sd_ellipsoid(m, {10, -11, 88}, {7, 5, 7}), 3.0f);       // nostril wings
    d = smin(d, sd_ellipsoid(p, {0, -33, 82}, {19, 5, 8}), 4.0f);       // upper lip
    d = smin(d, sd_ellipsoid(p, {0, -44, 80}, {17, 5, 8}), 4.0f);       // lower lip
    // Neck: vertical cylinder, radius 48, merged smoothly into the head.
    const float neck = glm::length(glm::vec2(p.x, p.z + 15.0f)) - 48.0f;
    d = smin(d, smax(neck, p.y + 10.0f, 4.0f), 22.0f);
    return smax(d, -(p.y + 115.0f), 4.0f);  // flat bottom cut, slightly rounded edge
}

// Outermost root of sd along the ray c + r dir, r in (0, r_max]: a star-shaped surface around c.
// Sphere tracing inward from r_max (steps of 0.6 sd: the smooth unions only roughly bound the
// distance), then bisection to float precision.
float radial_root(float (*sd)(glm::vec3), glm::vec3 c, glm::vec3 dir, float r_max) {
    float hi = r_max, r = r_max;
    for (int k = 0; k < 2000 && r > 0.0f; ++k) {
        const float d = sd(c + r * dir);
        if (d <= 0.0f) break;
        hi = r;
        r -= std::max(0.6f * d, 0.05f);
    }
    float lo = std::max(r, 0.0f);  // sd(lo) <= 0 < sd(hi)
    for (int k = 0; k < 24; ++k) {
        const float mid = 0.5f * (lo + hi);
        (sd(c + mid * dir) > 0.0f ? hi : lo) = mid;
    }
    return 0.5f * (lo + hi);
}

}  // namespace

Mesh make_slab(float size_x, float size_y, float thickness, glm::vec2 uv_scale, int subdivisions) {
    if (!(size_x > 0 && size_y > 0 && thickness >= 0 && uv_scale.x > 0 && uv_scale.y > 0 && subdivisions >= 1))
        throw std::invalid_argument("make_slab: sizes and uv_scale must be positive, thickness >= 0, subdivisions >= 1");
    Mesh mesh;
    mesh.name = "slab";
    const int n = subdivisions;
    // Same expressions everywhere so shared edges of the box weld exactly.
    const auto X = [&](int i) { return -0.5f * size_x + size_x * float(i) / float(n); };
    const auto Y = [&](int j) { return -0.5f * size_y + size_y * float(j) / float(n); };
    // A grid of (nu+1) x (nv+1) vertices from pos(i, j), uv(i, j); corners a b c d counter-clockwise
    // seen from `outward`.
    const auto grid = [&](int nu, int nv, auto pos, auto uv, glm::vec3 outward) {
        const uint32_t base = uint32_t(mesh.vertices.size());
        for (int j = 0; j <= nv; ++j)
            for (int i = 0; i <= nu; ++i) {
                Vertex v;
                v.position = pos(i, j);
                v.uv = uv(i, j);
                mesh.vertices.push_back(v);
            }
        for (int j = 0; j < nv; ++j)
            for (int i = 0; i < nu; ++i) {
                const uint32_t a = base + j * (nu + 1) + i, b = a + 1, c = a + nu + 2, d = a + nu + 1;
                const glm::vec3 pa = mesh.vertices[a].position, pb = mesh.vertices[b].position,
                                pc = mesh.vertices[c].position;
                if (glm::dot(glm::cross(pb - pa, pc - pa), outward) >= 0.0f)
                    mesh.indices.insert(mesh.indices.end(), {a, b, c, a, c, d});
                else
                    mesh.indices.insert(mesh.indices.end(), {a, c, b, a, d, c});
            }
    };
    // Top: u along +x, v along -y (an image lies upright seen from +z with +y up).
    grid(n, n, [&](int i, int j) { return glm::vec3(X(i), Y(j), 0.0f); },
         [&](int i, int j) { return glm::vec2(uv_scale.x * float(i) / n, uv_scale.y * (1.0f - float(j) / n)); },
         {0, 0, 1});
    if (thickness > 0.0f) {
        // The box below maps to u in [2, 3], outside the texture: it never takes texels of the top.
        const float zb = -thickness;
        const auto out_uv = [&](int nu, int nv) {
            return [=](int i, int j) { return glm::vec2(2.0f + float(i) / nu, float(j) / nv); };
        };
        grid(n, n, [&](int i, int j) { return glm::vec3(X(i), Y(j), zb); }, out_uv(n, n), {0, 0, -1});
        grid(n, 1, [&](int i, int j) { return glm::vec3(X(i), Y(0), j ? 0.0f : zb); }, out_uv(n, 1), {0, -1, 0});
        grid(n, 1, [&](int i, int j) { return glm::vec3(X(i), Y(n), j ? 0.0f : zb); }, out_uv(n, 1), {0, 1, 0});
        grid(n, 1, [&](int i, int j) { return glm::vec3(X(0), Y(i), j ? 0.0f : zb); }, out_uv(n, 1), {-1, 0, 0});
        grid(n, 1, [&](int i, int j) { return glm::vec3(X(n), Y(i), j ? 0.0f : zb); }, out_uv(n, 1), {1, 0, 0});
    }
    // Flat faces: face normals, not smoothed over the box edges.
    for (size_t t = 0; t < mesh.indices.size(); t += 3) {
        Vertex* v[3] = {&mesh.vertices[mesh.indices[t]], &mesh.vertices[mesh.indices[t + 1]],
                        &mesh.vertices[mesh.indices[t + 2]]};
        const glm::vec3 nrm = glm::normalize(glm::cross(v[1]->position - v[0]->position, v[2]->position - v[0]->position));
        for (Vertex* p : v) p->normal = nrm;
    }
    generate_tangents(mesh);
    compute_bounds(mesh);
    return mesh;
}

Mesh make_sphere(float radius, int segments) {
    if (!(radius > 0.0f) || segments < 4) throw std::invalid_argument("make_sphere: radius > 0 and segments >= 4");
    Mesh mesh;
    mesh.name = "sphere";
    const float g = 4.0f / 1024.0f;
    add_closed_latlong(mesh, segments, std::max(2, segments / 2),
                       [&](float th, float ph) { return radius * direction(th, ph); }, {{g, g}, {1 - g, 1 - g}});
    finish(mesh);
    return mesh;
}

Mesh make_bust(int resolution) {
    if (resolution < 16) throw std::invalid_argument("make_bust: resolution >= 16");
    Mesh mesh;
    mesh.name = "bust";
    const float g = kGutter;
    const float split = 0.74f;  // head chart left, ears right

    // Head and neck: star-shaped around c, one chart, seam down the back of the head.
    const glm::vec3 c(0.0f, -5.0f, 10.0f);
    const auto head_surface = [&](float th, float ph) { return c + radial_root(sd_head, c, direction(th, ph), 200.0f) * direction(th, ph); };
    // More rings and columns on the face (theta ~ pi/2, phi ~ pi) than on the crown and the back:
    // detail where it is seen, and a non-uniform UV stretch.
    const auto theta_of = [](float t) { return kPi * t + 0.175f * std::sin(2.0f * kPi * t); };
    const auto phi_of = [](float t) { return 2.0f * kPi * t + 0.45f * std::sin(2.0f * kPi * t); };
    add_closed_latlong(mesh, 2 * resolution, resolution, head_surface, {{g, g}, {split - g / 2, 1 - g}}, theta_of, phi_of);

    // Ears: thin curved plates (about 5 mm thick, 60 mm tall), front edge buried in the head,
    // back edge standing 10 mm off it. Each ear is its own closed part and UV chart.
    const float xs = radial_root(sd_head, {0, 8, -12}, {1, 0, 0}, 200.0f);  // head side at the ear
    const float a = 25.0f * kPi / 180.0f;
    for (int side = 0; side < 2; ++side) {
        const float sx = side == 0 ? 1.0f : -1.0f;  // mirror in x for the left ear
        const glm::vec3 centre(xs + 3.0f, 8.0f, -12.0f);
        const glm::vec3 D(std::sin(a), 0, -std::cos(a)), N(std::cos(a), 0, std::sin(a)), Y(0, 1, 0);
        const auto ear = [=](float th, float ph) {
            const float y = 30.0f * std::cos(th), dd = 17.0f * std::sin(th) * std::cos(ph),
                        nn = 2.5f * std::sin(th) * std::sin(ph);
            const float cup = 0.012f * dd * dd;  // bends the plate so its back edge turns outward
            glm::vec3 p = centre + y * Y + dd * D + (nn + cup) * N;
            p.x *= sx;
            return p;
        };
        const UvRect rect = side == 0 ? UvRect{{split + g / 2, g}, {1 - g, 0.5f - g / 2}}
                                      : UvRect{{split + g / 2, 0.5f + g / 2}, {1 - g, 1 - g}};
        add_closed_latlong(mesh, std::max(16, resolution / 2), std::max(12, resolution / 3), ear, rect);
    }
    finish(mesh);
    return mesh;
}

}  // namespace scene
