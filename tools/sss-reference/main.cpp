// sss-reference: renders the view skin-capture renders, on the CPU, with exact ray-traced
// visibility and the diffusion integral computed by brute-force probe sampling, the hierarchical
// method of Jensen & Buhler (2002), or photon tracing through the medium. Argument parsing and
// output only; the work is in src/reference/.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <tuple>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/cli.h"
#include "reference/frame.h"
#include "scene/image_io.h"
#include "scene/scene_loader.h"

namespace {

// A progress line on stderr, redrawn at most 10 times a second, shown only once work has run
// for over a second (so quick runs print nothing).
class ProgressBar {
public:
    void operator()(double done, const std::string& what) {
        std::lock_guard<std::mutex> lock(mutex_);
        const double t = std::chrono::duration<double>(clock::now() - start_).count();
        if (t < 1.0 || t - last_ < 0.1) return;
        last_ = t;
        const int width = 30, filled = int(done * width + 0.5);
        std::fprintf(stderr, "\rsss-reference: %-18s [%s%s] %5.1f %%  %6.1f s", what.c_str(),
                     std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(), 100.0 * done, t);
        shown_ = true;
    }
    // Done: keep the last bar on its line. Failed: erase it, so the error is the only line left.
    void finish(bool ok = true) {
        if (shown_) std::fprintf(stderr, ok ? "\n" : "\r\033[K");
        shown_ = false;
    }

private:
    using clock = std::chrono::steady_clock;
    std::mutex mutex_;
    clock::time_point start_ = clock::now();
    double last_ = -1;
    bool shown_ = false;
};

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"sss-reference: CPU ground truth for the skin renderer (exact visibility; brute | hierarchical | photon)"};
    std::string scene_path, out_exr, out_png, exitance_out, size = "640x360", method = "brute", model = "gaussians";
    reference::ReferenceOptions opt;
    bool json = false;
    float exposure = 1.0f;
    app.add_option("--scene", scene_path, "scene JSON (default: the embedded default scene)");
    app.add_option("--out", out_exr, "EXR output: linear HDR radiance (diffuse + specular)");
    app.add_option("--png", out_png, "PNG output (the GPU's tone map)");
    app.add_option("--exitance-out", exitance_out, "EXR output: diffuse exitance M per pixel (alpha: coverage)");
    app.add_option("--size", size, "frame size WxH")->capture_default_str();
    app.add_option("--method", method, "brute | hierarchical | photon")->capture_default_str();
    app.add_option("--profile-model", model, "gaussians (the profile's sum) | dipole | multipole (exact model of the profile's source medium)")->capture_default_str();
    app.add_option("--samples", opt.brute_samples, "brute: probe samples per pixel")->capture_default_str();
    app.add_option("--pixel-grid", opt.pixel_grid, "n: each pixel is the mean over n x n sub-pixel centres (a box filter; 1: the pixel centre, as the GPU samples), the probe samples shared among them")->capture_default_str();
    app.add_option("--near-samples", opt.near_samples, "hierarchical: probe samples where irradiance varies near x_o")->capture_default_str();
    app.add_option("--tangent-share", opt.tangent_share, "share of probe samples along each tangent axis (0 .. 0.5; pbrt-v4: 0.25)")->capture_default_str();
    app.add_option("--epsilon", opt.epsilon, "hierarchical: solid-angle tolerance of a node used whole (sr)")->capture_default_str();
    app.add_option("--sample-spacing", opt.sample_spacing_mm, "hierarchical: irradiance sample spacing in mm (0: automatic)");
    app.add_option("--photons", opt.photons, "photon: photons per light")->check(cli::NonNegativeInteger)->capture_default_str();
    app.add_option("--gather-radius", opt.gather_radius_mm, "photon: density-estimation radius in mm (0: automatic)");
    app.add_option("--time-limit", opt.time_limit_s, "seconds; stop with an error if the estimate cannot finish in time");
    app.add_option("--seed", opt.seed, "random seed (results are deterministic per seed)")->check(cli::NonNegativeInteger)->capture_default_str();
    app.add_option("--exposure", exposure, "exposure for the PNG")->check(cli::PositiveFinite)->capture_default_str();
    app.add_flag("--json", json, "print settings, sample counts, timings and the reference's own error as JSON");
    if (const auto rc = cli::parse(app, argc, argv, "sss-reference")) return *rc;

    ProgressBar bar;
    try {
        std::tie(opt.width, opt.height) = cli::parse_size(size, "--size");
        opt.method = reference::parse_method(method);
        opt.profile_model = reference::parse_profile_model(model);
        if (opt.brute_samples < 1 || opt.brute_samples > 1 << 20) throw std::runtime_error("--samples: expected 1..1048576");
        if (opt.near_samples < 1 || opt.near_samples > 1 << 20) throw std::runtime_error("--near-samples: expected 1..1048576");
        if (opt.pixel_grid < 1 || opt.pixel_grid > reference::kMaxPixelGrid)
            throw std::runtime_error("--pixel-grid: expected 1.." + std::to_string(reference::kMaxPixelGrid));
        if (!(opt.tangent_share >= 0 && opt.tangent_share <= 0.5)) throw std::runtime_error("--tangent-share: expected 0 .. 0.5");
        if (!(opt.epsilon > 0 && opt.epsilon < 100)) throw std::runtime_error("--epsilon: expected a solid angle in (0, 100) sr");
        if (!(opt.sample_spacing_mm >= 0 && std::isfinite(opt.sample_spacing_mm)))
            throw std::runtime_error("--sample-spacing: expected a finite spacing >= 0 mm");
        if (!(opt.time_limit_s >= 0 && std::isfinite(opt.time_limit_s))) throw std::runtime_error("--time-limit: expected seconds >= 0");
        if (opt.photons < 1) throw std::runtime_error("--photons: expected at least 1");
        if (!(exposure > 0 && std::isfinite(exposure))) throw std::runtime_error("--exposure: expected a finite value > 0");
        if (out_exr.empty() && out_png.empty() && exitance_out.empty() && !json)
            throw std::runtime_error("nothing to write: give --out, --png, --exitance-out or --json");
        opt.progress = [&bar](double d, const std::string& w) { bar(d, w); };

        const scene::Scene sc = scene_path.empty() ? scene::default_scene() : scene::load_scene_file(scene_path);
        const reference::ReferenceFrame f = reference::render_reference(sc, opt);
        bar.finish();
        if (!out_exr.empty()) scene::write_exr(out_exr, f.radiance);
        if (!out_png.empty()) scene::write_png(out_png, reference::tonemap(f.radiance, exposure));
        if (!exitance_out.empty()) scene::write_exr(exitance_out, f.exitance);
        if (json) {
            nlohmann::json j = f.stats;
            j["scene"] = sc.origin;
            std::cout << j.dump(2) << "\n";
        } else {
            std::printf("%s: %ux%u, %s, %.2f s (prepare %.2f s), mean relative standard error %.3g\n",
                        sc.origin.c_str(), opt.width, opt.height, method.c_str(), f.stats["seconds_total"].get<double>(),
                        f.stats["seconds_prepare"].get<double>(), f.stats["mean_relative_standard_error"].get<double>());
        }
        return 0;
    } catch (const std::exception& e) {
        bar.finish(false);
        cli::print_error("sss-reference", e.what());
        return 1;
    }
}
