#include "sss/fresnel.h"

#include <algorithm>
#include <cmath>

namespace sss {

double fresnel_dielectric(double eta, double cos_i) {
    cos_i = std::clamp(cos_i, 0.0, 1.0);
    // Snell: sin_t = sin_i / eta.
    const double sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1.0) return 1.0;  // total internal reflection
    const double cos_t = std::sqrt(1.0 - sin2_t);
    const double r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    const double r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    return 0.5 * (r_parl * r_parl + r_perp * r_perp);
}

double diffuse_fresnel_reflectance_exact(double eta) {
    // 2 * int_0^1 F(mu) mu dmu with composite 16-point Gauss-Legendre over 64 panels; the
    // integrand has a kink at the critical angle for eta < 1, which the panels resolve.
    static const double x[8] = {0.0950125098376374, 0.2816035507792589, 0.4580167776572274, 0.6178762444026438,
                                0.7554044083550030, 0.8656312023878318, 0.9445750230732326, 0.9894009349916499};
    static const double w[8] = {0.1894506104550685, 0.1826034150449236, 0.1691565193950025, 0.1495959888165767,
                                0.1246289712555339, 0.0951585116824928, 0.0622535239386479, 0.0271524594117541};
    const int panels = 64;
    double sum = 0.0;
    for (int p = 0; p < panels; ++p) {
        const double a = double(p) / panels, b = double(p + 1) / panels;
        const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
        for (int i = 0; i < 8; ++i)
            for (double s : {-1.0, 1.0}) {
                const double mu = mid + s * half * x[i];
                sum += w[i] * half * fresnel_dielectric(eta, mu) * mu;
            }
    }
    return 2.0 * sum;
}

double diffuse_fresnel_reflectance_fit(double eta) {
    if (eta >= 1.0) return -1.440 / (eta * eta) + 0.710 / eta + 0.668 + 0.0636 * eta;
    return -0.4399 + 0.7099 / eta - 0.3319 / (eta * eta) + 0.0636 / (eta * eta * eta);
}

}  // namespace sss
