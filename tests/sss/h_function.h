// Chandrasekhar's H-function for isotropic scattering: the exact total reflectance of an
// index-matched half-space, R(mu0) = 1 - H(mu0) sqrt(1 - albedo). Shared by the physics tests
// (1-D Monte Carlo) and the reference tests (3-D photon tracer).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace sss_test {

// Chandrasekhar H-function for isotropic scattering with albedo w, computed from
//   1/H(mu) = sqrt(1 - w) + (w/2) int_0^1 mu' H(mu') / (mu + mu') dmu'
// (Chandrasekhar 1960, eq. V.(27)) by fixed-point iteration on a graded Gauss-Legendre grid.
struct HFunction {
    double w;
    std::vector<double> x, q, H;
    explicit HFunction(double w_) : w(w_) {
        static const double gx[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
        static const double gw[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
        std::vector<double> edges{0.0};
        for (int i = 12; i >= 1; --i) edges.push_back(std::pow(0.5, i));  // graded towards mu = 0
        for (int i = 1; i <= 16; ++i) edges.push_back(0.5 + 0.5 * i / 16.0);
        for (size_t p = 0; p + 1 < edges.size(); ++p) {
            const double mid = 0.5 * (edges[p] + edges[p + 1]), half = 0.5 * (edges[p + 1] - edges[p]);
            for (int i = 0; i < 4; ++i)
                for (double s : {-1.0, 1.0}) {
                    x.push_back(mid + s * half * gx[i]);
                    q.push_back(half * gw[i]);
                }
        }
        H.assign(x.size(), 1.0);
        for (int it = 0; it < 200000; ++it) {
            double change = 0;
            std::vector<double> Hn(x.size());
            for (size_t i = 0; i < x.size(); ++i) Hn[i] = eval_with(x[i]);
            for (size_t i = 0; i < x.size(); ++i) change = std::max(change, std::abs(Hn[i] - H[i]));
            H = Hn;
            if (change < 1e-14) break;
        }
    }
    double eval_with(double mu) const {
        double s = 0;
        for (size_t j = 0; j < x.size(); ++j) s += q[j] * x[j] * H[j] / (mu + x[j]);
        return 1.0 / (std::sqrt(1.0 - w) + 0.5 * w * s);
    }
    double first_moment() const {  // int_0^1 H(mu) mu dmu
        double s = 0;
        for (size_t j = 0; j < x.size(); ++j) s += q[j] * x[j] * H[j];
        return s;
    }
    double zeroth_moment() const {
        double s = 0;
        for (size_t j = 0; j < x.size(); ++j) s += q[j] * H[j];
        return s;
    }
};


// Total diffuse reflectance of an index-matched isotropic half-space lit at incidence cosine mu0.
inline double half_space_reflectance(double albedo, double mu0) {
    return 1.0 - HFunction(albedo).eval_with(mu0) * std::sqrt(1.0 - albedo);
}

// ... and under uniform diffuse illumination (incident power ~ mu): 2 int_0^1 R(mu) mu dmu
// = 1 - 2 sqrt(1 - albedo) int_0^1 H(mu) mu dmu.
inline double half_space_diffuse_reflectance(double albedo) {
    return 1.0 - 2.0 * std::sqrt(1.0 - albedo) * HFunction(albedo).first_moment();
}

}  // namespace sss_test
