#include "sweep.h"

#include <algorithm>
#include <functional>
#include <stdexcept>

namespace bench {
namespace {

using Values = std::vector<std::string>;

// A setting of a method: its name in labels, whether it is crossed with the other grid knobs,
// the values of the full and the quick sweep (base first), and what a value does.
struct Knob {
    std::string name;
    bool grid;
    std::function<Values(const SweepScope&)> values;
    std::function<void(GpuConfig&, const std::string&)> apply;
};

Values gaussian_counts(const SweepScope& s) {
    Values v{std::to_string(s.max_gaussians)};  // base: the whole profile
    if (s.quick) {
        if (s.max_gaussians > 1) v.push_back("1");
        return v;
    }
    for (int k = s.max_gaussians - 1; k >= 1; --k) v.push_back(std::to_string(k));
    return v;
}

const std::vector<Knob>& knobs() {
    static const std::vector<Knob> table = {
        {"K", true, gaussian_counts, [](GpuConfig& c, const std::string& v) { c.gaussians = std::stoi(v); }},
        {"irr", true,
         [](const SweepScope& s) {
             return s.quick ? Values{"plan", "256"} : Values{"plan", "128", "256", "512", "1024", "2048"};
         },
         [](GpuConfig& c, const std::string& v) { c.options.irradiance_size = v == "plan" ? 0 : uint32_t(std::stoul(v)); }},
        {"budget", false,
         [](const SweepScope& s) { return s.quick ? Values{"0.5%", "2%"} : Values{"0.5%", "0.1%", "2%"}; },
         [](GpuConfig& c, const std::string& v) { c.options.level_error_budget = std::stod(v) / 100.0; }},
        {"stretch", false, [](const SweepScope&) { return Values{"on", "off"}; },
         [](GpuConfig& c, const std::string& v) { c.options.stretch_correction = v == "on"; }},
        // Light through thin parts: as the plan decides (base), or left out.
        {"transmission", false, [](const SweepScope&) { return Values{"auto", "off"}; },
         [](GpuConfig& c, const std::string& v) {
             c.options.transmission = v == "off" ? render::Transmission::Off : render::Transmission::Auto;
         }},
        // Method auto's largest predicted error per object (--error-budget): the default 2 %, and
        // 6 %, where the bust's table lets local diffuse and screen space in (README, issue 9).
        {"error-budget", false, [](const SweepScope&) { return Values{"2%", "6%"}; },
         [](GpuConfig& c, const std::string& v) { c.options.error_budget = std::stod(v) / 100.0; }},
    };
    return table;
}

struct GpuMethod {
    std::string name;
    render::Method method;
    std::vector<std::string> knobs;
};

// One line per method.
const std::vector<GpuMethod> kGpuMethods = {
    {"texture", render::Method::TextureSpace, {"K", "irr", "budget", "stretch", "transmission"}},
    {"off", render::Method::Off, {}},
    {"screen", render::Method::Screen, {"K"}},
    {"auto", render::Method::Auto, {"error-budget"}},  // per object
};

const Knob& knob(const std::string& name) {
    for (const auto& k : knobs())
        if (k.name == name) return k;
    throw std::logic_error("sss-bench: unknown knob " + name);
}

GpuSetting make_setting(const GpuMethod& m, const std::map<std::string, std::string>& values) {
    GpuSetting s;
    s.method = m.name;
    s.knobs = values;
    s.config.options.method = m.method;
    s.config.options.specular = false;  // errors are measured on diffuse radiance
    for (const auto& name : m.knobs) {
        knob(name).apply(s.config, values.at(name));
        if (!s.label.empty()) s.label += ' ';
        s.label += name;
        s.label += '=';
        s.label += values.at(name);
    }
    if (s.label.empty()) s.label.push_back('-');  // a method without knobs
    return s;
}

}  // namespace

std::vector<std::string> gpu_method_names() {
    std::vector<std::string> names;
    for (const auto& m : kGpuMethods) names.push_back(m.name);
    return names;
}

std::vector<GpuSetting> gpu_settings(const SweepScope& scope, const std::vector<std::string>& methods) {
    std::vector<GpuSetting> out;
    for (const auto& m : kGpuMethods) {
        if (!methods.empty() && std::find(methods.begin(), methods.end(), m.name) == methods.end()) continue;
        std::map<std::string, std::string> base;
        std::map<std::string, Values> values;
        for (const auto& name : m.knobs) {
            values[name] = knob(name).values(scope);
            base[name] = values[name].front();
        }
        // The grid: every combination of the grid knobs' values, the others at base.
        std::vector<std::map<std::string, std::string>> grid{base};
        for (const auto& name : m.knobs) {
            if (!knob(name).grid) continue;
            std::vector<std::map<std::string, std::string>> next;
            for (const auto& g : grid)
                for (const auto& v : values[name]) {
                    auto c = g;
                    c[name] = v;
                    next.push_back(c);
                }
            grid = next;
        }
        for (const auto& g : grid) out.push_back(make_setting(m, g));
        // One at a time around the base.
        for (const auto& name : m.knobs) {
            if (knob(name).grid) continue;
            for (size_t i = 1; i < values[name].size(); ++i) {
                auto c = base;
                c[name] = values[name][i];
                out.push_back(make_setting(m, c));
            }
        }
    }
    return out;
}

}  // namespace bench
