// The diffusion integral the real-time methods approximate, computed on the CPU:
//
//   M(x_o) = ∫_A R(‖x_i − x_o‖) E(x_i) dA(x_i)                                   [Jensen et al. 2001, eq. 5]
//
// with E exactly as the GPU's irradiance pass defines it (Shading::entering_irradiance, exact
// visibility) and R the object's radial profile: the profile's Gaussians, or the physics
// library's exact model for the medium in the profile's `source` (--profile-model).
//
// brute: the whole integral by probe-ray Monte Carlo around each x_o (pbrt-v4's BSSRDF probe
// rays, one-sample MIS over three projection axes): a radius importance-sampled from R (a tabulated
// CDF of the channel mixture), stratified; the probe segment finds every crossing of the object's
// surface; E is evaluated there with shadow rays. Every Gaussian, however narrow, is resolved, and
// the per-pixel standard error is measured. Converges as samples per pixel rise (tests/reference).
//
// hierarchical [Jensen & Buhler 2002]: the integral is split smoothly in distance,
// R = R φ + R (1 − φ), φ(r) = 1 for r ≤ 2h, a cos² taper to 0 at 4h, h the spacing of area-uniform
// stratified irradiance samples:
//  - far part R (1 − φ): smooth and zero inside 2h, summed over an octree of the samples; a node
//    is used whole (its area-weighted irradiance at its centroid) when its solid angle seen from
//    x_o, A_node / d², is below ε (sr) and x_o is outside it.
//  - near part R φ: E(x_o) ∫ R φ dA where the samples within 5h vary by less than 5 % (the linear
//    part of E integrates to zero against a radial kernel), else probe-ray sampling as in brute.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "reference/exitance.h"
#include "reference/geometry.h"
#include "reference/shading.h"
#include "sss/model.h"

namespace reference {

// A radial profile R(r) per channel (1/mm²), as a table fine enough for linear interpolation.
class RadialProfile {
public:
    // The Gaussian sum of a profile.
    static RadialProfile from_gaussians(const sss::DiffusionProfile& profile);
    // An exact model of a medium (sss::evaluate_model), tabulated.
    static RadialProfile from_model(const sss::MaterialSpec& medium);

    glm::dvec3 operator()(double r_mm) const;
    double cutoff_mm() const { return cutoff_mm_; }            // energy beyond < 1e-5 of the total
    const std::vector<double>& scales_mm() const { return scales_mm_; }  // where R changes shape
    glm::dvec3 total() const { return total_; }                 // ∫ R dA (numerical)

private:
    void finish();
    double cutoff_mm_ = 0, step_mm_ = 0;
    std::vector<glm::dvec3> table_;  // R at r = i * step
    std::vector<double> scales_mm_;
    glm::dvec3 total_{0};
};

struct DiffusionSettings {
    double sample_spacing_mm = 0;     // h; 0: automatic
    size_t max_surface_samples = 20'000'000;
    bool hierarchical = false;
    double epsilon = 0.05;            // hierarchical: solid-angle tolerance (sr)
    int brute_samples = 256;          // probe samples per pixel (brute)
    int near_samples = 256;           // probe samples per pixel for the near part where E varies
    // Share of the probe samples along each tangent axis (pbrt-v4 uses 1/4; 0: probes along the
    // normal only). Tangent probes only find surface that folds back (walls parallel to n); on the
    // bust they changed the mean radiance by < 1e-5 relative while raising the noise 10x (1024
    // samples per pixel: mean relative standard error 0.16 % with t = 0, 1.7 % with t = 1/4).
    double tangent_share = 0.0;
    uint64_t seed = 1;
    sss::ModelKind profile_model = sss::ModelKind::Gaussians;  // Gaussians: the profile's own sum
    Progress progress;
};

// Builds the per-object irradiance samples and hierarchies (objects with a profile), then answers
// M(x_o). Objects without a profile reflect locally: M = E(x_o) (albedo 1, as the GPU).
std::unique_ptr<ExitanceEstimator> make_diffusion_estimator(const Shading& shading, const DiffusionSettings& settings);

}  // namespace reference
