#include "reference/geometry.h"

#include "scene/mesh_thickness.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

#include <embree3/rtcore.h>

namespace reference {

namespace {

uint64_t splitmix64(uint64_t x) {
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

// Embree requires t_min <= t_max and finite origins and directions (ray.valid()); callers that
// step along a segment can pass an empty interval, which is simply no hit.
bool valid_ray(glm::vec3 o, glm::vec3 d, float t_min, float t_max) {
    return t_min >= 0.0f && t_min <= t_max && std::isfinite(o.x) && std::isfinite(o.y) && std::isfinite(o.z) &&
           std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z) && glm::dot(d, d) > 0.0f;
}

RTCRayHit make_ray(glm::vec3 o, glm::vec3 d, float t_min, float t_max) {
    RTCRayHit rh{};
    rh.ray.org_x = o.x, rh.ray.org_y = o.y, rh.ray.org_z = o.z;
    rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z;
    rh.ray.tnear = t_min;
    rh.ray.tfar = t_max;
    rh.ray.mask = 0xffffffffu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    return rh;
}

}  // namespace

double hash_uniform(uint64_t seed, uint64_t index, uint64_t dimension) {
    const uint64_t h = splitmix64(splitmix64(splitmix64(seed) ^ index) ^ (dimension * 0x632be59bd9b4e019ull));
    return double(h >> 11) * 0x1.0p-53;
}

struct SceneGeometry::Embree {
    RTCDevice device = nullptr;
    RTCScene all = nullptr;
    std::vector<RTCScene> per_object;
    ~Embree() {
        for (RTCScene s : per_object) rtcReleaseScene(s);
        if (all) rtcReleaseScene(all);
        if (device) rtcReleaseDevice(device);
    }
};

SceneGeometry::SceneGeometry(const scene::Scene& scene) : scene_(scene), embree_(std::make_unique<Embree>()) {
    embree_->device = rtcNewDevice(nullptr);
    if (!embree_->device) throw std::runtime_error("Embree: cannot create a device (error " +
                                                   std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
    embree_->all = rtcNewScene(embree_->device);
    rtcSetSceneBuildQuality(embree_->all, RTC_BUILD_QUALITY_HIGH);
    float extent = 0;
    for (size_t oi = 0; oi < scene.objects.size(); ++oi) {
        const scene::Object& obj = scene.objects[oi];
        ObjectData d;
        d.mm_per_unit = 1.0 / obj.world_units_per_mm;
        const glm::mat3 nm = glm::transpose(glm::inverse(glm::mat3(obj.model)));
        for (const scene::Vertex& v : obj.mesh.vertices) {
            d.positions.push_back(glm::vec3(obj.model * glm::vec4(v.position, 1.0f)));
            d.normals.push_back(glm::normalize(nm * v.normal));
            d.tangents.push_back(glm::vec4(glm::mat3(obj.model) * glm::vec3(v.tangent), v.tangent.w));
            d.uvs.push_back(v.uv);
            extent = std::max(extent, glm::length(d.positions.back()));
        }
        d.indices = obj.mesh.indices;
        d.area_cdf.reserve(d.indices.size() / 3);
        for (size_t t = 0; t + 2 < d.indices.size(); t += 3) {
            const glm::dvec3 a(d.positions[d.indices[t]]), b(d.positions[d.indices[t + 1]]), c(d.positions[d.indices[t + 2]]);
            d.area_mm2 += 0.5 * glm::length(glm::cross(b - a, c - a)) * d.mm_per_unit * d.mm_per_unit;
            d.area_cdf.push_back(d.area_mm2);
        }
        // The same buffers go into the scene of all objects and the object's own scene.
        RTCScene own = rtcNewScene(embree_->device);
        rtcSetSceneBuildQuality(own, RTC_BUILD_QUALITY_HIGH);
        for (RTCScene target : {embree_->all, own}) {
            RTCGeometry g = rtcNewGeometry(embree_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
            rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, d.positions.data(), 0,
                                       sizeof(glm::vec3), d.positions.size());
            rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, d.indices.data(), 0,
                                       3 * sizeof(uint32_t), d.indices.size() / 3);
            rtcCommitGeometry(g);
            rtcAttachGeometryByID(target, g, unsigned(oi));
            rtcReleaseGeometry(g);
        }
        objects_.push_back(std::move(d));
        rtcCommitScene(own);
        embree_->per_object.push_back(own);
    }
    rtcCommitScene(embree_->all);
    ray_epsilon_ = std::max(1e-5f * extent, 1e-6f);
}

SceneGeometry::~SceneGeometry() = default;

SurfaceHit SceneGeometry::surface_at(int object, uint32_t tri, float b1, float b2) const {
    const ObjectData& d = objects_[object];
    const uint32_t i0 = d.indices[3 * tri], i1 = d.indices[3 * tri + 1], i2 = d.indices[3 * tri + 2];
    const float b0 = 1.0f - b1 - b2;
    SurfaceHit h;
    h.object = object;
    h.triangle = tri;
    h.position = b0 * d.positions[i0] + b1 * d.positions[i1] + b2 * d.positions[i2];
    glm::vec3 ng = glm::cross(d.positions[i1] - d.positions[i0], d.positions[i2] - d.positions[i0]);
    const float len = glm::length(ng);
    ng = len > 0 ? ng / len : d.normals[i0];
    const glm::vec3 n = b0 * d.normals[i0] + b1 * d.normals[i1] + b2 * d.normals[i2];
    h.normal = glm::length(n) > 0 ? glm::normalize(n) : ng;
    // Outward geometric normal: the side the vertex normals point to.
    h.geometric_normal = glm::dot(ng, h.normal) < 0 ? -ng : ng;
    h.tangent = b0 * d.tangents[i0] + b1 * d.tangents[i1] + b2 * d.tangents[i2];
    h.tangent.w = d.tangents[i0].w;
    h.uv = b0 * d.uvs[i0] + b1 * d.uvs[i1] + b2 * d.uvs[i2];
    h.shadow_origin = h.position;
    const float b[3] = {b0, b1, b2};
    const uint32_t vi[3] = {i0, i1, i2};
    for (int k = 0; k < 3; ++k) {
        const glm::vec3& nk = d.normals[vi[k]];
        h.shadow_origin -= b[k] * std::min(0.0f, glm::dot(h.position - d.positions[vi[k]], nk)) * nk;
    }
    return h;
}

std::optional<SurfaceHit> SceneGeometry::intersect(glm::vec3 o, glm::vec3 dir, float t_min, float t_max) const {
    if (!valid_ray(o, dir, t_min, t_max)) return std::nullopt;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh = make_ray(o, dir, t_min, t_max);
    rtcIntersect1(embree_->all, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
    SurfaceHit h = surface_at(int(rh.hit.geomID), rh.hit.primID, rh.hit.u, rh.hit.v);
    h.t = rh.ray.tfar;
    return h;
}

std::optional<SurfaceHit> SceneGeometry::intersect_object(int object, glm::vec3 o, glm::vec3 dir, float t_min,
                                                          float t_max) const {
    if (!valid_ray(o, dir, t_min, t_max)) return std::nullopt;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh = make_ray(o, dir, t_min, t_max);
    rtcIntersect1(embree_->per_object[object], &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
    SurfaceHit h = surface_at(object, rh.hit.primID, rh.hit.u, rh.hit.v);
    h.t = rh.ray.tfar;
    return h;
}

bool SceneGeometry::occluded(glm::vec3 o, glm::vec3 dir, float t_min, float t_max) const {
    if (!valid_ray(o, dir, t_min, t_max)) return false;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay r = make_ray(o, dir, t_min, t_max).ray;
    rtcOccluded1(embree_->all, &ctx, &r);
    return r.tfar < 0.0f;  // Embree sets tfar = -inf on a hit
}

std::vector<SurfacePoint> SceneGeometry::sample_surface(int object, size_t n, uint64_t seed) const {
    const ObjectData& d = objects_[object];
    std::vector<SurfacePoint> out;
    if (n == 0 || d.area_mm2 <= 0) return out;
    out.resize(n);
    const double share = d.area_mm2 / double(n);
    for (size_t i = 0; i < n; ++i) {
        const double target = (double(i) + hash_uniform(seed, i, 0)) * share;
        const size_t tri = std::min(size_t(std::upper_bound(d.area_cdf.begin(), d.area_cdf.end(), target) -
                                           d.area_cdf.begin()),
                                    d.area_cdf.size() - 1);
        // Uniform point in the triangle (the square-root warp, pbrt-v4 SampleUniformTriangle).
        const double su = std::sqrt(hash_uniform(seed, i, 1)), u2 = hash_uniform(seed, i, 2);
        out[i].hit = surface_at(object, uint32_t(tri), float(su * (1.0 - u2)), float(su * u2));
        out[i].area_mm2 = share;
    }
    return out;
}

std::vector<SurfacePoint> SceneGeometry::stratified_surface_points(int object, size_t n, uint64_t seed) const {
    const ObjectData& d = objects_[object];
    std::vector<SurfacePoint> out;
    if (n == 0 || d.area_mm2 <= 0) return out;
    out.reserve(n + d.area_cdf.size());
    const double share = d.area_mm2 / double(n);
    // Triangle t gets floor(c_t + xi) points, c_t = its expected count (the total stays n on
    // average), placed by the R2 low-discrepancy sequence [Roberts 2018] with a random offset,
    // warped into the triangle by the square-root map (pbrt-v4 SampleUniformTriangle), which
    // preserves area: well stratified inside and across triangles.
    constexpr double a1 = 0.7548776662466927, a2 = 0.5698402909980532;  // 1/g, 1/g^2, g^3 = g + 1
    double prev = 0;
    for (size_t tri = 0; tri < d.area_cdf.size(); ++tri) {
        const double expected = (d.area_cdf[tri] - prev) / share;
        prev = d.area_cdf[tri];
        const size_t count = size_t(expected + hash_uniform(seed, tri, 0));
        const double o1 = hash_uniform(seed, tri, 1), o2 = hash_uniform(seed, tri, 2);
        for (size_t k = 0; k < count; ++k) {
            const double u1 = std::fmod(o1 + a1 * double(k + 1), 1.0), u2 = std::fmod(o2 + a2 * double(k + 1), 1.0);
            const double su = std::sqrt(u1);
            SurfacePoint p;
            p.hit = surface_at(object, uint32_t(tri), float(su * (1.0 - u2)), float(su * u2));
            p.area_mm2 = share;
            out.push_back(p);
        }
    }
    // The points stand for the whole area exactly.
    for (SurfacePoint& p : out) p.area_mm2 = d.area_mm2 / double(out.size());
    return out;
}

bool SceneGeometry::inside_closed_mesh(const SurfaceHit& hit) const {
    // As scene::buried_vertex_counts: parity along the outward normal and two directions tilted
    // from it, the majority kept (a ray through an edge of the other part can flip one parity).
    const glm::vec3 n = hit.geometric_normal;
    const glm::vec3 t = glm::normalize(glm::cross(n, std::abs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0)));
    const glm::vec3 b = glm::cross(n, t);
    const glm::vec3 origin = hit.position + n * (8.0f * ray_epsilon_);
    int odd = 0;
    for (const glm::vec3 d : {n, glm::normalize(n + 0.37f * t + 0.11f * b), glm::normalize(n - 0.23f * t + 0.41f * b)}) {
        int crossings = 0;
        for (float s = 0.0f; crossings < 64; ++crossings) {
            const auto h = intersect_object(hit.object, origin, d, s);
            if (!h) break;
            s = h->t + 4.0f * ray_epsilon_;
        }
        odd += crossings % 2;
    }
    return odd >= 2;
}

std::vector<std::pair<glm::vec3, glm::vec3>> SceneGeometry::open_edges(int object, size_t limit) const {
    const scene::Object& o = scene_.objects[object];
    auto edges = scene::open_edges(o.mesh, limit);
    for (auto& [a, b] : edges) a = glm::vec3(o.model * glm::vec4(a, 1.0f)), b = glm::vec3(o.model * glm::vec4(b, 1.0f));
    return edges;
}

}  // namespace reference
