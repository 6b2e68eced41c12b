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

// GPU time per fetch of each method's passes (pass_fetches), fitted as sum(ms) / sum(fetches) over
// the default bust at 1280x720, 640x360 and 320x180 (skin-capture --method texture|screen --bench 4
// --json --explain --no-specular, lavapipe on this 2-core machine, one run): texture space 12.6 /
// 17.7 / 24.5 ns per fetch (its irradiance pass shades per texel, counted as one fetch), screen
// space 5.6 / 5.7 / 6.4 ns. A device-specific model: on a discrete GPU the ratio differs.
constexpr double kTextureMsPerFetch = 13.5e-6, kScreenMsPerFetch = 5.6e-6;

}  // namespace

// Measured by tools/lod-table (build/bin/lod-table --size 320x180 and --size 256x256, lavapipe,
// one run each, after the pixel term's terminator ramp and its reach to sigma 4/3 mm, rows of both
// sizes merged: between rows the prediction is the larger neighbour, so a footprint measured at
// one size is bounded by the other's nearest rows too): the
// default scene's bust (skin1, sigma_w 2.88 mm) with the camera moved along its line of sight, so
// the pixel footprint is the variable; each cheaper method's frame against texture space's at the
// plan's size, relative RMS of the diffuse radiance (sss-bench's measure, worst channel, silhouette
// left out). That is the jump a switch shows, which the continuity test checks
// (LodSwitchDoesNotPopBeyondTheBudget). sss-bench's errors against the brute-force reference
// (README "Method auto") do not predict it: both methods are 6-8 % from the reference, and the
// excess sqrt(e_screen^2 - e_texture^2) was 1.5 % where the frames differ by 5.4 % (their errors
// are not independent). Beyond ~2 pixels per sigma_w every Gaussian is narrower than a pixel and
// screen space is local diffuse.
const std::vector<LodSample>& lod_error_table() {
    static const std::vector<LodSample> table = {
        {0.0184, 0.1051, 0.0333},  // 256x256, factor 0.25: pixel 0.053 mm, 64516 pixels
        {0.0262, 0.1153, 0.0208},  // 320x180, factor 0.25: pixel 0.075 mm, 56575 pixels
        {0.0748, 0.0929, 0.0158},  // 256x256, factor 0.35: pixel 0.215 mm, 64516 pixels
        {0.1063, 0.1216, 0.0583},  // 320x180, factor 0.35: pixel 0.306 mm, 51350 pixels
        {0.1695, 0.1010, 0.0537},  // 256x256, factor 0.50: pixel 0.488 mm, 61364 pixels
        {0.2410, 0.1000, 0.0524},  // 320x180, factor 0.50: pixel 0.695 mm, 31883 pixels
        {0.2687, 0.0889, 0.0456},  // 256x256, factor 0.70: pixel 0.774 mm, 40122 pixels
        {0.3822, 0.0816, 0.0306},  // 320x180, factor 0.70: pixel 1.101 mm, 19687 pixels
        {0.4057, 0.0777, 0.0300},  // 256x256, factor 1.00: pixel 1.169 mm, 20524 pixels
        {0.5769, 0.0757, 0.0296},  // 320x180, factor 1.00: pixel 1.662 mm, 10028 pixels
        {0.5816, 0.0757, 0.0296},  // 256x256, factor 1.40: pixel 1.676 mm, 10240 pixels
        {0.8272, 0.0738, 0.0257},  // 320x180, factor 1.40: pixel 2.383 mm, 4999 pixels
        {0.8410, 0.0761, 0.0245},  // 256x256, factor 2.00: pixel 2.423 mm, 4920 pixels
        {1.1839, 0.1058, 0.0258},  // 256x256, factor 2.80: pixel 3.411 mm, 2443 pixels
        {1.1961, 0.0718, 0.0257},  // 320x180, factor 2.00: pixel 3.446 mm, 2378 pixels
        {1.6838, 0.0688, 0.0242},  // 320x180, factor 2.80: pixel 4.852 mm, 1165 pixels
        {1.6961, 0.0696, 0.0242},  // 256x256, factor 4.00: pixel 4.887 mm, 1159 pixels
        {2.3776, 0.0820, 0.0651},  // 256x256, factor 5.60: pixel 6.851 mm, 564 pixels
        {2.4122, 0.0850, 0.0649},  // 320x180, factor 4.00: pixel 6.951 mm, 550 pixels
        {3.3815, 0.0629, 0.0556},  // 320x180, factor 5.60: pixel 9.743 mm, 267 pixels
        {3.3989, 0.0581, 0.0571},  // 256x256, factor 8.00: pixel 9.793 mm, 262 pixels
        {4.8339, 0.0747, 0.0640},  // 320x180, factor 8.00: pixel 13.928 mm, 116 pixels
        {6.8006, 0.0808, 0.0835},  // 256x256, factor 16.00: pixel 19.595 mm, 52 pixels
        {9.6720, 0.0904, 0.0788},  // 320x180, factor 16.00: pixel 27.869 mm, 21 pixels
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
    if (!(x > t.front().pixel_over_sigma)) return value(t.front());  // also NaN
    if (x >= t.back().pixel_over_sigma) return value(t.back());
    for (size_t i = 1; i < t.size(); ++i) {
        if (x == t[i].pixel_over_sigma) return value(t[i]);
        if (x < t[i].pixel_over_sigma) return std::max(value(t[i - 1]), value(t[i]));
    }
    return value(t.back());
}

double pass_fetches(const PlannedPass& p) {
    switch (p.kind) {
        case PassKind::Stretch:        // made once for static meshes (deforming: every frame, one
        case PassKind::StretchDilate:  // fetch per texel, small beside the chain)
        case PassKind::Surface:
        case PassKind::Shadow:
        case PassKind::Exitance:
        case PassKind::Final:
        case PassKind::Tonemap:
        case PassKind::FloorCopy: return 0.0;
        case PassKind::ScreenBlurX:
        case PassKind::ScreenBlurY: return double(p.rect[2]) * p.rect[3] * 2.0 * double(std::max<size_t>(p.taps.size(), 1));
        case PassKind::ScreenDownsample:  // 2 x 2 source pixels: 4 gathers, 4 colours
            return double(p.rect[2]) * p.rect[3] * 8.0;
        case PassKind::ScreenAccumulate:  // depth; per level: 2 gathers (depth, id) and 4 pixels
        case PassKind::ScreenComposite:   // irradiance, exit, depth; per level: the same
            return double(p.rect[2]) * p.rect[3] * (3.0 + 6.0 * double(p.lookups.size()));
        default: return double(p.width) * p.height * double(std::max<size_t>(p.taps.size(), 1));
    }
}

double camera_lookup_fetches(const ObjectPlan& op) {
    const double pixels = double(op.screen_rect[2]) * op.screen_rect[3];
    double fetches = 0;
    for (const auto& lv : op.levels)
        if (lv.bspline) fetches += 3.0 * pixels;
    return fetches;
}

LodChoice choose_lod(const Scene& scene, const ObjectStats& st, const RenderOptions& options, int oi, double screen_cost,
                     double texture_cost) {
    const Object& obj = scene.objects[oi];
    const auto& profile = *obj.material.profile;
    const double r_px = screen_radius_px(scene.camera, options, st.center, st.radius);
    const double radius_mm = st.radius / obj.world_units_per_mm;
    const double pixel_mm = r_px > 0 ? radius_mm / r_px : 1e30;
    const double x = pixel_mm / std::max(profile_sigma_mm(profile), 1e-9);
    struct Candidate {
        ObjectMethod method;
        double error, cost;
    };
    const Candidate candidates[] = {
        {ObjectMethod::Local, predicted_lod_error(ObjectMethod::Local, x), 0.0},
        {ObjectMethod::ScreenSpace, predicted_lod_error(ObjectMethod::ScreenSpace, x), screen_cost * kScreenMsPerFetch},
        {ObjectMethod::TextureSpace, 0.0, texture_cost * kTextureMsPerFetch},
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
        why << object_method_name(c.method) << " " << pct(c.error) << " / " << num(c.cost) << " ms"
            << (&c == &candidates[2] ? "" : ", ");
    why << " -> " << object_method_name(best->method) << ", the cheapest within the " << pct(options.error_budget)
        << " budget";
    out.why = why.str();
    return out;
}

}  // namespace render
