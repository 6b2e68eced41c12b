#include "sss/model.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sss/media.h"

namespace sss {

ModelKind parse_model_kind(const std::string& n) {
    if (n == "dipole") return ModelKind::Dipole;
    if (n == "burley") return ModelKind::Burley;
    if (n == "multipole") return ModelKind::Multipole;
    if (n == "mc") return ModelKind::MonteCarlo;
    throw Error("model: unknown model '" + n + "' (dipole, burley, multipole, mc)");
}

std::string model_name(ModelKind k) {
    switch (k) {
        case ModelKind::Dipole: return "dipole";
        case ModelKind::Burley: return "burley";
        case ModelKind::Multipole: return "multipole";
        case ModelKind::MonteCarlo: return "mc";
        case ModelKind::Layered: return "multipole-layers";
        case ModelKind::Gaussians: return "gaussians";
    }
    return "?";
}

void MaterialSpec::validate() const {
    if (model == ModelKind::Gaussians) {
        if (gaussians.gaussians.empty()) throw Error("gaussians: empty target");
        return;
    }
    if (model == ModelKind::Layered || (model == ModelKind::MonteCarlo && !stack.layers.empty())) {
        stack.validate();
        return;
    }
    check_coefficients(sigma_s_prime, "sigma-s-prime");
    check_coefficients(sigma_a, "sigma-a");
    for (int c = 0; c < 3; ++c)
        if (!(sigma_s_prime[c] + sigma_a[c] > 0))
            throw Error("sigma-s-prime: sigma_s' + sigma_a must be positive (channel " + std::to_string(c) + ")");
    if (!std::isfinite(eta) || eta <= 0) throw Error("eta: must be finite and positive");
    if (std::isnan(thickness_mm) || thickness_mm <= 0) throw Error("thickness: must be positive");
    for (int c = 0; c < 3; ++c) validate_optical(sigma_s_prime[c], sigma_a[c], eta, "");
}

namespace {

// Reflectance concentrated at r = 0 that the real-space samples do not carry (the uncollided
// beam reflected by the bottom face of a finite slab, a delta at the entry point).
Rgb delta_reflectance(const MaterialSpec& m) {
    Rgb d{0, 0, 0};
    if (m.model == ModelKind::Multipole)
        for (int c = 0; c < 3; ++c) d[c] = Slab(m.sigma_s_prime[c], m.sigma_a[c], m.thickness_mm, m.eta, m.eta).ballistic_R;
    if (m.model == ModelKind::Layered) d = stack_ballistic_R(m.stack);
    return d;
}

// Length scales (mm) bracketing the profile, over the three channels.
void scales(const MaterialSpec& m, double& lo, double& hi) {
    lo = kInfinity;
    hi = 0;
    if (m.model == ModelKind::Gaussians) {
        for (const auto& g : m.gaussians.gaussians) {
            lo = std::min(lo, std::sqrt(g.variance_mm2));
            hi = std::max(hi, 8.0 * std::sqrt(g.variance_mm2));
        }
        return;
    }
    if (m.model == ModelKind::Layered || (m.model == ModelKind::MonteCarlo && !m.stack.layers.empty())) {
        for (int c = 0; c < 3; ++c) {
            double depth = 0;
            for (const auto& L : m.stack.layers) {
                const double st = L.sigma_s_prime[c] + L.sigma_a[c];
                lo = std::min(lo, std::min(1.0 / st, L.thickness_mm));
                const double str = std::sqrt(3.0 * L.sigma_a[c] * st);
                const double reach = str > 0 ? 30.0 / str : 1e4 / st;
                hi = std::max(hi, std::min(reach, 1e4 / st) + (L.thickness_mm < kInfinity ? depth : 0));
                if (L.thickness_mm < kInfinity) depth += L.thickness_mm;
            }
        }
        hi = std::max(hi, 10 * lo);
        return;
    }
    for (int c = 0; c < 3; ++c) {
        const Dipole d(m.sigma_s_prime[c], m.sigma_a[c], m.eta);
        lo = std::min(lo, m.model == ModelKind::Burley ? Burley(m.sigma_s_prime[c], m.sigma_a[c]).d : d.z_r);
        if (m.model == ModelKind::Multipole && m.thickness_mm < kInfinity) lo = std::min(lo, m.thickness_mm);
        hi = std::max(hi, d.length_scale_max());
    }
}

}  // namespace

std::vector<Rgb> evaluate_model(const MaterialSpec& m, const std::vector<double>& radii) {
    m.validate();
    std::vector<Rgb> out(radii.size(), Rgb{0, 0, 0});
    switch (m.model) {
        case ModelKind::Dipole:
            for (int c = 0; c < 3; ++c) {
                const Dipole d(m.sigma_s_prime[c], m.sigma_a[c], m.eta);
                for (size_t i = 0; i < radii.size(); ++i) out[i][c] = d.R(radii[i]);
            }
            break;
        case ModelKind::Burley:
            for (int c = 0; c < 3; ++c) {
                const Burley b(m.sigma_s_prime[c], m.sigma_a[c]);
                for (size_t i = 0; i < radii.size(); ++i) out[i][c] = b.R(radii[i]);
            }
            break;
        case ModelKind::Multipole:
            for (int c = 0; c < 3; ++c) {
                const Slab s(m.sigma_s_prime[c], m.sigma_a[c], m.thickness_mm, m.eta, m.eta);
                for (size_t i = 0; i < radii.size(); ++i) out[i][c] = s.R(radii[i]);
            }
            break;
        case ModelKind::Layered:
            for (int c = 0; c < 3; ++c) {
                const auto v = stack_R(m.stack, c, radii);
                for (size_t i = 0; i < radii.size(); ++i) out[i][c] = v[i];
            }
            break;
        case ModelKind::Gaussians:
            for (size_t i = 0; i < radii.size(); ++i) out[i] = m.gaussians.evaluate(radii[i]);
            break;
        case ModelKind::MonteCarlo: {
            // Piecewise-constant histogram lookup.
            const auto mc = run_material_mc(m);
            for (int c = 0; c < 3; ++c)
                for (size_t i = 0; i < radii.size(); ++i) {
                    const auto& e = mc[c].edges;
                    const auto it = std::upper_bound(e.begin(), e.end(), radii[i]);
                    const size_t b = size_t(it - e.begin());
                    out[i][c] = (b >= 1 && b < e.size()) ? mc[c].profile[b - 1] : 0.0;
                }
            break;
        }
    }
    return out;
}

Rgb model_total_reflectance(const MaterialSpec& m) {
    m.validate();
    Rgb t{0, 0, 0};
    switch (m.model) {
        case ModelKind::Dipole:
            for (int c = 0; c < 3; ++c) t[c] = Dipole(m.sigma_s_prime[c], m.sigma_a[c], m.eta).total();
            break;
        case ModelKind::Burley:
            for (int c = 0; c < 3; ++c) t[c] = Burley(m.sigma_s_prime[c], m.sigma_a[c]).total();
            break;
        case ModelKind::Multipole:
            for (int c = 0; c < 3; ++c) t[c] = Slab(m.sigma_s_prime[c], m.sigma_a[c], m.thickness_mm, m.eta, m.eta).total_R();
            break;
        case ModelKind::Layered: t = stack_total_R(m.stack); break;
        case ModelKind::Gaussians: t = m.gaussians.weight_sum(); break;
        case ModelKind::MonteCarlo: {
            const auto mc = run_material_mc(m);
            for (int c = 0; c < 3; ++c) t[c] = mc[c].total_reflectance;
            break;
        }
    }
    return t;
}

Rgb model_total_transmittance(const MaterialSpec& m) {
    m.validate();
    Rgb t{0, 0, 0};
    switch (m.model) {
        case ModelKind::Multipole:
            for (int c = 0; c < 3; ++c) t[c] = Slab(m.sigma_s_prime[c], m.sigma_a[c], m.thickness_mm, m.eta, m.eta).total_T();
            break;
        case ModelKind::Layered: t = stack_total_T(m.stack); break;
        case ModelKind::MonteCarlo: {
            const auto mc = run_material_mc(m);
            for (int c = 0; c < 3; ++c) t[c] = mc[c].transmittance;
            break;
        }
        default: break;
    }
    return t;
}

std::vector<Rgb> evaluate_model_transmittance(const MaterialSpec& m, const std::vector<double>& radii) {
    std::vector<Rgb> out;
    if (m.model != ModelKind::Multipole || !(m.thickness_mm < kInfinity)) return out;
    out.assign(radii.size(), Rgb{0, 0, 0});
    for (int c = 0; c < 3; ++c) {
        const Slab s(m.sigma_s_prime[c], m.sigma_a[c], m.thickness_mm, m.eta, m.eta);
        for (size_t i = 0; i < radii.size(); ++i) out[i][c] = s.T(radii[i]);
    }
    return out;
}

std::optional<MaterialSpec> profile_medium(const DiffusionProfile& profile, ModelKind homogeneous_model,
                                           const std::string& where) {
    const nlohmann::json& src = profile.source;
    auto rgb_field = [&](const char* key) {
        if (!src[key].is_array() || src[key].size() != 3)
            throw Error(where + ": source." + key + ": expected [r, g, b] in 1/mm");
        Rgb v{};
        for (int c = 0; c < 3; ++c) {
            if (!src[key][c].is_number()) throw Error(where + ": source." + key + ": expected numbers");
            v[c] = src[key][c].get<double>();
        }
        return v;
    };
    MaterialSpec m;
    m.eta = profile.eta;
    if (!src.is_object()) return std::nullopt;
    if (src.contains("layers")) {
        const nlohmann::json layers = src["layers"].is_object() ? src["layers"] : nlohmann::json{{"layers", src["layers"]}};
        m.stack = parse_layer_file_text(layers.dump(), where + ": source.layers");
        m.model = ModelKind::Layered;
        m.eta = m.stack.layers.front().eta;
    } else if (src.contains("sigma_a") && src.contains("sigma_s_prime")) {
        m.sigma_a = rgb_field("sigma_a");
        m.sigma_s_prime = rgb_field("sigma_s_prime");
        if (src.contains("eta") && src["eta"].is_number()) m.eta = src["eta"].get<double>();
        m.model = homogeneous_model;
    } else {
        return std::nullopt;
    }
    m.validate();
    return m;
}

Rgb slab_transmittance(const MaterialSpec& m, double d) {
    Rgb t{0, 0, 0};
    if (!(d >= 0) || !(d < kInfinity)) return t;
    d = std::max(d, 1e-9);  // d -> 0: the limit, a film that passes all but the Fresnel losses
    if (m.model == ModelKind::Layered) {
        LayerStack cut;
        cut.origin = m.stack.origin;
        double depth = 0;
        for (const Layer& L : m.stack.layers) {
            Layer l = L;
            l.thickness_mm = std::min(L.thickness_mm, d - depth);
            cut.layers.push_back(l);
            depth += l.thickness_mm;
            if (depth >= d) break;
        }
        return stack_total_T(cut);  // diffuse + uncollided
    }
    for (int c = 0; c < 3; ++c) {
        const Slab s(m.sigma_s_prime[c], m.sigma_a[c], d, m.eta, m.eta);
        t[c] = s.total_T();  // T_hat(0): diffuse part plus the uncollided beam
    }
    return t;
}

TransmittanceTable make_transmittance_table(const MaterialSpec& m, const Rgb& R, int entries, double cutoff) {
    if (entries < 2 || entries > 256) throw Error("transmittance: entries must be within 2..256");
    TransmittanceTable table;
    table.cutoff = cutoff;
    // Diffusion transmittance decays like e^{-sigma_tr d} for d >> 1/sigma_t' (a single maximum near
    // a transport mean free path): from the largest d of a doubling search at which T >= cutoff R,
    // bisect towards the first thickness beyond it where T < cutoff R.
    for (int c = 0; c < 3; ++c) {
        auto above = [&](double d) { return slab_transmittance(m, d)[c] >= cutoff * R[c]; };
        double lo = 0, hi = 0;
        for (double d = 1e-3; d <= 1e4; d *= 2)
            if (above(d)) lo = d;
            else if (lo > 0) { hi = d; break; }
        if (lo > 0 && hi == 0) hi = lo = 1e4;  // still above at 10 m: clamp
        while (lo > 0 && hi - lo > 1e-4 * hi) {
            const double mid = 0.5 * (lo + hi);
            (above(mid) ? lo : hi) = mid;
        }
        table.thickness_max_mm[c] = lo;
    }
    for (int c = 0; c < 3; ++c) table.values[c].assign(size_t(entries), 0.0);
    for (int c = 0; c < 3; ++c)
        for (int j = 0; j < entries && table.thickness_max_mm[c] > 0; ++j)
            table.values[c][size_t(j)] = slab_transmittance(m, table.thickness_max_mm[c] * j / (entries - 1))[c];
    table.model = {{"model", m.model == ModelKind::Layered ? "multipole-layers (layer stack cut at d)" : "multipole slab"},
                   {"eta", m.eta},
                   {"part", "total: diffuse + uncollided beam (both leave with the diffuse exit distribution)"},
                   {"citation", "Donner, Jensen, 'Light Diffusion in Multi-Layered Translucent Materials', SIGGRAPH 2005"}};
    table.fit_error = transmittance_table_error(table, m);
    return table;
}

Rgb transmittance_table_error(const TransmittanceTable& table, const MaterialSpec& m) {
    Rgb worst{0, 0, 0};
    for (int c = 0; c < 3; ++c) {
        const size_t n = table.values[c].size();
        const double dmax = table.thickness_max_mm[c];
        if (n < 2 || !(dmax > 0)) continue;
        for (size_t j = 0; j + 1 < n; ++j)
            for (double f : {0.25, 0.5, 0.75}) {
                const double d = dmax * (double(j) + f) / double(n - 1);
                const double exact = slab_transmittance(m, d)[c];
                if (exact <= 0) continue;
                worst[c] = std::max(worst[c], std::abs(table.evaluate(c, d) - exact) / exact);
            }
    }
    return worst;
}

std::array<McResult, 3> run_material_mc(const MaterialSpec& m) {
    std::array<McOptions, 3> opts;
    double r_min = kInfinity, r_max = 0;
    for (int c = 0; c < 3; ++c) {
        McOptions& o = opts[c];
        if (!m.stack.layers.empty()) {
            m.stack.validate();
            o.eta = m.stack.layers[0].eta;
            for (size_t j = 0; j < m.stack.layers.size(); ++j) {
                const auto& L = m.stack.layers[j];
                if (L.eta != o.eta)
                    throw Error(m.stack.origin + ": layers[" + std::to_string(j) +
                                "].eta: the Monte Carlo tracer needs index-matched layers (same eta)");
                o.layers.push_back({L.sigma_s_prime[c], L.sigma_a[c], 0.0, L.thickness_mm});
            }
        } else {
            o = half_space(m.sigma_s_prime[c], m.sigma_a[c], 0.0, m.eta);
            if (m.thickness_mm < kInfinity) o.layers[0].thickness_mm = m.thickness_mm;
        }
        o.samples = m.mc_samples;
        o.seed = m.mc_seed + 7919ull * c;
        o.bins = m.mc_bins;
        // One set of radial bins for the three channels: 0.01 mfp of the top layer up to
        // 12/sigma_tr (+10 mfp) of the least absorbing layer, over all channels.
        const double mfp = 1.0 / (o.layers[0].sigma_s + o.layers[0].sigma_a);
        double s_tr = kInfinity;
        for (const auto& L : o.layers) s_tr = std::min(s_tr, std::sqrt(3.0 * L.sigma_a * (L.sigma_s + L.sigma_a)));
        r_min = std::min(r_min, 0.01 * mfp);
        r_max = std::max(r_max, s_tr > 0 ? std::min(12.0 / s_tr + 10.0 * mfp, 1e4 * mfp) : 1e3 * mfp);
    }
    std::array<McResult, 3> out;
    for (int c = 0; c < 3; ++c) {
        opts[c].r_min_mm = r_min;
        opts[c].r_max_mm = r_max;
        out[c] = run_monte_carlo(opts[c]);
    }
    return out;
}

RadialSamples sample_model(const MaterialSpec& m) {
    m.validate();
    RadialSamples s;
    if (m.model == ModelKind::MonteCarlo) {
        // Common bins for all channels: use the widest automatic range of the three channels.
        const auto mc = run_material_mc(m);
        const auto& e = mc[0].edges;
        for (size_t b = 0; b + 1 < e.size(); ++b) {
            const double a = e[b], bb = e[b + 1];
            s.bin_lo.push_back(a);
            s.bin_hi.push_back(bb);
            s.r.push_back(std::sqrt(0.5 * (a * a + bb * bb)));
            s.metric.push_back(0.5 * (bb * bb - a * a));  // int_a^b r dr
            for (int c = 0; c < 3; ++c) {
                const double v = mc[c].profile[b], se = mc[c].profile_error[b];
                s.value[c].push_back(v);
                // chi-square weight; empty bins (se = 0) get the weight of a one-photon bin
                s.fit_weight[c].push_back(se > 0 ? 1.0 / (se * se) : 0.0);
            }
        }
        for (int c = 0; c < 3; ++c) {
            s.total_reflectance[c] = mc[c].total_reflectance;
            s.energy_standard_error[c] = mc[c].standard_error;
            s.exit_table[c] = mc[c].exit_radiance;
        }
        // Energy rows at the bin edges (exact partial sums of the histogram), then r = infinity.
        Rgb acc{0, 0, 0};
        for (size_t b = 0; b + 1 < e.size(); ++b) {
            s.energy_r.push_back(e[b + 1]);
            for (int c = 0; c < 3; ++c) {
                acc[c] += mc[c].profile[b] * std::numbers::pi * (e[b + 1] * e[b + 1] - e[b] * e[b]);
                s.energy[c].push_back(acc[c]);
            }
        }
        s.energy_r.push_back(kInfinity);
        for (int c = 0; c < 3; ++c) s.energy[c].push_back(s.total_reflectance[c]);
        s.density_weight = 0.01;
        s.variance_min = std::pow(0.5 * e[1], 2);
        s.variance_max = std::pow(e.back() / 2.0, 2);
        return s;
    }
    double lo, hi;
    scales(m, lo, hi);
    std::vector<double> r, w;
    const double r_lo = 1e-3 * lo;
    log_quadrature(r_lo, hi, m.model == ModelKind::Layered ? 3 : 4, r, w);
    const auto vals = evaluate_model(m, r);
    // Trim tails where the metric density r^2 R^2 (log-r measure) is negligible in every channel.
    Rgb peak{0, 0, 0};
    for (size_t i = 0; i < r.size(); ++i)
        for (int c = 0; c < 3; ++c) peak[c] = std::max(peak[c], r[i] * r[i] * vals[i][c] * vals[i][c]);
    size_t first = r.size(), last = 0;
    for (size_t i = 0; i < r.size(); ++i) {
        bool keep = false;
        for (int c = 0; c < 3; ++c)
            if (peak[c] > 0 && r[i] * r[i] * vals[i][c] * vals[i][c] > 1e-16 * peak[c]) keep = true;
        if (keep) {
            first = std::min(first, i);
            last = std::max(last, i);
        }
    }
    if (first > last) {  // all-zero profile
        first = 0;
        last = r.size() - 1;
    }
    // Energy rows at the panel boundaries of the quadrature (8 nodes per panel, uniform in ln r):
    // C(r_p) = C(r_lo) + sum of the Gauss-Legendre integrals of 2 pi r R over the panels below,
    // C(r_lo) ~ pi r_lo^2 R(r_lo) (R is flat or at most ~1/r below r_lo = 1e-3 of the smallest scale).
    {
        Rgb acc{};
        for (int c = 0; c < 3; ++c) acc[c] = std::numbers::pi * r_lo * r_lo * vals[0][c] + delta_reflectance(m)[c];
        const size_t panels = r.size() / 8;
        const double u0 = std::log(r_lo), h = (std::log(hi) - u0) / double(panels);
        for (size_t p = 0; p < panels; ++p) {
            for (size_t q = 8 * p; q < 8 * p + 8; ++q)
                for (int c = 0; c < 3; ++c) acc[c] += 2.0 * std::numbers::pi * w[q] * r[q] * vals[q][c];
            const double rb = std::exp(u0 + double(p + 1) * h);
            if (8 * p + 7 < first || 8 * p > last) continue;  // outside the trimmed range
            s.energy_r.push_back(rb);
            for (int c = 0; c < 3; ++c) s.energy[c].push_back(acc[c]);
        }
    }
    for (size_t i = first; i <= last; ++i) {
        s.r.push_back(r[i]);
        s.metric.push_back(w[i] * r[i]);  // int r f dr
        for (int c = 0; c < 3; ++c) {
            s.value[c].push_back(vals[i][c]);
            s.fit_weight[c].push_back(w[i] * r[i]);
        }
    }
    s.total_reflectance = model_total_reflectance(m);
    s.energy_r.push_back(kInfinity);
    for (int c = 0; c < 3; ++c) s.energy[c].push_back(s.total_reflectance[c]);
    s.variance_min = std::pow(std::max(s.r.front(), r_lo), 2);
    s.variance_max = std::pow(s.r.back() / 2.0, 2);
    if (!(s.variance_max > s.variance_min)) s.variance_max = 4 * s.variance_min;
    return s;
}

}  // namespace sss
