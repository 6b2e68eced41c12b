// Profile models of a three-channel material and their sampling into fit targets.
#pragma once

#include <string>
#include <vector>

#include "sss/diffusion.h"
#include "sss/fit.h"
#include "sss/montecarlo.h"

namespace sss {

enum class ModelKind { Dipole, Burley, Multipole, MonteCarlo, Layered, Gaussians };
ModelKind parse_model_kind(const std::string& name);  // "dipole" | "burley" | "multipole" | "mc"
std::string model_name(ModelKind k);

struct MaterialSpec {
    ModelKind model = ModelKind::Dipole;
    Rgb sigma_s_prime{0, 0, 0};      // 1/mm (homogeneous models)
    Rgb sigma_a{0, 0, 0};            // 1/mm
    double eta = 1.3;
    double thickness_mm = kInfinity; // multipole slab thickness (infinite: dipole with DJ05 poles)
    LayerStack stack;                // Layered, and MonteCarlo when stack is non-empty
    DiffusionProfile gaussians;      // Gaussians (a published sum used as a target)
    // Monte Carlo settings (MonteCarlo model).
    uint64_t mc_samples = 200000;
    uint64_t mc_seed = 1;
    int mc_bins = 48;
    void validate() const;
};

// Target samples: analytic models on a log-r Gauss-Legendre grid trimmed to where the metric
// density r R^2 exceeds 1e-16 of its peak; Monte Carlo as its histogram (chi-square weights).
RadialSamples sample_model(const MaterialSpec& m);
// R(r) per channel at arbitrary radii, and the model's total reflectance.
std::vector<Rgb> evaluate_model(const MaterialSpec& m, const std::vector<double>& radii);
Rgb model_total_reflectance(const MaterialSpec& m);
// Total transmittance through the bottom of a finite slab or stack (0 for half-spaces), including
// the ballistic part; and the diffuse T(r) of a single multipole slab (empty otherwise).
Rgb model_total_transmittance(const MaterialSpec& m);
std::vector<Rgb> evaluate_model_transmittance(const MaterialSpec& m, const std::vector<double>& radii);
// Per-channel Monte Carlo of the material (half-space of sigma_s', g = 0, or the layer stack).
std::array<McResult, 3> run_material_mc(const MaterialSpec& m);

}  // namespace sss
