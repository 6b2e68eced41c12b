#include "sss/profile_reduce.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sss {

DiffusionProfile reduce_gaussians(const DiffusionProfile& profile, int count) {
    DiffusionProfile out = profile;
    auto& g = out.gaussians;
    count = std::max(count, 1);
    auto mean_weight = [](const GaussianTerm& t) { return (t.weights[0] + t.weights[1] + t.weights[2]) / 3.0; };
    while (int(g.size()) > count) {
        size_t best = 0;
        double best_ratio = std::numeric_limits<double>::infinity();
        for (size_t k = 0; k + 1 < g.size(); ++k) {
            const double ratio = g[k + 1].variance_mm2 / std::max(g[k].variance_mm2, 1e-30);
            if (ratio < best_ratio) best_ratio = ratio, best = k;
        }
        const GaussianTerm& a = g[best];
        const GaussianTerm& b = g[best + 1];
        const double wa = mean_weight(a), wb = mean_weight(b);
        GaussianTerm m;
        // Weights of a fitted profile are positive; fall back to the plain mean if both are ~0.
        m.variance_mm2 = wa + wb > 1e-12 ? (wa * a.variance_mm2 + wb * b.variance_mm2) / (wa + wb)
                                         : 0.5 * (a.variance_mm2 + b.variance_mm2);
        for (int c = 0; c < 3; ++c) m.weights[c] = a.weights[c] + b.weights[c];
        g[best] = m;
        g.erase(g.begin() + long(best) + 1);
    }
    // The fit error described the full profile, not this reduction.
    if (int(profile.gaussians.size()) > count) out.fit_error.reset();
    return out;
}

}  // namespace sss
