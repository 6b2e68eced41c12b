#include "sss/montecarlo.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <sstream>

#include <tbb/parallel_for.h>

#include "sss/fresnel.h"
#include "sss/mc_sampling.h"

namespace sss {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr uint64_t kChunk = 1024;

struct Tally {
    double R = 0, R2 = 0, T = 0, T2 = 0, events = 0, W_trunc = 0;
    uint64_t truncated = 0;
    std::vector<double> h, h2, a, a2;  // radial and exit-direction histograms
};

std::string num(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
}

}  // namespace

void McOptions::validate() const {
    if (layers.empty()) throw Error("mc: layers: expected at least one layer");
    for (size_t j = 0; j < layers.size(); ++j) {
        const McLayer& L = layers[j];
        const std::string f = "mc: layers[" + std::to_string(j) + "].";
        if (!std::isfinite(L.sigma_s) || L.sigma_s < 0) throw Error(f + "sigma_s: must be finite and non-negative, got " + num(L.sigma_s));
        if (!std::isfinite(L.sigma_a) || L.sigma_a < 0) throw Error(f + "sigma_a: must be finite and non-negative, got " + num(L.sigma_a));
        if (!std::isfinite(L.g) || L.g <= -1 || L.g >= 1) throw Error(f + "g: must be in (-1, 1), got " + num(L.g));
        if (std::isnan(L.thickness_mm) || L.thickness_mm <= 0) throw Error(f + "thickness_mm: must be positive");
        if (!(L.thickness_mm < kInfinity)) {
            if (j + 1 != layers.size()) throw Error(f + "thickness_mm: only the last layer may be semi-infinite");
            if (!(L.sigma_s + L.sigma_a > 0)) throw Error(f + "sigma_t: must be positive in a semi-infinite layer");
        }
    }
    if (!std::isfinite(eta) || eta <= 0) throw Error("mc: eta: must be finite and positive, got " + num(eta));
    if (!std::isfinite(cos_incidence) || cos_incidence <= 0 || cos_incidence > 1)
        throw Error("mc: cos-incidence: must be in (0, 1], got " + num(cos_incidence));
    // Total internal reflection at entry: a beam from the denser outside (eta < 1) at
    // sin(theta_0) > eta does not enter at all (Snell: sin(theta_t) = sin(theta_0)/eta > 1).
    if (eta < 1.0 && 1.0 - cos_incidence * cos_incidence >= eta * eta)
        throw Error("mc: cos-incidence: " + num(cos_incidence) + " is beyond the critical angle for eta = " + num(eta) +
                    " (needs cos-incidence > " + num(std::sqrt(1.0 - eta * eta)) + "): total internal reflection, no light enters");
    if (samples < 1 || samples > kMaxSamples)
        throw Error("mc: samples: must be in [1, " + std::to_string(kMaxSamples) + "], got " + std::to_string(samples));
    if (angle_bins < 1 || angle_bins > 1000) throw Error("mc: angle_bins: must be in [1, 1000]");
    if (max_events < 1) throw Error("mc: max_events: must be at least 1");
    if (bins < 1 || bins > 100000) throw Error("mc: bins: must be in [1, 100000]");
    if (!std::isfinite(r_min_mm) || r_min_mm < 0) throw Error("mc: r_min: must be finite and non-negative");
    if (!std::isfinite(r_max_mm) || r_max_mm < 0) throw Error("mc: r_max: must be finite and non-negative");
}

McOptions half_space(double sigma_s, double sigma_a, double g, double eta) {
    McOptions o;
    o.layers.push_back({sigma_s, sigma_a, g, kInfinity});
    o.eta = eta;
    return o;
}

McResult run_monte_carlo(const McOptions& opt) {
    opt.validate();
    const auto t0 = std::chrono::steady_clock::now();
    const size_t nl = opt.layers.size();
    std::vector<double> top(nl + 1, 0.0);  // interface depths
    for (size_t j = 0; j < nl; ++j) top[j + 1] = top[j] + opt.layers[j].thickness_mm;
    const double bottom = top[nl];

    // Radial bins: scale from the top layer's reduced transport mean free path and sigma_tr.
    const McLayer& L0 = opt.layers[0];
    const double st0 = L0.sigma_s * (1.0 - L0.g) + L0.sigma_a;
    const double mfp = st0 > 0 ? 1.0 / st0 : 1.0;
    double r_min = opt.r_min_mm > 0 ? opt.r_min_mm : 0.01 * mfp;
    double r_max = opt.r_max_mm;
    if (!(r_max > 0)) {
        double s_tr_min = kInfinity;
        for (const auto& L : opt.layers) {
            const double st = L.sigma_s * (1.0 - L.g) + L.sigma_a;
            s_tr_min = std::min(s_tr_min, std::sqrt(3.0 * L.sigma_a * st));
        }
        r_max = s_tr_min > 0 ? std::min(12.0 / s_tr_min + 10.0 * mfp, 1e4 * mfp) : 1e3 * mfp;
    }
    if (r_max <= r_min) r_max = 10 * r_min;
    McResult res;
    res.edges.resize(opt.bins + 1);
    res.edges[0] = 0;
    for (int b = 1; b <= opt.bins; ++b)
        res.edges[b] = opt.bins == 1 ? r_max : r_min * std::pow(r_max / r_min, double(b - 1) / (opt.bins - 1));
    const double log_ratio = opt.bins > 1 ? std::log(r_max / r_min) / (opt.bins - 1) : 1.0;

    // Entry: Snell refraction of the collimated beam.
    const double mu0 = opt.cos_incidence;
    res.specular_reflectance = fresnel_dielectric(opt.eta, mu0);
    const double sin_t = std::sqrt(1.0 - mu0 * mu0) / opt.eta;
    const double cos_t0 = std::sqrt(std::max(0.0, 1.0 - sin_t * sin_t));
    const double eta_out = 1.0 / opt.eta;  // relative index seen from inside, for internal reflection
    const bool matched = opt.eta == 1.0;

    const uint64_t chunks = (opt.samples + kChunk - 1) / kChunk;
    std::vector<Tally> tallies(chunks);
    tbb::parallel_for(uint64_t(0), chunks, [&](uint64_t ch) {
        Tally& t = tallies[ch];
        t.h.assign(opt.bins, 0.0);
        t.h2.assign(opt.bins, 0.0);
        t.a.assign(opt.angle_bins, 0.0);
        t.a2.assign(opt.angle_bins, 0.0);
        mc::Xoshiro256 rng(opt.seed, ch);
        const uint64_t n0 = ch * kChunk, n1 = std::min(opt.samples, n0 + kChunk);
        for (uint64_t n = n0; n < n1; ++n) {
            double x = 0, y = 0, z = 0, dx = sin_t, dy = 0, dz = cos_t0, w = 1.0;
            size_t layer = 0;
            uint64_t events = 0;
            double tau = rng.optical_depth();  // optical depth to the next collision
            while (true) {
                const McLayer& L = opt.layers[layer];
                const double st = L.sigma_s + L.sigma_a;
                // Distance to the layer boundary along the direction.
                double tb = kInfinity;
                if (dz > 0) tb = (top[layer + 1] - z) / dz;
                else if (dz < 0) tb = (top[layer] - z) / dz;
                const double tc = st > 0 ? tau / st : kInfinity;
                if (tc < tb) {  // collision inside the layer
                    x += dx * tc;
                    y += dy * tc;
                    z += dz * tc;
                    w *= L.sigma_s / st;  // implicit capture
                    if (++events > opt.max_events) {  // stopped: weight accounted after the loop
                        ++t.truncated;
                        t.W_trunc += w;
                        break;
                    }
                    if (!mc::capture_and_roulette(w, 1.0, rng)) break;  // captured above: roulette only
                    mc::scatter(dx, dy, dz, mc::sample_hg(L.g, rng.uniform()), rng.uniform());
                    tau = rng.optical_depth();
                    continue;
                }
                // Reach the boundary.
                x += dx * tb;
                y += dy * tb;
                if (st > 0) tau -= st * tb;
                const bool up = dz < 0;
                if (up && layer == 0) {
                    z = 0;
                    const double F = matched ? 0.0 : fresnel_dielectric(eta_out, -dz);
                    if (F > 0 && rng.uniform() < F) {
                        dz = -dz;
                        continue;
                    }
                    const double r = std::sqrt(x * x + y * y);
                    t.R += w;
                    t.R2 += w * w;
                    int b = 0;  // bin b >= 1 covers [edges[b], edges[b+1]) = r_min ratio^{b-1} ...
                    if (opt.bins == 1) b = r < r_max ? 0 : 1;
                    else if (r >= r_min) b = int(std::min(1.0 + std::floor(std::log(r / r_min) / log_ratio), 1e9));
                    if (b < opt.bins) {
                        t.h[b] += w;
                        t.h2[b] += w * w;
                    }
                    // Exit direction outside: Snell, sin(theta_o) = eta sin(theta_i).
                    const double mu_o = matched ? -dz : std::sqrt(std::max(0.0, 1.0 - opt.eta * opt.eta * (1.0 - dz * dz)));
                    const int ab = std::min(opt.angle_bins - 1, int(mu_o * opt.angle_bins));
                    t.a[ab] += w;
                    t.a2[ab] += w * w;
                    break;
                }
                if (!up && layer + 1 == nl) {  // bottom of a finite slab
                    z = bottom;
                    const double F = matched ? 0.0 : fresnel_dielectric(eta_out, dz);
                    if (F > 0 && rng.uniform() < F) {
                        dz = -dz;
                        continue;
                    }
                    t.T += w;
                    t.T2 += w * w;
                    break;
                }
                // Index-matched internal interface: continue into the neighbouring layer.
                if (up) {
                    z = top[layer];
                    --layer;
                } else {
                    z = top[layer + 1];
                    ++layer;
                }
            }
            t.events += double(events);
        }
    });

    // Ordered reduction (deterministic).
    double R = 0, R2 = 0, T = 0, T2 = 0, ev = 0, W_trunc = 0;
    std::vector<double> h(opt.bins, 0.0), h2(opt.bins, 0.0), a(opt.angle_bins, 0.0), a2(opt.angle_bins, 0.0);
    for (const Tally& t : tallies) {
        R += t.R;
        R2 += t.R2;
        T += t.T;
        T2 += t.T2;
        ev += t.events;
        res.truncated += t.truncated;
        W_trunc += t.W_trunc;
        for (int b = 0; b < opt.bins; ++b) {
            h[b] += t.h[b];
            h2[b] += t.h2[b];
        }
        for (int b = 0; b < opt.angle_bins; ++b) {
            a[b] += t.a[b];
            a2[b] += t.a2[b];
        }
    }
    const double N = double(opt.samples);
    auto mean_se = [N](double s, double s2, double& mean, double& se) {
        mean = s / N;
        const double var = N > 1 ? std::max(0.0, (s2 / N - mean * mean)) / (N - 1) : 0.0;
        se = std::sqrt(var);
    };
    mean_se(R, R2, res.total_reflectance, res.standard_error);
    mean_se(T, T2, res.transmittance, res.transmittance_error);
    // Photons stopped by the event cap (see McResult::truncated_weight).
    res.truncated_weight = W_trunc / N;
    if (res.truncated_weight > 0) {
        bool conservative = !(bottom < kInfinity);
        for (const auto& L : opt.layers) conservative = conservative && L.sigma_a == 0.0;
        if (conservative) {
            res.total_reflectance += res.truncated_weight;  // a recurrent walk without loss: all of it returns
        } else {
            const double half = 0.5 * res.truncated_weight;
            res.total_reflectance += half;
            res.standard_error = std::hypot(res.standard_error, half);
            if (bottom < kInfinity) {
                res.transmittance += half;
                res.transmittance_error = std::hypot(res.transmittance_error, half);
            }
        }
    }
    // Exit-direction bins: average radiance per unit exitance, L/M = (W_j/W) / (pi dmu^2_j).
    res.exit_radiance.assign(opt.angle_bins, 0.0);
    res.exit_radiance_error.assign(opt.angle_bins, 0.0);
    if (R > 0)
        for (int b = 0; b < opt.angle_bins; ++b) {
            const double lo = double(b) / opt.angle_bins, hi = double(b + 1) / opt.angle_bins;
            double m, se;
            mean_se(a[b], a2[b], m, se);
            const double norm = (R / N) * kPi * (hi * hi - lo * lo);
            res.exit_radiance[b] = m / norm;
            res.exit_radiance_error[b] = se / norm;
        }
    res.profile.resize(opt.bins);
    res.profile_error.resize(opt.bins);
    for (int b = 0; b < opt.bins; ++b) {
        const double area = kPi * (res.edges[b + 1] * res.edges[b + 1] - res.edges[b] * res.edges[b]);
        double m, se;
        mean_se(h[b], h2[b], m, se);
        res.profile[b] = m / area;
        res.profile_error[b] = se / area;
    }
    res.samples = opt.samples;
    res.mean_events = ev / N;
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    res.samples_per_second = res.seconds > 0 ? N / res.seconds : 0;
    return res;
}

}  // namespace sss
