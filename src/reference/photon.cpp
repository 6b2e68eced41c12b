// Photon tracing through the medium (photon.h). The steps, each mirroring what the GPU's
// irradiance and final passes define, so that a photon frame differs from a GPU frame only by the
// transport the diffusion profile approximates:
//
//  1. Emission, per light and object with a profile ("emitter"), photons_per_light each:
//     directional light of irradiance I: uniform over the disc of the object's bounding sphere
//       projected along the light, flux Phi = I pi R^2 (R in mm), photon power Phi / N;
//     point / spot light of radiant intensity I (E = I / d^2): uniform directions in the cone that
//       holds the object's bounding sphere (the whole sphere when the light is inside it), flux
//       Phi = I Omega with Omega = 2 pi (1 - cos theta_max), times the spot's smoothstep falloff of
//       the photon's direction (common.glsl light_irradiance);
//     ambient irradiance A (uniform, unshadowed): area-uniform points, cosine-weighted incident
//       directions, Phi = A x area; the cosine-weighted mean of 1 - s F(eta, cos) is exactly the
//       GPU's 1 - s F_dr (F_dr = 2 int F mu dmu).
//     Visibility is exact: a photon counts only when the first surface along its ray (every object
//     of the scene) is the object it was sent to.
//  2. Entry (common.glsl transmitted_irradiance x pre_scatter_albedo): weight x pre-scatter albedo
//     x (1 - s F(eta, cos theta)), with s the specular scale and cos theta against the shading
//     normal, and x cos_shading / cos_geometric (the photon density on the surface goes with the
//     geometric cosine, the GPU's E with the shading normal's; the ratio is capped at
//     kMaxCosineRatio, which only touches grazing hits where interpolated normals differ from the
//     facets). s = 0: index matched, the photon goes straight on. s > 0: Snell refraction with the
//     material's eta (the same eta the GPU's Fresnel terms use).
//  3. Walk inside the closed mesh, per RGB channel (see below): sigma_s = sigma_s' with isotropic
//     scattering (g = 0, the similarity relation the profiles use), sigma_t = sigma_s + sigma_a,
//     exponential free flights (optical depth tau = -ln(1 - u)); the boundary is the first hit of
//     the object's own surface along the flight; implicit capture with Russian roulette
//     (sss::mc::capture_and_roulette, the same rule as the 1-D Monte Carlo).
//  4. Exit: with s > 0 the photon is internally reflected with probability s F(1/eta, cos_inside)
//     (total internal reflection included), else it leaves and its position and power are tallied.
//     s = 0: the boundary is index matched, every photon reaching it leaves. A photon that leaves
//     is not traced further (the GPU's irradiance holds direct light only: no re-entry).
//     The volume is the union of the mesh's closed parts: parts may overlap (the bust's ears are
//     closed plates buried in the head); a walk counts the parts it is in and leaves only through
//     a face with nothing of the object outside it.
//  5. Density estimation (exitance()): M(x_o) = sum_j P_j / (pi r^2) over the exit points of the
//     same object within the 3-D ball of radius r around x_o whose normal faces the same side
//     (dot > 0, so the far side of a thin part is not counted).
//       bias: M convolved with the disc of radius r: about (r^2 / 8) laplacian(M) where M is smooth
//       (the disc's second moment per axis is r^2 / 4), half a step within r of a shadow edge, and
//       on a surface of curvature k the ball cuts an area pi r^2 (1 + O(k^2 r^2)) (exactly pi r^2
//       on a sphere); it does not fall with the photon count, only with r.
//       variance: the photons are independent, each leaves at most one exit point per channel, so
//       Var M = sum_j (P_j / (pi r^2))^2 - M^2 / N per emitter; the reported standard error is
//       sqrt(sum_j (P_j / (pi r^2))^2), which exceeds the exact one by the fraction of photons
//       that land in the ball (far below 1 % for any useful r). Relative error ~ 1 / sqrt(k) for k
//       exit points in the ball (times the spread of their weights).
//     Automatic radius (gather_radius_mm = 0): r such that a ball holds kAutoNeighbours exit
//     points per channel at the object's mean exit density.
//
// Channels: each photon enters once (emission, visibility and entry are shared) and then walks
// three times, once per channel with that channel's sigma_s', sigma_a. A single walk with
// per-channel weights would have to sample flights with one sigma_t and re-weight the others by
// sigma_t ratios and exp(-delta sigma_t s) factors; for skin sigma_a differs tenfold between red
// and blue, so those weights spread widely and the variance grows; three analog walks cost three
// times a walk but each channel has exactly the variance of the 1-D reference Monte Carlo.
//
// Determinism: photons are traced in fixed chunks of kChunk, each chunk with its own xoshiro256**
// stream seeded by (seed, emitter, chunk); chunks run in parallel (TBB) and their exit points are
// concatenated per emitter in chunk order; the grid sorts them stably. The result depends only on
// the seed and the number of photons traced, not on the thread count or the batches. With a time
// limit, tracing goes in batches (the same chunks of every emitter) and stops after the batch that
// passes the limit, so the photon count (reported) depends on the machine's speed; when even the
// first batch (one chunk of kChunk photons per emitter) passes it, the limit is too short for any
// estimate: an error, not a result that overran the limit many times.
#include "reference/photon.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <sstream>
#include <unordered_map>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "sss/fresnel.h"
#include "sss/mc_sampling.h"
#include "sss/model.h"
#include "reference/medium.h"

namespace reference {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr uint64_t kChunk = 1024;             // photons per random stream
constexpr uint64_t kMaxEvents = 1'000'000;    // collisions per walk before it is dropped (counted)
constexpr double kMaxCosineRatio = 4.0;       // cap of cos_shading / cos_geometric at entry
constexpr double kAutoNeighbours = 400.0;     // exit points per channel in an automatic gather ball
constexpr double kBatchSeconds = 0.5;         // how long a batch of chunks should take
constexpr int kMaxInside = 8;                 // overlapping closed parts a walk may be inside at once
constexpr uint64_t kInsideCheckEvery = 256;   // collisions between checks that a walk is still inside

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string fmt(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
}

// The medium of one object, per channel, 1/mm.
struct ObjectMedium {
    bool traced = false;  // has a profile (and so a medium): photons enter it
    double sigma_s[3] = {0, 0, 0}, sigma_a[3] = {0, 0, 0};
    float eta = 1;         // the material's eta (the GPU's Fresnel terms)
    double medium_eta = 1; // the profile source's eta (reported; the boundary uses the material's)
};

enum class EmitterKind { Directional, Cone, Ambient };

struct Emitter {
    EmitterKind kind = EmitterKind::Directional;
    int light = -1;  // -1: ambient
    int object = 0;
    glm::dvec3 flux{0};        // total flux sent towards the object, (E units) x mm^2
    glm::dvec3 origin{0};      // directional: disc centre; cone: the light's position (world)
    glm::dvec3 axis{0, 0, 1};  // direction photons travel (directional) or cone axis
    glm::dvec3 e1{1, 0, 0}, e2{0, 1, 0};
    double radius = 0;         // directional: disc radius (world)
    double back_off = 0;       // directional: how far behind the disc photons start (world)
    double cos_max = -1;       // cone: cosine of the half-angle
};

// One exit point: where a channel's photon left the surface, and its power (before the final
// 1 / N of the photon count).
struct ExitPoint {
    glm::vec3 position;  // world
    glm::vec3 normal;    // interpolated vertex normal at the exit, world
    float power;         // (E units) x mm^2
    uint8_t channel;
    uint16_t object;
};

struct Counters {
    uint64_t emitted = 0, entered = 0, missed = 0, blocked = 0, walks = 0, exited = 0, absorbed = 0,
             leaked = 0, truncated = 0, events = 0, boundary_reflections = 0;
    glm::dvec3 entered_power{0}, exit_power{0}, leaked_power{0};  // before 1 / N
    void add(const Counters& o) {
        emitted += o.emitted, entered += o.entered, missed += o.missed, blocked += o.blocked;
        walks += o.walks, exited += o.exited, absorbed += o.absorbed, leaked += o.leaked;
        truncated += o.truncated, events += o.events, boundary_reflections += o.boundary_reflections;
        entered_power += o.entered_power, exit_power += o.exit_power, leaked_power += o.leaked_power;
    }
    nlohmann::json to_json(double inv_n) const {
        const glm::dvec3 pin = entered_power * inv_n, pout = exit_power * inv_n, plost = leaked_power * inv_n;
        return {{"emitted", emitted}, {"entered", entered}, {"missed", missed}, {"blocked", blocked},
                {"walks", walks}, {"exited", exited}, {"absorbed", absorbed}, {"leaked", leaked},
                {"truncated", truncated}, {"collisions", events}, {"boundary_reflections", boundary_reflections},
                {"entered_power", {pin.x, pin.y, pin.z}}, {"exit_power", {pout.x, pout.y, pout.z}},
                {"leaked_power", {plost.x, plost.y, plost.z}}};
    }
};

struct ChunkResult {
    std::vector<ExitPoint> exits;
    Counters counters;
};

glm::dvec3 perpendicular(glm::dvec3 a) {
    const glm::dvec3 h = std::abs(a.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    return glm::normalize(glm::cross(a, h));
}

// Snell refraction of the unit direction d (travelling into the surface) at outward normal n, from
// index 1 into relative index eta: t = d / eta + (cos_i / eta - cos_t) n. False on total reflection.
bool refract(glm::dvec3 d, glm::dvec3 n, double eta, glm::dvec3& t) {
    const double cos_i = -glm::dot(d, n);
    const double sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1.0) return false;
    const double cos_t = std::sqrt(1.0 - sin2_t);
    t = glm::normalize(d / eta + (cos_i / eta - cos_t) * n);
    return true;
}

// A per-object uniform grid (cell = gather radius) over the exit points, for fixed-radius queries.
struct Grid {
    double cell = 1;  // world units
    std::vector<ExitPoint> points;  // sorted by cell (stable: deterministic order)
    std::unordered_map<uint64_t, std::pair<uint32_t, uint32_t>> ranges;

    static uint64_t key(int64_t x, int64_t y, int64_t z) {
        return (uint64_t(x & 0x1fffff) << 42) | (uint64_t(y & 0x1fffff) << 21) | uint64_t(z & 0x1fffff);
    }
    int64_t coord(float v) const { return int64_t(std::floor(double(v) / cell)); }
    uint64_t key_of(glm::vec3 p) const { return key(coord(p.x), coord(p.y), coord(p.z)); }

    void build(std::vector<ExitPoint> pts, double cell_world) {
        cell = cell_world;
        std::vector<std::pair<uint64_t, uint32_t>> order(pts.size());
        for (size_t i = 0; i < pts.size(); ++i) order[i] = {key_of(pts[i].position), uint32_t(i)};
        std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
        points.resize(pts.size());
        for (size_t i = 0; i < order.size(); ++i) {
            points[i] = pts[order[i].second];
            auto [it, fresh] = ranges.emplace(order[i].first, std::make_pair(uint32_t(i), uint32_t(i + 1)));
            if (!fresh) it->second.second = uint32_t(i + 1);
        }
    }
};

class PhotonEstimator final : public ExitanceEstimator {
public:
    PhotonEstimator(const Shading& shading, const PhotonOptions& options);
    glm::vec3 exitance(const SurfaceHit& x_o, glm::vec3& standard_error) const override;
    nlohmann::json stats() const override { return stats_; }

private:
    void make_emitters();
    void trace_chunk(const Emitter& e, uint64_t chunk, uint64_t photons, ChunkResult& out) const;
    bool start_photon(const Emitter& e, sss::mc::Xoshiro256& rng, SurfaceHit& hit, glm::dvec3& dir,
                      glm::dvec3& weight, Counters& c) const;
    void walk(int object, int channel, glm::dvec3 pos, glm::dvec3 dir, int64_t entry_triangle, double power,
              sss::mc::Xoshiro256& rng, ChunkResult& out) const;

    const Shading& shading_;
    const SceneGeometry& geometry_;
    PhotonOptions options_;
    std::vector<ObjectMedium> media_;
    std::vector<Emitter> emitters_;
    std::vector<Grid> grids_;           // per object
    std::vector<double> radius_mm_;     // gather radius per object
    nlohmann::json stats_;
};

PhotonEstimator::PhotonEstimator(const Shading& shading, const PhotonOptions& options)
    : shading_(shading), geometry_(shading.geometry()), options_(options) {
    const auto t0 = Clock::now();
    const scene::Scene& sc = geometry_.scene();
    if (options.photons_per_light == 0) throw sss::Error("photon: photons per light: must be at least 1");
    if (!std::isfinite(options.gather_radius_mm) || options.gather_radius_mm < 0)
        throw sss::Error("photon: gather radius: must be finite and non-negative (0: automatic), got " +
                         fmt(options.gather_radius_mm));
    if (!std::isfinite(options.time_limit_s) || options.time_limit_s < 0)
        throw sss::Error("photon: time limit: must be finite and non-negative (0: none), got " + fmt(options.time_limit_s));

    // Media and closed meshes (every object with a profile is traced).
    media_.resize(sc.objects.size());
    for (size_t o = 0; o < sc.objects.size(); ++o) {
        const scene::Object& obj = sc.objects[o];
        if (!obj.material.profile) continue;
        const sss::MaterialSpec m = medium_of(obj, sss::ModelKind::Dipole);  // throws without a medium
        if (m.model == sss::ModelKind::Layered)
            throw sss::Error("object '" + obj.name + "' (profile " + obj.material.profile_origin +
                             "): a layered medium: the photon method traces homogeneous media only");
        const auto open = geometry_.open_edges(int(o), 3);
        if (!open.empty()) {
            std::ostringstream msg;
            msg << "object '" << obj.name << "': the photon method needs a closed mesh; open edges (world):";
            for (size_t i = 0; i < open.size(); ++i) {
                const auto& [a, b] = open[i];
                msg << (i ? "," : "") << " (" << a.x << ", " << a.y << ", " << a.z << ")-(" << b.x << ", " << b.y
                    << ", " << b.z << ")";
            }
            if (open.size() == 3) msg << ", ...";
            throw sss::Error(msg.str());
        }
        ObjectMedium& med = media_[o];
        med.traced = true;
        for (int c = 0; c < 3; ++c) {
            med.sigma_s[c] = m.sigma_s_prime[c];
            med.sigma_a[c] = m.sigma_a[c];
        }
        med.eta = obj.material.eta;
        med.medium_eta = m.eta;
    }
    make_emitters();

    // Trace in batches: each batch covers the next chunks of every emitter, so that all emitters
    // have traced the same photon count whenever tracing stops.
    const uint64_t n_total = options.photons_per_light;
    const uint64_t chunks_total = (n_total + kChunk - 1) / kChunk;
    const uint64_t threads = uint64_t(std::max(1, tbb::this_task_arena::max_concurrency()));
    // Batches only set how often time and progress are looked at (the chunks and their streams
    // are fixed): about kBatchSeconds each (a tenth of the time limit when that is shorter), sized
    // from the previous batch's speed, growing at most 4x, starting with one chunk per emitter.
    const double batch_s = options.time_limit_s > 0 ? std::min(kBatchSeconds, 0.1 * options.time_limit_s) : kBatchSeconds;
    uint64_t n_chunks = 1;
    // Exit points and counters per emitter, each in chunk order: the same whatever the batches.
    std::vector<std::vector<ExitPoint>> exits(emitters_.size());
    std::vector<Counters> emitter_counters(emitters_.size());
    uint64_t chunks_done = 0, batches = 0;
    const auto trace_start = Clock::now();
    double setup_s = seconds_since(t0);
    if (options.time_limit_s > 0 && setup_s >= options.time_limit_s)
        throw sss::Error("photon: time limit " + fmt(options.time_limit_s) + " s is too short: setting up took " +
                         fmt(setup_s) + " s and no photon was traced");
    while (chunks_done < chunks_total && !emitters_.empty()) {
        n_chunks = std::min(n_chunks, chunks_total - chunks_done);
        const auto batch_start = Clock::now();
        const uint64_t tasks = n_chunks * emitters_.size();
        std::vector<ChunkResult> results(tasks);
        tbb::parallel_for(uint64_t(0), tasks, [&](uint64_t t) {
            const uint64_t e = t / n_chunks, chunk = chunks_done + t % n_chunks;
            const uint64_t first = chunk * kChunk, count = std::min(kChunk, n_total - first);
            trace_chunk(emitters_[e], chunk, count, results[t]);
        });
        // Ordered reduction: emitter-major, chunk order within an emitter.
        for (uint64_t t = 0; t < tasks; ++t) {
            exits[t / n_chunks].insert(exits[t / n_chunks].end(), results[t].exits.begin(), results[t].exits.end());
            emitter_counters[t / n_chunks].add(results[t].counters);
        }
        chunks_done += n_chunks;
        ++batches;
        const double took = std::max(seconds_since(batch_start), 1e-6);
        n_chunks = std::clamp(uint64_t(double(n_chunks) * batch_s / took), uint64_t(1), 4 * n_chunks);
        const double elapsed = seconds_since(t0);
        if (options.progress) {
            double done = double(chunks_done) / double(chunks_total);
            if (options.time_limit_s > 0) done = std::max(done, elapsed / options.time_limit_s);
            options.progress(std::min(done, 1.0), "photons");
        }
        if (options.time_limit_s > 0 && elapsed >= options.time_limit_s) {
            // The first batch (one chunk per emitter) is the least work that gives an estimate.
            if (batches == 1)
                throw sss::Error("photon: time limit " + fmt(options.time_limit_s) +
                                 " s is too short: the first " + std::to_string(std::min(kChunk, n_total)) +
                                 " photons per emitter (" + std::to_string(emitters_.size()) + " emitters) took " +
                                 fmt(elapsed) + " s");
            break;
        }
    }
    const double trace_s = seconds_since(trace_start);
    const uint64_t traced = std::min(n_total, chunks_done * kChunk);  // per emitter

    // Normalise (photon power = flux / N) and sort the exit points into per-object grids.
    const double inv_n = traced > 0 ? 1.0 / double(traced) : 0.0;
    std::vector<std::vector<ExitPoint>> per_object(sc.objects.size());
    std::vector<std::array<uint64_t, 3>> exits_per_channel(sc.objects.size(), {0, 0, 0});
    Counters counters;
    for (size_t e = 0; e < emitters_.size(); ++e) {
        counters.add(emitter_counters[e]);
        for (ExitPoint& p : exits[e]) {
            p.power = float(double(p.power) * inv_n);
            per_object[p.object].push_back(p);
            ++exits_per_channel[p.object][p.channel];
        }
        std::vector<ExitPoint>().swap(exits[e]);
    }
    grids_.resize(sc.objects.size());
    radius_mm_.assign(sc.objects.size(), 0.0);
    nlohmann::json objects = nlohmann::json::array();
    for (size_t o = 0; o < sc.objects.size(); ++o) {
        if (!media_[o].traced) continue;
        const auto& n = exits_per_channel[o];
        uint64_t n_min = std::min({n[0], n[1], n[2]});
        if (n_min == 0) n_min = std::max({n[0], n[1], n[2]});
        const double area = geometry_.surface_area_mm2(int(o));
        double r = options.gather_radius_mm;
        if (!(r > 0)) r = n_min > 0 ? std::sqrt(kAutoNeighbours * area / (kPi * double(n_min))) : std::sqrt(area / kPi);
        radius_mm_[o] = r;
        grids_[o].build(std::move(per_object[o]), r / geometry_.mm_per_world_unit(int(o)));
        const ObjectMedium& med = media_[o];
        objects.push_back({{"object", sc.objects[o].name},
                           {"gather_radius_mm", r},
                           {"gather_radius", options.gather_radius_mm > 0 ? "given" : "automatic"},
                           {"exit_points", {n[0], n[1], n[2]}},
                           {"mean_exit_points_per_ball", {double(n[0]) * kPi * r * r / area,
                                                          double(n[1]) * kPi * r * r / area,
                                                          double(n[2]) * kPi * r * r / area}},
                           {"sigma_s_prime_per_mm", {med.sigma_s[0], med.sigma_s[1], med.sigma_s[2]}},
                           {"sigma_a_per_mm", {med.sigma_a[0], med.sigma_a[1], med.sigma_a[2]}},
                           {"eta_boundary", med.eta},
                           {"eta_medium_source", med.medium_eta},
                           {"surface_area_mm2", area}});
    }
    const uint64_t photons = traced * emitters_.size();
    stats_ = {{"method", "photon"},
              {"seed", options.seed},
              {"photons_per_emitter", traced},
              {"photons_requested_per_emitter", n_total},
              {"emitters", emitters_.size()},
              {"photons", photons},
              {"batches", batches},
              {"trace_seconds", trace_s},
              {"setup_seconds", setup_s},
              {"photons_per_second", trace_s > 0 ? double(photons) / trace_s : 0.0},
              {"walks_per_second", trace_s > 0 ? double(counters.walks) / trace_s : 0.0},
              {"threads", threads},
              {"time_limit_s", options.time_limit_s},
              {"stopped_by_time_limit", traced < n_total},
              {"counters", counters.to_json(inv_n)},
              {"objects", objects},
              {"estimator",
               "fixed-radius ball gather: M(x) = sum P_j / (pi r^2) over exit points within r whose normal faces "
               "x's side; bias: M blurred by the disc of radius r (about r^2/8 laplacian M; does not fall with N); "
               "standard error sqrt(sum (P_j / (pi r^2))^2) per channel (photons independent)"}};
}

void PhotonEstimator::make_emitters() {
    const scene::Scene& sc = geometry_.scene();
    // Bounding spheres (world): of each object, and of the whole scene (where directional photons
    // start, so that every occluder is in front of them).
    std::vector<glm::dvec3> centre(sc.objects.size());
    std::vector<double> radius(sc.objects.size(), 0.0);
    glm::dvec3 lo(1e300), hi(-1e300);
    for (size_t o = 0; o < sc.objects.size(); ++o) {
        glm::dvec3 olo(1e300), ohi(-1e300);
        for (const scene::Vertex& v : sc.objects[o].mesh.vertices) {
            const glm::dvec3 p(sc.objects[o].model * glm::vec4(v.position, 1.0f));
            olo = glm::min(olo, p), ohi = glm::max(ohi, p);
        }
        centre[o] = 0.5 * (olo + ohi);
        for (const scene::Vertex& v : sc.objects[o].mesh.vertices)
            radius[o] = std::max(radius[o], glm::length(glm::dvec3(sc.objects[o].model * glm::vec4(v.position, 1.0f)) - centre[o]));
        radius[o] = radius[o] * (1.0 + 1e-4) + double(geometry_.ray_epsilon());
        lo = glm::min(lo, olo), hi = glm::max(hi, ohi);
    }
    const glm::dvec3 scene_centre = 0.5 * (lo + hi);
    const double scene_radius = 0.5 * glm::length(hi - lo);
    for (size_t o = 0; o < sc.objects.size(); ++o) {
        if (!media_[o].traced) continue;
        const double mm = geometry_.mm_per_world_unit(int(o)), mm2 = mm * mm;
        for (int l = 0; l < int(sc.lights.size()); ++l) {
            const scene::Light& light = sc.lights[l];
            const glm::dvec3 I = glm::dvec3(light.color) * double(light.intensity);
            if (I == glm::dvec3(0.0)) continue;
            Emitter e;
            e.light = l;
            e.object = int(o);
            if (light.type == scene::LightType::Directional) {
                e.kind = EmitterKind::Directional;
                e.axis = glm::normalize(glm::dvec3(light.direction));
                e.origin = centre[o];
                e.radius = radius[o];
                e.back_off = glm::length(centre[o] - scene_centre) + scene_radius + radius[o];
                e.flux = I * (kPi * e.radius * e.radius * mm2);  // Phi = I pi R^2, R in mm
            } else {
                e.kind = EmitterKind::Cone;
                e.origin = glm::dvec3(light.position);
                const glm::dvec3 to = centre[o] - e.origin;
                const double d = glm::length(to);
                e.axis = d > 0 ? to / d : glm::dvec3(0, 0, 1);
                e.cos_max = d > radius[o] ? std::sqrt(1.0 - (radius[o] / d) * (radius[o] / d)) : -1.0;
                e.flux = I * (2.0 * kPi * (1.0 - e.cos_max) * mm2);  // Phi = I Omega
            }
            e.e1 = perpendicular(e.axis);
            e.e2 = glm::cross(e.axis, e.e1);
            emitters_.push_back(e);
        }
        if (sc.ambient != glm::vec3(0.0f)) {
            Emitter e;
            e.kind = EmitterKind::Ambient;
            e.object = int(o);
            e.flux = glm::dvec3(sc.ambient) * geometry_.surface_area_mm2(int(o));  // Phi = A x area
            emitters_.push_back(e);
        }
    }
}

// Emission, visibility and entry (steps 1-2): the entry point, the direction inside and the
// photon's power per channel (before 1 / N). False when the photon does not enter.
bool PhotonEstimator::start_photon(const Emitter& e, sss::mc::Xoshiro256& rng, SurfaceHit& hit, glm::dvec3& dir,
                                   glm::dvec3& weight, Counters& c) const {
    const scene::Scene& sc = geometry_.scene();
    glm::dvec3 L;  // unit, from the surface towards where the light comes from
    weight = e.flux;
    double cos_geometric = 1;
    if (e.kind == EmitterKind::Ambient) {
        hit = geometry_.sample_surface(e.object, 1, rng.next()).front().hit;
        const SurfaceMaterial m = shading_.material_at(hit);
        // Cosine-weighted incident direction about the shading normal (Malley's method).
        const double u1 = rng.uniform(), u2 = rng.uniform();
        const double rr = std::sqrt(u1), phi = 2.0 * kPi * u2;
        const glm::dvec3 n(m.shading_normal), t1 = perpendicular(n), t2 = glm::cross(n, t1);
        L = rr * std::cos(phi) * t1 + rr * std::sin(phi) * t2 + std::sqrt(std::max(0.0, 1.0 - u1)) * n;
        cos_geometric = -1;  // no projected-density correction: ambient is per unit area already
        ++c.emitted;
        // Ambient is unshadowed (as on the GPU), but a point of a part buried inside another part
        // of the object (a back face of the object first towards L) is not on the surface.
        const glm::dvec3 ng(hit.geometric_normal);
        const glm::dvec3 from = glm::dvec3(hit.position) + 8.0 * double(geometry_.ray_epsilon()) * ng;
        const auto h = geometry_.intersect_object(e.object, glm::vec3(from), glm::vec3(L));
        if (glm::dot(L, ng) <= 0 || (h && glm::dot(glm::dvec3(h->geometric_normal), L) > 0)) {
            ++c.blocked;
            return false;
        }
    } else {
        glm::dvec3 origin, d;
        if (e.kind == EmitterKind::Directional) {
            const double r = e.radius * std::sqrt(rng.uniform()), phi = 2.0 * kPi * rng.uniform();
            d = e.axis;
            origin = e.origin + r * (std::cos(phi) * e.e1 + std::sin(phi) * e.e2) - e.back_off * d;
        } else {
            const double cos_t = 1.0 - rng.uniform() * (1.0 - e.cos_max), phi = 2.0 * kPi * rng.uniform();
            const double sin_t = std::sqrt(std::max(0.0, 1.0 - cos_t * cos_t));
            d = cos_t * e.axis + sin_t * (std::cos(phi) * e.e1 + std::sin(phi) * e.e2);
            origin = e.origin;
            weight *= double(spot_falloff(sc.lights[e.light], glm::vec3(d)));
        }
        ++c.emitted;
        if (weight == glm::dvec3(0.0)) return false;
        const auto h = geometry_.intersect(glm::vec3(origin), glm::vec3(d));
        if (!h) {
            ++c.missed;
            return false;
        }
        if (h->object != e.object) {
            ++c.blocked;
            return false;
        }
        hit = *h;
        L = -d;
        cos_geometric = glm::dot(glm::dvec3(hit.geometric_normal), L);
        if (cos_geometric <= 0) {  // a back face first: the ray started inside something
            ++c.blocked;
            return false;
        }
    }
    const scene::Material& mat = sc.objects[e.object].material;
    const SurfaceMaterial m = shading_.material_at(hit);
    const double s = m.specular_scale;
    const glm::dvec3 ns(m.shading_normal), ng(hit.geometric_normal);
    const double cos_s = glm::dot(ns, L);
    if (cos_s <= 0) return false;  // the GPU adds a light only where N . L > 0
    // Step 2: 1 - s F(eta, cos) and the pre-scatter albedo, as transmitted_irradiance x pre_albedo.
    double factor = 1.0 - s * sss::fresnel_dielectric(mat.eta, cos_s);
    if (cos_geometric > 0) factor *= std::min(cos_s / cos_geometric, kMaxCosineRatio);
    weight *= factor * glm::dvec3(m.pre_albedo);
    if (!(weight.x > 0 || weight.y > 0 || weight.z > 0)) return false;
    // Direction inside: straight on when index matched (s = 0), Snell refraction otherwise; it must
    // point into the mesh (against the facet normal), else it is mirrored across the facet.
    dir = -L;
    glm::dvec3 t;
    if (s > 0 && refract(-L, ns, mat.eta, t)) dir = t;
    const double dn = glm::dot(dir, ng);
    if (dn >= 0) dir = glm::normalize(dir - (2.0 * dn + 1e-6) * ng);
    ++c.entered;
    return true;
}

// Step 3-4: one channel's random walk from just inside the entry point until it leaves or dies.
void PhotonEstimator::walk(int object, int channel, glm::dvec3 pos, glm::dvec3 dir, int64_t entry_triangle,
                           double power, sss::mc::Xoshiro256& rng, ChunkResult& out) const {
    const ObjectMedium& med = media_[object];
    const double ss = med.sigma_s[channel], st = ss + med.sigma_a[channel];
    const double world_per_mm = 1.0 / geometry_.mm_per_world_unit(object);
    // A walk goes on from a face from the hit point itself, skipping hits closer than t_skip along
    // the ray (the face just crossed, or its neighbour when the hit was on an edge) and any hit of
    // that same triangle (a grazing ray off a plane meets it again beyond t_skip through rounding
    // alone; a straight ray cannot meet a plane twice). No offset along the normal: that would
    // jump over another face within the offset (where the bust's ears pass through its head the
    // two surfaces meet at an angle), and the count of parts the walk is in would be off.
    const float t_skip = geometry_.ray_epsilon();
    float t_min = t_skip;               // the walk starts on the entry face...
    int64_t last_triangle = entry_triangle;  // ... of this triangle
    Counters& c = out.counters;
    ++c.walks;
    double w = 1.0;  // relative weight (implicit capture)
    double tau = rng.optical_depth();
    uint64_t events = 0;
    int inside = 1;
    while (true) {
        const double flight = st > 0 ? tau / st * world_per_mm : 1e30;  // world units
        const float t_max = float(std::min(flight, 1e30));
        auto h = geometry_.intersect_object(object, glm::vec3(pos), glm::vec3(dir), t_min, t_max);
        if (h && int64_t(h->triangle) == last_triangle)
            h = geometry_.intersect_object(object, glm::vec3(pos), glm::vec3(dir), h->t + t_skip, t_max);
        if (!h) {  // collision inside
            pos += dir * flight;
            t_min = 0.0f;
            last_triangle = -1;
            if (++events > kMaxEvents) {
                ++c.truncated;
                break;
            }
            if (!sss::mc::capture_and_roulette(w, ss / st, rng)) {
                ++c.absorbed;
                break;
            }
            sss::mc::scatter(dir.x, dir.y, dir.z, sss::mc::sample_hg(0.0, rng.uniform()), rng.uniform());
            tau = rng.optical_depth();
            // Now and then: is the photon still inside? A ray from inside a closed surface hits it
            // in every direction; none means the walk slipped out through a crack of the mesh.
            if (events % kInsideCheckEvery == 0 &&
                !geometry_.intersect_object(object, glm::vec3(pos), glm::vec3(dir))) {
                ++c.leaked;
                c.leaked_power[channel] += power * w;
                break;
            }
            continue;
        }
        // A face: the optical depth left carries on across it (or after an internal reflection).
        if (st > 0) tau = std::max(0.0, tau - st * double(h->t) / world_per_mm);
        const glm::dvec3 ng(h->geometric_normal);
        const double cos_out = glm::dot(dir, ng);
        // The volume is the union of the mesh's closed parts (overlapping parts are allowed, e.g.
        // the bust's ears buried in its head): `inside` counts the parts the photon is in; faces
        // crossed with inside > 1 join parts of the same medium, index matched.
        if (cos_out <= 0 || inside > 1) {
            inside += cos_out <= 0 ? 1 : -1;
            if (inside > kMaxInside) {  // in more parts than any real overlap: lost through a crack
                ++c.leaked;
                c.leaked_power[channel] += power * w;
                break;
            }
            pos = glm::dvec3(h->position);
            t_min = t_skip;
            last_triangle = h->triangle;
            continue;
        }
        const double s = shading_.material_at(*h).specular_scale;
        const double F = s > 0 ? s * sss::fresnel_dielectric(1.0 / med.eta, cos_out) : 0.0;
        if (F > 0 && rng.uniform() < F) {  // internal reflection (total beyond the critical angle)
            ++c.boundary_reflections;
            dir = glm::normalize(dir - 2.0 * cos_out * ng);
            pos = glm::dvec3(h->position);
            t_min = t_skip;
            last_triangle = h->triangle;
            continue;
        }
        out.exits.push_back({h->position, h->normal, float(power * w), uint8_t(channel), uint16_t(object)});
        ++c.exited;
        c.exit_power[channel] += power * w;
        break;
    }
    c.events += events;
}

void PhotonEstimator::trace_chunk(const Emitter& e, uint64_t chunk, uint64_t photons, ChunkResult& out) const {
    const uint64_t emitter_index = uint64_t(&e - emitters_.data());
    sss::mc::Xoshiro256 rng(options_.seed, (emitter_index << 40) ^ chunk);
    for (uint64_t i = 0; i < photons; ++i) {
        SurfaceHit hit;
        glm::dvec3 dir, weight;
        if (!start_photon(e, rng, hit, dir, weight, out.counters)) continue;
        out.counters.entered_power += weight;
        const glm::dvec3 pos(hit.position);
        for (int ch = 0; ch < 3; ++ch)
            if (weight[ch] > 0) walk(e.object, ch, pos, dir, int64_t(hit.triangle), weight[ch], rng, out);
    }
}

glm::vec3 PhotonEstimator::exitance(const SurfaceHit& x, glm::vec3& standard_error) const {
    standard_error = glm::vec3(0.0f);
    if (x.object < 0 || x.object >= int(media_.size())) return glm::vec3(0.0f);
    // An object without a profile has no subsurface transport: the GPU's local diffuse M = E.
    if (!media_[x.object].traced) return shading_.entering_irradiance(x);
    const Grid& g = grids_[x.object];
    const double r_world = radius_mm_[x.object] / geometry_.mm_per_world_unit(x.object);
    const double r2 = r_world * r_world;
    const double inv_area = 1.0 / (kPi * radius_mm_[x.object] * radius_mm_[x.object]);
    const int64_t cx = g.coord(x.position.x), cy = g.coord(x.position.y), cz = g.coord(x.position.z);
    glm::dvec3 sum(0.0), sum2(0.0);
    for (int64_t dz = -1; dz <= 1; ++dz)
        for (int64_t dy = -1; dy <= 1; ++dy)
            for (int64_t dx = -1; dx <= 1; ++dx) {
                const auto it = g.ranges.find(Grid::key(cx + dx, cy + dy, cz + dz));
                if (it == g.ranges.end()) continue;
                for (uint32_t i = it->second.first; i < it->second.second; ++i) {
                    const ExitPoint& p = g.points[i];
                    const glm::dvec3 d = glm::dvec3(p.position) - glm::dvec3(x.position);
                    if (glm::dot(d, d) > r2 || glm::dot(p.normal, x.normal) <= 0.0f) continue;
                    const double v = double(p.power) * inv_area;
                    sum[p.channel] += v;
                    sum2[p.channel] += v * v;
                }
            }
    standard_error = glm::vec3(glm::sqrt(sum2));
    return glm::vec3(sum);
}

}  // namespace

std::unique_ptr<ExitanceEstimator> make_photon_estimator(const Shading& shading, const PhotonOptions& options) {
    return std::make_unique<PhotonEstimator>(shading, options);
}

}  // namespace reference
