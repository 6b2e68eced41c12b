#include "render/frame_plan.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace render {

namespace {

// Plan constants. Each says why it has its value.
constexpr uint32_t kMinIrradianceSize = 128;   // below this the atlas' charts lose their gutters
constexpr uint32_t kMaxIrradianceSize = 2048;  // 32 MiB per RGBA16F level; beyond it lavapipe crawls
constexpr uint32_t kMinLevelSize = 32;
constexpr uint32_t kStaticStretchSize = 1024;  // made once, sampled bilinearly at any level size
// Whatever the error budget allows, a level's texel stays within 1.5 sigma of its Gaussian, so
// the taps of the next level still resolve it.
constexpr double kMaxTexelPerSigma = 1.5;
constexpr int kMaxHalfTaps = 15;
// Kernels end at 2.5 sigma: the 1.2 % of a 1-D Gaussian's mass beyond is folded inside by the
// variance-matched weights (the chain's variances stay exact); 3 sigma would cost 2 more fetches
// per pass for the first level.
constexpr double kKernelHalfWidthSigmas = 2.5;
// The texture carries only Gaussians at least a texel wide (the narrower ones are evaluated at the
// pixel in the camera pass), so half a texel per pixel keeps every blurred level at >= 2 pixels.
constexpr double kTexelsPerPixel = 0.5;               // matches MAX_TAPS = 31 in shaders/blur.frag


std::string fmt(double v, int precision = 3) {
    std::ostringstream s;
    s.precision(precision);
    s << v;
    return s.str();
}

std::string rgb_str(const sss::Rgb& c) { return "(" + fmt(c[0]) + ", " + fmt(c[1]) + ", " + fmt(c[2]) + ")"; }

// Screen radius in pixels of a world-space sphere seen by the camera.
double screen_radius_px(const Camera& cam, const RenderOptions& o, glm::vec3 center, float radius) {
    if (cam.orthographic) return radius / (0.5 * cam.ortho_height) * 0.5 * o.height;
    const double d = std::max(double(glm::length(center - cam.position)), 1.01 * radius);
    const double t = std::tan(0.5 * double(cam.fov_y_deg) * std::numbers::pi / 180.0);
    return radius / (std::sqrt(d * d - double(radius) * radius) * t) * 0.5 * o.height;
}

}  // namespace

// The exponent is clamped to [0, 31] before the shift, so no finite or infinite input (a scale of
// 1e38, a field of view of 1e-30) shifts by a negative amount or by 32 or more bits; NaN gives 1.
uint32_t round_pow2(double x) {
    if (!(x > 1.0)) return 1;  // also NaN
    const double e = std::round(std::log2(x));
    return e >= 31.0 ? uint32_t(1) << 31 : uint32_t(1) << int(e);
}
uint32_t ceil_pow2(double x) {
    if (!(x > 1.0)) return 1;
    const double e = std::ceil(std::log2(x) - 1e-9);
    return e >= 31.0 ? uint32_t(1) << 31 : uint32_t(1) << int(std::max(e, 0.0));
}

const char* pass_kind_name(PassKind kind) {
    switch (kind) {
        case PassKind::Shadow: return "shadow";
        case PassKind::Stretch: return "stretch";
        case PassKind::StretchDilate: return "stretch-dilate";
        case PassKind::Irradiance: return "irradiance";
        case PassKind::BlurU: return "blur-u";
        case PassKind::BlurV: return "blur-v";
        case PassKind::Exitance: return "exitance";
        case PassKind::Final: return "final";
        case PassKind::Tonemap: return "tonemap";
        case PassKind::FloorCopy: return "floor-copy";
    }
    return "?";
}

std::string shadow_map_name(int slot) { return "shadow-map[" + std::to_string(slot) + "]"; }
std::string stretch_name(const Object& o) { return "stretch[" + o.name + "]"; }
std::string irradiance_name(const Object& o) { return "irradiance[" + o.name + "]"; }
std::string level_name(const Object& o, int level) { return "level[" + o.name + "][" + std::to_string(level) + "]"; }
std::string blur_temp_name(const Object& o, int level) { return "blur-temp[" + o.name + "][" + std::to_string(level) + "]"; }
std::string exitance_name(const Object& o) { return "exitance[" + o.name + "]"; }

FramePlan make_frame_plan(const Scene& scene, const std::vector<ObjectStats>& stats, const RenderOptions& options,
                          const PlanState& state) {
    FramePlan plan;
    plan.options = options;

    // 1. Shadow maps: one per light that casts shadows.
    for (int l = 0; l < int(scene.lights.size()); ++l) {
        const Light& light = scene.lights[l];
        const std::string name = "shadow[" + std::to_string(l) + "]";
        if (!light.cast_shadows) {
            plan.left_out.push_back({name, "light " + std::to_string(l) + " casts no shadows"});
            continue;
        }
        const int slot = int(plan.shadowed_lights.size());
        plan.shadowed_lights.push_back(l);
        PlannedPass p{PassKind::Shadow, name};
        p.light = l;
        p.width = p.height = uint32_t(light.shadow_map_size);
        p.writes = {shadow_map_name(slot)};
        p.why = "light " + std::to_string(l) + " casts shadows";
        plan.passes.push_back(p);
    }
    std::vector<std::string> shadow_reads;
    for (int s = 0; s < int(plan.shadowed_lights.size()); ++s) shadow_reads.push_back(shadow_map_name(s));

    // 2. Texture-space diffusion per object with a profile.
    for (int oi = 0; oi < int(scene.objects.size()); ++oi) {
        const Object& obj = scene.objects[oi];
        const ObjectStats& st = stats[oi];
        ObjectPlan op;
        op.object = oi;
        const auto& profile = obj.material.profile;
        if (profile) op.total_reflectance = profile->weight_sum();
        const std::string tag = "[" + obj.name + "]";
        if (!profile || options.method == Method::Off) {
            const std::string why = !profile ? "object '" + obj.name + "' has no diffusion profile"
                                             : "method off: diffuse is evaluated locally";
            for (const char* k : {"stretch", "irradiance", "blur"}) plan.left_out.push_back({k + tag, why});
            op.notes.push_back(why + (profile ? ", scaled by the profile's total reflectance" : ""));
            plan.objects.push_back(op);
            continue;
        }
        op.texture_space = true;

        // Irradiance size: pinned, or matched to the object's pixel density on screen. A surface
        // patch facing the camera at the bounding sphere's distance gets kTexelsPerPixel texels
        // per pixel along each axis: N^2 = area_mm2 * (kTexelsPerPixel r_px / R_mm)^2 / uv_coverage.
        const double r_px = screen_radius_px(scene.camera, options, st.center, st.radius);
        const double radius_mm = st.radius / obj.world_units_per_mm;
        if (options.irradiance_size) {
            op.irradiance_size = options.irradiance_size;
            op.size_why = "pinned by --irradiance-size";
        } else {
            const double n =
                std::sqrt(st.surface_area_mm2 / std::max(st.uv_coverage, 1e-3)) * kTexelsPerPixel * r_px / radius_mm;
            op.irradiance_size = std::clamp(round_pow2(n), kMinIrradianceSize, kMaxIrradianceSize);
            op.size_why = "screen footprint: radius " + fmt(r_px, 4) + " px needs about " + fmt(n, 4) +
                          " texels across (nearest power of two, clamped to " + std::to_string(kMinIrradianceSize) +
                          ".." + std::to_string(kMaxIrradianceSize) + ")";
        }
        const uint32_t N = op.irradiance_size;
        auto texel_mm_at = [&](uint32_t size) { return std::sqrt(st.mm_per_uv_u * st.mm_per_uv_v) / size; };
        op.texel_mm = texel_mm_at(N);
        op.stretch_size = obj.is_static ? kStaticStretchSize : N;

        // Stretch map: static meshes keep the one from an earlier frame.
        const bool stretch_ready = oi < int(state.stretch_ready.size()) && state.stretch_ready[oi];
        if (stretch_ready) {
            plan.left_out.push_back({"stretch" + tag, "static mesh: stretch map made in an earlier frame"});
        } else {
            PlannedPass s{PassKind::Stretch, "stretch" + tag};
            s.object = oi;
            s.width = s.height = op.stretch_size;
            s.writes = {stretch_name(obj) + "-raw"};
            s.why = obj.is_static ? "static mesh: made once, kept for later frames" : "deforming mesh: every frame";
            plan.passes.push_back(s);
            PlannedPass d{PassKind::StretchDilate, "stretch-dilate" + tag};
            d.object = oi;
            d.width = d.height = op.stretch_size;
            d.reads = {stretch_name(obj) + "-raw"};
            d.writes = {stretch_name(obj)};
            d.why = "pads chart borders so blur taps near seams see a valid stretch";
            plan.passes.push_back(d);
        }

        // Gaussian chain: level k = blur(level k-1, v_k - v_{k-1}), since G(a) * G(b) = G(a + b).
        const size_t first_blur_pass = plan.passes.size();
        double prev_var = 0;
        uint32_t prev_size = N;
        std::string prev = irradiance_name(obj);
        for (int g = 0; g < int(profile->gaussians.size()); ++g) {
            const auto& term = profile->gaussians[g];
            const double sigma = std::sqrt(term.variance_mm2);
            const std::string gname = "gaussian " + std::to_string(g) + " (v = " + fmt(term.variance_mm2) + " mm^2)";
            if (sigma < op.texel_mm) {
                for (int c = 0; c < 3; ++c) op.unblurred_weight[c] += term.weights[c];
                plan.left_out.push_back({"blur" + tag + "[g" + std::to_string(g) + "]",
                                         gname + ": sigma " + fmt(sigma) + " mm is narrower than a texel (" +
                                             fmt(op.texel_mm) + " mm); its weight joins the unblurred term"});
                continue;
            }
            if (term.weights[0] + term.weights[1] + term.weights[2] <= 0) {
                plan.left_out.push_back({"blur" + tag + "[g" + std::to_string(g) + "]", gname + ": zero weight"});
                continue;
            }
            PlannedLevel lv;
            lv.gaussian = g;
            lv.variance_mm2 = term.variance_mm2;
            lv.increment_mm2 = term.variance_mm2 - prev_var;
            lv.weight = term.weights;
            // Level resolution from an error budget. A level is looked up bilinearly; for a blurred
            // sharp edge the linear-interpolation error is at most h^2/8 max|f''| = 0.242 h^2/(8 sigma^2)
            // of the level's weight. Keeping that below budget x (channel's total reflectance)
            // gives h <= sigma sqrt(8 budget / (0.242 share)), share = max_c w_c / W_c. So a wide or
            // light Gaussian runs at 1/2, 1/4, ... resolution, a heavy narrow one at full.
            double share = 0;
            for (int c = 0; c < 3; ++c)
                if (op.total_reflectance[c] > 0) share = std::max(share, term.weights[c] / op.total_reflectance[c]);
            const double h_max = sigma * std::min(kMaxTexelPerSigma, std::sqrt(8.0 * options.level_error_budget /
                                                                               (0.242 * std::max(share, 1e-12))));
            lv.size = std::clamp(ceil_pow2(N * op.texel_mm / h_max), std::min(kMinLevelSize, prev_size), prev_size);
            const int level = int(op.levels.size());
            const std::string size_note =
                lv.size == N ? "full resolution"
                             : "reduced to " + std::to_string(lv.size) + "^2 (texel " + fmt(texel_mm_at(lv.size)) +
                                   " mm <= " + fmt(h_max) + " mm for a " + fmt(100 * options.level_error_budget) +
                                   " % lookup-error budget)";
            // Each 1-D pass downsamples only along its own axis: blur-u goes from prev_size^2 to
            // size x prev_size, blur-v from there to size^2. Taps sit on the source's texel grid
            // (spacing: the atlas' typical mm per source texel along that axis); when the pass
            // halves the resolution the output sample lies on a texel boundary, so the taps are
            // offset by half a texel and still each read whole texels.
            const bool halves = lv.size < prev_size;
            for (PassKind kind : {PassKind::BlurU, PassKind::BlurV}) {
                const bool u = kind == PassKind::BlurU;
                const double spacing = (u ? st.mm_per_uv_u : st.mm_per_uv_v) / prev_size;
                const auto texel_taps = make_blur_taps(lv.increment_mm2, spacing, kMaxHalfTaps, kKernelHalfWidthSigmas,
                                                       halves);
                PlannedPass b{kind, std::string(pass_kind_name(kind)) + tag + "[" + std::to_string(level) + "]"};
                b.object = oi;
                b.level = level;
                b.width = lv.size;
                b.height = u ? prev_size : lv.size;
                b.reads = {u ? prev : blur_temp_name(obj, level), stretch_name(obj)};
                b.writes = {u ? blur_temp_name(obj, level) : level_name(obj, level)};
                b.taps = pair_for_bilinear(texel_taps);
                b.why = gname + ": adds " + fmt(lv.increment_mm2) + " mm^2, " + std::to_string(texel_taps.size()) +
                        "-texel kernel in " + std::to_string(b.taps.size()) + " bilinear fetches, " + size_note;
                lv.taps += int(b.taps.size());
                plan.passes.push_back(b);
            }
            op.levels.push_back(lv);
            prev_var = term.variance_mm2;
            prev_size = lv.size;
            prev = level_name(obj, level);
        }
        // The irradiance texture only feeds the chain: without a blurred level it is not needed.
        if (op.levels.empty()) {
            plan.left_out.push_back({"irradiance" + tag, "no Gaussian is wider than a texel: all diffuse light is "
                                                         "evaluated at the pixel"});
        } else {
            PlannedPass irr{PassKind::Irradiance, "irradiance" + tag};
            irr.object = oi;
            irr.width = irr.height = N;
            irr.reads = shadow_reads;
            irr.writes = {irradiance_name(obj)};
            irr.why = op.size_why;
            plan.passes.insert(plan.passes.begin() + first_blur_pass, irr);
        }
        if (options.exitance_pass) {
            PlannedPass e{PassKind::Exitance, "exitance" + tag};
            e.object = oi;
            e.width = e.height = N;
            e.reads = shadow_reads;
            for (int l = 0; l < int(op.levels.size()); ++l) e.reads.push_back(level_name(obj, l));
            e.writes = {exitance_name(obj)};
            e.why = "requested: diffuse exitance in texture space (energy checks, --dump-passes)";
            plan.passes.push_back(e);
        }
        plan.objects.push_back(op);
    }

    // 3. Camera pass: diffuse from the levels (or local) plus the specular layer, linear HDR.
    PlannedPass fin{PassKind::Final, "final"};
    fin.width = options.width;
    fin.height = options.height;
    fin.reads = shadow_reads;
    for (const auto& op : plan.objects) {
        if (!op.texture_space) continue;
        const Object& obj = scene.objects[op.object];
        for (int l = 0; l < int(op.levels.size()); ++l) fin.reads.push_back(level_name(obj, l));
    }
    fin.writes = {"hdr", "depth"};
    fin.why = options.specular ? "diffuse + specular into linear HDR" : "diffuse only (specular layer off)";
    plan.passes.push_back(fin);
    if (!options.specular) plan.left_out.push_back({"specular", "switched off by the options"});

    PlannedPass tm{PassKind::Tonemap, "tonemap"};
    tm.width = options.width;
    tm.height = options.height;
    tm.reads = {"hdr"};
    tm.writes = {"ldr"};
    tm.why = "exposure, filmic curve, sRGB encoding for PNG and display";
    plan.passes.push_back(tm);

    if (options.floor_pass) {
        for (const auto& op : plan.objects) {
            if (!op.texture_space) continue;
            const Object& obj = scene.objects[op.object];
            PlannedPass f{PassKind::FloorCopy, "floor-copy[" + obj.name + "]"};
            f.object = op.object;
            f.width = f.height = op.irradiance_size;
            f.reads = {irradiance_name(obj)};
            f.writes = {"floor-copy-target[" + obj.name + "]"};
            f.why = "benchmark floor: one texelFetch per texel of the irradiance texture";
            plan.passes.push_back(f);
            break;
        }
    }
    return plan;
}

std::vector<std::string> FramePlan::pass_names() const {
    std::vector<std::string> n;
    for (const auto& p : passes) n.push_back(p.name);
    return n;
}

std::string FramePlan::explain() const {
    std::ostringstream s;
    s << "frame plan: " << options.width << "x" << options.height << ", method "
      << (options.method == Method::TextureSpace ? "texture" : "off") << ", " << passes.size() << " passes\n";
    for (const auto& p : passes) {
        s << "  run  " << p.name << "  " << p.width << "x" << p.height << "  -- " << p.why << "\n";
    }
    for (const auto& l : left_out) s << "  skip " << l.name << "  -- " << l.why << "\n";
    for (const auto& op : objects) {
        s << "  object " << op.object << ": "
          << (op.texture_space ? "texture-space, irradiance " + std::to_string(op.irradiance_size) + "^2, texel " +
                                     fmt(op.texel_mm) + " mm, " + std::to_string(op.levels.size()) + " blurred levels"
                               : std::string("local diffuse"))
          << ", unblurred weight " << rgb_str(op.unblurred_weight) << ", total reflectance "
          << rgb_str(op.total_reflectance) << "\n";
        for (const auto& n : op.notes) s << "    note: " << n << "\n";
    }
    return s.str();
}

nlohmann::json FramePlan::to_json() const {
    nlohmann::json j;
    j["width"] = options.width;
    j["height"] = options.height;
    j["passes"] = nlohmann::json::array();
    for (const auto& p : passes)
        j["passes"].push_back({{"name", p.name}, {"kind", pass_kind_name(p.kind)}, {"width", p.width},
                               {"height", p.height}, {"reads", p.reads}, {"writes", p.writes}, {"why", p.why},
                               {"taps", p.taps.size()}});
    j["left_out"] = nlohmann::json::array();
    for (const auto& l : left_out) j["left_out"].push_back({{"name", l.name}, {"why", l.why}});
    return j;
}

}  // namespace render
