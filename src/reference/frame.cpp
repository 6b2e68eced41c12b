#include "reference/frame.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

#include <tbb/parallel_for.h>

#include "reference/diffusion_integral.h"
#include "reference/photon.h"
#include "sss/profile.h"

namespace reference {

Method parse_method(const std::string& name) {
    if (name == "brute") return Method::Brute;
    if (name == "hierarchical") return Method::Hierarchical;
    if (name == "photon") return Method::Photon;
    throw sss::Error("--method: expected brute | hierarchical | photon, got '" + name + "'");
}

std::string method_name(Method m) {
    switch (m) {
        case Method::Brute: return "brute";
        case Method::Hierarchical: return "hierarchical";
        case Method::Photon: return "photon";
    }
    return "?";
}

ProfileModel parse_profile_model(const std::string& name) {
    if (name == "gaussians") return ProfileModel::Gaussians;
    if (name == "dipole") return ProfileModel::Dipole;
    if (name == "multipole") return ProfileModel::Multipole;
    throw sss::Error("--profile-model: expected gaussians | dipole | multipole, got '" + name + "'");
}

namespace {

sss::ModelKind model_kind(ProfileModel m) {
    switch (m) {
        case ProfileModel::Gaussians: return sss::ModelKind::Gaussians;
        case ProfileModel::Dipole: return sss::ModelKind::Dipole;
        case ProfileModel::Multipole: return sss::ModelKind::Multipole;
    }
    return sss::ModelKind::Gaussians;
}

scene::ImageRgba32f make_image(uint32_t w, uint32_t h, float alpha) {
    scene::ImageRgba32f img;
    img.width = int(w), img.height = int(h);
    img.rgba.assign(size_t(w) * h * 4, 0.0f);
    for (size_t i = 3; i < img.rgba.size(); i += 4) img.rgba[i] = alpha;
    return img;
}

void put(scene::ImageRgba32f& img, size_t pixel, glm::vec3 c, float alpha = 1.0f) {
    img.rgba[4 * pixel + 0] = c.r, img.rgba[4 * pixel + 1] = c.g, img.rgba[4 * pixel + 2] = c.b;
    img.rgba[4 * pixel + 3] = alpha;
}

}  // namespace

ReferenceFrame render_reference(const scene::Scene& sc, const ReferenceOptions& opt) {
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    auto elapsed = [&] { return std::chrono::duration<double>(clock::now() - t0).count(); };
    auto check_time = [&](const char* stage) {
        if (opt.time_limit_s > 0 && elapsed() > opt.time_limit_s)
            throw sss::Error("--time-limit " + std::to_string(opt.time_limit_s) + " s: too short for any estimate (" +
                             stage + " alone took " + std::to_string(elapsed()) + " s)");
    };

    if (opt.pixel_grid < 1 || opt.pixel_grid > kMaxPixelGrid)
        throw sss::Error("pixel grid " + std::to_string(opt.pixel_grid) + ": expected 1.." + std::to_string(kMaxPixelGrid));
    SceneGeometry geometry(sc);
    Shading shading(geometry);
    std::unique_ptr<ExitanceEstimator> estimator;
    if (opt.method == Method::Photon) {
        PhotonOptions po;
        po.photons_per_light = opt.photons;
        po.gather_radius_mm = opt.gather_radius_mm;
        po.seed = opt.seed;
        po.time_limit_s = opt.time_limit_s;
        po.progress = opt.progress;
        estimator = make_photon_estimator(shading, po);
    } else {
        DiffusionSettings ds;
        ds.hierarchical = opt.method == Method::Hierarchical;
        ds.sample_spacing_mm = opt.sample_spacing_mm;
        ds.max_surface_samples = opt.max_surface_samples;
        ds.epsilon = opt.epsilon;
        // The pixel's probe samples are shared by its sub-pixel points (ReferenceOptions::pixel_grid).
        const int sub = opt.pixel_grid * opt.pixel_grid;
        ds.brute_samples = std::max(1, opt.brute_samples / sub);
        ds.near_samples = std::max(1, opt.near_samples / sub);
        ds.tangent_share = opt.tangent_share;
        ds.seed = opt.seed;
        ds.profile_model = model_kind(opt.profile_model);
        ds.progress = opt.progress;
        estimator = make_diffusion_estimator(shading, ds);
    }
    const double prepare_s = elapsed();
    check_time("preparing the estimator");

    const uint32_t W = opt.width, H = opt.height;
    ReferenceFrame f;
    f.width = W, f.height = H;
    f.radiance = make_image(W, H, 1.0f);
    f.diffuse = make_image(W, H, 1.0f);
    f.exitance = make_image(W, H, 0.0f);
    f.diffuse_error = make_image(W, H, 1.0f);
    f.object_id.assign(size_t(W) * H, -1);
    for (size_t i = 0; i < size_t(W) * H; ++i) put(f.radiance, i, sc.background), put(f.diffuse, i, sc.background);

    const CameraRays camera(sc, W, H);
    // One pixel: the mean over a grid x grid of sub-pixel centres (1: the pixel centre); sub-pixels
    // that miss every object see the background. The object at the pixel centre (for the masks) is
    // the middle sub-pixel's when the grid is odd, else one more ray.
    struct PixelMean {
        glm::vec3 exitance{0.0f}, diffuse{0.0f}, diffuse_variance{0.0f}, radiance{0.0f};
        int hits = 0, centre_object = -1;
    };
    const int grid = opt.pixel_grid;
    auto sample_pixel = [&](uint32_t x, uint32_t y) {
        PixelMean p;
        glm::vec3 o, d;
        if (grid % 2 == 0) {
            camera.ray(x, y, o, d);
            if (const auto centre = geometry.intersect(o, d)) p.centre_object = centre->object;
        }
        for (int j = 0; j < grid; ++j)
            for (int i = 0; i < grid; ++i) {
                camera.ray_at(x + (i + 0.5) / grid, y + (j + 0.5) / grid, o, d);
                const auto hit = geometry.intersect(o, d);
                if (hit && grid % 2 == 1 && i == grid / 2 && j == grid / 2) p.centre_object = hit->object;
                if (!hit) {
                    p.diffuse += sc.background, p.radiance += sc.background;
                    continue;
                }
                ++p.hits;
                const SurfaceMaterial m = shading.material_at(*hit);
                const glm::vec3 V = camera.to_eye(hit->position);
                glm::vec3 se;
                const glm::vec3 M = estimator->exitance(*hit, se);
                const glm::vec3 diffuse = shading.diffuse_radiance(M, *hit, m, V);
                const glm::vec3 diffuse_se = shading.diffuse_radiance(se, *hit, m, V);
                p.exitance += M, p.diffuse += diffuse, p.diffuse_variance += diffuse_se * diffuse_se;
                p.radiance += diffuse + shading.specular_radiance(*hit, m, V);
            }
        return p;
    };
    std::atomic<uint32_t> rows{0};
    std::atomic<bool> out_of_time{false};
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, H, 1), [&](const tbb::blocked_range<uint32_t>& range) {
        for (uint32_t y = range.begin(); y < range.end(); ++y) {
            if (out_of_time) return;
            for (uint32_t x = 0; x < W; ++x) {
                const size_t px = size_t(y) * W + x;
                const PixelMean p = sample_pixel(x, y);
                f.object_id[px] = p.centre_object;
                if (p.hits == 0) continue;
                const float inv = 1.0f / float(grid * grid);
                put(f.exitance, px, p.exitance / float(p.hits), float(p.hits) * inv);
                put(f.diffuse, px, p.diffuse * inv);
                put(f.diffuse_error, px, glm::sqrt(p.diffuse_variance) * inv);
                put(f.radiance, px, p.radiance * inv);
            }
            const uint32_t done = ++rows;
            if (opt.progress) opt.progress(double(done) / H, "pixels");
            if (opt.time_limit_s > 0 && elapsed() > opt.time_limit_s) out_of_time = true;
        }
    });
    if (out_of_time)
        throw sss::Error("--time-limit " + std::to_string(opt.time_limit_s) + " s: too short for the frame (" +
                         std::to_string(rows.load()) + " of " + std::to_string(H) + " rows done)");

    // The reference's own error: mean relative standard error over the objects' pixels.
    double rel = 0;
    size_t n = 0;
    for (size_t i = 0; i < f.object_id.size(); ++i) {
        if (f.object_id[i] < 0) continue;
        for (int c = 0; c < 3; ++c) {
            const float v = f.diffuse.rgba[4 * i + c];
            if (v > 0) rel += double(f.diffuse_error.rgba[4 * i + c]) / v, ++n;
        }
    }
    f.stats = estimator->stats();
    f.stats["width"] = W, f.stats["height"] = H;
    f.stats["pixel_grid"] = opt.pixel_grid;
    f.stats["seconds_prepare"] = prepare_s;
    f.stats["seconds_total"] = elapsed();
    f.stats["seconds_pixels"] = elapsed() - prepare_s;
    f.stats["mean_relative_standard_error"] = n ? rel / double(n) : 0.0;
    return f;
}

scene::ImageRgba8 tonemap(const scene::ImageRgba32f& hdr, float exposure) {
    scene::ImageRgba8 out;
    out.width = hdr.width, out.height = hdr.height;
    out.rgba.resize(size_t(hdr.width) * hdr.height * 4);
    for (size_t i = 0; i < size_t(hdr.width) * hdr.height; ++i) {
        const glm::u8vec3 c = tonemap_srgb8({hdr.rgba[4 * i], hdr.rgba[4 * i + 1], hdr.rgba[4 * i + 2]}, exposure);
        out.rgba[4 * i] = c.r, out.rgba[4 * i + 1] = c.g, out.rgba[4 * i + 2] = c.b, out.rgba[4 * i + 3] = 255;
    }
    return out;
}

std::vector<bool> interior_mask(const std::vector<int>& id, uint32_t W, uint32_t H) {
    std::vector<bool> m(id.size(), false);
    for (uint32_t y = 1; y + 1 < H; ++y)
        for (uint32_t x = 1; x + 1 < W; ++x) {
            const size_t i = size_t(y) * W + x;
            const int o = id[i];
            m[i] = o >= 0 && id[i - 1] == o && id[i + 1] == o && id[i - W] == o && id[i + W] == o;
        }
    return m;
}

}  // namespace reference
