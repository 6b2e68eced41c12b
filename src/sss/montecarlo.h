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
    uint64_t max_events = 1000000;  // per photon; photons beyond are dropped and counted
    void validate() const;
};

struct McResult {
    double total_reflectance = 0, standard_error = 0;    // diffuse, per unit power entering
    double transmittance = 0, transmittance_error = 0;   // through the bottom of a finite slab
    double specular_reflectance = 0;                     // F(eta, mu0) of the incident beam
    uint64_t samples = 0, truncated = 0;
    double seconds = 0, samples_per_second = 0;
    double mean_events = 0;
    std::vector<double> edges;                           // bins+1 radii, mm (edges[0] = 0)
    std::vector<double> profile, profile_error;          // R(r) bin averages and standard errors, 1/mm^2
};

McResult run_monte_carlo(const McOptions& options);

// Convenience: a homogeneous half-space with sigma_s' (g = 0), sigma_a, index eta.
McOptions half_space(double sigma_s, double sigma_a, double g, double eta);

}  // namespace sss
