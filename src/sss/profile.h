// Diffusion profile as a sum of 2-D Gaussians, and its JSON form ("schema": "sss-profile/1").
//
//   R(r) = sum_k w_k,c G(v_k, r),   G(v, r) = exp(-r^2 / (2 v)) / (2 pi v)      [d'Eon & Luebke 2007]
//
// G is normalised over the plane, so the total diffuse reflectance of channel c is sum_k w_k,c.
// Variances are in mm^2, radii in mm. The renderer and the fitting tool share this type.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "sss/one_line.h"

namespace sss {

// One-line, user-facing error ("file: field: problem"). Library code throws, programs print it.
struct Error : std::runtime_error {
    explicit Error(const std::string& what) : std::runtime_error(one_line(what)) {}
};

using Rgb = std::array<double, 3>;

struct GaussianTerm {
    double variance_mm2 = 0.0;
    Rgb weights{0.0, 0.0, 0.0};
};

// Transmittance through a slab of the profile's medium, lit from behind at normal incidence, per
// unit flux entering the back face (JSON "transmittance", optional; issue 10). Per channel c a
// uniform grid d_j = j thickness_max_mm[c] / (N - 1), j = 0..N-1, of the multipole's (or layered
// slab's) total transmittance T_c(d_j) [DJ05] (diffuse part and uncollided beam); beyond thickness_max_mm[c] it is below `cutoff` of the channel's total
// reflectance and is taken as 0. Made by sss::make_transmittance_table (src/sss/model.h).
struct TransmittanceTable {
    Rgb thickness_max_mm{0, 0, 0};
    std::array<std::vector<double>, 3> values;  // N >= 2 entries per channel, the same N in each
    double cutoff = 1e-3;                       // of the total reflectance
    std::optional<Rgb> fit_error;               // worst relative error of the linear lookup (model.h)
    nlohmann::json model = nlohmann::json::object();  // provenance: medium and model
    // T_c(d) by linear interpolation on the grid; 0 beyond thickness_max_mm[c] (and for d < 0).
    double evaluate(int channel, double d_mm) const;
    // Largest thickness with a non-zero entry over the three channels (0: none).
    double reach_mm() const;
};

struct DiffusionProfile {
    double eta = 1.4;                          // relative index of refraction of the medium
    std::vector<GaussianTerm> gaussians;       // sorted by increasing variance
    std::optional<Rgb> total_reflectance;      // of the model the fit was made to, per channel
    std::optional<Rgb> fit_error;              // r-weighted relative L2 error e_c per channel
    nlohmann::json source = nlohmann::json::object();  // provenance: every input of the fit
    // Optional exit angular distribution from transport (JSON "exit_radiance_factor"): per channel,
    // N >= 2 values of L/M in 1/sr at the bin centres mu_j = (j + 1/2)/N of the outside exit cosine
    // (Monte Carlo exit-direction bins, normal incidence). Empty: the diffusion formula (below).
    std::array<std::vector<double>, 3> exit_table;
    bool has_exit_table() const { return !exit_table[0].empty(); }
    // Optional slab transmittance table (above). Older files have none; the renderer then makes it
    // at load time from the medium in `source` when there is one (scene loader).
    std::optional<TransmittanceTable> transmittance;

    // Total diffuse reflectance of the Gaussian sum itself: sum_k w_k,c.
    Rgb weight_sum() const;
    // R(r) of the Gaussian sum, per channel, in 1/mm^2.
    Rgb evaluate(double r_mm) const;
};

// Radiance leaving the surface towards cos_theta_o per unit diffuse exitance M, L/M in 1/sr; the
// one definition the GPU renderer (uploaded as a table to shaders/final.frag) and the CPU reference
// use. With a transport table: linear interpolation between the bin centres (j + 1/2)/N, linear
// extrapolation beyond the outer centres, clamped at 0. Without (older files): the diffusion
// assumption (1 - F(eta, mu_o)) / (pi (1 - F_dr(eta))), F_dr = 2 int F mu dmu (exact), whose
// cosine-weighted hemispherical integral is 1. cos_theta_o is clamped to [0, 1].
double exit_radiance_factor(const DiffusionProfile& profile, int channel, double cos_theta_o);
// The profile whose exit distribution a material uses: its own when it carries a transport table,
// else the diffusion assumption at the material's index (no profile, or an older file).
DiffusionProfile exit_source(const std::optional<DiffusionProfile>& profile, double material_eta);

// G(v, r) = exp(-r^2/(2v)) / (2 pi v), v in mm^2, r in mm.
double gaussian_2d(double variance_mm2, double r_mm);

// Parses and validates; `origin` names the input in error messages (a path, or "embedded:...").
DiffusionProfile parse_profile_json(std::string_view text, std::string_view origin);
DiffusionProfile load_profile(const std::filesystem::path& path);
std::string profile_to_json(const DiffusionProfile& profile);
void save_profile(const DiffusionProfile& profile, const std::filesystem::path& path);

}  // namespace sss
