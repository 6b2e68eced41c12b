// skin-capture: renders a scene headless (lavapipe on CI, or a real GPU) and writes PNG/EXR
// frames, per-pass timings and the frame plan. Argument parsing only; the work is in render/.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/cli.h"
#include "gpu/context.h"
#include "scene/image_io.h"
#include "render/renderer.h"
#include "scene/scene_loader.h"

namespace {

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

std::string file_safe(const std::string& s) {
    std::string o;
    for (char c : s) o += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_';
    while (!o.empty() && o.back() == '_') o.pop_back();
    return o;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"skin-capture: headless texture-space subsurface scattering renderer"};
    std::string scene_path, out_png, out_exr, size = "1280x720", method = "texture", device, dump_dir,
        transmission = "auto";
    uint32_t irradiance_size = 0;
    int bench = 0;
    bool explain = false, json = false, validation = false, no_stretch = false, no_specular = false, floor = false,
         no_baked = false;
    float exposure = 1.0f;
    app.add_option("--scene", scene_path, "scene JSON (default: the embedded default scene)");
    app.add_option("--out", out_png, "PNG output (sRGB, tone-mapped)");
    app.add_option("--exr", out_exr, "EXR output (linear HDR)");
    app.add_option("--size", size, "frame size WxH")->capture_default_str();
    double error_budget = 0.02;
    app.add_option("--method", method, "texture | off | screen | auto (per object, the cheapest within --error-budget)")
        ->check(CLI::IsMember({"texture", "off", "screen", "auto"}))
        ->capture_default_str();
    app.add_option("--error-budget", error_budget, "method auto: largest predicted error per object (fraction, e.g. 0.02)")
        ->check(cli::Fraction)
        ->capture_default_str();
    app.add_option("--irradiance-size", irradiance_size, "pin the irradiance texture size (power of two; 0 = auto)")
        ->check(cli::NonNegativeInteger);
    app.add_flag("--explain", explain, "print the frame plan and why each pass is in or out");
    app.add_option("--bench", bench, "render N frames and print each pass's median GPU time")->check(CLI::Range(1, 100000));
    app.add_flag("--json", json, "print timings (and the plan) as JSON");
    app.add_option("--dump-passes", dump_dir, "write irradiance, stretch and blur levels as EXR into DIR (irradiance and levels are area-premultiplied: rgb / alpha is the value)");
    app.add_option("--device", device, "Vulkan device: gpu | cpu | index | name substring");
    app.add_flag("--validation", validation, "enable VK_LAYER_KHRONOS_validation; any message fails the run (exit 2)");
    app.add_option("--transmission", transmission, "auto (the frame plan decides) | on | off: light through thin parts")
        ->check(CLI::IsMember({"auto", "on", "off"}))
        ->capture_default_str();
    app.add_flag("--no-stretch-correction", no_stretch, "blur with one constant mm-per-uv (for comparison)");
    app.add_flag("--no-specular", no_specular, "leave out the specular layer");
    bool no_seams = false;
    app.add_flag("--no-seams", no_seams, "blur each UV chart alone: taps do not cross seams (for comparison)");
    bool bilinear_levels = false;
    app.add_flag("--bilinear-levels", bilinear_levels,
                 "look every blurred level up bilinearly, never as a cubic B-spline (for comparison)");
    app.add_flag("--no-baked-surface", no_baked,
                 "rasterise static meshes into the irradiance atlas every frame instead of baking their surface once (for comparison)");
    app.add_option("--exposure", exposure, "exposure multiplier before tone mapping")->check(cli::PositiveFinite)->capture_default_str();
    app.add_flag("--bench-floor", floor, "add a texelFetch copy of the irradiance texture (benchmark floor)");
    if (const auto rc = cli::parse(app, argc, argv, "skin-capture")) return *rc;

    try {
        cli::ProgressNotice progress("skin-capture");
        render::RenderOptions options;
        std::tie(options.width, options.height) = cli::parse_size(size, "--size");
        options.method = *render::parse_method(method);
        options.error_budget = error_budget;
        if (irradiance_size && (irradiance_size & (irradiance_size - 1) || irradiance_size < 16 || irradiance_size > 8192))
            throw std::runtime_error("--irradiance-size: expected a power of two in 16..8192, got " +
                                     std::to_string(irradiance_size));
        options.irradiance_size = irradiance_size;
        options.stretch_correction = !no_stretch;
        options.transmission = transmission == "on"    ? render::Transmission::On
                               : transmission == "off" ? render::Transmission::Off
                                                       : render::Transmission::Auto;
        options.specular = !no_specular;
        options.baked_surface = !no_baked;
        options.cross_seams = !no_seams;
        options.bspline_levels = !bilinear_levels;
        options.exposure = exposure;
        options.floor_pass = floor;
        options.exitance_pass = !dump_dir.empty();

        progress.stage("loading the scene");
        const scene::Scene scene = scene_path.empty() ? scene::default_scene() : scene::load_scene_file(scene_path);
        progress.stage("preparing the GPU scene");
        gpu::ContextOptions co;
        co.validation = validation;
        co.device = device;
        gpu::Context ctx(co);
        render::Renderer renderer(ctx, scene);

        const int frames = std::max(bench, 1);
        std::map<std::string, std::vector<double>> pass_ms;
        std::vector<std::string> order;
        std::vector<double> frame_ms;
        render::FramePlan first_plan;
        for (int f = 0; f < frames; ++f) {
            progress.stage("rendering frame " + std::to_string(f + 1) + " of " + std::to_string(frames));
            const render::FramePlan plan = renderer.plan(options);
            if (f == 0) {
                first_plan = plan;
                if (explain && !json) std::cout << plan.explain();
            }
            const render::FrameResult r = renderer.render(plan);
            // The first frame also makes the static stretch maps; benchmark the steady state.
            if (bench > 1 && f == 0) continue;
            for (const auto& t : r.timings) {
                if (!pass_ms.count(t.name)) order.push_back(t.name);
                pass_ms[t.name].push_back(t.ms);
            }
            frame_ms.push_back(r.frame_ms);
        }

        progress.stage("writing the outputs");
        if (!out_png.empty()) scene::write_png(out_png, renderer.read_ldr());
        if (!out_exr.empty()) scene::write_exr(out_exr, renderer.read_hdr());
        if (!dump_dir.empty()) {
            std::filesystem::create_directories(dump_dir);
            for (const auto& name : renderer.resource_names()) {
                if (name == render::ldr_name() || name == render::camera_depth_name() || name.rfind("blur-temp", 0) == 0) continue;
                scene::write_exr(std::filesystem::path(dump_dir) / (file_safe(name) + ".exr"), renderer.read_resource(name));
            }
        }

        if (json) {
            nlohmann::json j;
            j["device"] = ctx.device_name();
            j["width"] = options.width;
            j["height"] = options.height;
            j["frames_timed"] = frame_ms.size();
            j["frame_ms"] = median(frame_ms);
            j["passes"] = nlohmann::json::array();
            for (const auto& n : order) j["passes"].push_back({{"name", n}, {"median_ms", median(pass_ms[n])}});
            if (explain) j["plan"] = first_plan.to_json();
            std::cout << j.dump(2) << "\n";
        } else {
            std::printf("device: %s, %ux%u, %zu frame(s) timed\n", ctx.device_name().c_str(), options.width,
                        options.height, frame_ms.size());
            for (const auto& n : order) std::printf("  %-28s %9.3f ms\n", n.c_str(), median(pass_ms[n]));
            std::printf("  %-28s %9.3f ms\n", "frame (GPU)", median(frame_ms));
        }
        if (validation && ctx.validation_message_count() > 0) {
            std::fprintf(stderr, "skin-capture: error: %zu validation message(s)\n", ctx.validation_message_count());
            return 2;
        }
        return 0;
    } catch (const std::exception& e) {
        cli::print_error("skin-capture", e.what());
        return 1;
    }
}
