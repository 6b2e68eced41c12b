// sss-fit: material parameters -> diffusion profiles -> sum-of-Gaussians JSON ("sss-profile/1").
// Subcommands: fit, profile, mc, report, list. See docs/physics.md for usage and the physics.
#include <CLI/CLI.hpp>

#include "cli/cli.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <sstream>

#include "sss/diffusion.h"
#include "sss/fit.h"
#include "sss/media.h"
#include "sss/model.h"
#include "sss/montecarlo.h"
#include "sss/profile.h"
#include "render/frame_plan.h"

#ifndef SSS_FIT_PLOT_SCRIPT
#define SSS_FIT_PLOT_SCRIPT "plot_profile.py"
#endif

using namespace sss;

namespace {

double parse_number(const std::string& text, const std::string& what) {
    const char* b = text.c_str();
    char* e = nullptr;
    const double v = std::strtod(b, &e);
    if (e == b || *e != '\0') throw Error(what + ": not a number: '" + text + "'");
    return v;
}

std::vector<double> parse_list(const std::string& text, const std::string& what) {
    std::vector<double> out;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) out.push_back(parse_number(item, what));
    if (out.empty()) throw Error(what + ": expected comma-separated numbers");
    return out;
}

Rgb parse_rgb(const std::string& text, const std::string& what) {
    const auto v = parse_list(text, what);
    if (v.size() == 1) return {v[0], v[0], v[0]};
    if (v.size() != 3) throw Error(what + ": expected 1 or 3 comma-separated numbers (r,g,b)");
    return {v[0], v[1], v[2]};
}

// A photon count: a plain decimal integer in [1, kMaxSamples] (no sign, fraction, exponent or
// wrap-around: CLI11's unsigned conversion would turn "-5" into 2^64 - 5).
std::string num_text(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
}

uint64_t parse_samples(const std::string& text, const std::string& what) {
    bool digits = !text.empty() && text.size() <= 20;
    for (char ch : text) digits = digits && ch >= '0' && ch <= '9';
    if (!digits) throw Error(what + ": expected a positive whole number of photons, got '" + text + "'");
    errno = 0;
    const unsigned long long v = std::strtoull(text.c_str(), nullptr, 10);
    if (errno == ERANGE || v < 1 || v > kMaxSamples)
        throw Error(what + ": must be in [1, " + std::to_string(kMaxSamples) + "], got '" + text + "'");
    return v;
}

nlohmann::json rgb_json(const Rgb& v) { return nlohmann::json::array({v[0], v[1], v[2]}); }

// Material options shared by fit / profile / report.
struct MaterialArgs {
    std::string material, mix, sps, sa, ss, g, layers, preset, target;
    std::string eta;
    double concentration = 1.0;
    std::string model = "dipole";
    std::string thickness;
    std::string samples_text;
    uint64_t samples = 200000, seed = 1;
    int bins = 48;

    void add(CLI::App* app, bool with_model = true) {
        app->add_option("--material", material, "medium name (see `sss-fit list`)");
        app->add_option("--mix", mix, "volume-fraction mixture NAME:F,NAME:F (fractions sum to 1)");
        app->add_option("--sigma-s-prime", sps, "reduced scattering r,g,b in 1/mm");
        app->add_option("--sigma-s", ss, "scattering r,g,b in 1/mm (with --g; similarity gives sigma_s')");
        app->add_option("--g", g, "HG mean cosine r,g,b (with --sigma-s)");
        app->add_option("--sigma-a", sa, "absorption r,g,b in 1/mm");
        app->add_option("--layers", layers, "layer file (JSON) for a multi-layer multipole profile");
        app->add_option("--preset", preset, "built-in layer stack: skin3");
        app->add_option("--target-profile", target, "fit a Gaussian-sum profile JSON as the target");
        app->add_option("--eta", eta, "relative index of refraction (default: the medium's, else 1.3)");
        app->add_option("--concentration", concentration, "scale all coefficients (dilution), default 1");
        if (with_model) app->add_option("--model", model, "dipole | burley | multipole | mc");
        app->add_option("--thickness", thickness, "slab thickness in mm for --model multipole / mc");
        app->add_option("--samples", samples_text, "Monte Carlo photons per channel (--model mc, default 200000)");
        app->add_option("--seed", seed, "Monte Carlo seed")->check(cli::NonNegativeInteger);
        app->add_option("--bins", bins, "Monte Carlo radial bins");
    }

    MaterialSpec build(nlohmann::json& source) {
        if (!samples_text.empty()) samples = parse_samples(samples_text, "samples");
        MaterialSpec m;
        int given = !material.empty() + !mix.empty() + (!sps.empty() || !ss.empty()) + !layers.empty() + !preset.empty() + !target.empty();
        if (given == 0) throw Error("material: give one of --material, --mix, --sigma-s-prime/--sigma-a, --layers, --preset, --target-profile");
        if (given > 1) throw Error("material: give only one of --material, --mix, --sigma-s-prime, --layers, --preset, --target-profile");
        m.model = parse_model_kind(model);
        source["model"] = model;
        double default_eta = 1.3;
        if (!layers.empty() || !preset.empty()) {
            m.stack = !layers.empty() ? load_layer_file(layers) : (preset == "skin3" ? skin_three_layer_preset() : throw Error("preset: unknown preset '" + preset + "' (skin3)"));
            if (m.model == ModelKind::Dipole || m.model == ModelKind::Multipole) m.model = ModelKind::Layered;
            else if (m.model != ModelKind::MonteCarlo) throw Error("model: layer stacks use --model multipole or mc");
            source["layers"] = layer_stack_to_json(m.stack);
            if (!layers.empty()) source["layer_file"] = layers;
            else source["preset"] = preset;
            source["model"] = m.model == ModelKind::Layered ? "multipole-layers" : "mc-layers";
            default_eta = m.stack.layers[0].eta;
        } else if (!target.empty()) {
            m.model = ModelKind::Gaussians;
            m.gaussians = load_profile(target);
            source["target_profile"] = target;
            source["model"] = "gaussians";
            default_eta = m.gaussians.eta;
        } else {
            Medium med;
            if (!material.empty()) {
                med = find_medium(material);
                source["material"] = med.name;
                source["citation"] = med.citation;
                if (!med.note.empty()) source["note"] = med.note;
            } else if (!mix.empty()) {
                med = sss::mix(parse_mix(mix));
                source["mix"] = mix;
                source["citation"] = med.citation;
            } else {
                if (sa.empty()) throw Error("sigma-a: required with --sigma-s-prime / --sigma-s");
                med.sigma_a = parse_rgb(sa, "sigma-a");
                check_coefficients(med.sigma_a, "sigma-a");
                if (!sps.empty()) {
                    if (!ss.empty()) throw Error("sigma-s: give --sigma-s-prime or --sigma-s with --g, not both");
                    med.sigma_s_prime = parse_rgb(sps, "sigma-s-prime");
                    check_coefficients(med.sigma_s_prime, "sigma-s-prime");
                } else {
                    if (g.empty()) throw Error("g: required with --sigma-s");
                    const Rgb sv = parse_rgb(ss, "sigma-s");
                    check_coefficients(sv, "sigma-s");
                    med.sigma_s_prime = reduced_scattering(sv, parse_rgb(g, "g"));
                    source["sigma_s"] = rgb_json(sv);
                    source["g"] = rgb_json(parse_rgb(g, "g"));
                }
                med.eta = 1.3;
            }
            if (!std::isfinite(concentration) || concentration < 0) throw Error("concentration: must be finite and non-negative");
            med = scaled(med, concentration);
            for (int c = 0; c < 3; ++c)
                if (!(med.sigma_s_prime[c] + med.sigma_a[c] <= 1e9))  // also inf / NaN
                    throw Error("concentration: " + num_text(concentration) + " makes sigma_t' = " + num_text(med.sigma_s_prime[c] + med.sigma_a[c]) +
                                " /mm, beyond 1e9 /mm (a mean free path below 1e-9 mm)");
            if (concentration != 1.0) source["concentration"] = concentration;
            m.sigma_s_prime = med.sigma_s_prime;
            m.sigma_a = med.sigma_a;
            source["sigma_s_prime"] = rgb_json(m.sigma_s_prime);
            source["sigma_a"] = rgb_json(m.sigma_a);
            source["units"] = "1/mm";
            default_eta = med.eta > 0 ? med.eta : 1.3;
        }
        m.eta = eta.empty() ? default_eta : parse_number(eta, "eta");
        if (!std::isfinite(m.eta) || m.eta <= 0) throw Error("eta: must be finite and positive");
        source["eta"] = m.eta;
        if (!thickness.empty()) {
            m.thickness_mm = parse_number(thickness, "thickness");
            if (!std::isfinite(m.thickness_mm) || m.thickness_mm <= 0) throw Error("thickness: must be finite and positive");
            source["thickness_mm"] = m.thickness_mm;
        }
        if (m.model == ModelKind::MonteCarlo) {
            if (samples < 100) throw Error("samples: need at least 100 photons per channel");
            m.mc_samples = samples;
            m.mc_seed = seed;
            m.mc_bins = bins;
            source["mc"] = {{"samples_per_channel", samples}, {"seed", seed}, {"bins", bins}, {"incidence_cosine", 1.0}};
        }
        m.validate();
        return m;
    }
};

std::string script_path() {
    if (const char* p = std::getenv("SSS_FIT_PLOT_SCRIPT")) return p;
    return SSS_FIT_PLOT_SCRIPT;
}

// Calls the matplotlib helper; never fails the command (prints why it skipped).
void run_plot(const std::string& kind, const std::string& csv, const std::string& png, const std::string& title) {
    const std::string cmd = std::string("'") + SSS_FIT_PYTHON + "' '" + script_path() + "' " + kind + " '" + csv + "' '" + png + "' '" + title + "'";
    const int rc = std::system(cmd.c_str());
    if (rc != 0) std::cerr << "sss-fit: plot skipped (" << png << "): needs python3 with matplotlib (see message above)\n";
    else std::cerr << "sss-fit: wrote " << png << "\n";
}

void write_profile_csv(const std::string& path, const RadialSamples& s, const std::vector<GaussianTerm>& terms) {
    std::ofstream o(path);
    if (!o) throw Error(path + ": cannot write");
    o << "r_mm,R_r,R_g,R_b,G_r,G_g,G_b\n" << std::setprecision(10);
    for (size_t i = 0; i < s.size(); ++i) {
        Rgb g{0, 0, 0};
        for (const auto& t : terms)
            for (int c = 0; c < 3; ++c) g[c] += t.weights[c] * basis_value(s, i, t.variance_mm2);
        o << s.r[i] << "," << s.value[0][i] << "," << s.value[1][i] << "," << s.value[2][i] << "," << g[0] << "," << g[1] << "," << g[2] << "\n";
    }
}

DiffusionProfile to_profile(const FitResult& f, const RadialSamples& s, double eta, const nlohmann::json& source) {
    DiffusionProfile p;
    p.eta = eta;
    p.gaussians = f.terms;
    p.total_reflectance = s.total_reflectance;
    p.fit_error = f.error;
    p.source = source;
    p.exit_table = s.exit_table;
    // Slab transmittance of the fitted medium (thin parts lit from behind), when it has one.
    if (const auto medium = profile_medium(p, ModelKind::Multipole, "fit"))
        p.transmittance = make_transmittance_table(*medium, p.weight_sum());
    return p;
}

// The transmission table's figures against the multipole (sss-fit report, sss-fit transmittance).
void print_transmittance(const TransmittanceTable& t, const MaterialSpec& medium, const Rgb& R) {
    const Rgb err = transmittance_table_error(t, medium);
    std::cout << "Transmission table (" << t.model.value("model", std::string("?")) << ", total (diffuse + uncollided), per unit flux entering the back face; "
              << t.values[0].size() << " entries per channel up to where T < " << t.cutoff * 100 << " % of R):\n"
              << std::setprecision(4) << " reach (mm)        " << t.thickness_max_mm[0] << "  " << t.thickness_max_mm[1] << "  " << t.thickness_max_mm[2]
              << "\n fit error (max relative, linear lookup vs multipole)  " << std::scientific << std::setprecision(2) << err[0] << "  " << err[1]
              << "  " << err[2] << std::defaultfloat << "\n d_mm   T_r        T_g        T_b        T_r/R_r    T_g/R_g    T_b/R_b   (multipole; table)\n";
    for (double d : {0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0}) {
        const Rgb exact = slab_transmittance(medium, d);
        std::cout << " " << std::setw(5) << d << std::scientific << std::setprecision(3);
        for (int c = 0; c < 3; ++c) std::cout << "  " << exact[c];
        for (int c = 0; c < 3; ++c) std::cout << "  " << (R[c] > 0 ? exact[c] / R[c] : 0.0);
        std::cout << "  ;";
        for (int c = 0; c < 3; ++c) std::cout << " " << t.evaluate(c, d);
        std::cout << std::defaultfloat << "\n";
    }
}

int cmd_list() {
    // Column widths from the content, so no entry runs into the next column.
    std::vector<std::array<std::string, 5>> rows{{"key", "table", "sigma_s' (1/mm)", "sigma_a (1/mm)", "eta"}};
    for (const auto& m : all_media()) {
        const char* t = m.table == MediaTable::Jensen2001 ? "Jensen2001" : m.table == MediaTable::Narasimhan2006 ? "Narasimhan2006" : "project";
        std::ostringstream a, b, e;
        a << m.sigma_s_prime[0] << "," << m.sigma_s_prime[1] << "," << m.sigma_s_prime[2];
        b << m.sigma_a[0] << "," << m.sigma_a[1] << "," << m.sigma_a[2];
        e << m.eta;
        rows.push_back({m.key, t, a.str(), b.str(), e.str()});
    }
    std::array<size_t, 5> w{};
    for (const auto& r : rows)
        for (size_t i = 0; i < 5; ++i) w[i] = std::max(w[i], r[i].size());
    for (const auto& r : rows) {
        for (size_t i = 0; i < 4; ++i) std::cout << std::left << std::setw(int(w[i] + 2)) << r[i];
        std::cout << r[4] << "\n";
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"sss-fit: diffusion profiles, Monte Carlo reference and sum-of-Gaussians fits (units: mm, 1/mm)"};
    app.require_subcommand(1);

    // ---- fit
    auto* fit = app.add_subcommand("fit", "fit K Gaussians to a profile and write sss-profile/1 JSON");
    MaterialArgs fa;
    fa.add(fit);
    int K = 0;
    double tolerance = 0;
    std::string out_path, plot_path;
    auto* optK = fit->add_option("--gaussians", K, "number of Gaussians K");
    auto* optT = fit->add_option("--tolerance", tolerance, "smallest K with every channel's e_c <= E");
    optK->excludes(optT);
    fit->add_option("--out", out_path, "output profile JSON")->required();
    fit->add_option("--plot", plot_path, "PNG: profile vs fit (log scale)");

    // ---- profile
    auto* prof = app.add_subcommand("profile", "print R(r) per channel and the total reflectance");
    MaterialArgs pa;
    pa.add(prof);
    std::string radii_text;
    bool json_out = false;
    prof->add_option("--radii", radii_text, "r1,r2,... in mm")->required();
    prof->add_flag("--json", json_out, "JSON output");

    // ---- mc
    auto* mc = app.add_subcommand("mc", "Monte Carlo random walk in a half-space (or slab)");
    std::string mc_albedo, mc_sps, mc_sa, mc_g = "0", mc_thick;
    double mc_eta = 1.0, mc_mu = 1.0;
    uint64_t mc_samples = 100000, mc_seed = 1;
    std::string mc_samples_text;
    bool mc_json = false;
    mc->add_option("--albedo", mc_albedo, "single-scattering albedo (sigma_t = 1/mm)");
    mc->add_option("--sigma-s-prime", mc_sps, "scattering r,g,b in 1/mm (with --g: sigma_s; default g = 0)");
    mc->add_option("--sigma-a", mc_sa, "absorption r,g,b in 1/mm");
    mc->add_option("--g", mc_g, "HG mean cosine");
    mc->add_option("--eta", mc_eta, "relative index of refraction (1 = index matched)");
    mc->add_option("--cos-incidence", mc_mu, "incidence cosine mu0 in (0, 1]");
    mc->add_option("--thickness", mc_thick, "slab thickness in mm (default: half-space)");
    mc->add_option("--samples", mc_samples_text, "photons (default 100000)");
    mc->add_option("--seed", mc_seed, "seed")->check(cli::NonNegativeInteger);
    mc->add_flag("--json", mc_json, "JSON output");

    // ---- report
    auto* rep = app.add_subcommand("report", "fit error and cost for K = 1..8, model errors against Monte Carlo");
    MaterialArgs ra;
    ra.add(rep);
    int kmax = 8;
    std::string rep_csv, rep_plot;
    rep->add_option("--kmax", kmax, "largest K");
    double rep_texel_mm = 0.25;
    uint32_t rep_size = 1024;
    rep->add_option("--texel-mm", rep_texel_mm, "renderer cost: irradiance texel size in mm (default 0.25)");
    rep->add_option("--irradiance-size", rep_size, "renderer cost: irradiance texture size (default 1024)")->check(cli::NonNegativeInteger);
    rep->add_option("--csv", rep_csv, "also write the K table as CSV");
    rep->add_option("--plot", rep_plot, "PNG prefix: <prefix>-profile.png and <prefix>-error.png");

    auto* lst = app.add_subcommand("list", "list the media");

    // ---- transmittance
    auto* trn = app.add_subcommand("transmittance", "add the slab transmittance table of a profile's medium (its source) to the profile");
    std::string trn_in, trn_out;
    int trn_entries = 64;
    trn->add_option("--profile", trn_in, "sss-profile/1 JSON with a medium in its source")->required();
    trn->add_option("--out", trn_out, "output profile (default: print the table only)");
    trn->add_option("--entries", trn_entries, "entries per channel (2..256, default 64)");

    if (const auto rc = cli::parse(app, argc, argv, "sss-fit")) return *rc;

    try {
        if (lst->parsed()) return cmd_list();
        cli::ProgressNotice progress("sss-fit");
        for (const CLI::App* sub : app.get_subcommands()) progress.stage("running '" + sub->get_name() + "'");
        if (trn->parsed()) {
            DiffusionProfile p = load_profile(trn_in);
            const auto medium = profile_medium(p, ModelKind::Multipole, trn_in);
            if (!medium) throw Error(trn_in + ": source: names no medium (sigma_a, sigma_s_prime or layers)");
            p.transmittance = make_transmittance_table(*medium, p.weight_sum(), trn_entries);
            print_transmittance(*p.transmittance, *medium, p.weight_sum());
            if (!trn_out.empty()) {
                save_profile(p, trn_out);
                std::cout << "wrote " << trn_out << "\n";
            }
            return 0;
        }

        if (fit->parsed()) {
            if (optK->count() == 0 && optT->count() == 0) throw Error("gaussians: give --gaussians K or --tolerance E");
            if (optK->count() && (K < 1 || K > kMaxGaussians))
                throw Error("gaussians: K must be in [1, " + std::to_string(kMaxGaussians) + "], got " + std::to_string(K));
            nlohmann::json source;
            const MaterialSpec m = fa.build(source);
            const RadialSamples s = sample_model(m);
            FitResult f = optK->count() ? fit_gaussians(s, K) : fit_gaussians_tolerance(s, tolerance);
            // A fit must keep the light: sum w / R_total >= 0.97 in every channel, else it fails
            // (for a layer stack naming its thinnest layer, whose near-field spike is the usual cause).
            for (int c = 0; c < 3; ++c)
                if (f.energy_ratio[c] < kMinEnergyRatio) {
                    std::ostringstream msg;
                    msg << "gaussians: the K = " << f.terms.size() << " fit keeps " << f.energy_ratio[c] << " of the light in channel " << c
                        << " (needs >= " << kMinEnergyRatio << ")";
                    if (!m.stack.layers.empty()) {
                        size_t thin = 0;
                        for (size_t j = 0; j < m.stack.layers.size(); ++j)
                            if (m.stack.layers[j].thickness_mm < m.stack.layers[thin].thickness_mm) thin = j;
                        msg << "; layers[" << thin << "] '" << m.stack.layers[thin].name << "' (" << m.stack.layers[thin].thickness_mm << " mm) is too thin to fit";
                    }
                    msg << "; try more Gaussians";
                    throw Error(msg.str());
                }
            source["fit"] = {{"gaussians", f.terms.size()},
                             {"objective", "sum_c e_c^2 + E_c,rms^2 (density and energy-within-radius residuals)"},
                             {"metric", "e_c = sqrt(int r (R-G)^2 dr / int r R^2 dr); E_c = max_r |C_fit(r) - C(r)| / R_total, C(r) = energy within r"},
                             {"density_error", rgb_json(f.error)},
                             {"energy_error", rgb_json(f.energy_error)},
                             {"energy_ratio", rgb_json(f.energy_ratio)},
                             {"radii_mm", {s.r.front(), s.r.back()}}, {"samples", s.size()}, {"seconds", f.seconds}};
            if (m.model == ModelKind::MonteCarlo) {
                source["fitted_to"] = "transport: the project's Monte Carlo radial histogram (sss::run_monte_carlo), exit directions tallied";
                source["error_against_transport"] = {{"energy_error", rgb_json(f.energy_error)},
                                                     {"energy_ratio", rgb_json(f.energy_ratio)},
                                                     {"mc_total_reflectance", rgb_json(s.total_reflectance)},
                                                     {"mc_standard_error", rgb_json(s.energy_standard_error)}};
            } else {
                source["fitted_to"] = "the " + model_name(m.model) + " diffusion model (not transport; see docs/physics.md)";
            }
            if (optT->count()) source["fit"]["tolerance"] = tolerance;
            source["tool"] = "sss-fit (skin_sss)";
            const DiffusionProfile p = to_profile(f, s, m.eta, source);
            save_profile(p, out_path);
            std::cout << "wrote " << out_path << ": K = " << f.terms.size() << ", e_c = " << f.error[0] << " " << f.error[1] << " " << f.error[2]
                      << ", energy error E_c = " << f.energy_error[0] << " " << f.energy_error[1] << " " << f.energy_error[2]
                      << ", sum w / R_total = " << f.energy_ratio[0] << " " << f.energy_ratio[1] << " " << f.energy_ratio[2]
                      << ", total reflectance = " << s.total_reflectance[0] << " " << s.total_reflectance[1] << " " << s.total_reflectance[2]
                      << ", fit " << f.seconds << " s\n";
            if (!plot_path.empty()) {
                const std::string csv = plot_path + ".csv";
                write_profile_csv(csv, s, f.terms);
                run_plot("profile", csv, plot_path, fa.material.empty() ? model_name(m.model) : fa.material);
            }
            return 0;
        }

        if (prof->parsed()) {
            nlohmann::json source;
            const MaterialSpec m = pa.build(source);
            const auto radii = parse_list(radii_text, "radii");
            for (double r : radii)
                if (!std::isfinite(r) || r < 0) throw Error("radii: must be finite and non-negative");
            const auto vals = evaluate_model(m, radii);
            const Rgb tot = model_total_reflectance(m);
            const Rgb totT = model_total_transmittance(m);
            const auto tvals = evaluate_model_transmittance(m, radii);  // single multipole slab only
            const bool finite = m.thickness_mm < kInfinity || (!m.stack.layers.empty() && m.stack.layers.back().thickness_mm < kInfinity);
            if (json_out) {
                nlohmann::json j;
                j["model"] = source["model"];
                j["units"] = {{"r", "mm"}, {"R", "1/mm^2"}, {"T", "1/mm^2"}};
                j["radii_mm"] = radii;
                j["R"] = nlohmann::json::array();
                for (const auto& v : vals) j["R"].push_back(rgb_json(v));
                j["total_reflectance"] = rgb_json(tot);
                if (!tvals.empty()) {
                    j["T"] = nlohmann::json::array();
                    for (const auto& v : tvals) j["T"].push_back(rgb_json(v));
                }
                if (finite) j["total_transmittance"] = rgb_json(totT);
                j["source"] = source;
                std::cout << j.dump(2) << "\n";
            } else {
                std::cout << "r_mm,R_r,R_g,R_b" << (tvals.empty() ? "" : ",T_r,T_g,T_b") << "\n" << std::setprecision(10);
                for (size_t i = 0; i < radii.size(); ++i) {
                    std::cout << radii[i] << "," << vals[i][0] << "," << vals[i][1] << "," << vals[i][2];
                    if (!tvals.empty()) std::cout << "," << tvals[i][0] << "," << tvals[i][1] << "," << tvals[i][2];
                    std::cout << "\n";
                }
                std::cout << "total_reflectance," << tot[0] << "," << tot[1] << "," << tot[2] << "\n";
                if (finite) std::cout << "total_transmittance," << totT[0] << "," << totT[1] << "," << totT[2] << "\n";
            }
            return 0;
        }

        if (mc->parsed()) {
            if (!mc_samples_text.empty()) mc_samples = parse_samples(mc_samples_text, "samples");
            std::vector<McOptions> runs;
            const bool scalar = !mc_albedo.empty();
            if (scalar == !mc_sps.empty()) throw Error("mc: give either --albedo A or --sigma-s-prime and --sigma-a");
            const double g = parse_number(mc_g, "g");
            if (scalar) {
                const double a = parse_number(mc_albedo, "albedo");
                if (!std::isfinite(a) || a < 0 || a > 1) throw Error("albedo: must be in [0, 1], got " + mc_albedo);
                runs.push_back(half_space(a, 1.0 - a, g, mc_eta));
            } else {
                if (mc_sa.empty()) throw Error("sigma-a: required with --sigma-s-prime");
                const Rgb s = parse_rgb(mc_sps, "sigma-s-prime"), a = parse_rgb(mc_sa, "sigma-a");
                check_coefficients(s, "sigma-s-prime");
                check_coefficients(a, "sigma-a");
                for (int c = 0; c < 3; ++c) runs.push_back(half_space(s[c], a[c], g, mc_eta));
            }
            for (auto& o : runs) {
                o.cos_incidence = mc_mu;
                o.samples = mc_samples;
                o.seed = mc_seed;
                if (!mc_thick.empty()) {
                    o.layers[0].thickness_mm = parse_number(mc_thick, "thickness");
                    if (!std::isfinite(o.layers[0].thickness_mm)) throw Error("thickness: must be finite");
                }
            }
            std::vector<McResult> res;
            for (auto& o : runs) res.push_back(run_monte_carlo(o));
            nlohmann::json j;
            auto field = [&](auto get) {
                if (scalar) return nlohmann::json(get(res[0]));
                nlohmann::json a = nlohmann::json::array();
                for (const auto& r : res) a.push_back(get(r));
                return a;
            };
            j["total_reflectance"] = field([](const McResult& r) { return r.total_reflectance; });
            j["standard_error"] = field([](const McResult& r) { return r.standard_error; });
            j["transmittance"] = field([](const McResult& r) { return r.transmittance; });
            j["transmittance_error"] = field([](const McResult& r) { return r.transmittance_error; });
            j["specular_reflectance"] = field([](const McResult& r) { return r.specular_reflectance; });
            j["samples"] = mc_samples;
            j["truncated"] = field([](const McResult& r) { return r.truncated; });
            j["seconds"] = field([](const McResult& r) { return r.seconds; });
            j["samples_per_second"] = field([](const McResult& r) { return r.samples_per_second; });
            j["mean_scattering_events"] = field([](const McResult& r) { return r.mean_events; });
            j["seed"] = mc_seed;
            j["eta"] = mc_eta;
            j["cos_incidence"] = mc_mu;
            j["note"] = "total_reflectance: diffuse, per unit power entering the medium (specular reported separately)";
            if (mc_json) std::cout << j.dump(2) << "\n";
            else std::cout << j.dump() << "\n";
            return 0;
        }

        if (rep->parsed()) {
            if (kmax < 1 || kmax > 16) throw Error("kmax: must be in [1, 16]");
            nlohmann::json source;
            const MaterialSpec m = ra.build(source);
            const RadialSamples s = sample_model(m);
            const auto chain = fit_gaussians_chain(s, kmax);
            if (!(rep_texel_mm > 0) || !std::isfinite(rep_texel_mm)) throw Error("texel-mm: must be positive");
            if (rep_size < 16 || rep_size > 8192) throw Error("irradiance-size: must be in [16, 8192]");
            // The renderer's cost of each fit, from the renderer's own frame plan (the same rules
            // skin-capture --explain prints): a flat atlas of rep_size^2 texels of rep_texel_mm.
            auto renderer_cost = [&](const sss::FitResult& f) {
                scene::Scene scene;
                scene::Object o;
                o.name = "report";
                o.material.profile = sss::DiffusionProfile{};
                o.material.profile->gaussians = f.terms;
                scene.objects.push_back(o);
                scene::ObjectStats st;
                st.mm_per_uv_u = st.mm_per_uv_v = rep_texel_mm * rep_size;
                st.uv_coverage = 1;
                st.surface_area_mm2 = st.mm_per_uv_u * st.mm_per_uv_v;
                st.radius = 1;
                render::RenderOptions opt;
                opt.irradiance_size = rep_size;
                const auto plan = render::make_frame_plan(scene, {st}, opt, {});
                int passes = 0;
                double fetches = 0;  // bilinear fetches per irradiance texel, all blur passes
                for (const auto& p : plan.passes)
                    if (p.kind == render::PassKind::BlurU || p.kind == render::PassKind::BlurV) {
                        ++passes;
                        fetches += double(p.taps.size() + 1) * p.width * p.height / (double(rep_size) * rep_size);
                    }
                return std::pair{passes, fetches};
            };
            // Renderer time per fetch from the benchmark data kept in the repository: the floor pass
            // (one texelFetch per texel of a 1024^2 irradiance, lavapipe, docs/bench-render.json).
            double ms_per_fetch_1024 = -1;
            {
                std::ifstream bj(SSS_FIT_BENCH_JSON);
                if (bj) {
                    try {
                        const auto j = nlohmann::json::parse(bj);
                        if (j.contains("floor_copy_ms") && j["floor_copy_ms"].is_number()) ms_per_fetch_1024 = j["floor_copy_ms"].get<double>();
                    } catch (const nlohmann::json::exception&) {
                    }
                }
            }
            const double ms_scale = ms_per_fetch_1024 > 0 ? ms_per_fetch_1024 * double(rep_size) * rep_size / (1024.0 * 1024.0) : -1;

            // Models against Monte Carlo (only for homogeneous media or layer stacks): profile error
            // e_c, energy error E_c (max over the MC bin edges and r = infinity), total R.
            std::ostringstream mcsv;
            double model_energy_error = -1;  // of the fitted model against transport (max over channels)
            std::string model_error_what;
            std::vector<std::string> model_lines;
            Rgb mc_se{0, 0, 0};
            if (m.model != ModelKind::Gaussians) {
                MaterialSpec mcs = m;
                mcs.model = ModelKind::MonteCarlo;
                mcs.mc_samples = ra.samples;
                mcs.mc_seed = ra.seed;
                mcs.mc_bins = ra.bins;
                const RadialSamples ref = sample_model(mcs);
                mc_se = ref.energy_standard_error;
                std::vector<std::pair<std::string, MaterialSpec>> models;
                if (m.stack.layers.empty()) {
                    for (auto k : {ModelKind::Dipole, ModelKind::Burley, ModelKind::Multipole}) {
                        MaterialSpec x = m;
                        x.model = k;
                        models.push_back({model_name(k) + (k == ModelKind::Multipole && !(m.thickness_mm < kInfinity) ? "(semi-inf)" : ""), x});
                    }
                } else {
                    MaterialSpec x = m;
                    x.model = ModelKind::Layered;
                    models.push_back({"multipole-layers", x});
                }
                mcsv << "model,Rd_r,Rd_g,Rd_b,rel_err_Rd_r,rel_err_Rd_g,rel_err_Rd_b,profile_e_r,profile_e_g,profile_e_b,energy_E_r,energy_E_g,energy_E_b\n";
                for (auto& [name, x] : models) {
                    // Model averaged over each MC annulus (4-point Gauss-Legendre in r^2).
                    std::vector<double> rr;
                    static const double gx[2] = {0.3399810435848563, 0.8611363115940526}, gw[2] = {0.6521451548625461, 0.3478548451374538};
                    for (size_t i = 0; i < ref.size(); ++i) {
                        const double a2 = ref.bin_lo[i] * ref.bin_lo[i], b2 = ref.bin_hi[i] * ref.bin_hi[i];
                        for (int q = 0; q < 2; ++q)
                            for (double sg : {-1.0, 1.0}) rr.push_back(std::sqrt(0.5 * (a2 + b2) + sg * 0.5 * (b2 - a2) * gx[q]));
                    }
                    const auto v = evaluate_model(x, rr);
                    const Rgb tot = model_total_reflectance(x);
                    Rgb num{0, 0, 0}, den{0, 0, 0}, rel{}, E{0, 0, 0}, C{0, 0, 0};
                    if (x.model == ModelKind::Multipole && x.thickness_mm < kInfinity)  // the ballistic delta at r = 0
                        for (int c = 0; c < 3; ++c) C[c] = Slab(x.sigma_s_prime[c], x.sigma_a[c], x.thickness_mm, x.eta, x.eta).ballistic_R;
                    if (x.model == ModelKind::Layered) C = stack_ballistic_R(x.stack);
                    for (size_t i = 0; i < ref.size(); ++i) {
                        Rgb avg{0, 0, 0};
                        int n = 0;
                        for (int q = 0; q < 2; ++q)
                            for (int sg = 0; sg < 2; ++sg, ++n)
                                for (int c = 0; c < 3; ++c) avg[c] += 0.5 * gw[q] * v[4 * i + n][c];
                        for (int c = 0; c < 3; ++c) {
                            const double d = avg[c] - ref.value[c][i];
                            num[c] += ref.metric[i] * d * d;
                            den[c] += ref.metric[i] * ref.value[c][i] * ref.value[c][i];
                            C[c] += avg[c] * 2.0 * ref.metric[i] * std::numbers::pi;  // area of the annulus = 2 pi int r dr
                            E[c] = std::max(E[c], std::abs(C[c] - ref.energy[c][i]) / ref.total_reflectance[c]);
                        }
                    }
                    Rgb e{};
                    for (int c = 0; c < 3; ++c) {
                        e[c] = den[c] > 0 ? std::sqrt(num[c] / den[c]) : 0;
                        rel[c] = ref.total_reflectance[c] > 0 ? tot[c] / ref.total_reflectance[c] - 1 : 0;
                        E[c] = std::max(E[c], std::abs(tot[c] - ref.total_reflectance[c]) / ref.total_reflectance[c]);
                    }
                    std::ostringstream line;
                    line << " " << std::left << std::setw(18) << name << std::right << std::fixed << std::setprecision(4);
                    for (double t : tot) line << " " << std::setw(8) << t;
                    line << std::showpos;
                    for (double t : rel) line << " " << std::setw(8) << t;
                    line << std::noshowpos;
                    for (double t : e) line << " " << std::setw(8) << t;
                    for (double t : E) line << " " << std::setw(8) << t;
                    model_lines.push_back(line.str());
                    mcsv << name << "," << tot[0] << "," << tot[1] << "," << tot[2] << "," << rel[0] << "," << rel[1] << "," << rel[2] << "," << e[0] << "," << e[1] << "," << e[2]
                         << "," << E[0] << "," << E[1] << "," << E[2] << "\n";
                    const bool fitted = (m.model == x.model) || (m.model == ModelKind::Layered && x.model == ModelKind::Layered);
                    if (fitted) {
                        model_energy_error = std::max({E[0], E[1], E[2]});
                        model_error_what = name + " against Monte Carlo";
                    }
                }
                if (m.model == ModelKind::MonteCarlo) {  // the target is transport: its error is the MC noise
                    model_energy_error = 0;
                    for (int c = 0; c < 3; ++c) model_energy_error = std::max(model_energy_error, 2.0 * mc_se[c] / ref.total_reflectance[c]);
                    model_error_what = "2 MC standard errors of the total";
                }
                std::cout << "Monte Carlo reference: " << ra.samples << " photons/channel, seed " << ra.seed << "; total R = ";
                for (int c = 0; c < 3; ++c) std::cout << std::setprecision(5) << ref.total_reflectance[c] << " +- " << std::setprecision(2) << mc_se[c] << (c < 2 ? ", " : "\n");
            }

            std::ostringstream csv;
            csv << "K,e_r,e_g,e_b,E_r,E_g,E_b,ratio_r,ratio_g,ratio_b,fit_seconds,blur_passes,fetches_per_texel,renderer_ms\n";
            std::cout << "Fit of the " << source["model"].get<std::string>() << " profile. e_c = sqrt(int r (R-G)^2 dr / int r R^2 dr) (density);\n"
                      << "E_c = max_r |C_fit(r) - C(r)| / R_total, C = energy within radius r (>= |sum w/R_total - 1|); ratio = sum w / R_total.\n";
            std::cout << "Renderer cost from its frame plan at " << rep_size << "^2 texels of " << rep_texel_mm
                      << " mm: 1-D blur passes, bilinear fetches per irradiance texel (taps + stretch lookup), and ms = fetches x "
                      << (ms_scale > 0 ? std::to_string(ms_scale) + " ms (the floor pass's ms per fetch per texel, lavapipe, docs/bench-render.json)" : std::string("n/a (docs/bench-render.json not found)"))
                      << "\n";
            if (model_energy_error >= 0)
                std::cout << "'*': fit energy error below the model error (" << model_error_what << ", max E = " << std::setprecision(4) << model_energy_error
                          << "): more Gaussians do not bring the profile closer to transport\n";
            std::cout << " K  e_r       e_g       e_b       E_r       E_g       E_b       ratio_r ratio_g ratio_b fit_s    passes fetches/texel  ms\n";
            for (size_t k = 0; k < chain.size(); ++k) {
                const auto& f = chain[k];
                const int Kk = int(k + 1);
                const auto [passes, fetches] = renderer_cost(f);
                const double ms = ms_scale > 0 ? fetches * ms_scale : -1;
                const bool below = model_energy_error >= 0 && f.energy_error[0] <= model_energy_error && f.energy_error[1] <= model_energy_error &&
                                   f.energy_error[2] <= model_energy_error;
                std::cout << std::setw(2) << Kk << "  " << std::scientific << std::setprecision(2) << f.error[0] << "  " << f.error[1] << "  " << f.error[2] << "  "
                          << f.energy_error[0] << "  " << f.energy_error[1] << "  " << f.energy_error[2] << "  " << std::fixed << std::setprecision(4)
                          << f.energy_ratio[0] << "  " << f.energy_ratio[1] << "  " << f.energy_ratio[2] << "  " << f.seconds << "  " << std::setw(4) << passes
                          << "   " << std::setw(9) << std::setprecision(2) << fetches << "  " << std::setw(7) << std::setprecision(1) << ms << (below ? " *" : "") << "\n";
                csv << Kk << "," << f.error[0] << "," << f.error[1] << "," << f.error[2] << "," << f.energy_error[0] << "," << f.energy_error[1] << "," << f.energy_error[2]
                    << "," << f.energy_ratio[0] << "," << f.energy_ratio[1] << "," << f.energy_ratio[2] << "," << f.seconds << "," << passes << "," << fetches << "," << ms << "\n";
            }
            if (!model_lines.empty()) {
                std::cout << "\nModels against Monte Carlo (relRd: total R relative to MC; e: density error; E: energy error)\n"
                          << " model              Rd_r     Rd_g     Rd_b     relRd_r  relRd_g  relRd_b  e_r      e_g      e_b      E_r      E_g      E_b\n";
                for (const auto& l : model_lines) std::cout << l << "\n";
            }
            if (m.model != ModelKind::Gaussians) {
                MaterialSpec medium = m;
                if (medium.stack.layers.empty()) medium.model = ModelKind::Multipole;
                else medium.model = ModelKind::Layered;
                medium.thickness_mm = kInfinity;
                std::cout << "\n";
                print_transmittance(make_transmittance_table(medium, s.total_reflectance), medium, s.total_reflectance);
            }
            std::cout << "\nCSV\n" << csv.str() << mcsv.str();
            if (!rep_csv.empty()) {
                std::ofstream o(rep_csv);
                if (!o) throw Error(rep_csv + ": cannot write");
                o << csv.str();
                if (!mcsv.str().empty()) o << "\n" << mcsv.str();
            }
            if (!rep_plot.empty()) {
                const std::string pcsv = rep_plot + "-profile.csv", ecsv = rep_plot + "-error.csv";
                write_profile_csv(pcsv, s, chain.back().terms);
                std::ofstream(ecsv) << csv.str();
                run_plot("profile", pcsv, rep_plot + "-profile.png", "profile vs K=" + std::to_string(kmax) + " fit");
                run_plot("error", ecsv, rep_plot + "-error.png", "fit error vs K");
            }
            return 0;
        }
    } catch (const std::exception& e) {
        cli::print_error("sss-fit", e.what());
        return 1;
    }
    return 1;
}
