// Measured scattering media, similarity, concentration scaling and mixtures.
//
// Units: every coefficient is in 1/mm. Channels are (R, G, B).
//
//   similarity relation [Jensen01 §2]:   sigma_s' = sigma_s (1 - g),   sigma_t' = sigma_s' + sigma_a
//   concentration / mixtures [Narasimhan06 §3]: coefficients scale linearly with concentration, so
//   a mixture by volume fractions f_i (sum f_i = 1) has sigma = sum_i f_i sigma_i, per channel, for
//   sigma_a and for sigma_s' alike (sigma_s' is linear in the scatterer density at fixed g).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sss/profile.h"

namespace sss {

enum class MediaTable { Jensen2001, Narasimhan2006, Project };

struct Medium {
    std::string name;                 // as printed in the source table
    std::string key;                  // lookup key: lower-case, letters and digits only
    MediaTable table = MediaTable::Project;
    Rgb sigma_s_prime{0, 0, 0};       // reduced scattering coefficient, 1/mm
    Rgb sigma_a{0, 0, 0};             // absorption coefficient, 1/mm
    std::optional<Rgb> sigma_s;       // single-scattering coefficient, 1/mm (Narasimhan06 only)
    std::optional<Rgb> g;             // HG mean cosine (Narasimhan06 only)
    double eta = 1.3;                 // relative index of refraction assumed for the medium
    std::string citation;
    std::string note;

    Rgb sigma_t_prime() const;        // sigma_s' + sigma_a
    Rgb reduced_albedo() const;       // alpha' = sigma_s' / sigma_t' (0 where sigma_t' = 0)
};

// Lower-case, keep [a-z0-9]: "Head & Shoulders Shampoo" -> "headshouldersshampoo".
std::string medium_key(std::string_view name);

// All media of both tables (and the project's "water" diluent). Stable order.
const std::vector<Medium>& all_media();
// Throws sss::Error("medium: unknown medium 'x' (try `sss-fit list`)").
const Medium& find_medium(std::string_view name);

// Similarity relation, per channel: sigma_s' = sigma_s (1 - g). Validates g in (-1, 1).
Rgb reduced_scattering(const Rgb& sigma_s, const Rgb& g);

// Scales all coefficients by a (relative) concentration c >= 0.
Medium scaled(const Medium& m, double concentration);

struct MixComponent {
    std::string name;
    double fraction = 0.0;
};
// Parses "wholemilk:0.5,espresso:0.5". Fractions must be finite, in [0,1], and sum to 1 (1e-6).
std::vector<MixComponent> parse_mix(std::string_view spec);
// Volume-fraction mixture; eta is the fraction-weighted mean of the components' eta.
Medium mix(const std::vector<MixComponent>& components);

// Validates a coefficient triple: finite and non-negative; `what` names it in the error.
void check_coefficients(const Rgb& v, std::string_view what);

}  // namespace sss
