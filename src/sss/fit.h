// Sum-of-Gaussians fitting of radial profiles.
//
//   G(v, r) = exp(-r^2/(2v)) / (2 pi v)        (2-D normalised, [dEon07])
//   e_c = sqrt( int r (R_c - G_c)^2 dr / int r R_c^2 dr )   per channel c
//
// The K variances are shared by the three channels; the weights are non-negative per channel.
// For fixed variances the weights are a non-negative least-squares problem per channel, solved by
// Lawson-Hanson active set (exact, finite). The variances are optimised in log space by
// Levenberg-Marquardt on the variable-projection residual (weights eliminated by NNLS), from
// deterministic starts: log-spaced variances spanning quantiles of the error metric's radial
// density, and a greedy chain K-1 -> K inserting a Gaussian into every gap. No randomness.
#pragma once

#include <array>
#include <vector>

#include "sss/profile.h"

namespace sss {

// A radial target: point samples with quadrature weights (analytic models), or bin averages
// (Monte Carlo histograms; then the Gaussians are bin-averaged exactly too).
struct RadialSamples {
    std::vector<double> r;                        // mm
    std::vector<double> metric;                   // int r f(r) dr ~= sum_i metric_i f_i
    std::array<std::vector<double>, 3> value;     // R_c(r_i), 1/mm^2
    std::array<std::vector<double>, 3> fit_weight;// objective weights (= metric, or 1/se^2 for MC)
    std::vector<double> bin_lo, bin_hi;           // non-empty: values are averages over annuli
    Rgb total_reflectance{0, 0, 0};               // of the model (not of the samples)
    // Energy rows: C_c(r) = int_0^r 2 pi r' R_c dr' (energy within radius r, per unit power
    // entering) at radii uniform in ln r, the last at r = infinity where C = total_reflectance.
    // A Gaussian's is exact: C_v(r) = 1 - exp(-r^2/(2v)).
    std::vector<double> energy_r;                 // mm (the last is kInfinity)
    std::array<std::vector<double>, 3> energy;    // C_c(energy_r[i])
    Rgb energy_standard_error{0, 0, 0};           // Monte Carlo: s.e. of the total (for reports)
    // Weight of the density residual in the objective relative to the energy residual: 1 for
    // analytic models; 0.01 for Monte Carlo histograms, whose chi-square density residual is
    // dominated by the diverging single-scattering near field (docs/physics.md section 4).
    double density_weight = 1.0;
    std::array<std::vector<double>, 3> exit_table; // Monte Carlo: exit-direction L/M per bin (1/sr)
    double variance_min = 0, variance_max = 0;    // bounds for the fitted variances, mm^2
    size_t size() const { return r.size(); }
};

// Composite Gauss-Legendre (8 points per panel) in u = ln r on [r_lo, r_hi]:
// nodes r_i and weights w_i with int f(r) dr ~= sum_i w_i f(r_i) (w_i includes dr = r du).
void log_quadrature(double r_lo, double r_hi, int panels_per_decade, std::vector<double>& r, std::vector<double>& w);

// Basis value of Gaussian v at sample i (point value or exact annulus average).
double basis_value(const RadialSamples& s, size_t i, double variance_mm2);

// e_c of a Gaussian sum against the samples, using the metric weights.
Rgb fit_errors(const RadialSamples& s, const std::vector<GaussianTerm>& terms);
// Energy error E_c = max_i |C_fit(r_i) - C_c(r_i)| / R_total,c over the energy rows: the largest
// misplaced or lost fraction of the light within any radius. The row at r = infinity makes
// E_c >= |sum_k w_k,c / R_total,c - 1|, so a fit that loses light cannot report a small E_c.
// It is what a rendered edge shows (an edge response is an integral of C), and finite for
// profiles whose density diverges at r -> 0 (Monte Carlo single scattering, Burley).
Rgb energy_errors(const RadialSamples& s, const std::vector<GaussianTerm>& terms);
// Sum_k w_k,c / R_total,c per channel.
Rgb energy_ratio(const RadialSamples& s, const std::vector<GaussianTerm>& terms);

struct FitResult {
    std::vector<GaussianTerm> terms;  // sorted by variance
    Rgb error{0, 0, 0};               // e_c per channel
    Rgb energy_error{0, 0, 0};        // E_c per channel (energy_errors)
    Rgb energy_ratio{0, 0, 0};        // sum w / R_total per channel
    double seconds = 0;
    int evaluations = 0;
    double max_error() const { return std::max(error[0], std::max(error[1], error[2])); }
};

// The objective minimised is sum_c [ e_c,w^2 + e_E,c^2 ]: the density residual (metric or
// chi-square weights, normalised) plus the energy residual (C_fit - C)/R_total over the energy
// rows, root-mean-square (so its scale matches E_c). Neither alone: the density term alone keeps
// light-losing fits of near-field spikes; the energy term alone ignores the shape at small r.
inline constexpr int kMaxGaussians = 16;
inline constexpr double kMinEnergyRatio = 0.97;  // sss-fit fit refuses a fit keeping less light  // K cap (the renderer blurs at most 8 levels)

// Best K-Gaussian fit.
FitResult fit_gaussians(const RadialSamples& s, int K);
// Smallest K <= k_max with max_c e_c <= tolerance; throws sss::Error if none reaches it.
FitResult fit_gaussians_tolerance(const RadialSamples& s, double tolerance, int k_max = 16);
// All K = 1..k_max (the chain), for reports.
std::vector<FitResult> fit_gaussians_chain(const RadialSamples& s, int k_max);

// Non-negative least squares min ||A x - b||, x >= 0 (Lawson & Hanson 1974, ch. 23).
std::vector<double> nnls(const std::vector<std::vector<double>>& columns, const std::vector<double>& b);

}  // namespace sss
