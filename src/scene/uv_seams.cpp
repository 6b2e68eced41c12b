// UV seams and the seam map (uv_seams.h).
#include "scene/uv_seams.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

namespace scene {

namespace {

double cross2(glm::dvec2 a, glm::dvec2 b) { return a.x * b.y - a.y * b.x; }
glm::dvec2 cmul(glm::dvec2 a, glm::dvec2 b) { return {a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x}; }
glm::dvec2 cdiv(glm::dvec2 a, glm::dvec2 b) { return cmul(a, glm::dvec2(b.x, -b.y)) / glm::dot(b, b); }

double segment_distance(glm::dvec2 q, glm::dvec2 a, glm::dvec2 b) {
    const glm::dvec2 e = b - a;
    const double t = std::clamp(glm::dot(q - a, e) / std::max(glm::dot(e, e), 1e-300), 0.0, 1.0);
    return glm::length(q - (a + t * e));
}

// Outside this side's chart (or on the edge's line): where a tap needs the partner.
bool outside(const SeamSide& s, glm::dvec2 q) { return cross2(s.a1 - s.a0, q - s.a0) * s.inside_sign <= 0; }

}  // namespace

std::vector<SeamSide> find_uv_seams(const Mesh& mesh) {
    // Weld by exact position: seam vertices are copies of one point with two UVs.
    std::map<std::tuple<float, float, float>, uint32_t> ids;
    std::vector<uint32_t> pid(mesh.vertices.size());
    for (size_t v = 0; v < mesh.vertices.size(); ++v) {
        const glm::vec3& p = mesh.vertices[v].position;
        pid[v] = ids.emplace(std::tuple{p.x, p.y, p.z}, uint32_t(ids.size())).first->second;
    }
    struct HalfEdge {
        uint32_t i0, i1, i2;  // vertices: the edge and the triangle's third
    };
    std::map<std::pair<uint32_t, uint32_t>, std::vector<HalfEdge>> edges;
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
        for (int e = 0; e < 3; ++e) {
            const uint32_t i0 = mesh.indices[t + e], i1 = mesh.indices[t + (e + 1) % 3], i2 = mesh.indices[t + (e + 2) % 3];
            if (pid[i0] == pid[i1]) continue;  // collapsed edge
            edges[{std::min(pid[i0], pid[i1]), std::max(pid[i0], pid[i1])}].push_back({i0, i1, i2});
        }
    const auto uv = [&](uint32_t v) { return glm::dvec2(mesh.vertices[v].uv); };
    std::vector<SeamSide> sides;
    for (const auto& [key, halves] : edges) {
        if (halves.size() != 2) continue;  // open boundary or non-manifold: no partner
        const HalfEdge& h = halves[0];
        const HalfEdge& k = halves[1];
        const bool same_order = pid[h.i0] == pid[k.i0];
        const glm::dvec2 a0 = uv(h.i0), a1 = uv(h.i1);
        const glm::dvec2 b0 = uv(same_order ? k.i0 : k.i1), b1 = uv(same_order ? k.i1 : k.i0);
        const double tol = 1e-7;
        if (glm::length(a0 - b0) < tol && glm::length(a1 - b1) < tol) continue;  // one chart: no seam
        if (glm::length(a1 - a0) < tol || glm::length(b1 - b0) < tol) continue;  // collapsed in UV
        // One side per half-edge: (edge here, third vertex here) -> (edge there, third vertex there).
        const auto side = [&](glm::dvec2 p0, glm::dvec2 p1, glm::dvec2 inner, glm::dvec2 q0, glm::dvec2 q1, glm::dvec2 q_inner) {
            SeamSide s;
            s.a0 = p0, s.a1 = p1;
            s.inside_sign = cross2(p1 - p0, inner - p0) >= 0 ? 1.0 : -1.0;
            s.alpha = cdiv(q1 - q0, p1 - p0);
            s.beta = q0 - cmul(s.alpha, p0);
            // This chart's triangle must land outside the partner's: on the other side of q0 -> q1
            // from the partner's own third vertex (else one chart is mirrored against the other).
            const glm::dvec2 mapped = cmul(s.alpha, inner) + s.beta;
            s.mirror_mismatch = cross2(q1 - q0, mapped - q0) * cross2(q1 - q0, q_inner - q0) > 0;
            return s;
        };
        const glm::dvec2 b_inner = uv(k.i2);
        sides.push_back(side(a0, a1, uv(h.i2), b0, b1, b_inner));
        sides.push_back(side(b0, b1, b_inner, a0, a1, uv(h.i2)));
    }
    return sides;
}

SeamMap make_seam_map(const Mesh& mesh, const std::vector<SeamSide>& sides, int size, double reach_uv) {
    SeamMap map;
    map.size = size;
    map.texels.assign(size_t(size) * size, glm::vec4(0.0f));
    map.distance.assign(map.texels.size(), float(reach_uv));
    for (const SeamSide& s : sides) map.mirrored_edges += s.mirror_mismatch ? 1 : 0;
    map.mirrored_edges /= 2;
    if (sides.empty()) return map;

    const auto centre = [&](int x, int y) { return glm::dvec2((x + 0.5) / size, (y + 0.5) / size); };
    const auto texel_box = [&](glm::dvec2 lo, glm::dvec2 hi, double pad) {
        return std::array<int, 4>{std::max(0, int(std::floor(lo.x * size - pad))), std::max(0, int(std::floor(lo.y * size - pad))),
                                  std::min(size - 1, int(std::ceil(hi.x * size + pad))), std::min(size - 1, int(std::ceil(hi.y * size + pad)))};
    };

    // Coverage: texel centres inside some UV triangle (the rasteriser's rule for the atlas).
    std::vector<bool> covered(map.texels.size(), false);
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const glm::dvec2 p[3] = {glm::dvec2(mesh.vertices[mesh.indices[t]].uv), glm::dvec2(mesh.vertices[mesh.indices[t + 1]].uv),
                                 glm::dvec2(mesh.vertices[mesh.indices[t + 2]].uv)};
        const double area = cross2(p[1] - p[0], p[2] - p[0]);
        if (std::abs(area) < 1e-14) continue;
        const auto box = texel_box(glm::min(p[0], glm::min(p[1], p[2])), glm::max(p[0], glm::max(p[1], p[2])), 0);
        for (int y = box[1]; y <= box[3]; ++y)
            for (int x = box[0]; x <= box[2]; ++x) {
                const glm::dvec2 q = centre(x, y);
                bool in = true;
                for (int e = 0; e < 3 && in; ++e) in = cross2(p[(e + 1) % 3] - p[e], q - p[e]) * area >= 0;
                if (in) covered[size_t(y) * size + x] = true;
            }
    }

    // Nearest seam side per uncovered texel (on its outside, within reach): seeded along each edge,
    // then carried across the gutter by two raster sweeps each way (a chamfer-style transform
    // carrying the edge, with the exact distance to it re-evaluated at every texel).
    std::vector<int> best(map.texels.size(), -1);
    std::vector<double> dist(map.texels.size(), std::numeric_limits<double>::infinity());
    const auto offer = [&](int x, int y, int s) {
        const size_t i = size_t(y) * size + x;
        if (covered[i] || s < 0 || best[i] == s) return;
        const glm::dvec2 q = centre(x, y);
        if (!outside(sides[s], q)) return;
        const double d = segment_distance(q, sides[s].a0, sides[s].a1);
        if (d <= reach_uv && d < dist[i]) dist[i] = d, best[i] = s;
    };
    for (int s = 0; s < int(sides.size()); ++s) {
        if (sides[s].mirror_mismatch) continue;
        const auto box = texel_box(glm::min(sides[s].a0, sides[s].a1), glm::max(sides[s].a0, sides[s].a1), 2);
        for (int y = box[1]; y <= box[3]; ++y)
            for (int x = box[0]; x <= box[2]; ++x)
                if (segment_distance(centre(x, y), sides[s].a0, sides[s].a1) <= 2.0 / size) offer(x, y, s);
    }
    // The same transform without the side and coverage conditions gives every texel its distance
    // to the nearest seam edge (the blur's test for whether it needs the map at all).
    std::vector<int> nearest(map.texels.size(), -1);
    const auto offer_distance = [&](int x, int y, int s) {
        const size_t i = size_t(y) * size + x;
        if (s < 0 || nearest[i] == s) return;
        const double d = segment_distance(centre(x, y), sides[s].a0, sides[s].a1);
        if (d < map.distance[i]) map.distance[i] = float(d), nearest[i] = s;
    };
    for (int s = 0; s < int(sides.size()); ++s) {
        const auto box = texel_box(glm::min(sides[s].a0, sides[s].a1), glm::max(sides[s].a0, sides[s].a1), 2);
        for (int y = box[1]; y <= box[3]; ++y)
            for (int x = box[0]; x <= box[2]; ++x) offer_distance(x, y, s);
    }
    const auto sweep_both = [&](const auto& offer_one, const std::vector<int>& from) {
        for (int sweep = 0; sweep < 2; ++sweep) {
            for (int y = 0; y < size; ++y)
                for (int x = 0; x < size; ++x)
                    for (auto [dx, dy] : {std::pair{-1, 0}, {-1, -1}, {0, -1}, {1, -1}})
                        if (x + dx >= 0 && x + dx < size && y + dy >= 0) offer_one(x, y, from[size_t(y + dy) * size + x + dx]);
            for (int y = size - 1; y >= 0; --y)
                for (int x = size - 1; x >= 0; --x)
                    for (auto [dx, dy] : {std::pair{1, 0}, {1, 1}, {0, 1}, {-1, 1}})
                        if (x + dx >= 0 && x + dx < size && y + dy < size) offer_one(x, y, from[size_t(y + dy) * size + x + dx]);
        }
    };
    sweep_both(offer, best);
    sweep_both(offer_distance, nearest);
    // A map is kept only where it lands inside a chart: past a pole (a UV line that is one 3-D
    // point) the surface continues at the opposite longitude, mirrored, which no edge's similarity
    // gives; those texels keep no map and their taps are renormalised away as before.
    for (size_t i = 0; i < best.size(); ++i) {
        if (best[i] < 0) continue;
        const SeamSide& s = sides[best[i]];
        const glm::dvec2 q = centre(int(i % size), int(i / size));
        const glm::dvec2 p = cmul(s.alpha, q) + s.beta;
        const int px = int(std::floor(p.x * size)), py = int(std::floor(p.y * size));
        if (px < 0 || py < 0 || px >= size || py >= size || !covered[size_t(py) * size + px]) continue;
        map.texels[i] = glm::vec4(float(s.alpha.x), float(s.alpha.y), float(s.beta.x), float(s.beta.y));
        ++map.mapped_texels;
    }
    return map;
}

glm::dvec2 across_seam(const SeamMap& map, glm::dvec2 uv) {
    if (map.size <= 0) return uv;
    const int x = std::clamp(int(std::floor(uv.x * map.size)), 0, map.size - 1);
    const int y = std::clamp(int(std::floor(uv.y * map.size)), 0, map.size - 1);
    const glm::vec4 m = map.texels[size_t(y) * map.size + x];
    if (m.x == 0.0f && m.y == 0.0f) return uv;
    return cmul(glm::dvec2(m.x, m.y), uv) + glm::dvec2(m.z, m.w);
}

}  // namespace scene
