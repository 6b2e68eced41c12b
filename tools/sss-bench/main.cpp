// sss-bench: error against run time for every method and setting. Renders each GPU setting of the
// sweep (sweep.cpp) on each scene, times it (median of N frames after a warm-up frame, per-pass
// GPU timestamps), measures its diffuse radiance against a CPU brute-force reference with the same
// profile (cached on disk), compares the CPU references with each other (hierarchical vs brute,
// brute vs photon tracing, other profile models), and writes results.csv, results.json, heat maps
// and a Pareto plot.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include "cli/cli.h"
#include <nlohmann/json.hpp>

#include "gpu/context.h"
#include "metrics.h"
#include "reference/frame.h"
#include "reference/geometry.h"
#include "reference/medium.h"
#include "reference/shading.h"
#include "reference_cache.h"
#include "render/renderer.h"
#include "scene/embedded_assets.h"
#include "scene/image_io.h"
#include "scene/scene_loader.h"
#include "sss/profile_reduce.h"
#include "sweep.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct BenchError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// ---------------------------------------------------------------------------------------------
// Scenes

struct SceneEntry {
    std::string name;
    std::function<scene::Scene()> load;
};

scene::Scene embedded_scene(const std::string& file) {
    const auto text = scene::find_embedded_asset("scenes/" + file);
    if (!text) throw BenchError("embedded:scenes/" + file + ": missing from the build");
    return scene::parse_scene_json(*text, std::string(scene::kEmbeddedPrefix) + "scenes",
                                   std::string(scene::kEmbeddedPrefix) + "scenes/" + file);
}

// The default list: the slab with a shadow edge, the sphere, the procedural bust, and the head scan
// when ../shared has it (never in the quick sweep).
std::vector<SceneEntry> default_scenes(bool quick) {
    std::vector<SceneEntry> s = {
        {"slab-edge", [] { return embedded_scene("slab-edge.json"); }},
        {"sphere", [] { return embedded_scene("sphere.json"); }},
        {"bust", [] { return scene::default_scene(); }},
    };
    if (!quick && fs::exists(fs::path(SSS_BENCH_SHARED_DIR) / "assets" / "lee-perry-smith"))
        s.push_back({"head", [] { return scene::load_scene_file(fs::path(SSS_BENCH_ASSETS) / "scenes" / "lee-perry-smith.json"); }});
    return s;
}

int max_gaussians(const scene::Scene& s) {
    int k = 0;
    for (const auto& o : s.objects)
        if (o.material.profile) k = std::max(k, int(o.material.profile->gaussians.size()));
    return k;
}

scene::Scene with_gaussians(scene::Scene s, int count) {
    if (count > 0)
        for (auto& o : s.objects)
            if (o.material.profile) o.material.profile = sss::reduce_gaussians(*o.material.profile, count);
    return s;
}

// The pixels the errors are measured on: interior pixels (reference::interior_mask: all four
// neighbours show the same object, so silhouette pixels are left out) of objects with a profile
// (of every object when none has one).
bench::PixelMask object_pixels(const scene::Scene& s, const reference::ReferenceFrame& f) {
    bool any_profile = false;
    for (const auto& o : s.objects) any_profile |= o.material.profile.has_value();
    const auto interior = reference::interior_mask(f.object_id, f.width, f.height);
    bench::PixelMask m;
    const size_t n = size_t(f.width) * f.height;
    m.compare.assign(n, false);
    m.object.assign(n, false);
    for (size_t p = 0; p < n; ++p) {
        const int id = f.object_id[p];
        if (id < 0 || id >= int(s.objects.size())) continue;
        m.object[p] = !any_profile || s.objects[id].material.profile.has_value();
        m.compare[p] = m.object[p] && interior[p];
    }
    return m;
}

// The pixels of thin parts lit from behind (issue 10's region), from the scene's geometry alone
// (exact ray casts, independent of the GPU's shadow maps): a compared pixel whose surface point P
// has a profile with a transmittance table T and an inward thickness t (the ray from P along the
// inward geometric normal to the object's far face) below the table's reach, and a light that
// reaches that far face Q (exact visibility as the reference shades it, cos_b = N_Q . L > 0) with
// cos_b T_c(t) >= cutoff R_c in some channel: the plan's transmission rule, per pixel.
bench::PixelMask thin_lit_pixels(const scene::Scene& s, const bench::PixelMask& mask, uint32_t w, uint32_t h) {
    bench::PixelMask thin{std::vector<bool>(mask.compare.size(), false), mask.object};
    const reference::SceneGeometry geometry(s);
    const reference::Shading shading(geometry);
    const reference::CameraRays rays(s, w, h);
    const float eps = 8.0f * geometry.ray_epsilon();
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const size_t p = size_t(y) * w + x;
            if (!mask.compare[p]) continue;
            glm::vec3 o, d;
            rays.ray(x, y, o, d);
            const auto hit = geometry.intersect(o, d);
            if (!hit) continue;
            const scene::Object& obj = s.objects[hit->object];
            const auto& profile = obj.material.profile;
            if (!profile || !profile->transmittance) continue;
            const sss::TransmittanceTable& table = *profile->transmittance;
            const glm::vec3 N = glm::normalize(hit->geometric_normal);
            const auto far = geometry.intersect_object(hit->object, hit->position - N * eps, -N);
            if (!far) continue;
            const double t_mm = (far->t + eps) / obj.world_units_per_mm;
            if (!(t_mm < table.reach_mm())) continue;
            const sss::Rgb R = profile->weight_sum();
            for (int l = 0; l < int(s.lights.size()) && !thin.compare[p]; ++l) {
                glm::vec3 L;
                if (shading.light_irradiance(l, *far, L) == glm::vec3(0.0f)) continue;
                const double cos_b = glm::dot(glm::normalize(far->geometric_normal), L);
                if (!(cos_b > 0)) continue;
                for (int c = 0; c < 3; ++c)
                    if (cos_b * table.evaluate(c, t_mm) >= table.cutoff * R[c]) thin.compare[p] = true;
            }
        }
    return thin;
}

// ---------------------------------------------------------------------------------------------
// Rows

struct Row {
    std::string scene, method, setting, against, device;
    json knobs = json::object();
    double ms = kNaN;                              // per frame (GPU), or per reference run (CPU)
    std::vector<std::pair<std::string, double>> passes;  // GPU: median ms per pass, plan order
    uint32_t irradiance_size = 0;
    int levels = -1;
    reference::ImageError diffuse;
    std::optional<reference::ImageError> exitance;
    double reference_rel_stderr = kNaN;            // the reference's own mean relative standard error
    std::string heatmap;
    bool cached = false;
};

struct Skip {
    std::string scene, method, setting, reason;
};

double median(std::vector<double> v) {
    if (v.empty()) return kNaN;
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// Pass names are "kind[object][level]": the kind is what the CSV's ms_* columns group by.
std::string pass_group(const std::string& name) {
    const std::string kind = name.substr(0, name.find('['));
    if (kind == "blur-u" || kind == "blur-v") return "blur";
    if (kind == "shadow" || kind == "irradiance" || kind == "final" || kind == "tonemap") return kind;
    return "other";
}
const std::vector<std::string> kPassGroups = {"shadow", "irradiance", "blur", "final", "tonemap", "other"};

std::string file_safe(const std::string& s) {
    std::string o;
    for (char c : s) o += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.' ? c : '_';
    return o;
}

std::string fmt(double v, int precision = 6) {
    if (std::isnan(v)) return "";
    std::ostringstream s;
    s.precision(precision);
    s << v;
    return s.str();
}

std::string csv_field(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string o = "\"";
    for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
    return o + "\"";
}

// The scalar figures are the worst channel.
double worst(const reference::ImageError& e, double reference::ChannelError::*field) {
    return std::max({e.channel[0].*field, e.channel[1].*field, e.channel[2].*field});
}
double rel_rms(const reference::ImageError& e) { return worst(e, &reference::ChannelError::relative_rms); }
double p95(const reference::ImageError& e) { return worst(e, &reference::ChannelError::p95); }
double max_error(const reference::ImageError& e) { return worst(e, &reference::ChannelError::max); }

json stats_json(const reference::ImageError& e) {
    json j;
    j["pixels"] = e.pixels;
    j["rel_rms"] = rel_rms(e), j["p95"] = p95(e), j["max"] = max_error(e);
    // RMS without the worst 1 % of pixels (shadow-map edges, rims): where a few pixels carry the RMS.
    j["rel_rms_99"] = worst(e, &reference::ChannelError::relative_rms_99);
    for (const char* k : {"rel_rms", "rel_rms_99", "p95", "max", "mean_ratio"}) j[std::string(k) + "_rgb"] = json::array();
    for (const auto& c : e.channel) {
        j["rel_rms_rgb"].push_back(c.relative_rms);
        j["rel_rms_99_rgb"].push_back(c.relative_rms_99);
        j["p95_rgb"].push_back(c.p95);
        j["max_rgb"].push_back(c.max);
        j["mean_ratio_rgb"].push_back(c.mean_ratio);
    }
    return j;
}

json row_json(const Row& r) {
    json j;
    j["scene"] = r.scene, j["method"] = r.method, j["setting"] = r.setting, j["against"] = r.against;
    j["device"] = r.device, j["knobs"] = r.knobs;
    j["ms"] = std::isnan(r.ms) ? json(nullptr) : json(r.ms);
    j["passes"] = json::array();
    for (const auto& [n, ms] : r.passes) j["passes"].push_back({{"name", n}, {"ms", ms}});
    if (r.irradiance_size) j["irradiance_size"] = r.irradiance_size;
    if (r.levels >= 0) j["levels"] = r.levels;
    j["diffuse"] = stats_json(r.diffuse);
    j["exitance"] = r.exitance ? stats_json(*r.exitance) : json(nullptr);
    if (!std::isnan(r.reference_rel_stderr)) j["reference_rel_stderr"] = r.reference_rel_stderr;
    j["heatmap"] = r.heatmap;
    j["cached"] = r.cached;
    return j;
}

void write_csv(const fs::path& path, const std::vector<Row>& rows) {
    std::ofstream out(path);
    out << "scene,method,setting,against,device,ms";
    for (const auto& g : kPassGroups) out << ",ms_" << g;
    out << ",irradiance_size,levels,pixels,rel_rms,p95,max";
    for (const char* k : {"rel_rms", "p95", "max", "mean_ratio"})
        for (const char* c : {"r", "g", "b"}) out << "," << k << "_" << c;
    out << ",exit_rel_rms,exit_p95,exit_max,reference_rel_stderr,heatmap\n";
    for (const auto& r : rows) {
        out << csv_field(r.scene) << "," << csv_field(r.method) << "," << csv_field(r.setting) << ","
            << csv_field(r.against) << "," << csv_field(r.device) << "," << fmt(r.ms);
        std::map<std::string, double> group;
        for (const auto& [n, ms] : r.passes) group[pass_group(n)] += ms;
        for (const auto& g : kPassGroups) out << "," << (r.passes.empty() ? "" : fmt(group[g]));
        out << "," << (r.irradiance_size ? std::to_string(r.irradiance_size) : "") << ","
            << (r.levels >= 0 ? std::to_string(r.levels) : "") << "," << r.diffuse.pixels << "," << fmt(rel_rms(r.diffuse))
            << "," << fmt(p95(r.diffuse)) << "," << fmt(max_error(r.diffuse));
        for (int k = 0; k < 4; ++k)
            for (int c = 0; c < 3; ++c) {
                const auto& ce = r.diffuse.channel[c];
                out << "," << fmt(k == 0 ? ce.relative_rms : k == 1 ? ce.p95 : k == 2 ? ce.max : ce.mean_ratio);
            }
        if (r.exitance) out << "," << fmt(rel_rms(*r.exitance)) << "," << fmt(p95(*r.exitance)) << "," << fmt(max_error(*r.exitance));
        else out << ",,,";
        out << "," << fmt(r.reference_rel_stderr) << "," << csv_field(r.heatmap) << "\n";
    }
    if (!out) throw BenchError(path.string() + ": cannot write");
}

// ---------------------------------------------------------------------------------------------
// Exitance in texture space: the GPU's exitance texture (post-scatter albedo x M, per texel) looked
// up bilinearly at each compared pixel's surface UV (found by casting the same pixel ray as the
// reference), against the reference's M(x_o) x post-scatter albedo at that point.

class ExitanceProbe {
public:
    ExitanceProbe(const scene::Scene& s, uint32_t w, uint32_t h) : geometry_(s), shading_(geometry_), rays_(s, w, h) {
        const size_t n = size_t(w) * h;
        hits_.resize(n);
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                glm::vec3 o, d;
                rays_.ray(x, y, o, d);
                hits_[size_t(y) * w + x] = geometry_.intersect(o, d);
            }
    }

    // The reference's exitance with the post-scatter albedo applied (what the GPU texture holds).
    scene::ImageRgba32f reference_exitance(const reference::ReferenceFrame& f) const {
        scene::ImageRgba32f out = f.exitance;
        for (size_t p = 0; p < hits_.size(); ++p) {
            if (!hits_[p]) continue;
            const glm::vec3 a = shading_.material_at(*hits_[p]).post_albedo;
            for (int c = 0; c < 3; ++c) out.rgba[p * 4 + c] *= a[c];
        }
        return out;
    }

    // The GPU's texture-space exitance at each pixel's UV (wrap, bilinear, divided by coverage).
    scene::ImageRgba32f gpu_exitance(render::Renderer& renderer, uint32_t w, uint32_t h) const {
        std::map<int, scene::ImageRgba32f> tex;
        scene::ImageRgba32f out;
        out.width = int(w), out.height = int(h);
        out.rgba.assign(size_t(w) * h * 4, 0.0f);
        for (size_t p = 0; p < hits_.size(); ++p) {
            if (!hits_[p]) continue;
            const int oi = hits_[p]->object;
            if (!tex.count(oi)) tex[oi] = renderer.read_resource(render::exitance_name(renderer.scene().objects[oi]));
            const auto& t = tex[oi];
            const glm::vec2 uv = hits_[p]->uv;
            const double fx = uv.x * t.width - 0.5, fy = uv.y * t.height - 0.5;
            const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
            const double ax = fx - x0, ay = fy - y0;
            double acc[4] = {0, 0, 0, 0};
            for (int dy = 0; dy < 2; ++dy)
                for (int dx = 0; dx < 2; ++dx) {
                    const int x = ((x0 + dx) % t.width + t.width) % t.width, y = ((y0 + dy) % t.height + t.height) % t.height;
                    const double wgt = (dx ? ax : 1 - ax) * (dy ? ay : 1 - ay);
                    for (int c = 0; c < 4; ++c) acc[c] += wgt * t.rgba[(size_t(y) * t.width + x) * 4 + c];
                }
            for (int c = 0; c < 3; ++c) out.rgba[p * 4 + c] = float(acc[3] > 1e-6 ? acc[c] / acc[3] : kNaN);
            out.rgba[p * 4 + 3] = 1.0f;
        }
        return out;
    }

private:
    reference::SceneGeometry geometry_;
    reference::Shading shading_;
    reference::CameraRays rays_;
    std::vector<std::optional<reference::SurfaceHit>> hits_;
};

// ---------------------------------------------------------------------------------------------

struct Args {
    std::vector<std::string> scene_files;
    std::string out = "bench-out", size = "640x360", cache, device;
    std::vector<std::string> scene_filter, method_filter;
    std::vector<double> epsilons;
    int frames = 5;
    uint64_t photons = 0;
    int brute_samples = 0;
    int pixel_grid = 1;
    bool quick = false, json_out = false, no_cache = false, validation = false, no_plot = false, no_heatmaps = false;
};

const std::vector<std::string> kReferenceMethods = {"hierarchical", "photon", "dipole", "multipole"};

void parse_size(const std::string& size, uint32_t& w, uint32_t& h) {
    std::smatch m;
    if (!std::regex_match(size, m, std::regex(R"((\d{1,5})x(\d{1,5}))")) || std::stoul(m[1]) < 8 || std::stoul(m[2]) < 8 ||
        std::stoul(m[1]) > 8192 || std::stoul(m[2]) > 8192)
        throw BenchError("--size: expected WxH with 8..8192, got '" + size + "'");
    w = uint32_t(std::stoul(m[1])), h = uint32_t(std::stoul(m[2]));
}

class Bench {
public:
    explicit Bench(const Args& a) : args_(a), cache_(a.no_cache ? fs::path() : fs::path(a.cache)) {
        parse_size(a.size, width_, height_);
        for (const auto& m : a.method_filter) {
            const auto gpu = bench::gpu_method_names();
            if (std::find(gpu.begin(), gpu.end(), m) == gpu.end() &&
                std::find(kReferenceMethods.begin(), kReferenceMethods.end(), m) == kReferenceMethods.end()) {
                std::string known;
                for (const auto& n : gpu) known += n + ", ";
                for (const auto& n : kReferenceMethods) known += n + (n == kReferenceMethods.back() ? "" : ", ");
                throw BenchError("--methods: unknown method '" + m + "' (known: " + known + ")");
            }
        }
        for (double e : a.epsilons)
            if (!(e > 0 && e < 10)) throw BenchError("--epsilons: each must be in (0, 10), got " + fmt(e));
    }

    bool wants(const std::string& method) const {
        return args_.method_filter.empty() ||
               std::find(args_.method_filter.begin(), args_.method_filter.end(), method) != args_.method_filter.end();
    }

    // Brute, hierarchical and photon frames with this run's size and seed; the quick sweep's are coarse.
    reference::ReferenceOptions reference_options(reference::Method method) const {
        reference::ReferenceOptions o;
        o.width = width_, o.height = height_;
        o.method = method;
        o.seed = 1;
        if (args_.quick) {
            o.brute_samples = 64;
            o.near_samples = 64;
            o.max_surface_samples = 200'000;
            o.photons = 200'000;
        }
        if (args_.photons) o.photons = args_.photons;
        if (args_.brute_samples) o.brute_samples = o.near_samples = args_.brute_samples;
        o.pixel_grid = args_.pixel_grid;
        return o;
    }

    bench::TimedReference reference(const scene::Scene& s, const std::string& name, const reference::ReferenceOptions& o,
                                    const std::string& what) {
        status(name + ": " + what + " reference...");
        auto r = cache_.get(s, name, o);
        status(name + ": " + what + (r.from_cache ? " (from the cache)" : "") + " " + fmt(r.seconds, 4) + " s");
        references_.push_back({{"scene", name}, {"what", what}, {"seconds", r.seconds}, {"cached", r.from_cache},
                               {"stats", r.frame.stats}});
        return r;
    }

    void status(const std::string& line) const {
        if (!args_.json_out || isatty(2)) std::fprintf(stderr, "sss-bench: %s\n", line.c_str());
    }

    gpu::Context& context() {
        if (!ctx_) {
            gpu::ContextOptions co;
            co.validation = args_.validation;
            co.device = args_.device;
            ctx_ = std::make_unique<gpu::Context>(co);
        }
        return *ctx_;
    }

    void heat_map(Row& row, const bench::ErrorImage& img) {
        if (args_.no_heatmaps) return;
        const fs::path rel = fs::path("heatmaps") / file_safe(row.scene) /
                             (file_safe(row.method + "_" + row.setting + (row.against == "brute" ? "" : "_vs_" + row.against)) + ".png");
        fs::create_directories((fs::path(args_.out) / rel).parent_path());
        scene::write_png(fs::path(args_.out) / rel, bench::heat_map(img));
        row.heatmap = rel.string();
    }

    Row compared(const std::string& scene_name, const std::string& method, const std::string& setting,
                 const std::string& against, const scene::ImageRgba32f& test, const scene::ImageRgba32f& ref,
                 const bench::PixelMask& mask) {
        Row r;
        r.scene = scene_name, r.method = method, r.setting = setting, r.against = against;
        r.diffuse = reference::compare_images(test, ref, mask.compare);
        heat_map(r, bench::error_image(test, ref, mask));
        return r;
    }

    void run_scene(const SceneEntry& entry, const scene::Scene& s) {
        const std::string& name = entry.name;
        const auto brute = reference(s, name, reference_options(reference::Method::Brute), "brute");
        const bench::PixelMask mask = object_pixels(s, brute.frame);
        if (mask.count() == 0) throw BenchError(name + ": no object pixel in the view at " + args_.size);

        if (wants("hierarchical"))
            for (double eps : epsilons()) {
                auto o = reference_options(reference::Method::Hierarchical);
                o.epsilon = eps;
                const auto h = reference(s, name, o, "hierarchical eps=" + fmt(eps));
                Row r = compared(name, "hierarchical", "eps=" + fmt(eps), "brute", h.frame.diffuse, brute.frame.diffuse, mask);
                r.reference_rel_stderr = mean_relative_stderr(brute.frame, mask);
                finish_reference_row(r, h);
            }

        // Photon tracing: the exact transport the profile approximates, where the profile names a medium.
        std::optional<bench::TimedReference> photon;
        std::optional<bench::PixelMask> thin;  // thin parts lit from behind, where photon tracing ran
        if (wants("photon") && args_.quick && name != "slab-edge") {
            // The quick sweep traces photons through the slab only, to stay within its time budget;
            // the full sweep traces every scene whose profile names a medium.
            skip(name, "photon", "-", "quick sweep: photon tracing on slab-edge only");
        } else if (wants("photon")) {
            try {
                photon = reference(s, name, reference_options(reference::Method::Photon), "photon");
            } catch (const sss::Error& e) {
                skip(name, "photon", "-", e.what());
            }
            if (photon) {
                Row r = compared(name, "brute", "profile=gaussians", "photon", brute.frame.diffuse, photon->frame.diffuse, mask);
                r.reference_rel_stderr = mean_relative_stderr(photon->frame, mask);
                finish_reference_row(r, brute);
                // The same on the thin parts lit from behind alone (against = photon-thin), where
                // there are any: light through thin parts is what photon tracing carries exactly.
                thin = thin_lit_pixels(s, mask, width_, height_);
                if (thin->count() == 0) {
                    thin.reset();
                    skip(name, "photon-thin", "-", "no thin part lit from behind in view");
                } else {
                    status(name + ": " + std::to_string(thin->count()) + " pixels of thin parts lit from behind");
                    Row rt = compared(name, "brute", "profile=gaussians", "photon-thin", brute.frame.diffuse,
                                      photon->frame.diffuse, *thin);
                    rt.reference_rel_stderr = mean_relative_stderr(photon->frame, *thin);
                    finish_reference_row(rt, brute);
                }
            }
        }

        // GPU settings against brute, and against photon tracing where it ran (light through thin
        // parts, which the Gaussian profile's integral carries only by the 3-D distance).
        run_gpu(name, s, brute.frame, photon ? &photon->frame : nullptr, mask, thin ? &*thin : nullptr);

        // The exact radial profile of the profile's medium instead of its Gaussian fit.
        for (const auto& [model_name, model] : {std::pair{"dipole", reference::ProfileModel::Dipole},
                                                std::pair{"multipole", reference::ProfileModel::Multipole}}) {
            if (!wants(model_name) || (args_.quick && model != reference::ProfileModel::Dipole)) continue;
            auto o = reference_options(reference::Method::Brute);
            o.profile_model = model;
            std::optional<bench::TimedReference> m;
            try {
                m = reference(s, name, o, std::string("brute profile=") + model_name);
            } catch (const sss::Error& e) {
                skip(name, "brute", std::string("profile=") + model_name, e.what());
                continue;
            }
            const std::string setting = std::string("profile=") + model_name;
            Row r = compared(name, "brute", setting, "brute", m->frame.diffuse, brute.frame.diffuse, mask);
            r.reference_rel_stderr = mean_relative_stderr(brute.frame, mask);
            finish_reference_row(r, *m);
            if (photon) {
                Row rp = compared(name, "brute", setting, "photon", m->frame.diffuse, photon->frame.diffuse, mask);
                rp.reference_rel_stderr = mean_relative_stderr(photon->frame, mask);
                finish_reference_row(rp, *m);
            }
        }
    }

    std::vector<double> epsilons() const {
        if (!args_.epsilons.empty()) return args_.epsilons;
        return args_.quick ? std::vector<double>{0.05} : std::vector<double>{0.02, 0.05, 0.1, 0.3};
    }

    static double mean_relative_stderr(const reference::ReferenceFrame& f, const bench::PixelMask& mask) {
        if (f.diffuse_error.rgba.size() != f.diffuse.rgba.size()) return kNaN;
        double sum = 0;
        size_t n = 0;
        for (size_t p = 0; p < mask.compare.size(); ++p)
            if (mask.compare[p])
                for (int c = 0; c < 3; ++c)
                    if (f.diffuse.rgba[p * 4 + c] > 0) sum += f.diffuse_error.rgba[p * 4 + c] / f.diffuse.rgba[p * 4 + c], ++n;
        return n ? sum / double(n) : kNaN;
    }

    void finish_reference_row(Row& r, const bench::TimedReference& timed) {
        r.device = "cpu";
        r.ms = timed.seconds * 1000.0;
        r.cached = timed.from_cache;
        rows_.push_back(r);
    }

    void skip(const std::string& scene, const std::string& method, const std::string& setting, const std::string& why) {
        status(scene + ": " + method + (setting == "-" ? "" : " " + setting) + " skipped: " + why);
        skipped_.push_back({scene, method, setting, why});
    }

    void run_gpu(const std::string& name, const scene::Scene& s, const reference::ReferenceFrame& ref,
                 const reference::ReferenceFrame* photon, const bench::PixelMask& mask, const bench::PixelMask* thin) {
        bench::SweepScope scope;
        scope.max_gaussians = std::max(1, max_gaussians(s));
        scope.quick = args_.quick;
        std::vector<std::string> gpu_methods;
        for (const auto& m : bench::gpu_method_names())
            if (wants(m)) gpu_methods.push_back(m);
        if (gpu_methods.empty()) return;
        const auto settings = bench::gpu_settings(scope, gpu_methods);

        const double ref_stderr = mean_relative_stderr(ref, mask);
        std::optional<ExitanceProbe> probe;
        scene::ImageRgba32f ref_exitance;
        // One renderer per profile reduction (the scene the renderer holds), settings in table order.
        std::vector<int> counts;
        for (const auto& st : settings)
            if (std::find(counts.begin(), counts.end(), st.config.gaussians) == counts.end()) counts.push_back(st.config.gaussians);
        std::map<std::string, Row> by_key;
        for (int count : counts) {
            render::Renderer renderer(context(), with_gaussians(s, count));
            for (const auto& st : settings) {
                if (st.config.gaussians != count) continue;
                status(name + ": " + st.method + " " + st.label);
                render::RenderOptions options = st.config.options;
                options.width = width_, options.height = height_;
                std::map<std::string, std::vector<double>> pass_ms;
                std::vector<std::string> order;
                std::vector<double> frame_ms;
                render::FramePlan plan;
                for (int f = 0; f <= args_.frames; ++f) {  // frame 0: warm-up (and the static stretch maps)
                    plan = renderer.plan(options);
                    const render::FrameResult fr = renderer.render(plan);
                    if (f == 0) continue;
                    for (const auto& t : fr.timings) {
                        if (!pass_ms.count(t.name)) order.push_back(t.name);
                        pass_ms[t.name].push_back(t.ms);
                    }
                    frame_ms.push_back(fr.frame_ms);
                }
                const scene::ImageRgba32f hdr = renderer.read_hdr();
                Row r = compared(name, st.method, st.label, "brute", hdr, ref.diffuse, mask);
                r.reference_rel_stderr = ref_stderr;
                r.device = context().device_name();
                r.ms = median(frame_ms);
                for (const auto& n : order) r.passes.push_back({n, median(pass_ms[n])});
                for (const auto& [k, v] : st.knobs) r.knobs[k] = v;
                for (const auto& op : plan.objects)
                    if (op.texture_space) {
                        r.irradiance_size = op.irradiance_size;
                        r.levels = int(op.levels.size());
                        break;
                    }
                // Exitance in texture space: one more frame with the exitance pass (untimed).
                if (r.irradiance_size && ref.exitance.rgba.size() == ref.diffuse.rgba.size()) {
                    options.exitance_pass = true;
                    renderer.render(renderer.plan(options));
                    if (!probe) {
                        probe.emplace(s, width_, height_);
                        ref_exitance = probe->reference_exitance(ref);
                    }
                    r.exitance = reference::compare_images(probe->gpu_exitance(renderer, width_, height_), ref_exitance,
                                                           mask.compare);
                }
                rows_.push_back(r);
                if (photon) {
                    Row rp = r;
                    const Row against = compared(name, st.method, st.label, "photon", hdr, photon->diffuse, mask);
                    rp.against = against.against, rp.diffuse = against.diffuse, rp.heatmap = against.heatmap;
                    rp.reference_rel_stderr = mean_relative_stderr(*photon, mask);
                    rp.exitance = {};
                    rows_.push_back(rp);
                    if (thin) {
                        const Row on_thin = compared(name, st.method, st.label, "photon-thin", hdr, photon->diffuse, *thin);
                        rp.against = on_thin.against, rp.diffuse = on_thin.diffuse, rp.heatmap = on_thin.heatmap;
                        rp.reference_rel_stderr = mean_relative_stderr(*photon, *thin);
                        rows_.push_back(rp);
                    }
                }
            }
        }
    }

    void run() {
        const auto t0 = std::chrono::steady_clock::now();
        // Every scene is loaded (and so checked) before any work starts.
        std::vector<SceneEntry> entries;
        if (args_.scene_files.empty()) entries = default_scenes(args_.quick);
        for (const auto& f : args_.scene_files) {
            if (!fs::exists(f)) throw BenchError(f + ": no such scene file");
            entries.push_back({fs::path(f).stem().string(), [f] { return scene::load_scene_file(f); }});
        }
        if (!args_.scene_filter.empty()) {
            for (const auto& want : args_.scene_filter)
                if (std::none_of(entries.begin(), entries.end(), [&](const SceneEntry& e) { return e.name == want; })) {
                    std::string known;
                    for (const auto& e : entries) known += (known.empty() ? "" : ", ") + e.name;
                    throw BenchError("--scenes: no scene named '" + want + "' (available: " + known + ")");
                }
            std::erase_if(entries, [&](const SceneEntry& e) {
                return std::find(args_.scene_filter.begin(), args_.scene_filter.end(), e.name) == args_.scene_filter.end();
            });
        }
        std::vector<scene::Scene> scenes;
        for (const auto& e : entries) scenes.push_back(e.load());
        fs::create_directories(args_.out);
        for (size_t i = 0; i < entries.size(); ++i) {
            run_scene(entries[i], scenes[i]);
            // Written after every scene, so a long sweep that is stopped keeps what it measured.
            run_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            write_files();
        }
        write_outputs();
    }

    // The cheapest GPU setting (frame ms) whose relative RMS against brute is within each budget.
    json cheapest() const {
        json out = json::array();
        std::vector<std::string> scenes;
        for (const auto& r : rows_)
            if (std::find(scenes.begin(), scenes.end(), r.scene) == scenes.end()) scenes.push_back(r.scene);
        for (const auto& sc : scenes)
            for (double budget : {0.01, 0.02, 0.05}) {
                const Row* best = nullptr;
                const Row* closest = nullptr;
                for (const auto& r : rows_) {
                    if (r.scene != sc || r.device == "cpu" || r.against != "brute" || !bench::finite(r.diffuse)) continue;
                    if (!closest || rel_rms(r.diffuse) < rel_rms(closest->diffuse)) closest = &r;
                    if (rel_rms(r.diffuse) <= budget && (!best || r.ms < best->ms)) best = &r;
                }
                json j{{"scene", sc}, {"budget", budget}};
                if (best)
                    j.update({{"method", best->method}, {"setting", best->setting}, {"ms", best->ms}, {"rel_rms", rel_rms(best->diffuse)}});
                else if (closest)
                    j.update({{"method", nullptr}, {"closest", closest->method + " " + closest->setting},
                              {"closest_rel_rms", rel_rms(closest->diffuse)}});
                out.push_back(j);
            }
        return out;
    }

    json write_files() const {
        const fs::path out(args_.out);
        write_csv(out / "results.csv", rows_);
        json j;
        j["device"] = ctx_ ? json(ctx_->device_name()) : json(nullptr);
        j["width"] = width_, j["height"] = height_, j["frames"] = args_.frames, j["quick"] = args_.quick;
        j["run_seconds"] = run_seconds_;
        j["rows"] = json::array();
        for (const auto& r : rows_) j["rows"].push_back(row_json(r));
        j["skipped"] = json::array();
        for (const auto& s : skipped_) j["skipped"].push_back({{"scene", s.scene}, {"method", s.method}, {"setting", s.setting}, {"reason", s.reason}});
        j["cheapest"] = cheapest();
        j["references"] = references_;
        std::ofstream(out / "results.json") << j.dump(2) << "\n";
        return j;
    }

    void write_outputs() const {
        const fs::path out(args_.out);
        const json j = write_files();
        if (!args_.no_plot) {
            const std::string cmd = std::string("'") + SSS_BENCH_PYTHON + "' '" + SSS_BENCH_PLOT_SCRIPT + "' '" +
                                    (out / "results.json").string() + "' '" + (out / "pareto.png").string() + "'" +
                                    (args_.json_out ? " >&2" : "");
            if (std::system(cmd.c_str()) != 0)
                std::fprintf(stderr, "sss-bench: warning: the Pareto plot was not made (%s needs python3-matplotlib)\n",
                             SSS_BENCH_PLOT_SCRIPT);
        }
        if (args_.json_out) {
            std::cout << j.dump(2) << "\n";
            return;
        }
        print_table(j);
    }

    void print_table(const json& j) const {
        std::printf("%-10s %-12s %-38s %-7s %10s %8s %8s %8s %8s\n", "scene", "method", "setting", "against", "ms",
                    "rel_rms", "p95", "max", "exit_rms");
        for (const auto& r : rows_)
            std::printf("%-10s %-12s %-38s %-7s %10.3f %7.3f%% %7.3f%% %7.2f%% %7s\n", r.scene.c_str(), r.method.c_str(),
                        r.setting.c_str(), r.against.c_str(), r.ms, 100 * rel_rms(r.diffuse), 100 * p95(r.diffuse),
                        100 * max_error(r.diffuse), r.exitance ? (fmt(100 * rel_rms(*r.exitance), 3) + "%").c_str() : "-");
        for (const auto& s : skipped_)
            std::printf("skipped: %s %s %s: %s\n", s.scene.c_str(), s.method.c_str(), s.setting.c_str(), s.reason.c_str());
        std::printf("cheapest GPU setting within a relative-RMS budget (diffuse, against brute):\n");
        for (const auto& c : j["cheapest"]) {
            if (c["method"].is_null())
                std::printf("  %-10s <= %g%%: none (closest: %s, %.3f%%)\n", c["scene"].get<std::string>().c_str(),
                            100 * c["budget"].get<double>(), c.value("closest", std::string("-")).c_str(),
                            100 * c.value("closest_rel_rms", kNaN));
            else
                std::printf("  %-10s <= %g%%: %s %s, %.3f ms, %.3f%%\n", c["scene"].get<std::string>().c_str(),
                            100 * c["budget"].get<double>(), c["method"].get<std::string>().c_str(),
                            c["setting"].get<std::string>().c_str(), c["ms"].get<double>(), 100 * c["rel_rms"].get<double>());
        }
        std::printf("%zu rows, %.1f s, results in %s\n", rows_.size(), run_seconds_, args_.out.c_str());
    }

    size_t validation_messages() const { return ctx_ ? ctx_->validation_message_count() : 0; }

private:
    Args args_;
    bench::ReferenceCache cache_;
    uint32_t width_ = 0, height_ = 0;
    std::unique_ptr<gpu::Context> ctx_;
    std::vector<Row> rows_;
    std::vector<Skip> skipped_;
    json references_ = json::array();  // every reference frame used: time and the library's stats
    double run_seconds_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"sss-bench: error against run time for every method and setting (GPU frames against CPU references)"};
    Args a;
    app.add_option("scenes", a.scene_files, "scene files (default: slab-edge, sphere, bust, and the head scan when ../shared has it)");
    app.add_option("--out", a.out, "output folder: results.csv, results.json, pareto.png, heatmaps/")->capture_default_str();
    app.add_option("--size", a.size, "frame size WxH (GPU frames and references)")->capture_default_str();
    app.add_option("--frames", a.frames, "timed frames per GPU setting (after one warm-up frame)")
        ->check(CLI::Range(1, 1000))
        ->capture_default_str();
    app.add_option("--scenes", a.scene_filter, "only these scenes (names: slab-edge, sphere, bust, head, or a file's stem)")
        ->delimiter(',');
    app.add_option("--methods", a.method_filter, "only these methods: texture, screen, auto, off, hierarchical, photon, dipole, multipole")
        ->delimiter(',');
    app.add_option("--epsilons", a.epsilons, "hierarchical tolerances (default 0.02,0.05,0.1,0.3; quick 0.05)")->delimiter(',');
    app.add_option("--photons", a.photons, "photons per light for the photon reference (default: the library's)");
    app.add_option("--brute-samples", a.brute_samples, "probe samples per pixel of brute and of hierarchical's near part (default: the library's; quick 64)")
        ->check(CLI::Range(1, 1 << 20));
    app.add_option("--reference-pixel-grid", a.pixel_grid,
                   "n: each reference pixel is the mean over n x n sub-pixel centres (a box filter; 1: the pixel centre, as the GPU samples)")
        ->check(CLI::Range(1, reference::kMaxPixelGrid))
        ->capture_default_str();
    app.add_option("--cache", a.cache, "reference cache folder")->capture_default_str();
    app.add_flag("--no-cache", a.no_cache, "compute every reference afresh and store nothing");
    app.add_flag("--quick", a.quick, "reduced sweep: 160x90, 2 frames, a few settings, coarse references, no head scan");
    app.add_flag("--json", a.json_out, "print results.json to stdout instead of the table");
    app.add_option("--device", a.device, "Vulkan device: gpu | cpu | index | name substring");
    app.add_flag("--validation", a.validation, "enable VK_LAYER_KHRONOS_validation; any message fails the run (exit 2)");
    app.add_flag("--no-plot", a.no_plot, "do not make the Pareto plot");
    app.add_flag("--no-heatmaps", a.no_heatmaps, "do not write heat maps");
    a.cache = SSS_BENCH_DEFAULT_CACHE;
    if (const auto rc = cli::parse(app, argc, argv, "sss-bench")) return *rc;
    if (a.quick) {
        if (app.count("--size") == 0) a.size = "160x90";
        if (app.count("--frames") == 0) a.frames = 2;
    }
    try {
        Bench bench(a);
        bench.run();
        if (a.validation && bench.validation_messages() > 0) {
            std::fprintf(stderr, "sss-bench: error: %zu validation message(s)\n", bench.validation_messages());
            return 2;
        }
        return 0;
    } catch (const std::exception& e) {
        std::string what = e.what();
        std::replace(what.begin(), what.end(), '\n', ' ');
        std::fprintf(stderr, "sss-bench: error: %s\n", what.c_str());
        return 1;
    }
}
