#include "sss/profile.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "sss/fresnel.h"
#include "sss/input_file.h"

namespace sss {

namespace {

[[noreturn]] void fail(std::string_view origin, std::string_view field, std::string_view problem) {
    throw Error(std::string(origin) + ": " + std::string(field) + ": " + std::string(problem));
}

double finite_number(const nlohmann::json& j, std::string_view origin, const std::string& field) {
    if (!j.is_number()) fail(origin, field, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(origin, field, "must be finite");
    return v;
}

Rgb rgb_of(const nlohmann::json& j, std::string_view origin, const std::string& field) {
    if (!j.is_array() || j.size() != 3) fail(origin, field, "expected an array of 3 numbers [r, g, b]");
    Rgb out{};
    for (int c = 0; c < 3; ++c) out[c] = finite_number(j[c], origin, field + "[" + std::to_string(c) + "]");
    return out;
}

}  // namespace

double gaussian_2d(double variance_mm2, double r_mm) {
    return std::exp(-r_mm * r_mm / (2.0 * variance_mm2)) / (2.0 * std::numbers::pi * variance_mm2);
}

Rgb DiffusionProfile::weight_sum() const {
    Rgb s{0, 0, 0};
    for (const auto& g : gaussians)
        for (int c = 0; c < 3; ++c) s[c] += g.weights[c];
    return s;
}

Rgb DiffusionProfile::evaluate(double r_mm) const {
    Rgb s{0, 0, 0};
    for (const auto& g : gaussians) {
        const double G = gaussian_2d(g.variance_mm2, r_mm);
        for (int c = 0; c < 3; ++c) s[c] += g.weights[c] * G;
    }
    return s;
}

double TransmittanceTable::evaluate(int c, double d) const {
    const std::vector<double>& v = values[size_t(c)];
    const double dmax = thickness_max_mm[size_t(c)];
    if (v.size() < 2 || !(dmax > 0) || !(d >= 0) || d > dmax) return 0.0;
    const double t = d / dmax * double(v.size() - 1);
    const size_t i = std::min(size_t(t), v.size() - 2);
    const double f = t - double(i);
    return v[i] + (v[i + 1] - v[i]) * f;
}

double TransmittanceTable::reach_mm() const {
    return std::max({thickness_max_mm[0], thickness_max_mm[1], thickness_max_mm[2]});
}

DiffusionProfile exit_source(const std::optional<DiffusionProfile>& profile, double material_eta) {
    if (profile && profile->has_exit_table()) return *profile;
    DiffusionProfile p;
    p.eta = material_eta;
    return p;
}

double exit_radiance_factor(const DiffusionProfile& p, int c, double mu) {
    if (!(mu >= 0.0)) mu = 0.0;  // also NaN
    mu = std::min(mu, 1.0);
    if (!p.has_exit_table())
        return (1.0 - fresnel_dielectric(p.eta, mu)) / (std::numbers::pi * (1.0 - diffuse_fresnel_reflectance_exact(p.eta)));
    const std::vector<double>& v = p.exit_table[size_t(c)];
    const int n = int(v.size());
    const double t = mu * n - 0.5;
    const int i = std::clamp(int(std::floor(t)), 0, n - 2);
    const double f = t - i;
    return std::max(0.0, v[size_t(i)] + (v[size_t(i) + 1] - v[size_t(i)]) * f);
}

DiffusionProfile parse_profile_json(std::string_view text, std::string_view origin) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        // Only the byte position: the parser's message quotes the input, which for a binary file
        // would echo its bytes to the terminal.
        fail(origin, "json", "malformed JSON (parse error at byte " + std::to_string(e.byte) + ")");
    } catch (const nlohmann::json::exception& e) {
        // out_of_range: a number such as 1e999 (found by fuzz_profile). Its message quotes only the
        // number's token, which is printable ("number overflow parsing '1e999'").
        fail(origin, "json", "malformed JSON (" + std::string(e.what()) + ")");
    }
    if (!j.is_object()) fail(origin, "json", "expected an object at top level");
    if (!j.contains("schema") || j["schema"] != "sss-profile/1")
        fail(origin, "schema", "expected \"sss-profile/1\"");
    if (!j.contains("units") || j["units"] != "mm") fail(origin, "units", "expected \"mm\"");

    DiffusionProfile p;
    if (!j.contains("eta")) fail(origin, "eta", "missing");
    p.eta = finite_number(j["eta"], origin, "eta");
    if (p.eta <= 0.0) fail(origin, "eta", "must be positive");

    if (!j.contains("gaussians") || !j["gaussians"].is_array() || j["gaussians"].empty())
        fail(origin, "gaussians", "expected a non-empty array");
    for (size_t k = 0; k < j["gaussians"].size(); ++k) {
        const auto& g = j["gaussians"][k];
        const std::string field = "gaussians[" + std::to_string(k) + "]";
        if (!g.is_object() || !g.contains("variance_mm2") || !g.contains("weights"))
            fail(origin, field, "expected {\"variance_mm2\": v, \"weights\": [r, g, b]}");
        GaussianTerm t;
        t.variance_mm2 = finite_number(g["variance_mm2"], origin, field + ".variance_mm2");
        if (t.variance_mm2 <= 0.0) fail(origin, field + ".variance_mm2", "must be positive");
        t.weights = rgb_of(g["weights"], origin, field + ".weights");
        for (double w : t.weights)
            if (w < 0.0) fail(origin, field + ".weights", "must be non-negative");
        p.gaussians.push_back(t);
    }
    std::stable_sort(p.gaussians.begin(), p.gaussians.end(),
                     [](const GaussianTerm& a, const GaussianTerm& b) { return a.variance_mm2 < b.variance_mm2; });
    if (j.contains("total_reflectance")) p.total_reflectance = rgb_of(j["total_reflectance"], origin, "total_reflectance");
    if (j.contains("fit_error")) p.fit_error = rgb_of(j["fit_error"], origin, "fit_error");
    if (j.contains("source")) p.source = j["source"];
    if (j.contains("exit_radiance_factor")) {
        const auto& e = j["exit_radiance_factor"];
        if (!e.is_object() || !e.contains("per_sr") || !e["per_sr"].is_array() || e["per_sr"].size() != 3)
            fail(origin, "exit_radiance_factor", "expected {\"per_sr\": [[r...], [g...], [b...]]}");
        for (int c = 0; c < 3; ++c) {
            const auto& row = e["per_sr"][c];
            const std::string field = "exit_radiance_factor.per_sr[" + std::to_string(c) + "]";
            if (!row.is_array() || row.size() < 2 || row.size() > 256 || row.size() != e["per_sr"][0].size())
                fail(origin, field, "expected 2..256 numbers, the same count in every channel");
            for (size_t i = 0; i < row.size(); ++i) {
                const double v = finite_number(row[i], origin, field + "[" + std::to_string(i) + "]");
                if (v < 0.0) fail(origin, field, "must be non-negative");
                p.exit_table[size_t(c)].push_back(v);
            }
            // The table is a radiance per unit exitance: its cosine-weighted integral must be 1
            // (bin j has projected solid angle pi ((j+1)^2 - j^2)/N^2); 2 % allows the MC noise.
            double integral = 0;
            const double n = double(row.size());
            for (size_t i = 0; i < row.size(); ++i) integral += p.exit_table[size_t(c)][i] * std::numbers::pi * (2.0 * double(i) + 1.0) / (n * n);
            if (std::abs(integral - 1.0) > 0.02)
                fail(origin, field, "cosine-weighted integral is " + std::to_string(integral) + ", expected 1 (L/M in 1/sr)");
        }
    }
    if (j.contains("transmittance")) {
        const auto& t = j["transmittance"];
        const std::string field = "transmittance";
        if (!t.is_object() || !t.contains("thickness_max_mm") || !t.contains("per_channel") ||
            !t["per_channel"].is_array() || t["per_channel"].size() != 3)
            fail(origin, field, "expected {\"thickness_max_mm\": [r, g, b], \"per_channel\": [[r...], [g...], [b...]]}");
        TransmittanceTable table;
        table.thickness_max_mm = rgb_of(t["thickness_max_mm"], origin, field + ".thickness_max_mm");
        for (double d : table.thickness_max_mm)
            if (d < 0.0) fail(origin, field + ".thickness_max_mm", "must be non-negative");
        for (int c = 0; c < 3; ++c) {
            const auto& row = t["per_channel"][c];
            const std::string rf = field + ".per_channel[" + std::to_string(c) + "]";
            if (!row.is_array() || row.size() < 2 || row.size() > 256 || row.size() != t["per_channel"][0].size())
                fail(origin, rf, "expected 2..256 numbers, the same count in every channel");
            for (size_t i = 0; i < row.size(); ++i) {
                const double v = finite_number(row[i], origin, rf + "[" + std::to_string(i) + "]");
                if (v < 0.0 || v > 1.0) fail(origin, rf, "must be within [0, 1] (a transmittance)");
                table.values[size_t(c)].push_back(v);
            }
        }
        if (t.contains("cutoff")) {
            table.cutoff = finite_number(t["cutoff"], origin, field + ".cutoff");
            if (table.cutoff <= 0.0 || table.cutoff >= 1.0) fail(origin, field + ".cutoff", "must be within (0, 1)");
        }
        if (t.contains("fit_error")) table.fit_error = rgb_of(t["fit_error"], origin, field + ".fit_error");
        if (t.contains("model")) table.model = t["model"];
        p.transmittance = std::move(table);
    }
    return p;
}

DiffusionProfile load_profile(const std::filesystem::path& path) {
    return parse_profile_json(read_input_file(path, "profile file", kMaxJsonFileBytes), path.string());
}

std::string profile_to_json(const DiffusionProfile& p) {
    nlohmann::json j;
    j["schema"] = "sss-profile/1";
    j["units"] = "mm";
    j["eta"] = p.eta;
    j["gaussians"] = nlohmann::json::array();
    for (const auto& g : p.gaussians)
        j["gaussians"].push_back({{"variance_mm2", g.variance_mm2}, {"weights", g.weights}});
    if (p.total_reflectance) j["total_reflectance"] = *p.total_reflectance;
    if (p.fit_error) j["fit_error"] = *p.fit_error;
    j["source"] = p.source;
    if (p.has_exit_table())
        j["exit_radiance_factor"] = {
            {"per_sr", {p.exit_table[0], p.exit_table[1], p.exit_table[2]}},
            {"cos_theta_o", "bin centres (j + 1/2)/N of the outside exit cosine; L/M in 1/sr, linear between centres"}};
    if (p.transmittance) {
        const TransmittanceTable& t = *p.transmittance;
        j["transmittance"] = {
            {"thickness_max_mm", t.thickness_max_mm},
            {"per_channel", {t.values[0], t.values[1], t.values[2]}},
            {"cutoff", t.cutoff},
            {"model", t.model},
            {"grid", "per channel d_j = j thickness_max_mm / (N - 1) mm; total slab transmittance per unit flux entering "
                     "the back face at normal incidence, linear between entries, 0 beyond thickness_max_mm"}};
        if (t.fit_error) j["transmittance"]["fit_error"] = *t.fit_error;
    }
    return j.dump(2) + "\n";
}

void save_profile(const DiffusionProfile& p, const std::filesystem::path& path) {
    std::ofstream out(path, std::ios::binary);
    if (!out) throw Error(path.string() + ": cannot write profile file");
    out << profile_to_json(p);
}

}  // namespace sss
