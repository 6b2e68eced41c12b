// Photon tracing through the medium (the lecture notes' Monte Carlo; the truth the diffusion
// profile approximates): photons from each light with exact visibility, Fresnel refraction into
// the object's medium (its profile's `source`: sigma_s', sigma_a, eta), a random walk inside the
// closed mesh, Fresnel at exit, and the exit points gathered into exitance M(x) by density
// estimation around each visible surface point.
#pragma once

#include <cstdint>
#include <memory>

#include "reference/exitance.h"

namespace reference {

struct PhotonOptions {
    uint64_t photons_per_light = 2'000'000;
    double gather_radius_mm = 0;  // 0: automatic
    uint64_t seed = 1;
    double time_limit_s = 0;      // 0: none
    Progress progress;
};

// Throws sss::Error (one line) for an object whose profile names no medium, or whose mesh is not
// closed (naming open edges).
std::unique_ptr<ExitanceEstimator> make_photon_estimator(const Shading& shading, const PhotonOptions& options);

}  // namespace reference
