// Monte Carlo reference: random-walk photon tracer in a half-space or a layered slab.
//
// Photons arrive collimated at incidence cosine mu0 on a smooth boundary of relative index eta;
// they refract in (the specular part F(eta, mu0) is reported separately and does NOT enter
// total_reflectance, which is the diffuse reflectance per unit power entering the medium, the same
// normalisation as the dipole's R_d). Inside: exponential free flights (sigma_t = sigma_s + sigma_a
// of the layer), Henyey-Greenstein scattering with mean cosine g, implicit capture (weight *= albedo)
// with Russian roulette (weight < 0.01: survive with p = 0.1, weight *= 10). At an outer boundary a
// photon is internally reflected with the exact Fresnel probability, else it leaves and is tallied.
// Internal layer interfaces are index-matched (all layers share eta). Units: mm, 1/mm.
//
// Deterministic for a given seed and sample count, independent of thread count: photons are
// grouped in fixed chunks, each chunk has its own xoshiro256** stream seeded by splitmix64(seed,
// chunk), and the chunk tallies are reduced in chunk order.
#pragma once

#include <cstdint>
#include <vector>

#include "sss/diffusion.h"

namespace sss {

// Largest photon count per run (10^10: hours on this machine; anything larger is an input error).
inline constexpr uint64_t kMaxSamples = 10000000000ull;

struct McLayer {
    double sigma_s = 0;             // scattering coefficient, 1/mm
    double sigma_a = 0;             // absorption coefficient, 1/mm
    double g = 0;                   // HG mean cosine
    double thickness_mm = kInfinity;
};

struct McOptions {
    std::vector<McLayer> layers;    // top first; the last may be semi-infinite
    double eta = 1.0;               // relative index of the medium (top and bottom boundaries)
    double cos_incidence = 1.0;     // mu0 in (0, 1]
    uint64_t samples = 100000;
    uint64_t seed = 1;
    int bins = 64;                  // log-spaced radial bins in [r_min, r_max], plus [0, r_min)
    double r_min_mm = 0;            // 0: automatic (0.01 mfp)
    double r_max_mm = 0;            // 0: automatic
    int angle_bins = 16;            // exit-direction bins, uniform in the outside cosine mu_o on [0, 1]
    uint64_t max_events = 1000000;  // per photon; photons beyond are stopped, counted and accounted (below)
    void validate() const;
};

struct McResult {
    double total_reflectance = 0, standard_error = 0;    // diffuse, per unit power entering
    double transmittance = 0, transmittance_error = 0;   // through the bottom of a finite slab
    double specular_reflectance = 0;                     // F(eta, mu0) of the incident beam
    uint64_t samples = 0, truncated = 0;
    // Weight of the photons stopped by the event cap, per photon started. Their fate is unknown:
    // in a non-absorbing half-space every one of them leaves through the top eventually (the walk
    // is recurrent and no weight is lost), so it is added to total_reflectance; otherwise half of
    // it is added to R (and to T for a finite slab) and the half-width is added in quadrature to
    // standard_error (and transmittance_error), so the interval covers the cap's bias.
    double truncated_weight = 0;
    double seconds = 0, samples_per_second = 0;
    double mean_events = 0;
    std::vector<double> edges;                           // bins+1 radii, mm (edges[0] = 0)
    std::vector<double> profile, profile_error;          // R(r) bin averages and standard errors, 1/mm^2
    // Exit directions: bin j covers mu_o in [j/N, (j+1)/N) (mu_o = cosine of the direction after
    // refraction out of the medium). exit_radiance[j] = average radiance over the bin per unit
    // diffuse exitance, L/M in 1/sr: (W_j / W) / (pi ((j+1)^2 - j^2)/N^2), so that
    // sum_j exit_radiance[j] pi ((j+1)^2 - j^2)/N^2 = 1 (the cosine-weighted integral of L/M).
    std::vector<double> exit_radiance, exit_radiance_error;
};

McResult run_monte_carlo(const McOptions& options);

// Convenience: a homogeneous half-space with sigma_s' (g = 0), sigma_a, index eta.
McOptions half_space(double sigma_s, double sigma_a, double g, double eta);

}  // namespace sss
