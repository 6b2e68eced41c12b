#include "reference/diffusion_integral.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <numbers>

#include <tbb/parallel_for.h>

#include "reference/medium.h"

namespace reference {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kTableSize = 16384;
constexpr double kTailEnergy = 1e-5;  // fraction of the profile's energy left beyond its cut-off

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

glm::dvec3 rgb(const sss::Rgb& c) { return {c[0], c[1], c[2]}; }

// Smooth split of unity between the near cubature and the far irradiance samples:
// φ = 1 for r ≤ a, cos² taper to 0 at b = 2a.
double near_window(double r, double a) {
    if (r <= a) return 1.0;
    if (r >= 2.0 * a) return 0.0;
    const double c = std::cos(0.5 * kPi * (r - a) / a);
    return c * c;
}

// Radial importance sampling of R(r) w(r) (w: window) over the plane: a tabulated CDF of the
// channel-mixture density p(r) = (1/3) Σ_c R_c(r) w(r) 2πr / T_c, T_c = ∫ R_c w dA.
class RadialSampler {
public:
    RadialSampler(const RadialProfile& profile, double window_a /* <= 0: none */, bool far)
        : profile_(profile), a_(window_a), far_(far) {
        r_max_ = profile.cutoff_mm();
        if (!far && a_ > 0) r_max_ = std::min(r_max_, 2.0 * a_);
        const int n = 8192;
        dr_ = r_max_ / n;
        std::vector<glm::dvec3> f(n + 1);
        for (int i = 0; i <= n; ++i) f[i] = value(i * dr_) * (2.0 * kPi * i * dr_);
        for (int i = 0; i < n; ++i) total_ += 0.5 * (f[i] + f[i + 1]) * dr_;
        cdf_.assign(n + 1, 0.0);
        pdf_.assign(n + 1, 0.0);
        for (int i = 0; i <= n; ++i)
            for (int c = 0; c < 3; ++c)
                if (total_[c] > 0) pdf_[i] += f[i][c] / total_[c] / 3.0;
        for (int i = 0; i < n; ++i) cdf_[i + 1] = cdf_[i] + 0.5 * (pdf_[i] + pdf_[i + 1]) * dr_;
        const double norm = cdf_.back();
        if (norm > 0) {
            for (double& c : cdf_) c /= norm;
            for (double& p : pdf_) p /= norm;
        }
    }
    glm::dvec3 value(double r) const {
        if (r >= r_max_) return glm::dvec3(0);
        if (a_ <= 0) return profile_(r);
        const double w = near_window(r, a_);
        return profile_(r) * (far_ ? 1.0 - w : w);
    }
    // Radius with the density p(r) (1/mm), from u in [0, 1).
    double sample(double u) const {
        const size_t i = std::min(size_t(std::upper_bound(cdf_.begin(), cdf_.end(), u) - cdf_.begin()), cdf_.size() - 1);
        const size_t j = i == 0 ? 0 : i - 1;
        const double span = cdf_[j + 1] - cdf_[j];
        const double t = span > 0 ? (u - cdf_[j]) / span : 0.5;
        return (double(j) + std::clamp(t, 0.0, 1.0)) * dr_;
    }
    // Plane density of the sampled point at plane radius r: p(r) / (2πr), 1/mm².
    double plane_pdf(double r) const {
        if (r >= r_max_ || r <= 0) return r <= 0 ? pdf_[1] / (2.0 * kPi * dr_) : 0.0;
        const double x = r / dr_;
        const size_t i = std::min(size_t(x), pdf_.size() - 2);
        const double t = x - double(i);
        return ((1 - t) * pdf_[i] + t * pdf_[i + 1]) / (2.0 * kPi * r);
    }
    double r_max() const { return r_max_; }
    glm::dvec3 total() const { return total_; }  // ∫ R w dA per channel

private:
    const RadialProfile& profile_;
    double a_, r_max_ = 0, dr_ = 0;
    bool far_;
    std::vector<double> cdf_, pdf_;
    glm::dvec3 total_{0};
};

// ∫ R w E dA around x_o by probe-ray sampling (pbrt-v4 BSSRDF probe rays): a radius from the
// sampler and an angle give a point in the plane through x_o normal to an axis (n, t, b); the probe
// segment through the sphere of radius r_max finds every crossing of the object's surface. The axes get fixed shares of the samples (c = 1/2, 1/4, 1/4), so with the
// balance heuristic every sample's value is f(x_i) / Σ_b c_b p_b(x_i) [Veach 1997, eq. 9.13];
// within an axis the radius is stratified in its CDF and the angle by the golden ratio.
// The standard error pairs neighbouring strata (a conservative estimate for stratified sampling).
glm::dvec3 probe_integral(const Shading& shading, const RadialSampler& sampler, const SurfaceHit& xo, int samples,
                          double tangent_share, uint64_t seed, uint64_t pixel_key, glm::dvec3& standard_error) {
    const SceneGeometry& geo = shading.geometry();
    const double mm = geo.mm_per_world_unit(xo.object);
    const glm::dvec3 n = glm::normalize(glm::dvec3(xo.normal));
    const glm::dvec3 tseed = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    const glm::dvec3 t = glm::normalize(glm::cross(n, tseed)), b = glm::cross(n, t);
    const glm::dvec3 axes[3] = {n, t, b};
    const double axis_share[3] = {1.0 - 2.0 * tangent_share, tangent_share, tangent_share};
    const glm::dvec3 po(xo.position);
    const double r_max = sampler.r_max();
    constexpr double kGolden = 0.6180339887498949;
    glm::dvec3 total(0), variance(0);
    for (int axis = 0; axis < 3; ++axis) {
        if (axis_share[axis] <= 0) continue;
        const int na = std::max(1, int(std::lround(samples * axis_share[axis])));
        const glm::dvec3& A = axes[axis];
        const glm::dvec3& U = axes[(axis + 1) % 3];
        const glm::dvec3& V = axes[(axis + 2) % 3];
        glm::dvec3 sum(0), prev(0);
        // One random rotation of the golden-ratio angles per pixel and axis (Cranley-Patterson).
        const double rotation = hash_uniform(seed, pixel_key * 3 + uint64_t(axis), 15);
        for (int k = 0; k < na; ++k) {
            const uint64_t idx = (pixel_key * 1315423911ull + uint64_t(k)) * 3 + uint64_t(axis);
            const double r = sampler.sample((k + hash_uniform(seed, idx, 12)) / na);
            const double phi = 2.0 * kPi * std::fmod(k * kGolden + rotation, 1.0);
            const double l = std::sqrt(std::max(r_max * r_max - r * r, 0.0));
            const glm::dvec3 q = po + (U * std::cos(phi) + V * std::sin(phi)) * (r / mm);
            // Every crossing of the probe segment q + A l .. q - A l with the object.
            SurfaceHit hits[16];
            int nh = 0;
            const glm::vec3 origin(q + A * (l / mm));
            const glm::vec3 dir(-A);
            float t_min = 0.0f;
            const float t_end = float(2.0 * l / mm);
            while (nh < 16) {
                auto h = geo.intersect_object(xo.object, origin, dir, t_min, t_end);
                if (!h) break;
                hits[nh++] = *h;
                t_min = h->t + 4.0f * geo.ray_epsilon();
            }
            // Every crossing counts, each with its own balance-heuristic density Σ_b c_b p_b(x_j):
            // a point is produced by technique b with expected count c_b p_b (plane density times
            // |n_j · b|), so the sum is unbiased (choosing one crossing and dividing by their
            // number, as pbrt-v3 does, is not when the axes see different numbers of crossings).
            glm::dvec3 v(0);
            for (int j = 0; j < nh; ++j) {
                const SurfaceHit& xi = hits[j];
                const glm::dvec3 d = (glm::dvec3(xi.position) - po) * mm;
                const glm::dvec3 f = sampler.value(glm::length(d));
                if (f == glm::dvec3(0)) continue;
                const glm::dvec3 ng(xi.geometric_normal);
                double pdf = 0;
                for (int c = 0; c < 3; ++c) {
                    const double along = glm::dot(d, axes[c]);
                    const double rc = std::sqrt(std::max(glm::dot(d, d) - along * along, 0.0));
                    pdf += axis_share[c] * sampler.plane_pdf(rc) * std::abs(glm::dot(ng, axes[c]));
                }
                if (pdf > 0) v += f * glm::dvec3(shading.entering_irradiance(xi)) / pdf;
            }
            sum += v;
            if (k % 2 == 1) variance += (v - prev) * (v - prev) * (axis_share[axis] / na) * (axis_share[axis] / na);
            prev = v;
        }
        total += axis_share[axis] * sum / double(na);
    }
    standard_error = glm::sqrt(variance);
    return total;
}

// Area-weighted irradiance samples of one object in an octree [Jensen & Buhler 2002, §4].
struct Octree {
    struct Node {
        glm::dvec3 lo, hi, centroid;   // world units
        glm::dvec3 power{0};           // Σ E_i A_i
        double area = 0;               // Σ A_i, mm²
        double radius = 0;             // centroid to farthest bbox corner, world units
        uint32_t first = 0, count = 0; // points (leaves)
        int32_t child[8];
        bool leaf = true;
    };
    std::vector<Node> nodes;
    std::vector<glm::dvec3> pos;
    std::vector<glm::dvec3> power;  // E_i A_i
    std::vector<double> area;

    void build(std::vector<uint32_t>& idx, const std::vector<SurfacePoint>& pts, const std::vector<glm::dvec3>& E) {
        std::vector<uint32_t> order;
        order.reserve(idx.size());
        nodes.reserve(2 * idx.size() / 4 + 16);
        build_node(idx, 0, idx.size(), pts, E, order, 0);
        // Points stored in leaf order.
        pos.resize(order.size());
        power.resize(order.size());
        area.resize(order.size());
        for (size_t i = 0; i < order.size(); ++i) {
            pos[i] = glm::dvec3(pts[order[i]].hit.position);
            area[i] = pts[order[i]].area_mm2;
            power[i] = E[order[i]] * area[i];
        }
    }

    int build_node(std::vector<uint32_t>& idx, size_t begin, size_t end, const std::vector<SurfacePoint>& pts,
                   const std::vector<glm::dvec3>& E, std::vector<uint32_t>& order, int depth) {
        const int id = int(nodes.size());
        nodes.push_back(Node{});
        Node nd;
        nd.lo = glm::dvec3(1e300), nd.hi = glm::dvec3(-1e300);
        glm::dvec3 c(0);
        for (size_t i = begin; i < end; ++i) {
            const glm::dvec3 p(pts[idx[i]].hit.position);
            nd.lo = glm::min(nd.lo, p), nd.hi = glm::max(nd.hi, p);
            nd.area += pts[idx[i]].area_mm2;
            nd.power += E[idx[i]] * pts[idx[i]].area_mm2;
            c += p * pts[idx[i]].area_mm2;
        }
        nd.centroid = nd.area > 0 ? c / nd.area : 0.5 * (nd.lo + nd.hi);
        for (int k = 0; k < 8; ++k) {
            const glm::dvec3 corner((k & 1) ? nd.hi.x : nd.lo.x, (k & 2) ? nd.hi.y : nd.lo.y, (k & 4) ? nd.hi.z : nd.lo.z);
            nd.radius = std::max(nd.radius, glm::length(corner - nd.centroid));
        }
        for (int& ch : nd.child) ch = -1;
        if (end - begin <= 8 || depth > 40) {
            nd.leaf = true;
            nd.first = uint32_t(order.size());
            nd.count = uint32_t(end - begin);
            for (size_t i = begin; i < end; ++i) order.push_back(idx[i]);
            nodes[id] = nd;
            return id;
        }
        nd.leaf = false;
        const glm::dvec3 mid = 0.5 * (nd.lo + nd.hi);
        // Partition into the 8 octants.
        std::array<std::vector<uint32_t>, 8> part;
        for (size_t i = begin; i < end; ++i) {
            const glm::dvec3 p(pts[idx[i]].hit.position);
            part[(p.x > mid.x) | ((p.y > mid.y) << 1) | ((p.z > mid.z) << 2)].push_back(idx[i]);
        }
        size_t at = begin;
        std::array<std::pair<size_t, size_t>, 8> ranges;
        for (int k = 0; k < 8; ++k) {
            ranges[k] = {at, at + part[k].size()};
            std::copy(part[k].begin(), part[k].end(), idx.begin() + at);
            at += part[k].size();
        }
        nodes[id] = nd;
        for (int k = 0; k < 8; ++k)
            if (ranges[k].second > ranges[k].first) {
                // All points in one octant (coincident points): split by count instead.
                if (ranges[k].second - ranges[k].first == end - begin) {
                    const size_t half = begin + (end - begin) / 2;
                    const int a = build_node(idx, begin, half, pts, E, order, depth + 1);
                    const int b2 = build_node(idx, half, end, pts, E, order, depth + 1);
                    nodes[id].child[0] = a, nodes[id].child[1] = b2;
                    break;
                }
                const int ch = build_node(idx, ranges[k].first, ranges[k].second, pts, E, order, depth + 1);
                nodes[id].child[k] = ch;
            }
        return id;
    }
};

struct ObjectIntegral {
    bool has_profile = false;
    std::unique_ptr<RadialProfile> profile;
    std::unique_ptr<RadialSampler> full, near, far;
    double h_mm = 0;
    size_t samples = 0;
    Octree tree;
    std::vector<glm::dvec3> far_table;  // R(1 − φ) at r = i * far_step (mm)
    double far_step = 1, far_cut = 0;
    glm::dvec3 near_total{0};           // ∫ R φ dA
};

class DiffusionEstimator : public ExitanceEstimator {
public:
    DiffusionEstimator(const Shading& shading, const DiffusionSettings& s) : shading_(shading), settings_(s) {
        const auto t0 = std::chrono::steady_clock::now();
        const SceneGeometry& geo = shading.geometry();
        const auto& objects = geo.scene().objects;
        objects_.resize(objects.size());
        for (size_t oi = 0; oi < objects.size(); ++oi) {
            ObjectIntegral& o = objects_[oi];
            if (!objects[oi].material.profile) continue;
            o.has_profile = true;
            o.profile = std::make_unique<RadialProfile>(
                s.profile_model == sss::ModelKind::Gaussians
                    ? RadialProfile::from_gaussians(*objects[oi].material.profile)
                    : RadialProfile::from_model(medium_of(objects[oi], s.profile_model)));
            if (!s.hierarchical) {  // brute samples the whole profile; hierarchical only its near part
                o.full = std::make_unique<RadialSampler>(*o.profile, 0.0, false);
                continue;
            }
            // Sample spacing: a sixteenth of the profile's widest scale, within the sample budget.
            const double area = geo.surface_area_mm2(int(oi));
            double h = s.sample_spacing_mm;
            if (h <= 0) h = std::max(o.profile->scales_mm().back() / 16.0, std::sqrt(area / double(s.max_surface_samples)));
            o.h_mm = h;
            o.near = std::make_unique<RadialSampler>(*o.profile, 2.0 * h, false);
            o.far = std::make_unique<RadialSampler>(*o.profile, 2.0 * h, true);
            o.near_total = o.near->total();
            o.samples = std::min(size_t(std::ceil(area / (h * h))), s.max_surface_samples);
            const std::vector<SurfacePoint> pts = geo.stratified_surface_points(int(oi), o.samples, s.seed + oi);
            o.samples = pts.size();
            std::vector<glm::dvec3> E(pts.size());
            std::atomic<size_t> done{0};
            tbb::parallel_for(tbb::blocked_range<size_t>(0, pts.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
                for (size_t i = r.begin(); i < r.end(); ++i) E[i] = glm::dvec3(shading.entering_irradiance(pts[i].hit));
                const size_t d = done += r.size();
                if (s.progress) s.progress(double(d) / pts.size(), "irradiance samples");
            });
            std::vector<uint32_t> idx(pts.size());
            for (uint32_t i = 0; i < idx.size(); ++i) idx[i] = i;
            o.tree.build(idx, pts, E);
            o.far_cut = o.far->r_max();
            o.far_step = o.far_cut / (kTableSize - 1);
            o.far_table.resize(kTableSize);
            for (int i = 0; i < kTableSize; ++i) o.far_table[i] = o.far->value(i * o.far_step);
        }
        prepare_seconds_ = seconds_since(t0);
    }

    glm::vec3 exitance(const SurfaceHit& xo, glm::vec3& standard_error) const override {
        const ObjectIntegral& o = objects_[xo.object];
        if (!o.has_profile) {
            standard_error = glm::vec3(0);
            return shading_.entering_irradiance(xo);
        }
        const uint64_t key = uint64_t(xo.triangle) * 2654435761ull ^ uint64_t(std::fabs(xo.position.x) * 1e4) ^
                             (uint64_t(std::fabs(xo.position.y) * 1e4) << 20) ^ (uint64_t(std::fabs(xo.position.z) * 1e4) << 40);
        glm::dvec3 se(0);
        if (!settings_.hierarchical) {
            const glm::dvec3 m = probe_integral(shading_, *o.full, xo, settings_.brute_samples, settings_.tangent_share, settings_.seed, key, se);
            standard_error = glm::vec3(se);
            return glm::vec3(m);
        }
        // Far part from the octree; the leaves near x_o also tell whether E is smooth there.
        const double mm = shading_.geometry().mm_per_world_unit(xo.object);
        const glm::dvec3 p(xo.position);
        const double cut = o.far_cut / mm, eps = settings_.epsilon;
        const double near_r = 5.0 * o.h_mm / mm;  // beyond the near window's outer radius 4h
        const glm::dvec3 E0(shading_.entering_irradiance(xo));
        // Irradiance samples within the near window's reach: (offset in mm, luminance).
        thread_local std::vector<glm::dvec4> nearby;
        nearby.clear();
        glm::dvec3 far(0);
        int stack[256];
        int top = 0;
        stack[top++] = 0;
        while (top > 0) {
            const Octree::Node& nd = o.tree.nodes[stack[--top]];
            const glm::dvec3 closest = glm::clamp(p, nd.lo, nd.hi);
            const double dbox = glm::length(closest - p);
            if (dbox > cut) continue;
            const double d = glm::length(nd.centroid - p);
            if (!nd.leaf && dbox > near_r && d > nd.radius && nd.area / ((d * mm) * (d * mm)) < eps) {
                far += lookup(o, d * mm) * nd.power;
                continue;
            }
            if (nd.leaf) {
                for (uint32_t i = nd.first; i < nd.first + nd.count; ++i) {
                    const double r = glm::length(o.tree.pos[i] - p);
                    if (r < near_r) {
                        const glm::dvec3 e = o.tree.power[i] / o.tree.area[i];
                        nearby.emplace_back((o.tree.pos[i] - p) * mm, e.x + e.y + e.z);
                    }
                    if (r * mm < o.far_cut) far += lookup(o, r * mm) * o.tree.power[i];
                }
                continue;
            }
            for (int k = 0; k < 8; ++k)
                if (nd.child[k] >= 0 && top < 255) stack[top++] = nd.child[k];
        }
        // Near part: E(x_o) ∫ R φ dA where E is linear over the window to within 2 % of its value
        // (a linear term integrates to zero against a radial kernel on a plane, and a sphere's cap
        // within chord r has exactly the plane's area π r²), else probe sampling.
        glm::dvec3 nearv;
        if (linear_within(nearby, E0.x + E0.y + E0.z, 0.02)) {
            nearv = E0 * o.near_total;
        } else {
            nearv = probe_integral(shading_, *o.near, xo, settings_.near_samples, settings_.tangent_share, settings_.seed, key, se);
            ++probed_;
        }
        ++queries_;
        standard_error = glm::vec3(se);
        return glm::vec3(nearv + far);
    }

    nlohmann::json stats() const override {
        nlohmann::json j;
        j["method"] = settings_.hierarchical ? "hierarchical" : "brute";
        j["prepare_seconds"] = prepare_seconds_;
        j["profile_model"] = sss::model_name(settings_.profile_model);
        if (settings_.hierarchical) {
            j["epsilon_sr"] = settings_.epsilon;
            j["near_samples_per_pixel"] = settings_.near_samples;
            j["pixels_probed_near"] = probed_.load();
            j["pixels"] = queries_.load();
        } else {
            j["samples_per_pixel"] = settings_.brute_samples;
        }
        nlohmann::json objs = nlohmann::json::array();
        for (size_t oi = 0; oi < objects_.size(); ++oi) {
            const ObjectIntegral& o = objects_[oi];
            if (!o.has_profile) continue;
            objs.push_back({{"object", shading_.geometry().scene().objects[oi].name},
                            {"cutoff_mm", o.profile->cutoff_mm()},
                            {"sample_spacing_mm", o.h_mm},
                            {"irradiance_samples", o.samples},
                            {"octree_nodes", o.tree.nodes.size()}});
        }
        j["objects"] = objs;
        return j;
    }

private:
    // Least-squares fit e = a + g · x over the samples; true when every residual is below tol of
    // the scale (the larger of e(x_o) and the samples' largest value) and there are enough samples.
    static bool linear_within(const std::vector<glm::dvec4>& pts, double e0, double tol) {
        if (pts.size() < 8) return false;
        glm::dmat4 A(0.0);
        glm::dvec4 rhs(0.0);
        double scale = e0;
        for (const glm::dvec4& q : pts) {
            const glm::dvec4 row(1.0, q.x, q.y, q.z);
            A += glm::outerProduct(row, row);
            rhs += row * q.w;
            scale = std::max(scale, q.w);
        }
        if (scale <= 0) return true;  // dark everywhere
        if (std::abs(glm::determinant(A)) < 1e-300) return false;
        const glm::dvec4 c = glm::inverse(A) * rhs;
        for (const glm::dvec4& q : pts)
            if (std::abs(c.x + c.y * q.x + c.z * q.y + c.w * q.z - q.w) > tol * scale) return false;
        return true;
    }

    static glm::dvec3 lookup(const ObjectIntegral& o, double r_mm) {
        const double x = r_mm / o.far_step;
        const size_t i = size_t(x);
        if (i + 1 >= o.far_table.size()) return glm::dvec3(0);
        const double t = x - double(i);
        return (1 - t) * o.far_table[i] + t * o.far_table[i + 1];
    }

    const Shading& shading_;
    DiffusionSettings settings_;
    std::vector<ObjectIntegral> objects_;
    double prepare_seconds_ = 0;
    mutable std::atomic<size_t> probed_{0}, queries_{0};
};

}  // namespace

RadialProfile RadialProfile::from_gaussians(const sss::DiffusionProfile& profile) {
    RadialProfile p;
    double vmax = 0;
    for (const auto& g : profile.gaussians) {
        vmax = std::max(vmax, g.variance_mm2);
        p.scales_mm_.push_back(std::sqrt(g.variance_mm2));
    }
    // A 2-D Gaussian leaves exp(-r²/2v) of its energy beyond r.
    p.cutoff_mm_ = std::sqrt(2.0 * vmax * std::log(1.0 / kTailEnergy));
    p.step_mm_ = p.cutoff_mm_ / (kTableSize - 1);
    p.table_.resize(kTableSize);
    for (int i = 0; i < kTableSize; ++i) p.table_[i] = rgb(profile.evaluate(i * p.step_mm_));
    p.finish();
    return p;
}

RadialProfile RadialProfile::from_model(const sss::MaterialSpec& medium) {
    // Log-spaced samples of the exact model, then the cut-off where the remaining energy is small.
    std::vector<double> radii;
    for (int i = 0; i <= 480; ++i) radii.push_back(1e-4 * std::pow(10.0, 7.0 * i / 480.0));  // 1e-4 .. 1e3 mm
    const std::vector<sss::Rgb> vals = sss::evaluate_model(medium, radii);
    std::vector<double> cum(radii.size(), 0.0);  // energy within r, channel sum
    double total = 0;
    for (size_t i = 1; i < radii.size(); ++i) {
        const double r0 = radii[i - 1], r1 = radii[i];
        double f0 = 0, f1 = 0;
        for (int c = 0; c < 3; ++c) f0 += std::max(vals[i - 1][c], 0.0) * r0, f1 += std::max(vals[i][c], 0.0) * r1;
        total += 0.5 * (f0 + f1) * 2.0 * kPi * (r1 - r0);
        cum[i] = total;
    }
    RadialProfile p;
    p.cutoff_mm_ = radii.back();
    for (size_t i = 0; i < radii.size(); ++i)
        if (total - cum[i] < kTailEnergy * total) {
            p.cutoff_mm_ = radii[i];
            break;
        }
    for (double s = 1e-3; s < p.cutoff_mm_; s *= 4.0) p.scales_mm_.push_back(s);
    p.scales_mm_.push_back(p.cutoff_mm_ / 4.0);
    std::sort(p.scales_mm_.begin(), p.scales_mm_.end());
    p.step_mm_ = p.cutoff_mm_ / (kTableSize - 1);
    p.table_.resize(kTableSize);
    // Log-log interpolation between the model's samples (R is smooth in log r).
    size_t j = 0;
    for (int i = 0; i < kTableSize; ++i) {
        const double r = std::max(i * p.step_mm_, radii.front());
        while (j + 2 < radii.size() && radii[j + 1] < r) ++j;
        const double t = std::clamp((std::log(r) - std::log(radii[j])) / (std::log(radii[j + 1]) - std::log(radii[j])), 0.0, 1.0);
        for (int c = 0; c < 3; ++c) {
            const double a = std::max(vals[j][c], 1e-300), b = std::max(vals[j + 1][c], 1e-300);
            p.table_[i][c] = std::exp((1 - t) * std::log(a) + t * std::log(b));
        }
    }
    p.finish();
    return p;
}

void RadialProfile::finish() {
    total_ = glm::dvec3(0);
    for (int i = 0; i + 1 < kTableSize; ++i) {
        const double r0 = i * step_mm_, r1 = (i + 1) * step_mm_;
        total_ += 0.5 * (table_[i] * r0 + table_[i + 1] * r1) * 2.0 * kPi * step_mm_;
    }
}

glm::dvec3 RadialProfile::operator()(double r) const {
    const double x = r / step_mm_;
    const size_t i = size_t(x);
    if (i + 1 >= table_.size()) return glm::dvec3(0);
    const double t = x - double(i);
    return (1 - t) * table_[i] + t * table_[i + 1];
}

std::unique_ptr<ExitanceEstimator> make_diffusion_estimator(const Shading& shading, const DiffusionSettings& settings) {
    return std::make_unique<DiffusionEstimator>(shading, settings);
}

}  // namespace reference
