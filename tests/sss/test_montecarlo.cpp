// Monte Carlo against exact transport: Chandrasekhar's H-function for an index-matched isotropic
// half-space; determinism; energy bookkeeping in slabs.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cstdio>
#include <numbers>
#include <string>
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

TEST(MonteCarlo, ExitDirectionsMatchChandrasekhar) {
    // Index-matched isotropic half-space at normal incidence: the emergent radiance is exactly
    // L(mu) ~ H(mu0) H(mu) / (mu + mu0) (Chandrasekhar 1960, diffuse reflection function), so the
    // tallied exit-direction bins must be its projected-solid-angle averages (L/M in 1/sr).
    const double w = 0.9;
    const HFunction Hf(w);
    McOptions o = half_space(w, 1 - w, 0.0, 1.0);
    o.samples = 300000;
    o.seed = 20261214;
    o.angle_bins = 8;
    const McResult r = run_monte_carlo(o);
    auto f = [&](double mu) { return Hf.eval_with(mu) / (mu + 1.0) * mu; };  // L mu, up to a constant
    auto integral = [&](double a, double b) {  // 64-point midpoint rule, smooth integrand
        double s = 0;
        for (int i = 0; i < 64; ++i) s += f(a + (b - a) * (i + 0.5) / 64);
        return s * (b - a) / 64;
    };
    const double total = integral(0, 1);
    double worst_z = 0, sum = 0;
    for (int j = 0; j < o.angle_bins; ++j) {
        const double lo = double(j) / o.angle_bins, hi = double(j + 1) / o.angle_bins;
        const double exact = integral(lo, hi) / total / (std::numbers::pi * (hi * hi - lo * lo));
        const double z = (r.exit_radiance[j] - exact) / r.exit_radiance_error[j];
        worst_z = std::max(worst_z, std::abs(z));
        sum += r.exit_radiance[j] * std::numbers::pi * (hi * hi - lo * lo);
        std::printf("[mc] exit bin %d: L/M %.5f +- %.5f, exact %.5f, z %+.2f\n", j, r.exit_radiance[j], r.exit_radiance_error[j], exact, z);
        // 3.5 s.e. (8 bins) plus 0.3 % for the Chandrasekhar solver's own error
        EXPECT_NEAR(r.exit_radiance[j], exact, 3.5 * r.exit_radiance_error[j] + 0.003 * exact) << j;
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);  // cosine-weighted integral of L/M
}

TEST(MonteCarlo, EventCapIsAccountedFor) {
    // A conservative half-space returns all the light that enters: R = 1 exactly. With eta = 3.5
    // the walks are long and a low cap stops many photons; they must still be counted.
    McOptions o = half_space(1.0, 0.0, 0.0, 3.5);
    o.samples = 4000;
    o.max_events = 2000;
    const McResult r = run_monte_carlo(o);
    std::printf("[mc] albedo 1, eta 3.5, cap 2000 events: R = %.6f +- %.6f, %llu truncated (weight %.4f)\n", r.total_reflectance,
                r.standard_error, (unsigned long long)r.truncated, r.truncated_weight);
    EXPECT_GT(r.truncated, 100u);
    EXPECT_NEAR(r.total_reflectance, 1.0, 1e-9);
    // Absorbing medium, eta = 1, omega = 0.99 (exact R = 0.75272 from the H-function): a cap of
    // 30 events biases the raw tally low by several s.e.; the reported R +- s.e. must cover it.
    const double w = 0.99, exact = 1.0 - HFunction(w).eval_with(1.0) * std::sqrt(1.0 - w);
    McOptions a = half_space(w, 1 - w, 0.0, 1.0);
    a.samples = 100000;
    a.max_events = 30;
    const McResult ra = run_monte_carlo(a);
    std::printf("[mc] albedo 0.99, cap 30 events: R = %.5f +- %.5f (truncated weight %.4f), exact %.5f\n", ra.total_reflectance,
                ra.standard_error, ra.truncated_weight, exact);
    EXPECT_GT(ra.truncated_weight, 5 * 0.0015);  // the raw bias is many statistical s.e.
    EXPECT_LE(std::abs(ra.total_reflectance - exact), 3.0 * ra.standard_error);
}

TEST(MonteCarlo, TotalInternalReflectionAtEntryIsRejected) {
    // eta = 0.7 (medium optically thinner than outside): cos-incidence 0.2 is beyond the critical
    // angle (needs > sqrt(1 - 0.49) = 0.714): no light enters, so there is nothing to simulate.
    McOptions o = half_space(0.5, 0.5, 0.0, 0.7);
    o.cos_incidence = 0.2;
    try {
        run_monte_carlo(o);
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("cos-incidence"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("total internal reflection"), std::string::npos) << e.what();
    }
    o.cos_incidence = 0.8;  // inside the cone: fine
    EXPECT_GT(run_monte_carlo(o).total_reflectance, 0.0);
}
