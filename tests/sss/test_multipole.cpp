// [DJ05] multipole slabs and layer stacks in frequency space.
#include <gtest/gtest.h>

#include <cmath>

#include "sss/diffusion.h"
#include "sss/montecarlo.h"
#include "test_helpers.h"

using namespace sss;

TEST(Multipole, ThickSlabReproducesTheDipole) {
    // 100 mm of a medium with 1/sigma_tr = 2.5 mm and mfp 0.95 mm: ~105 mfp, 40 diffusion lengths.
    const double sp = 1.0, sa = 0.05, eta = 1.3;
    const Dipole dip(sp, sa, eta);
    const Slab slab(sp, sa, 100.0, eta, eta);
    double worst = 0;
    for (double r = 1e-3; r < 20; r *= 1.3) worst = std::max(worst, std::abs(slab.R(r) / dip.R(r) - 1.0));
    EXPECT_LT(worst, 0.01);
    EXPECT_NEAR(slab.total_R(), dip.total(), 0.01 * dip.total());
    EXPECT_LT(slab.total_T(), 1e-10);
    // Real-space pole sum and closed-form frequency-space sum agree on the total.
    const double I = integrate_2d([&](double r) { return slab.R(r); }, 1e-5, 200);
    EXPECT_NEAR(I, slab.total_R(), 1e-4 * slab.total_R());
    std::printf("[multipole] thick slab (100 mm) vs dipole: worst relative profile difference %.2e\n", worst);
    // 10 mm (~10 mfp, 4 diffusion lengths) is already within 1 % where the profile matters (r < 5 mm).
    const Slab s10(sp, sa, 10.0, eta, eta);
    double w10 = 0;
    for (double r = 1e-3; r < 5; r *= 1.3) w10 = std::max(w10, std::abs(s10.R(r) / dip.R(r) - 1.0));
    EXPECT_LT(w10, 0.01);
    std::printf("[multipole] 10 mm slab vs dipole (r < 5 mm): worst relative difference %.2e\n", w10);
}

TEST(Multipole, FiniteSlabTotalsMatchRealSpaceIntegrals) {
    // With absorption the pole series converges absolutely, so integrating the real-space sum
    // must reproduce the frequency-space totals (checks both).
    const Slab s(2.0, 0.2, 1.5, 1.4, 1.0);
    const double IR = integrate_2d([&](double r) { return s.R(r); }, 1e-6, 100);
    const double IT = integrate_2d([&](double r) { return s.T(r); }, 1e-6, 100);
    EXPECT_NEAR(IR + s.ballistic_R, s.total_R(), 1e-5);
    EXPECT_NEAR(IT + s.ballistic_T, s.total_T(), 1e-5);
}

TEST(Multipole, NonAbsorbingSlabConservesEnergy) {
    // sigma_a = 0: with the image series summed to infinity, R + T = 1 to rounding for every
    // thickness; T equals the diffusion answer w (z0 + z_b0)/(d + z_b0 + z_bd) + T_ball.
    for (double d : {1e-6, 1e-3, 0.1, 1.0, 10.0, 1e3})
        for (double eta : {1.0, 1.4}) {
            const Slab s(1.0, 0.0, d, eta, eta);
            EXPECT_NEAR(s.total_R() + s.total_T(), 1.0, 1e-12) << d;
            const double T = s.w * (s.z0 + s.zb0) / (d + s.zb0 + s.zbd) + s.ballistic_T;
            EXPECT_NEAR(s.total_T(), T, 1e-12) << d;
        }
}

TEST(Multipole, ThinLimitIsFiniteAndContinuous) {
    double prevR = -1, prevT = -1;
    for (double d = 1e-7; d < 1e3; d *= 1.01) {
        const Slab s(1.0, 0.1, d, 1.4, 1.4);
        const double R = s.total_R(), T = s.total_T();
        ASSERT_TRUE(std::isfinite(R) && std::isfinite(T)) << d;
        ASSERT_TRUE(std::isfinite(s.R(0.0)) && std::isfinite(s.T(0.0)) && std::isfinite(s.R(0.5))) << d;
        if (prevR >= 0) {
            EXPECT_LT(std::abs(R - prevR), 0.005) << d;  // no jumps on a 1 % thickness grid
            EXPECT_LT(std::abs(T - prevT), 0.005) << d;
        }
        prevR = R;
        prevT = T;
    }
    // d -> 0: only the two faces remain, R -> F(1 - F)/(1 - F^2), T -> (1 - F)/(1 - F^2), F = ((eta-1)/(eta+1))^2.
    const Slab thin(1.0, 0.1, 1e-6, 1.4, 1.4);
    const double F = std::pow(0.4 / 2.4, 2);
    EXPECT_NEAR(thin.total_R(), F * (1 - F) / (1 - F * F), 1e-5);
    EXPECT_NEAR(thin.total_T(), (1 - F) / (1 - F * F), 1e-5);
    // Continuity across the source-depth switch at d = 2 mfp.
    const double l = 1.0 / 1.1;
    const Slab a(1.0, 0.1, 2 * l * (1 - 1e-9), 1.4, 1.4), b(1.0, 0.1, 2 * l * (1 + 1e-9), 1.4, 1.4);
    EXPECT_NEAR(a.total_R(), b.total_R(), 1e-7);
}

TEST(Layers, SingleSemiInfiniteLayerIsTheDipole) {
    LayerStack s;
    s.layers.push_back({"bulk", {1.0, 2.0, 3.0}, {0.1, 0.01, 0.001}, kInfinity, 1.3});
    const std::vector<double> radii{0.0, 0.1, 1.0, 5.0};
    for (int c = 0; c < 3; ++c) {
        const Dipole d(s.layers[0].sigma_s_prime[c], s.layers[0].sigma_a[c], 1.3);
        const auto v = stack_R(s, c, radii);
        for (size_t i = 0; i < radii.size(); ++i) EXPECT_NEAR(v[i], d.R(radii[i]), 1e-12 * d.R(0));
        EXPECT_NEAR(stack_total_R(s)[c], d.total(), 1e-12);
    }
}

TEST(Layers, SkinPresetRealSpaceProfileIntegratesToFrequencySpaceTotal) {
    // Checks the inverse Hankel transform of the layer combination: int 2 pi r R(r) dr = R_hat(0).
    const LayerStack s = skin_three_layer_preset();
    std::vector<double> r, w;
    log_quadrature(1e-5, 40.0, 6, r, w);
    const Rgb tot = stack_total_R(s);
    for (int c = 0; c < 3; ++c) {
        const auto v = stack_R(s, c, r);
        double I = 0;
        for (size_t i = 0; i < r.size(); ++i) I += w[i] * 2 * M_PI * r[i] * v[i];
        std::printf("[layers] skin3 channel %d: total R %.5f, integral of R(r) %.5f\n", c, tot[c], I);
        EXPECT_NEAR(I, tot[c], 2e-3 * tot[c]);
        EXPECT_GT(tot[c], 0.0);
        EXPECT_LT(tot[c], 1.0);
    }
}

TEST(Layers, VanishingTopLayerLeavesTheBottomWithItsBoundary) {
    // An epidermis of 1e-6 mm on top of a dermis: the stack must equal the dermis alone, with the
    // eta = 1.4 boundary to air kept (it belongs to the surface, not to the vanishing layer).
    LayerStack s;
    s.layers.push_back({"film", {50, 50, 50}, {2, 2, 2}, 1e-6, 1.4});
    s.layers.push_back({"bulk", {4.5, 4.7, 4.8}, {0.085, 1.0, 25.0}, kInfinity, 1.4});
    for (int c = 0; c < 3; ++c) {
        const double Rs = stack_total_R(s)[c];
        const double Rb = Dipole(s.layers[1].sigma_s_prime[c], s.layers[1].sigma_a[c], 1.4).total();
        std::printf("[layers] 1e-6 mm film over bulk, channel %d: R %.6f, bulk alone %.6f\n", c, Rs, Rb);
        EXPECT_NEAR(Rs, Rb, 1e-3 * Rb);  // the film itself is 5e-5 optical depths
    }
}

TEST(Layers, OneFiniteLayerIsTheMultipoleSlab) {
    // The stratified solver with one finite layer against the closed-form infinite pole sums of
    // Slab (two independent derivations of the same boundary-value problem).
    for (double d : {0.01, 0.3, 1.0, 5.0}) {
        LayerStack s;
        s.layers.push_back({"slab", {1.0, 2.0, 40.0}, {0.05, 0.5, 1.0}, d, 1.4});
        for (int c = 0; c < 3; ++c) {
            const Slab sl(s.layers[0].sigma_s_prime[c], s.layers[0].sigma_a[c], d, 1.4, 1.4);
            for (double k : {0.0, 0.3, 3.0, 30.0}) {
                EXPECT_NEAR(stack_R_hat(s, c, k), sl.R_hat(k), 1e-12 + 1e-10 * sl.R_hat(k)) << d << " " << c << " " << k;
                EXPECT_NEAR(stack_T_hat(s, c, k), sl.T_hat(k), 1e-12 + 1e-10 * sl.T_hat(k)) << d << " " << c << " " << k;
            }
        }
    }
}

TEST(Layers, IdenticalLayersEqualTheUncutMedium) {
    // sigma_s' = 1, sigma_a = 0.05 /mm, eta 1.3 (the case): 1, 10 and 30 layers of the
    // medium over a half-space of it must give the half-space's R (total and profile) within 1 %.
    const Layer bulk{"bulk", {1, 1, 1}, {0.05, 0.05, 0.05}, kInfinity, 1.3};
    LayerStack uncut;
    uncut.layers.push_back(bulk);
    const double R0 = stack_total_R(uncut)[0];
    EXPECT_NEAR(R0, Dipole(1, 0.05, 1.3).total(), 1e-12);
    const std::vector<double> radii{0.05, 0.5, 2.0, 8.0};
    const auto P0 = stack_R(uncut, 0, radii);
    for (auto [n, t] : {std::pair{1, 0.01}, std::pair{10, 0.1}, std::pair{30, 0.05}}) {
        LayerStack s;
        for (int i = 0; i < n; ++i) s.layers.push_back({"cut", {1, 1, 1}, {0.05, 0.05, 0.05}, t, 1.3});
        s.layers.push_back(bulk);
        const double R = stack_total_R(s)[0];
        const auto P = stack_R(s, 0, radii);
        double worst = 0;
        for (size_t i = 0; i < radii.size(); ++i) worst = std::max(worst, std::abs(P[i] / P0[i] - 1));
        std::printf("[layers] %d x %g mm over the bulk: R %.10f (uncut %.10f), profile worst relative %.2e\n", n, t, R, R0, worst);
        EXPECT_NEAR(R / R0, 1.0, 0.01);
        EXPECT_LT(worst, 0.01);
    }
    // The finite stack too (30 layers, no bulk) against one slab of the same total thickness.
    LayerStack cut, one;
    for (int i = 0; i < 30; ++i) cut.layers.push_back({"cut", {1, 1, 1}, {0.05, 0.05, 0.05}, 0.1, 1.3});
    one.layers.push_back({"slab", {1, 1, 1}, {0.05, 0.05, 0.05}, 3.0, 1.3});
    EXPECT_NEAR(stack_total_R(cut)[0] / stack_total_R(one)[0], 1.0, 0.01);
    EXPECT_NEAR(stack_total_T(cut)[0] / stack_total_T(one)[0], 1.0, 0.01);
}

TEST(Layers, ThinSlabAgainstMonteCarloAtEta14) {
    // Slab R and T against the project's transport (MC) at eta = 1.4, sigma_a > 0, over
    // d = 0.01, 0.1, 1, 10 mean free paths. The bounds are the accuracy table of docs/physics.md
    // (section 1); the measured errors are printed.
    const double sps = 1.0, sa = 0.05, mfp = 1.0 / (sps + sa);
    struct Case {
        double d_mfp, bound_R, bound_T;
    };
    for (const Case& k : {Case{0.01, 0.003, 0.003}, Case{0.1, 0.006, 0.01}, Case{1.0, 0.02, 0.03}, Case{10.0, 0.015, 0.005}}) {
        const double d = k.d_mfp * mfp;
        const Slab s(sps, sa, d, 1.4, 1.4);
        McOptions o = half_space(sps, sa, 0.0, 1.4);
        o.layers[0].thickness_mm = d;
        o.samples = 200000;
        o.seed = 1401;
        const McResult mc = run_monte_carlo(o);
        const double eR = s.total_R() - mc.total_reflectance, eT = s.total_T() - mc.transmittance;
        std::printf("[multipole] eta 1.4 slab d = %g mfp: model R %.4f T %.4f | MC R %.4f +- %.4f T %.4f +- %.4f | error R %+.4f T %+.4f\n",
                    k.d_mfp, s.total_R(), s.total_T(), mc.total_reflectance, mc.standard_error, mc.transmittance, mc.transmittance_error, eR, eT);
        // The MC is an estimate too: its own 3 standard errors are added to the model's bound (the
        // same seed draws another sample under another compiler's exp/log: clang's 40 000-photon
        // run put T at d = 1 mfp 2.2 s.e. from gcc's).
        EXPECT_LT(std::abs(eR), k.bound_R + 3 * mc.standard_error) << k.d_mfp;
        EXPECT_LT(std::abs(eT), k.bound_T + 3 * mc.transmittance_error) << k.d_mfp;
    }
}
