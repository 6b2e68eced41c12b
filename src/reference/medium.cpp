#include "reference/medium.h"

namespace reference {

namespace {

sss::Rgb rgb_field(const nlohmann::json& j, const char* key, const std::string& where) {
    if (!j.contains(key) || !j[key].is_array() || j[key].size() != 3)
        throw sss::Error(where + ": source." + key + ": expected [r, g, b] in 1/mm");
    sss::Rgb v{};
    for (int c = 0; c < 3; ++c) {
        if (!j[key][c].is_number()) throw sss::Error(where + ": source." + key + ": expected numbers");
        v[c] = j[key][c].get<double>();
    }
    return v;
}

}  // namespace

sss::MaterialSpec medium_of(const scene::Object& object, sss::ModelKind model) {
    const std::string where = "object '" + object.name + "' (profile " + object.material.profile_origin + ")";
    if (!object.material.profile) throw sss::Error(where + ": has no diffusion profile");
    const nlohmann::json& src = object.material.profile->source;
    sss::MaterialSpec m;
    m.eta = object.material.profile->eta;
    if (src.contains("layers")) {
        const nlohmann::json layers = src["layers"].is_object() ? src["layers"] : nlohmann::json{{"layers", src["layers"]}};
        m.stack = sss::parse_layer_file_text(layers.dump(), where + ": source.layers");
        m.model = sss::ModelKind::Layered;
        m.eta = m.stack.layers.front().eta;
    } else if (src.contains("sigma_a") && src.contains("sigma_s_prime")) {
        m.sigma_a = rgb_field(src, "sigma_a", where);
        m.sigma_s_prime = rgb_field(src, "sigma_s_prime", where);
        if (src.contains("eta") && src["eta"].is_number()) m.eta = src["eta"].get<double>();
        m.model = model;
    } else {
        throw sss::Error(where + ": the profile's source names no medium (sigma_a, sigma_s_prime or layers); "
                         "--profile-model and --method photon need one");
    }
    m.validate();
    return m;
}

}  // namespace reference
