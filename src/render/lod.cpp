#include "render/lod.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace render {

namespace {

std::string pct(double v) {
    std::ostringstream s;
    s.precision(3);
    s << 100 * v << " %";
    return s.str();
}
std::string num(double v) {
    std::ostringstream s;
    s.precision(3);
    s << v;
    return s.str();
}

}  // namespace

// Measured by sss-bench (README "Method auto: the table"): LOD_TABLE_CITATION
const std::vector<LodSample>& lod_error_table() {
    static const std::vector<LodSample> table = {
        {0.1, 1.0, 1.0}, {100.0, 0.0, 0.0},  // TEMPORARY until measured
    };
    return table;
}

double profile_sigma_mm(const sss::DiffusionProfile& profile) {
    double widest = 0;
    for (int c = 0; c < 3; ++c) {
        double w = 0, wv = 0;
        for (const auto& g : profile.gaussians) w += g.weights[c], wv += g.weights[c] * g.variance_mm2;
        if (w > 0) widest = std::max(widest, wv / w);
    }
    return std::sqrt(widest);
}

double predicted_lod_error(ObjectMethod method, double x) {
    if (method == ObjectMethod::TextureSpace) return 0.0;
    const auto& t = lod_error_table();
    auto value = [&](const LodSample& s) { return method == ObjectMethod::Local ? s.local_error : s.screen_error; };
    if (!(x > t.front().pixel_over_sigma)) return value(t.front());
    if (x >= t.back().pixel_over_sigma) return value(t.back());
    for (size_t i = 1; i < t.size(); ++i)
        if (x < t[i].pixel_over_sigma) {
            const double a = std::log(t[i - 1].pixel_over_sigma), b = std::log(t[i].pixel_over_sigma);
            const double f = (std::log(x) - a) / (b - a);
            return value(t[i - 1]) + f * (value(t[i]) - value(t[i - 1]));
        }
    return value(t.back());
}

LodChoice choose_lod(const Scene& scene, const ObjectStats& st, const RenderOptions& options, int oi) {
    const Object& obj = scene.objects[oi];
    const auto& profile = *obj.material.profile;
    const double r_px = screen_radius_px(scene.camera, options, st.center, st.radius);
    const double radius_mm = st.radius / obj.world_units_per_mm;
    const double pixel_mm = r_px > 0 ? radius_mm / r_px : 1e30;
    const double x = pixel_mm / std::max(profile_sigma_mm(profile), 1e-9);
    // Costs (fetches): the chains the plan would make, Gaussians at least a pixel (texel) wide.
    const double pixels = std::min(std::numbers::pi * r_px * r_px, double(options.width) * options.height);
    const uint32_t N = options.irradiance_size ? options.irradiance_size
                                               : footprint_irradiance_size(footprint_irradiance_texels(st, r_px, radius_mm));
    const double texel_mm = std::sqrt(st.mm_per_uv_u * st.mm_per_uv_v) / N;
    double screen_taps = 0, texture_taps = 0, screen_levels = 0, prev_s = 0, prev_t = 0;
    for (const auto& g : profile.gaussians) {
        const double sigma = std::sqrt(g.variance_mm2);
        if (sigma >= pixel_mm) {
            const double inc = std::sqrt(g.variance_mm2 - prev_s);
            const double spacing = pixel_mm * std::max(1.0, std::ceil(2.5 * inc / (30 * pixel_mm)));
            screen_taps += 2 * (2 * std::ceil(2.5 * inc / spacing) + 1);
            screen_levels += 1;
            prev_s = g.variance_mm2;
        }
        if (sigma >= texel_mm) {
            const double inc = std::sqrt(g.variance_mm2 - prev_t);
            texture_taps += 2 * (std::ceil(2.5 * inc / texel_mm) + 1);  // 2n + 1 taps paired into ~n + 1 fetches
            prev_t = g.variance_mm2;
        }
    }
    struct Candidate {
        ObjectMethod method;
        double error, cost;
    };
    const Candidate candidates[] = {
        {ObjectMethod::Local, predicted_lod_error(ObjectMethod::Local, x), 0.0},
        {ObjectMethod::ScreenSpace, predicted_lod_error(ObjectMethod::ScreenSpace, x), pixels * (screen_taps + screen_levels + 2)},
        {ObjectMethod::TextureSpace, 0.0, double(N) * N * (1 + texture_taps)},
    };
    // The cheapest under the budget; texture space (error 0 by definition) always qualifies.
    const Candidate* best = nullptr;
    for (const auto& c : candidates)
        if (c.error <= options.error_budget && (!best || c.cost < best->cost)) best = &c;
    LodChoice out{best->method, best->error, best->cost, ""};
    std::ostringstream why;
    why << "pixel " << num(pixel_mm) << " mm = " << num(x) << " x the profile's width (" << num(profile_sigma_mm(profile))
        << " mm); predicted error / cost: ";
    for (const auto& c : candidates)
        why << object_method_name(c.method) << " " << pct(c.error) << " / " << num(c.cost) << " fetches"
            << (&c == &candidates[2] ? "" : ", ");
    why << " -> " << object_method_name(best->method) << ", the cheapest within the " << pct(options.error_budget)
        << " budget";
    out.why = why.str();
    return out;
}

}  // namespace render
