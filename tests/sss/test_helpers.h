#pragma once
#include <cmath>
#include <functional>
#include <vector>

#include "sss/fit.h"

// int_0^inf f(r) 2 pi r dr on a log-r Gauss-Legendre grid (8 points per panel, 6 panels/decade).
inline double integrate_2d(const std::function<double(double)>& f, double r_lo, double r_hi) {
    std::vector<double> r, w;
    sss::log_quadrature(r_lo, r_hi, 6, r, w);
    double s = 0;
    for (size_t i = 0; i < r.size(); ++i) s += w[i] * 2.0 * M_PI * r[i] * f(r[i]);
    return s;
}
