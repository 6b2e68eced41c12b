#include "scene/mesh_thickness.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

namespace scene {

MeshRayCaster::MeshRayCaster(const Object& obj) {
    const auto& m = obj.mesh;
    std::vector<glm::dvec3> world(m.vertices.size());
    glm::dvec3 lo(1e300), hi(-1e300);
    for (size_t i = 0; i < world.size(); ++i) {
        world[i] = glm::dvec3(obj.model * glm::vec4(m.vertices[i].position, 1.0f));
        lo = glm::min(lo, world[i]);
        hi = glm::max(hi, world[i]);
    }
    const size_t tris = m.indices.size() / 3;
    for (size_t t = 0; t < tris; ++t) {
        const glm::dvec3 a = world[m.indices[3 * t]], b = world[m.indices[3 * t + 1]], c = world[m.indices[3 * t + 2]];
        v0_.push_back(a);
        e1_.push_back(b - a);
        e2_.push_back(c - a);
    }
    if (tris == 0) return;
    // About one cell per triangle, cells as cubic as the bounds allow.
    const glm::dvec3 ext = glm::max(hi - lo, glm::dvec3(1e-9 * (1.0 + glm::length(hi - lo))));
    const double cell = std::cbrt(ext.x * ext.y * ext.z / double(tris));
    dims_ = glm::clamp(glm::ivec3(glm::ceil(ext / cell)), glm::ivec3(1), glm::ivec3(256));
    lo_ = lo - 1e-7 * ext;
    cell_ = (ext * (1.0 + 2e-7)) / glm::dvec3(dims_);
    const size_t n_cells = size_t(dims_.x) * dims_.y * dims_.z;
    std::vector<std::vector<uint32_t>> cells(n_cells);
    for (size_t t = 0; t < tris; ++t) {
        const glm::dvec3 a = v0_[t], b = a + e1_[t], c = a + e2_[t];
        const glm::ivec3 c0 = glm::clamp(glm::ivec3(glm::floor((glm::min(a, glm::min(b, c)) - lo_) / cell_)), glm::ivec3(0), dims_ - 1);
        const glm::ivec3 c1 = glm::clamp(glm::ivec3(glm::floor((glm::max(a, glm::max(b, c)) - lo_) / cell_)), glm::ivec3(0), dims_ - 1);
        for (int z = c0.z; z <= c1.z; ++z)
            for (int y = c0.y; y <= c1.y; ++y)
                for (int x = c0.x; x <= c1.x; ++x) cells[(size_t(z) * dims_.y + y) * dims_.x + x].push_back(uint32_t(t));
    }
    cell_start_.push_back(0);
    for (const auto& c : cells) {
        cell_items_.insert(cell_items_.end(), c.begin(), c.end());
        cell_start_.push_back(uint32_t(cell_items_.size()));
    }
}

double MeshRayCaster::hit(const glm::dvec3& o, const glm::dvec3& d, double t_min, double t_max) const {
    constexpr double kNone = std::numeric_limits<double>::infinity();
    if (cell_start_.empty()) return kNone;
    // Clip the ray to the grid's box (slab method).
    const glm::dvec3 hi = lo_ + cell_ * glm::dvec3(dims_);
    double t0 = t_min, t1 = t_max;
    for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-300) {
            if (o[a] < lo_[a] || o[a] > hi[a]) return kNone;
            continue;
        }
        double ta = (lo_[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    if (t0 > t1) return kNone;
    // Amanatides-Woo: step cell by cell; a hit inside the current cell ends the walk.
    const glm::dvec3 p = o + d * t0;
    glm::ivec3 c = glm::clamp(glm::ivec3(glm::floor((p - lo_) / cell_)), glm::ivec3(0), dims_ - 1);
    glm::ivec3 step;
    glm::dvec3 t_next, t_delta;
    for (int a = 0; a < 3; ++a) {
        step[a] = d[a] > 0 ? 1 : -1;
        if (std::abs(d[a]) < 1e-300) {
            t_next[a] = t_delta[a] = kNone;
            continue;
        }
        const double boundary = lo_[a] + cell_[a] * (c[a] + (d[a] > 0 ? 1 : 0));
        t_next[a] = (boundary - o[a]) / d[a];
        t_delta[a] = cell_[a] / std::abs(d[a]);
    }
    double best = kNone;
    for (;;) {
        const size_t ci = (size_t(c.z) * dims_.y + c.y) * dims_.x + c.x;
        for (uint32_t k = cell_start_[ci]; k < cell_start_[ci + 1]; ++k) {
            const uint32_t t = cell_items_[k];
            // Moller-Trumbore.
            const glm::dvec3 pv = glm::cross(d, e2_[t]);
            const double det = glm::dot(e1_[t], pv);
            if (std::abs(det) < 1e-300) continue;
            const double inv = 1.0 / det;
            const glm::dvec3 tv = o - v0_[t];
            const double u = glm::dot(tv, pv) * inv;
            if (u < 0 || u > 1) continue;
            const glm::dvec3 qv = glm::cross(tv, e1_[t]);
            const double v = glm::dot(d, qv) * inv;
            if (v < 0 || u + v > 1) continue;
            const double th = glm::dot(e2_[t], qv) * inv;
            if (th > t_min && th < t_max && th < best) best = th;
        }
        const int a = t_next.x < t_next.y ? (t_next.x < t_next.z ? 0 : 2) : (t_next.y < t_next.z ? 1 : 2);
        // A hit no farther than this cell's exit is the nearest (later cells lie beyond it).
        if (best <= t_next[a] || t_next[a] > t1) return best;
        c[a] += step[a];
        if (c[a] < 0 || c[a] >= dims_[a]) return best;
        t_next[a] += t_delta[a];
    }
}

MeshThickness measure_thickness(const Object& obj) {
    MeshThickness out;
    out.caster = std::make_shared<MeshRayCaster>(obj);
    const auto& m = obj.mesh;
    const glm::mat3 normal_matrix = glm::transpose(glm::inverse(glm::mat3(obj.model)));
    const double mm_per_unit = 1.0 / obj.world_units_per_mm;
    out.samples.resize(m.vertices.size());
    glm::dvec3 lo(1e300), hi(-1e300);
    for (size_t i = 0; i < m.vertices.size(); ++i) {
        ThicknessSample& s = out.samples[i];
        s.position = glm::vec3(obj.model * glm::vec4(m.vertices[i].position, 1.0f));
        const glm::vec3 n = normal_matrix * m.vertices[i].normal;
        s.normal = glm::length(n) > 0 ? glm::normalize(n) : glm::vec3(0, 0, 1);
        lo = glm::min(lo, glm::dvec3(s.position));
        hi = glm::max(hi, glm::dvec3(s.position));
    }
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        const glm::dvec3 a = out.samples[m.indices[t]].position, b = out.samples[m.indices[t + 1]].position,
                         c = out.samples[m.indices[t + 2]].position;
        const double area = 0.5 * glm::length(glm::cross(b - a, c - a)) * mm_per_unit * mm_per_unit;
        for (int k = 0; k < 3; ++k) out.samples[m.indices[t + k]].area_mm2 += float(area / 3.0);
    }
    // Inward ray from each vertex; hits closer than 1e-5 of the bounds are the vertex's own triangles.
    const double diameter = glm::length(hi - lo), eps = 1e-5 * diameter;
    for (ThicknessSample& s : out.samples) {
        const double t = out.caster->hit(glm::dvec3(s.position), -glm::dvec3(s.normal), eps, diameter * (1 + 1e-6));
        if (t < std::numeric_limits<double>::infinity()) {
            s.thickness_mm = float(t * mm_per_unit);
            out.min_thickness_mm = std::min(out.min_thickness_mm, double(s.thickness_mm));
        }
    }
    return out;
}

std::vector<std::pair<glm::vec3, glm::vec3>> open_edges(const Mesh& m, size_t limit) {
    std::map<std::tuple<float, float, float>, uint32_t> weld;
    std::vector<uint32_t> id(m.vertices.size());
    for (size_t i = 0; i < m.vertices.size(); ++i) {
        const glm::vec3 p = m.vertices[i].position;
        id[i] = weld.emplace(std::make_tuple(p.x, p.y, p.z), uint32_t(weld.size())).first->second;
    }
    std::map<std::pair<uint32_t, uint32_t>, std::pair<int, std::pair<uint32_t, uint32_t>>> uses;  // count, an example
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3)
        for (int e = 0; e < 3; ++e) {
            const uint32_t a = m.indices[t + e], b = m.indices[t + (e + 1) % 3];
            const auto k = std::minmax(id[a], id[b]);
            if (k.first == k.second) continue;
            auto& u = uses.try_emplace(k, 0, std::make_pair(a, b)).first->second;
            ++u.first;
        }
    std::vector<std::pair<glm::vec3, glm::vec3>> out;
    for (const auto& [k, u] : uses)
        if (u.first == 1 && out.size() < limit) out.emplace_back(m.vertices[u.second.first].position, m.vertices[u.second.second].position);
    return out;
}

std::vector<uint8_t> buried_vertex_counts(const Object& obj) {
    const auto& m = obj.mesh;
    if (m.indices.empty() || !open_edges(m, 1).empty()) return {};
    const MeshRayCaster caster(obj);
    const glm::mat3 normal_matrix = glm::transpose(glm::inverse(glm::mat3(obj.model)));
    glm::dvec3 lo(1e300), hi(-1e300);
    std::vector<glm::dvec3> world(m.vertices.size());
    for (size_t i = 0; i < world.size(); ++i) {
        world[i] = glm::dvec3(obj.model * glm::vec4(m.vertices[i].position, 1.0f));
        lo = glm::min(lo, world[i]), hi = glm::max(hi, world[i]);
    }
    const double diameter = glm::length(hi - lo), eps = 1e-5 * diameter;
    // Parity along three directions, the majority kept: a ray through an edge or a vertex of the
    // other part can miss both triangles there (or hit both), which flips one ray's parity.
    auto crossings = [&](const glm::dvec3& o, const glm::dvec3& d) {
        int n = 0;
        for (double t = eps; n < 64; ++n) {
            const double h = caster.hit(o, d, t, 2.0 * diameter);
            if (!(h < std::numeric_limits<double>::infinity())) break;
            t = h + eps;  // a hit on an edge shared by two triangles counts once
        }
        return n;
    };
    std::vector<uint8_t> inside(m.vertices.size(), 0);
    for (size_t i = 0; i < world.size(); ++i) {
        const glm::vec3 nv = normal_matrix * m.vertices[i].normal;
        if (!(glm::length(nv) > 0)) continue;
        const glm::dvec3 n = glm::normalize(glm::dvec3(nv));
        const glm::dvec3 t = glm::normalize(glm::cross(n, std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
        const glm::dvec3 b = glm::cross(n, t);
        const glm::dvec3 dirs[3] = {n, glm::normalize(n + 0.37 * t + 0.11 * b), glm::normalize(n - 0.23 * t + 0.41 * b)};
        int odd = 0;
        for (const auto& d : dirs) odd += crossings(world[i], d) % 2;
        inside[i] = odd >= 2;
    }
    std::vector<uint8_t> counts(m.indices.size() / 3, 0);
    bool any = false;
    for (size_t t = 0; t < counts.size(); ++t) {
        counts[t] = uint8_t(inside[m.indices[3 * t]] + inside[m.indices[3 * t + 1]] + inside[m.indices[3 * t + 2]]);
        any = any || counts[t] > 0;
    }
    if (!any) counts.clear();
    return counts;
}

}  // namespace scene
