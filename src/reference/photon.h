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
    // Photons per light and traced object (ambient light, when the scene has it, counts as a light).
    uint64_t photons_per_light = 2'000'000;
    // Radius of the gather ball (mm); 0: automatic (400 exit points per channel at the object's
    // mean exit density). Bias ~ (r^2 / 8) laplacian(M); standard error ~ 1 / r.
    double gather_radius_mm = 0;
    uint64_t seed = 1;
    double time_limit_s = 0;      // 0: none; else tracing stops after the batch that passes it
    Progress progress;            // optional: called between batches with "photons"
};

// Traces every object that has a profile (in the constructor: all the work is done on return);
// exitance(x_o, se) is then a const, thread-safe lookup that needs only x_o.object, position and
// normal. Objects without a profile are not traced: their exitance is the GPU's local diffuse
// M = E (Shading::entering_irradiance), se 0. The estimator keeps references to `shading` and its
// geometry and scene: they must outlive it. stats(): photon counts, speed, per-object radius and
// exit counts, leak/absorption counters, power bookkeeping, the estimator's bias/variance.
// Throws sss::Error (one line) for an object whose profile names no medium (medium_of), a layered
// medium, a mesh that is not closed (naming its first open edges with coordinates), a time limit
// shorter than the first batch (1024 photons per emitter) or than setting up, no photons, or a
// negative/NaN radius or time limit.
std::unique_ptr<ExitanceEstimator> make_photon_estimator(const Shading& shading, const PhotonOptions& options);

}  // namespace reference
