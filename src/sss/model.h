// Profile models of a three-channel material and their sampling into fit targets.
#pragma once

#include <optional>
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
// The medium a profile was fitted to, read back from its `source` (sss-fit writes it): a layer
// stack ("layers": always the layered multipole) or a homogeneous medium (sigma_a, sigma_s_prime,
// optional eta) evaluated with `homogeneous_model`. Empty when the source names no medium (e.g.
// published Gaussians); throws sss::Error prefixed by `where` when it names a malformed one.
std::optional<MaterialSpec> profile_medium(const DiffusionProfile& profile, ModelKind homogeneous_model,
                                           const std::string& where);

// ---- Transmission through thin parts (issue 10) -------------------------------------------------
// Total transmittance of a slab of thickness d_mm of the medium, lit from behind at normal
// incidence, per unit flux entering: the multipole slab [DJ05] (Slab::total_T, both faces at the
// medium's eta; diffuse part plus the uncollided beam, ballistic_bounces) or, for a layer stack,
// the stack cut at depth d_mm (layers below dropped, the one containing d_mm shortened: by
// reciprocity of diffusion T is the same from either face). The renderer lets the uncollided
// part leave with the diffuse exit distribution, as the photon reference does (its exit points
// carry the uncollided photons too): against it on a 4 mm skin1 slab the diffuse part alone
// is 13 / 29 / 68 % low (docs/physics.md §7).
Rgb slab_transmittance(const MaterialSpec& medium, double d_mm);
// The table of TransmittanceTable (profile.h): per channel, thickness_max_mm = the largest d at
// which T_c(d) >= cutoff R_c (R_c: the profile's total reflectance; found by doubling then
// bisection to 1e-4 relative, d <= 10 m), and `entries` samples on [0, thickness_max_mm]. Also
// records fit_error (transmittance_table_error).
TransmittanceTable make_transmittance_table(const MaterialSpec& medium, const Rgb& total_reflectance,
                                            int entries = 64, double cutoff = 1e-3);
// Worst relative error of the table's linear lookup against slab_transmittance, per
// channel, at the midpoints between entries and at 3 points inside each interval, over the
// thicknesses where T_c >= cutoff R_c (relative to the exact T there).
Rgb transmittance_table_error(const TransmittanceTable& table, const MaterialSpec& medium);

// Per-channel Monte Carlo of the material (half-space of sigma_s', g = 0, or the layer stack).
std::array<McResult, 3> run_material_mc(const MaterialSpec& m);

}  // namespace sss
