// Placeholder until the photon tracer lands (branch photon).
#include "reference/photon.h"

#include "sss/profile.h"

namespace reference {
std::unique_ptr<ExitanceEstimator> make_photon_estimator(const Shading&, const PhotonOptions&) {
    throw sss::Error("--method photon: not built yet");
}
}  // namespace reference
