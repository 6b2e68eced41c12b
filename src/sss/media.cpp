#include "sss/media.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

namespace sss {

namespace {

constexpr const char* kJensen01 =
    "Jensen, Marschner, Levoy, Hanrahan 2001, 'A Practical Model for Subsurface Light Transport', "
    "SIGGRAPH 2001, Fig. 5 (numbers as carried by pbrt-v3 medium.cpp, 1/mm)";
constexpr const char* kNarasimhan06 =
    "Narasimhan, Gupta, Donner, Ramamoorthi, Nayar, Jensen 2006, 'Acquiring Scattering Properties of "
    "Participating Media by Dilution', ACM TOG 25(3) (sigma_s', sigma_a from pbrt-v3 medium.cpp; "
    "sigma_s, g, eta from Mitsuba materials.h; 1/mm)";

// ---------------------------------------------------------------------------------------------
// TABLE 1. [Jensen01] Fig. 5: reduced scattering sigma_s' and absorption sigma_a in 1/mm (R, G, B).
// Transcribed from ../shared/reference/jensen2001_media.csv (pbrt-v3 SubsurfaceParameterTable).
// Chicken1/2 sigma_a,R: pbrt's 0.015 / 0.018 (Mitsuba has 0.0015 / 0.0018; pbrt reproduces the
// recalled paper R_d). eta: 1.3 for all media as stated for the paper; Mitsuba stores 1.5 for Marble
// and the recalled Marble R_d is reproduced only with 1.5 (unverified) -- see docs/physics.md.
struct JensenRow { const char* name; Rgb sps; Rgb sa; };
constexpr JensenRow kJensenTable[] = {
    {"Apple", {2.29, 2.39, 1.97}, {0.0030, 0.0034, 0.046}},
    {"Chicken1", {0.15, 0.21, 0.38}, {0.015, 0.077, 0.19}},
    {"Chicken2", {0.19, 0.25, 0.32}, {0.018, 0.088, 0.20}},
    {"Cream", {7.38, 5.47, 3.15}, {0.0002, 0.0028, 0.0163}},
    {"Ketchup", {0.18, 0.07, 0.03}, {0.061, 0.97, 1.45}},
    {"Marble", {2.19, 2.62, 3.00}, {0.0021, 0.0041, 0.0071}},
    {"Potato", {0.68, 0.70, 0.55}, {0.0024, 0.0090, 0.12}},
    {"Skimmilk", {0.70, 1.22, 1.90}, {0.0014, 0.0025, 0.0142}},
    {"Skin1", {0.74, 0.88, 1.01}, {0.032, 0.17, 0.48}},
    {"Skin2", {1.09, 1.59, 1.79}, {0.013, 0.070, 0.145}},
    {"Spectralon", {11.6, 20.4, 14.9}, {0.00, 0.00, 0.00}},
    {"Wholemilk", {2.55, 3.21, 3.77}, {0.0011, 0.0024, 0.014}},
};

// ---------------------------------------------------------------------------------------------
// TABLE 2. [Narasimhan06], the 35 of 40 media carried by pbrt-v3/v4 and Mitsuba, 1/mm, eta = 1.33.
// Columns: sigma_s' (pbrt), sigma_a (pbrt = Mitsuba), sigma_s and g (Mitsuba). pbrt's sigma_s'
// equals sigma_s (1 - g) to Mitsuba's 5-decimal rounding (max abs difference 5e-5; a test checks it).
// Transcribed from ../shared/reference/narasimhan2006_media.csv. The paper's own table was not seen.
struct NarasimhanRow { const char* name; Rgb sps; Rgb sa; Rgb ss; Rgb g; };
constexpr NarasimhanRow kNarasimhanTable[] = {
    {"Lowfat Milk", {0.89187, 1.5136, 2.532}, {0.002875, 0.00575, 0.0115}, {13.1157, 15.4445, 17.9572}, {0.93200, 0.90200, 0.85900}},
    {"Reduced Milk", {2.4858, 3.1669, 4.5214}, {0.0025556, 0.0051111, 0.012778}, {13.7335, 15.6003, 17.8007}, {0.81900, 0.79700, 0.74600}},
    {"Regular Milk", {4.5513, 5.8294, 7.136}, {0.0015333, 0.0046, 0.019933}, {18.2052, 20.3826, 22.3698}, {0.75000, 0.71400, 0.68100}},
    {"Espresso", {0.72378, 0.84557, 1.0247}, {4.7984, 6.5751, 8.8493}, {7.78262, 8.13050, 8.53875}, {0.90700, 0.89600, 0.88000}},
    {"Mint Mocha Coffee", {0.31602, 0.38538, 0.48131}, {3.772, 5.8228, 7.82}, {3.51133, 4.14383, 5.59667}, {0.91000, 0.90700, 0.91400}},
    {"Lowfat Soy Milk", {0.30576, 0.34233, 0.61664}, {0.0014375, 0.0071875, 0.035937}, {2.03838, 2.32875, 3.90281}, {0.85000, 0.85300, 0.84200}},
    {"Regular Soy Milk", {0.59223, 0.73866, 1.4693}, {0.0019167, 0.0095833, 0.065167}, {4.66325, 5.20183, 8.74575}, {0.87300, 0.85800, 0.83200}},
    {"Lowfat Chocolate Milk", {0.64925, 0.83916, 1.1057}, {0.0115, 0.0368, 0.1564}, {9.83710, 11.4954, 13.1629}, {0.93400, 0.92700, 0.91600}},
    {"Regular Chocolate Milk", {1.4585, 2.1289, 2.9527}, {0.010063, 0.043125, 0.14375}, {10.5685, 13.1416, 15.2202}, {0.86200, 0.83800, 0.80600}},
    {"Coke", {8.9053e-05, 8.372e-05, 0}, {0.10014, 0.16503, 0.2468}, {0.00254, 0.00299, 0.00000}, {0.96500, 0.97200, 0.00000}},
    {"Pepsi", {6.1697e-05, 4.2564e-05, 0}, {0.091641, 0.14158, 0.20729}, {0.00083, 0.00203, 0.00000}, {0.92600, 0.97900, 0.00000}},
    {"Sprite", {6.0306e-06, 6.4139e-06, 6.5504e-06}, {0.001886, 0.0018308, 0.0020025}, {0.00011, 0.00014, 0.00014}, {0.94300, 0.95300, 0.95200}},
    {"Gatorade", {0.0024574, 0.003007, 0.0037325}, {0.024794, 0.019289, 0.008878}, {0.03668, 0.04488, 0.05742}, {0.93300, 0.93300, 0.93500}},
    {"Chardonnay", {1.7982e-05, 1.3758e-05, 1.2023e-05}, {0.010782, 0.011855, 0.023997}, {0.00021, 0.00033, 0.00048}, {0.91400, 0.95800, 0.97500}},
    {"White Zinfandel", {1.7501e-05, 1.9069e-05, 1.288e-05}, {0.012072, 0.016184, 0.019843}, {0.00022, 0.00033, 0.00046}, {0.91900, 0.94300, 0.97200}},
    {"Merlot", {2.1129e-05, 0, 0}, {0.11632, 0.25191, 0.29434}, {0.00081, 0.00000, 0.00000}, {0.97400, 0.00000, 0.00000}},
    {"Budweiser Beer", {2.4356e-05, 2.4079e-05, 1.0564e-05}, {0.011492, 0.024911, 0.057786}, {0.00029, 0.00055, 0.00059}, {0.91700, 0.95600, 0.98200}},
    {"Coors Light Beer", {5.0922e-05, 4.301e-05, 0}, {0.006164, 0.013984, 0.034983}, {0.00062, 0.00127, 0.00000}, {0.91800, 0.96600, 0.00000}},
    {"Clorox", {0.0024035, 0.0031373, 0.003991}, {0.0033542, 0.014892, 0.026297}, {0.02731, 0.03302, 0.03695}, {0.91200, 0.90500, 0.89200}},
    {"Apple Juice", {0.00013612, 0.00015836, 0.000227}, {0.012957, 0.023741, 0.052184}, {0.00257, 0.00311, 0.00413}, {0.94700, 0.94900, 0.94500}},
    {"Cranberry Juice", {0.00010402, 0.00011646, 7.8139e-05}, {0.039437, 0.094223, 0.12426}, {0.00196, 0.00238, 0.00301}, {0.94700, 0.95100, 0.97400}},
    {"Grape Juice", {5.382e-05, 0, 0}, {0.10404, 0.23958, 0.29325}, {0.00138, 0.00000, 0.00000}, {0.96100, 0.00000, 0.00000}},
    {"Ruby Grapefruit Juice", {0.011002, 0.010927, 0.011036}, {0.085867, 0.18314, 0.25262}, {0.15496, 0.15391, 0.15995}, {0.92900, 0.92900, 0.93100}},
    {"White Grapefruit Juice", {0.22826, 0.23998, 0.32748}, {0.0138, 0.018831, 0.056781}, {0.50499, 0.52742, 0.75282}, {0.54800, 0.54500, 0.56500}},
    {"Shampoo", {0.0007176, 0.0008303, 0.0009016}, {0.014107, 0.045693, 0.061717}, {0.00797, 0.00874, 0.01127}, {0.91000, 0.90500, 0.92000}},
    {"Strawberry Shampoo", {0.00015671, 0.00015947, 1.518e-05}, {0.01449, 0.05796, 0.075823}, {0.00215, 0.00245, 0.00253}, {0.92700, 0.93500, 0.99400}},
    {"Head & Shoulders Shampoo", {0.023805, 0.028804, 0.034306}, {0.084621, 0.15688, 0.20365}, {0.26747, 0.27696, 0.29574}, {0.91100, 0.89600, 0.88400}},
    {"Lemon Tea Powder", {0.040224, 0.045264, 0.051081}, {2.4288, 4.5757, 7.2127}, {0.74489, 0.83823, 1.00158}, {0.94600, 0.94600, 0.94900}},
    {"Orange Powder", {0.00015617, 0.00017482, 0.0001762}, {0.001449, 0.003441, 0.007863}, {0.00193, 0.00213, 0.00226}, {0.91900, 0.91800, 0.92200}},
    {"Pink Lemonade Powder", {0.00012103, 0.00013073, 0.00012528}, {0.001165, 0.002366, 0.003195}, {0.00123, 0.00133, 0.00131}, {0.90200, 0.90200, 0.90400}},
    {"Cappuccino Powder", {1.8436, 2.5851, 2.1662}, {35.844, 49.547, 61.084}, {12.2094, 16.4659, 29.2727}, {0.84900, 0.84300, 0.92600}},
    {"Salt Powder", {0.027333, 0.032451, 0.031979}, {0.28415, 0.3257, 0.34148}, {0.13805, 0.15677, 0.17865}, {0.80200, 0.79300, 0.82100}},
    {"Sugar Powder", {0.00022272, 0.00025513, 0.000271}, {0.012638, 0.031051, 0.050124}, {0.00282, 0.00315, 0.00393}, {0.92100, 0.91900, 0.93100}},
    {"Suisse Mocha Powder", {2.7979, 3.5452, 4.3365}, {17.502, 27.004, 35.433}, {30.0848, 33.4452, 38.7191}, {0.90700, 0.89400, 0.88800}},
    {"Pacific Ocean Surface Water", {0.0001764, 0.00032095, 0.00019617}, {0.031845, 0.031324, 0.030147}, {0.00180, 0.00183, 0.00228}, {0.90200, 0.82500, 0.91400}},
};

std::vector<Medium> build_media() {
    std::vector<Medium> out;
    for (const auto& r : kJensenTable) {
        Medium m;
        m.name = r.name;
        m.key = medium_key(r.name);
        m.table = MediaTable::Jensen2001;
        m.sigma_s_prime = r.sps;
        m.sigma_a = r.sa;
        m.eta = 1.3;
        m.citation = kJensen01;
        if (m.key == "marble")
            m.note = "Mitsuba stores eta 1.5 for Marble; the recalled paper R_d matches only eta 1.5 (unverified)";
        out.push_back(m);
    }
    for (const auto& r : kNarasimhanTable) {
        Medium m;
        m.name = r.name;
        m.key = medium_key(r.name);
        m.table = MediaTable::Narasimhan2006;
        m.sigma_s_prime = r.sps;
        m.sigma_a = r.sa;
        m.sigma_s = r.ss;
        m.g = r.g;
        m.eta = 1.33;
        m.citation = kNarasimhan06;
        out.push_back(m);
    }
    // Idealised diluent for concentration series ("wholemilk:0.3,water:0.7"): clear water's own
    // absorption (~1e-4..1e-3 /mm in the visible) is neglected.
    Medium water;
    water.name = "Water";
    water.key = "water";
    water.table = MediaTable::Project;
    water.eta = 1.33;
    water.citation = "project: idealised non-scattering, non-absorbing diluent";
    out.push_back(water);
    return out;
}

}  // namespace

Rgb Medium::sigma_t_prime() const {
    return {sigma_s_prime[0] + sigma_a[0], sigma_s_prime[1] + sigma_a[1], sigma_s_prime[2] + sigma_a[2]};
}

Rgb Medium::reduced_albedo() const {
    Rgb t = sigma_t_prime(), a{};
    for (int c = 0; c < 3; ++c) a[c] = t[c] > 0 ? sigma_s_prime[c] / t[c] : 0.0;
    return a;
}

std::string medium_key(std::string_view name) {
    std::string k;
    for (char ch : name)
        if (std::isalnum(static_cast<unsigned char>(ch))) k.push_back(char(std::tolower(static_cast<unsigned char>(ch))));
    return k;
}

const std::vector<Medium>& all_media() {
    static const std::vector<Medium> media = build_media();
    return media;
}

const Medium& find_medium(std::string_view name) {
    const std::string k = medium_key(name);
    for (const auto& m : all_media())
        if (m.key == k && !k.empty()) return m;
    throw Error("medium: unknown medium '" + std::string(name) + "' (try `sss-fit list`)");
}

void check_coefficients(const Rgb& v, std::string_view what) {
    for (int c = 0; c < 3; ++c) {
        if (!std::isfinite(v[c])) throw Error(std::string(what) + ": channel " + std::to_string(c) + " is not finite");
        if (v[c] < 0) throw Error(std::string(what) + ": channel " + std::to_string(c) + " is negative");
    }
}

Rgb reduced_scattering(const Rgb& sigma_s, const Rgb& g) {
    check_coefficients(sigma_s, "sigma_s");
    Rgb out{};
    for (int c = 0; c < 3; ++c) {
        if (!std::isfinite(g[c]) || g[c] <= -1.0 || g[c] >= 1.0)
            throw Error("g: channel " + std::to_string(c) + " must be finite and in (-1, 1)");
        out[c] = sigma_s[c] * (1.0 - g[c]);  // similarity relation [Jensen01, §2]
    }
    return out;
}

Medium scaled(const Medium& m, double c) {
    if (!std::isfinite(c) || c < 0) throw Error("concentration: must be finite and non-negative");
    Medium s = m;
    for (int ch = 0; ch < 3; ++ch) {
        s.sigma_s_prime[ch] *= c;
        s.sigma_a[ch] *= c;
        if (s.sigma_s) (*s.sigma_s)[ch] *= c;
    }
    return s;
}

std::vector<MixComponent> parse_mix(std::string_view spec) {
    std::vector<MixComponent> out;
    std::string s(spec);
    std::stringstream ss(s);
    std::string item;
    double sum = 0;
    while (std::getline(ss, item, ',')) {
        const auto colon = item.rfind(':');
        if (colon == std::string::npos || colon == 0 || colon + 1 == item.size())
            throw Error("mix: expected NAME:FRACTION[,NAME:FRACTION...], got '" + item + "'");
        MixComponent c;
        c.name = item.substr(0, colon);
        const std::string num = item.substr(colon + 1);
        size_t used = 0;
        try {
            c.fraction = std::stod(num, &used);
        } catch (...) {
            used = 0;
        }
        if (used != num.size()) throw Error("mix: fraction of '" + c.name + "' is not a number: '" + num + "'");
        if (!std::isfinite(c.fraction) || c.fraction < 0 || c.fraction > 1)
            throw Error("mix: fraction of '" + c.name + "' must be in [0, 1]");
        find_medium(c.name);  // validates the name
        sum += c.fraction;
        out.push_back(c);
    }
    if (out.empty()) throw Error("mix: empty mixture");
    if (std::abs(sum - 1.0) > 1e-6) {
        std::ostringstream m;
        m << "mix: fractions sum to " << sum << ", expected 1";
        throw Error(m.str());
    }
    return out;
}

Medium mix(const std::vector<MixComponent>& components) {
    Medium out;
    out.table = MediaTable::Project;
    out.eta = 0;
    out.citation = "volume-fraction mixture, coefficients linear in concentration [Narasimhan06]";
    bool all_have_g = true;
    Rgb ss{0, 0, 0};
    for (const auto& c : components) {
        const Medium& m = find_medium(c.name);
        if (!out.name.empty()) out.name += ",";
        out.name += m.key + ":" + std::to_string(c.fraction);
        for (int ch = 0; ch < 3; ++ch) {
            out.sigma_s_prime[ch] += c.fraction * m.sigma_s_prime[ch];
            out.sigma_a[ch] += c.fraction * m.sigma_a[ch];
            if (m.sigma_s) ss[ch] += c.fraction * (*m.sigma_s)[ch];
        }
        if (!m.sigma_s && m.key != "water") all_have_g = false;
        out.eta += c.fraction * m.eta;
    }
    out.key = medium_key(out.name);
    if (all_have_g) {
        // Effective g of the mixture: sigma_s' = sigma_s (1 - g)  ->  g = 1 - sigma_s'/sigma_s.
        Rgb g{};
        for (int ch = 0; ch < 3; ++ch) g[ch] = ss[ch] > 0 ? 1.0 - out.sigma_s_prime[ch] / ss[ch] : 0.0;
        out.sigma_s = ss;
        out.g = g;
    }
    return out;
}

}  // namespace sss
