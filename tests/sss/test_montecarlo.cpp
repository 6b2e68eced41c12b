// Monte Carlo against exact transport: Chandrasekhar's H-function for an index-matched isotropic
// half-space; determinism; energy bookkeeping in slabs.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <vector>

#include "sss/montecarlo.h"
#include "tests/sss/h_function.h"

using namespace sss;
using sss_test::HFunction;

TEST(HFunction, SatisfiesItsMomentIdentity) {
    // alpha_0 = int_0^1 H dmu = (2/w)(1 - sqrt(1 - w)) (Chandrasekhar 1960): validates the solver.
    for (double w : {0.5, 0.9, 0.99, 0.999}) {
        const HFunction h(w);
        EXPECT_NEAR(h.zeroth_moment(), 2.0 / w * (1.0 - std::sqrt(1.0 - w)), 2e-6) << w;
    }
}

TEST(MonteCarlo, IndexMatchedHalfSpaceMatchesChandrasekhar) {
    // R(mu0) = 1 - H(mu0) sqrt(1 - albedo), isotropic scattering, eta = 1, collimated light.
    for (double w : {0.5, 0.9, 0.99, 0.999}) {
        const HFunction h(w);
        for (double mu0 : {1.0, 0.5}) {
            McOptions o = half_space(w, 1.0 - w, 0.0, 1.0);
            o.cos_incidence = mu0;
            o.samples = w > 0.995 ? 150000 : 250000;
            o.seed = 20261213;
            const McResult r = run_monte_carlo(o);
            const double exact = 1.0 - h.eval_with(mu0) * std::sqrt(1.0 - w);
            const double z = (r.total_reflectance - exact) / r.standard_error;
            std::printf("[mc] albedo %.3f mu0 %.1f: MC %.5f +- %.5f, exact %.5f, z = %+.2f, %.3g photons/s\n", w, mu0,
                        r.total_reflectance, r.standard_error, exact, z, r.samples_per_second);
            EXPECT_LT(std::abs(z), 3.0) << "albedo " << w << " mu0 " << mu0;
            EXPECT_GT(r.standard_error, 0.0);
            EXPECT_LT(r.standard_error, 2e-3);
            EXPECT_EQ(r.truncated, 0u);
        }
    }
}

TEST(MonteCarlo, DeterministicAndThreadCountIndependent) {
    McOptions o = half_space(0.9, 0.1, 0.8, 1.33);
    o.samples = 20000;
    o.seed = 42;
    o.cos_incidence = 0.7;
    const McResult a = run_monte_carlo(o);
    McResult b;
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        b = run_monte_carlo(o);
    }
    EXPECT_EQ(a.total_reflectance, b.total_reflectance);
    EXPECT_EQ(a.profile, b.profile);
    o.seed = 43;
    EXPECT_NE(run_monte_carlo(o).total_reflectance, a.total_reflectance);
}

TEST(MonteCarlo, HistogramIntegratesToTotal) {
    McOptions o = half_space(1.0, 0.05, 0.0, 1.3);
    o.samples = 50000;
    o.r_max_mm = 1e4;  // everything inside the histogram
    const McResult r = run_monte_carlo(o);
    double s = 0;
    for (size_t b = 0; b + 1 < r.edges.size(); ++b)
        s += r.profile[b] * M_PI * (r.edges[b + 1] * r.edges[b + 1] - r.edges[b] * r.edges[b]);
    EXPECT_NEAR(s, r.total_reflectance, 1e-12);
}

TEST(MonteCarlo, NonAbsorbingSlabConservesEnergy) {
    // sigma_a = 0: every photon leaves through the top or the bottom: R + T = 1 exactly per photon.
    for (double d : {0.01, 1.0, 10.0}) {
        McOptions o = half_space(1.0, 0.0, 0.0, 1.4);
        o.layers[0].thickness_mm = d;
        o.samples = 20000;
        const McResult r = run_monte_carlo(o);
        EXPECT_NEAR(r.total_reflectance + r.transmittance, 1.0, 1e-12) << d;
    }
}
