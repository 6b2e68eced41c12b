#include "sss/profile.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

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

DiffusionProfile parse_profile_json(std::string_view text, std::string_view origin) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
        fail(origin, "json", std::string("malformed JSON (") + e.what() + ")");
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
    return j.dump(2) + "\n";
}

void save_profile(const DiffusionProfile& p, const std::filesystem::path& path) {
    std::ofstream out(path, std::ios::binary);
    if (!out) throw Error(path.string() + ": cannot write profile file");
    out << profile_to_json(p);
}

}  // namespace sss
