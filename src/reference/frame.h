// A reference frame: the view skin-capture renders (same camera, pixel centres, exit Fresnel,
// specular layer and tone map), with exact ray-traced visibility and the diffuse exitance from one
// of the CPU methods. sss-reference writes it; sss-bench and the tests compare GPU frames with it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "reference/exitance.h"
#include "scene/image_io.h"
#include "scene/scene.h"

namespace reference {

enum class Method { Brute, Hierarchical, Photon };
Method parse_method(const std::string& name);  // "brute" | "hierarchical" | "photon"
std::string method_name(Method m);

// Which radial profile R(r) the diffusion methods integrate.
enum class ProfileModel { Gaussians, Dipole, Multipole };
ProfileModel parse_profile_model(const std::string& name);  // "gaussians" | "dipole" | "multipole"

constexpr int kMaxPixelGrid = 16;  // ReferenceOptions::pixel_grid

struct ReferenceOptions {
    uint32_t width = 640, height = 360;
    Method method = Method::Brute;
    ProfileModel profile_model = ProfileModel::Gaussians;
    // Diffusion methods: spacing of the area-uniform irradiance samples (mm; 0 = automatic from
    // the profile, within max_surface_samples) and the hierarchical method's solid-angle tolerance.
    double sample_spacing_mm = 0;
    size_t max_surface_samples = 20'000'000;
    double epsilon = 0.05;
    int brute_samples = 256;  // brute: probe samples per pixel
    int near_samples = 256;   // hierarchical: probe samples where E varies inside the near window
    double tangent_share = 0.25;  // probe samples per tangent axis (see DiffusionSettings)
    // Photon method: photons per light, gather radius (mm; 0 = automatic).
    uint64_t photons = 2'000'000;
    double gather_radius_mm = 0;
    uint64_t seed = 1;
    // n: each pixel is the mean over an n x n grid of sub-pixel centres (ordered supersampling, a
    // box filter over the pixel) instead of the pixel centre the GPU samples; the probe samples
    // (brute_samples, near_samples) are split among them, so a pixel costs about the same.
    int pixel_grid = 1;  // 1 .. kMaxPixelGrid
    double time_limit_s = 0;  // 0: none
    Progress progress;        // optional
};

struct ReferenceFrame {
    uint32_t width = 0, height = 0;
    scene::ImageRgba32f radiance;        // diffuse + specular, linear HDR (alpha 1)
    scene::ImageRgba32f diffuse;         // diffuse radiance only
    scene::ImageRgba32f exitance;        // M(x_o) at each pixel's surface point (alpha: coverage)
    scene::ImageRgba32f diffuse_error;   // standard error of `diffuse` (0: deterministic)
    std::vector<int> object_id;          // per pixel, -1 background
    nlohmann::json stats;                // method, samples, seconds, estimated error
};

ReferenceFrame render_reference(const scene::Scene& scene, const ReferenceOptions& options);

// shaders/tonemap.frag on the CPU: exposure, ACES fit, sRGB, 8 bits.
scene::ImageRgba8 tonemap(const scene::ImageRgba32f& hdr, float exposure);

// Pixels whose 4-neighbours all show the same object: error metrics leave out silhouette pixels,
// where a pixel-centre sample and a rasterised edge legitimately disagree.
std::vector<bool> interior_mask(const std::vector<int>& object_id, uint32_t width, uint32_t height);

}  // namespace reference
