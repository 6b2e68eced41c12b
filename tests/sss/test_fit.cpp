// Sum-of-Gaussians fitting: acceptance figures of issue 3.
#include <gtest/gtest.h>

#include <cmath>

#include "sss/fit.h"
#include "sss/media.h"
#include "sss/model.h"

using namespace sss;

namespace {
MaterialSpec dipole_of(const std::string& name, double eta) {
    const Medium& m = find_medium(name);
    MaterialSpec s;
    s.model = ModelKind::Dipole;
    s.sigma_s_prime = m.sigma_s_prime;
    s.sigma_a = m.sigma_a;
    s.eta = eta;
    return s;
}
DiffusionProfile gpugems3() { return load_profile(std::string(SSS_ASSETS_DIR) + "/profiles/skin-gpugems3.json"); }
}  // namespace

TEST(Nnls, KnownSolutionWithActiveConstraint) {
    // b = 2 a0 - 1 a1 (a1 ~ negative direction): NNLS must clamp x1 = 0 and fit a0 alone.
    std::vector<double> a0{1, 1, 0}, a1{0, 1, 1}, b{2, 1, -1};
    const auto x = nnls({a0, a1}, b);
    EXPECT_NEAR(x[0], 1.5, 1e-12);  // argmin ||x0 a0 - b||: x0 = (2 + 1)/2
    EXPECT_EQ(x[1], 0.0);
    const auto y = nnls({a0, a1}, {1, 3, 2});  // exact non-negative solution (1, 2)
    EXPECT_NEAR(y[0], 1.0, 1e-12);
    EXPECT_NEAR(y[1], 2.0, 1e-12);
}

TEST(Fit, JensenSkin1DipoleMeetsIssueBounds) {
    const RadialSamples s = sample_model(dipole_of("skin1", 1.3));
    const FitResult f4 = fit_gaussians(s, 4);
    const FitResult f6 = fit_gaussians(s, 6);
    std::printf("[fit] skin1 K=4 e_c = %.4f %.4f %.4f (%.3f s); K=6 e_c = %.5f %.5f %.5f (%.3f s)\n", f4.error[0], f4.error[1],
                f4.error[2], f4.seconds, f6.error[0], f6.error[1], f6.error[2], f6.seconds);
    EXPECT_LE(f4.max_error(), 0.02);
    EXPECT_LE(f6.max_error(), 0.003);
    for (const auto& t : f6.terms)
        for (double w : t.weights) EXPECT_GE(w, 0.0);
    // Deterministic: same input, bit-identical output.
    const FitResult again = fit_gaussians(s, 6);
    for (size_t k = 0; k < 6; ++k) {
        EXPECT_EQ(again.terms[k].variance_mm2, f6.terms[k].variance_mm2);
        EXPECT_EQ(again.terms[k].weights, f6.terms[k].weights);
    }
}

TEST(Fit, PublishedSixGaussiansRoundTrip) {
    // Fitting the GPU Gems 3 sum itself recovers it at K = 6 with e_c < 1e-3 in every channel.
    MaterialSpec m;
    m.model = ModelKind::Gaussians;
    m.gaussians = gpugems3();
    const RadialSamples s = sample_model(m);
    const FitResult f = fit_gaussians(s, 6);
    std::printf("[fit] GPU Gems 3 round trip e_c = %.2e %.2e %.2e\n", f.error[0], f.error[1], f.error[2]);
    for (int c = 0; c < 3; ++c) EXPECT_LT(f.error[c], 1e-3);
}

TEST(Fit, ThreeLayerSkinBeatsPublishedSixGaussians) {
    MaterialSpec m;
    m.model = ModelKind::Layered;
    m.stack = skin_three_layer_preset();
    m.eta = 1.4;
    const RadialSamples s = sample_model(m);
    const FitResult ours = fit_gaussians(s, 6);
    const DiffusionProfile gg = gpugems3();
    // GPU Gems 3 as published (white, weights sum to 1), rescaled per channel to this profile's
    // total reflectance, and with the best non-negative weights for its variances: ours must be at
    // least as accurate as every one of them.
    std::vector<GaussianTerm> scaledg = gg.gaussians, bestw = gg.gaussians;
    for (auto& t : scaledg)
        for (int c = 0; c < 3; ++c) t.weights[c] *= s.total_reflectance[c];
    for (int c = 0; c < 3; ++c) {
        std::vector<std::vector<double>> cols;
        std::vector<double> b;
        for (const auto& t : gg.gaussians) {
            std::vector<double> col;
            for (size_t i = 0; i < s.size(); ++i) col.push_back(std::sqrt(s.metric[i]) * basis_value(s, i, t.variance_mm2));
            cols.push_back(col);
        }
        for (size_t i = 0; i < s.size(); ++i) b.push_back(std::sqrt(s.metric[i]) * s.value[c][i]);
        const auto x = nnls(cols, b);
        for (size_t k = 0; k < x.size(); ++k) bestw[k].weights[c] = x[k];
    }
    const Rgb e_raw = fit_errors(s, gg.gaussians), e_scaled = fit_errors(s, scaledg), e_best = fit_errors(s, bestw);
    std::printf("[fit] skin3 own K=6 e_c = %.4f %.4f %.4f; GG3 raw %.3f %.3f %.3f; GG3 scaled %.4f %.4f %.4f; GG3 best weights %.4f %.4f %.4f\n",
                ours.error[0], ours.error[1], ours.error[2], e_raw[0], e_raw[1], e_raw[2], e_scaled[0], e_scaled[1], e_scaled[2],
                e_best[0], e_best[1], e_best[2]);
    for (int c = 0; c < 3; ++c) {
        EXPECT_LE(ours.error[c], e_raw[c]);
        EXPECT_LE(ours.error[c], e_scaled[c]);
        EXPECT_LE(ours.error[c], e_best[c]);
    }
}

TEST(Fit, ToleranceModePicksTheSmallestK) {
    const RadialSamples s = sample_model(dipole_of("marble", 1.5));
    const auto chain = fit_gaussians_chain(s, 6);
    const double tol = 0.01;
    const FitResult f = fit_gaussians_tolerance(s, tol);
    EXPECT_LE(f.max_error(), tol);
    const size_t K = f.terms.size();
    ASSERT_GE(K, 1u);
    if (K > 1) {
        EXPECT_GT(chain[K - 2].max_error(), tol);
    }
    EXPECT_THROW(fit_gaussians_tolerance(s, 1e-12, 3), Error);
}

TEST(Fit, FloatEvaluationAgreesWithDouble) {
    // The renderer evaluates sum_k w_k G(v_k, r) in float; relative agreement 1e-5 out to 3 sigma
    // of the widest Gaussian (the kernel's extent).
    std::vector<MaterialSpec> specs{dipole_of("skin1", 1.3), dipole_of("marble", 1.5), dipole_of("ketchup", 1.3)};
    MaterialSpec L;
    L.model = ModelKind::Layered;
    L.stack = skin_three_layer_preset();
    specs.push_back(L);
    double worst = 0;
    for (const auto& m : specs) {
        const FitResult f = fit_gaussians(sample_model(m), 6);
        const double rmax = 3 * std::sqrt(f.terms.back().variance_mm2);
        for (int i = 0; i <= 2000; ++i) {
            const double r = rmax * i / 2000.0;
            for (int c = 0; c < 3; ++c) {
                double d = 0;
                float fl = 0;
                for (const auto& t : f.terms) {
                    d += t.weights[c] * gaussian_2d(t.variance_mm2, r);
                    const float v = float(t.variance_mm2), rf = float(r);
                    fl += float(t.weights[c]) * (std::exp(-rf * rf / (2.0f * v)) / (2.0f * float(M_PI) * v));
                }
                if (d > 0) worst = std::max(worst, std::abs(double(fl) / d - 1.0));
            }
        }
    }
    std::printf("[fit] worst float32/double relative difference: %.2e\n", worst);
    EXPECT_LT(worst, 1e-5);
}
