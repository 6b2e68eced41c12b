// Closed forms of the diffusion profiles: [Jensen01] dipole total reflectance identity, Fresnel
// constants, Burley normalisation, Bessel J0.
#include <gtest/gtest.h>

#include <cmath>

#include "sss/diffusion.h"
#include "sss/fresnel.h"
#include "sss/media.h"
#include "test_helpers.h"

using namespace sss;

TEST(Fresnel, JensenConstantsAtEta13) {
    // README (a): F_dr(1.3) = 0.4448, A = 2.602 (derived from the Groenhuis polynomial).
    EXPECT_NEAR(internal_diffuse_fresnel(1.3), 0.4448, 5e-5);
    EXPECT_NEAR(boundary_A(1.3), 2.602, 5e-4);
    // The polynomial approximates the exact internal diffuse reflectance (light from inside,
    // i.e. the exact external average at 1/eta) to about 1% at eta = 1.3.
    EXPECT_NEAR(internal_diffuse_fresnel(1.3), diffuse_fresnel_reflectance_exact(1.0 / 1.3), 0.01);
}

TEST(Dipole, TotalReflectanceIdentityForAllTabulatedMedia) {
    // int_0^inf R_d(r) 2 pi r dr = (alpha'/2)(1 + e^{-(4/3)A sqrt(3(1-alpha'))}) e^{-sqrt(3(1-alpha'))}
    // within 1e-4 relative, every medium of both tables, eta in {1.0, 1.3, 1.5}.
    int checked = 0;
    double worst = 0;
    for (const auto& m : all_media()) {
        if (m.table == MediaTable::Project) continue;
        for (double eta : {1.0, 1.3, 1.5})
            for (int c = 0; c < 3; ++c) {
                const Dipole d(m.sigma_s_prime[c], m.sigma_a[c], eta);
                const double closed = d.total();
                const double numeric = integrate_2d([&](double r) { return d.R(r); }, 1e-5 * d.z_r, d.length_scale_max());
                if (closed == 0.0) {
                    EXPECT_EQ(numeric, 0.0) << m.name;
                } else {
                    const double rel = std::abs(numeric / closed - 1.0);
                    worst = std::max(worst, rel);
                    EXPECT_LT(rel, 1e-4) << m.name << " channel " << c << " eta " << eta;
                }
                ++checked;
            }
    }
    EXPECT_EQ(checked, (12 + 35) * 3 * 3);
    std::printf("[dipole] worst relative deviation of the integral from the closed form: %.3e\n", worst);
}

TEST(Dipole, SquaredBracketOfTheNotesViolatesTheIdentity) {
    // The lecture notes square the bracket. That form has the wrong units and fails the identity,
    // which is why the code uses the sum (this test guards the diagnosis, not the code path).
    const Dipole d(0.74, 0.032, 1.3);
    auto squared = [&](double r) {
        const double dr = std::sqrt(r * r + d.z_r * d.z_r), dv = std::sqrt(r * r + d.z_v * d.z_v);
        const double b = d.z_r * (1 + d.sigma_tr * dr) * std::exp(-d.sigma_tr * dr) / (dr * dr * dr) +
                         d.z_v * (1 + d.sigma_tr * dv) * std::exp(-d.sigma_tr * dv) / (dv * dv * dv);
        return d.alpha_prime / (4 * M_PI) * b * b;
    };
    const double sq = integrate_2d(squared, 1e-5 * d.z_r, d.length_scale_max());
    EXPECT_GT(std::abs(sq / d.total() - 1.0), 0.1);
}

TEST(Dipole, ReproducesDerivedReflectanceOfTheReferenceTable) {
    // jensen2001_media.csv rd_recomputed (derived, 3 decimals): Skin1 0.436 0.227 0.131 at eta 1.3;
    // Marble at eta 1.5: 0.830 0.791 0.753.
    const Medium& s = find_medium("skin1");
    const double want[3] = {0.436, 0.227, 0.131};
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(Dipole(s.sigma_s_prime[c], s.sigma_a[c], 1.3).total(), want[c], 6e-4);
    const Medium& m = find_medium("Marble");
    const double wm[3] = {0.830, 0.791, 0.753};
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(Dipole(m.sigma_s_prime[c], m.sigma_a[c], 1.5).total(), wm[c], 6e-4);
}

TEST(Dipole, HankelTransformAtZeroIsTheTotal) {
    const Dipole d(2.55, 0.0011, 1.3);
    EXPECT_NEAR(d.hankel(0.0), d.total(), 1e-14);
}

TEST(Burley, NormalisedToAlbedo) {
    for (double a : {0.1, 0.5, 0.9, 0.999}) {
        const Burley b(a, 1 - a);
        const double I = integrate_2d([&](double r) { return b.R(r); }, 1e-9 * b.d, 200 * b.d);
        EXPECT_NEAR(I, b.A, 1e-6 * b.A);
        EXPECT_GT(b.A, 0);
        EXPECT_LE(b.A, 1);
    }
    EXPECT_EQ(burley_albedo_from_single_scattering(0.0), 0.0);
}

TEST(Bessel, J0AgainstStdLibrary) {
    double worst = 0;
    for (double x = 0; x < 200; x += 0.0137) worst = std::max(worst, std::abs(bessel_j0(x) - std::cyl_bessel_j(0.0, x)));
    EXPECT_LT(worst, 2e-7);
}

TEST(Media, SimilarityReproducesPbrtReducedScattering) {
    // pbrt's sigma_s' equals Mitsuba's sigma_s (1 - g) to Mitsuba's 5-decimal rounding (<= 5e-5).
    int n = 0;
    for (const auto& m : all_media()) {
        if (m.table != MediaTable::Narasimhan2006) continue;
        const Rgb sp = reduced_scattering(*m.sigma_s, *m.g);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(sp[c], m.sigma_s_prime[c], 5.01e-5) << m.name;
        ++n;
    }
    EXPECT_EQ(n, 35);
}

TEST(Media, LookupMixAndConcentration) {
    EXPECT_EQ(find_medium("Whole Milk").key, "wholemilk");
    EXPECT_EQ(find_medium("head & shoulders shampoo").name, "Head & Shoulders Shampoo");
    EXPECT_THROW(find_medium("unobtainium"), Error);
    const Medium mx = mix(parse_mix("wholemilk:0.5,espresso:0.5"));
    const Medium& a = find_medium("wholemilk");
    const Medium& b = find_medium("espresso");
    for (int c = 0; c < 3; ++c) {
        EXPECT_DOUBLE_EQ(mx.sigma_a[c], 0.5 * a.sigma_a[c] + 0.5 * b.sigma_a[c]);
        EXPECT_DOUBLE_EQ(mx.sigma_s_prime[c], 0.5 * a.sigma_s_prime[c] + 0.5 * b.sigma_s_prime[c]);
    }
    const Medium half = mix(parse_mix("regularmilk:0.25,water:0.75"));
    const Medium sc = scaled(find_medium("regularmilk"), 0.25);
    for (int c = 0; c < 3; ++c) EXPECT_DOUBLE_EQ(half.sigma_a[c], sc.sigma_a[c]);
    EXPECT_THROW(parse_mix("wholemilk:0.5,espresso:0.4"), Error);
    EXPECT_THROW(parse_mix("wholemilk:nan,espresso:0.5"), Error);
    EXPECT_THROW(parse_mix("wholemilk"), Error);
    EXPECT_THROW(reduced_scattering({1, 1, 1}, {0.5, 1.0, 0.5}), Error);
}
