// libFuzzer target: the diffusion-profile loader (sss-profile/1 JSON). Any input gives a profile
// whose Gaussians are sorted with positive finite variances and non-negative weights, or a
// one-line sss::Error.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_common.h"
#include "sss/profile.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    try {
        const sss::DiffusionProfile p = sss::parse_profile_json(text, "fuzz.json");
        fuzz::require(!p.gaussians.empty(), "a profile without Gaussians was accepted");
        for (size_t k = 0; k < p.gaussians.size(); ++k) {
            fuzz::require(std::isfinite(p.gaussians[k].variance_mm2) && p.gaussians[k].variance_mm2 > 0, "bad variance accepted");
            if (k) fuzz::require(p.gaussians[k - 1].variance_mm2 <= p.gaussians[k].variance_mm2, "Gaussians not sorted");
            for (double w : p.gaussians[k].weights) fuzz::require(std::isfinite(w) && w >= 0, "bad weight accepted");
        }
    } catch (const sss::Error& e) {
        fuzz::require_one_line(e.what());
    }
    return 0;
}
