#include "reference/medium.h"

namespace reference {

sss::MaterialSpec medium_of(const scene::Object& object, sss::ModelKind model) {
    const std::string where = "object '" + object.name + "' (profile " + object.material.profile_origin + ")";
    if (!object.material.profile) throw sss::Error(where + ": has no diffusion profile");
    auto m = sss::profile_medium(*object.material.profile, model, where);
    if (!m)
        throw sss::Error(where + ": the profile's source names no medium (sigma_a, sigma_s_prime or layers); "
                         "--profile-model and --method photon need one");
    return *m;
}

}  // namespace reference
