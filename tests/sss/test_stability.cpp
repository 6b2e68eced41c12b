// Stability sweep over extreme parameters: no NaN/Inf anywhere, fits finite and valid, or a clear
// sss::Error naming the parameter.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sss/profile.h"
#include "sss/diffusion.h"
#include "sss/fit.h"
#include "sss/model.h"
#include "sss/montecarlo.h"

using namespace sss;

namespace {
const double kAlbedos[] = {0.0, 1e-9, 0.5, 0.99, 1.0 - 1e-9, 1.0};
const double kSigmaT[] = {1e-3, 1e-2, 1e-1, 1.0, 1e1, 1e2, 1e3};
const double kEtas[] = {1.0, 1.0001, 1.33, 2.5, 3.5, 0.75, 0.5};  // and eta < 1
const double kThick[] = {1e-6, 1e-4, 1e-2, 1.0, 1e2, 1e3};

bool finite_fit(const FitResult& f) {
    for (const auto& t : f.terms) {
        if (!std::isfinite(t.variance_mm2) || t.variance_mm2 <= 0) return false;
        for (double w : t.weights)
            if (!std::isfinite(w) || w < 0) return false;
    }
    for (double e : f.error)
        if (!std::isfinite(e) || e < 0) return false;
    return true;
}
}  // namespace

TEST(Stability, DipoleAndSlabsOverExtremeParameters) {
    int cases = 0;
    for (double a : kAlbedos)
        for (double st : kSigmaT)
            for (double eta : kEtas) {
                const double sp = a * st, sa = (1 - a) * st;
                const Dipole d(sp, sa, eta);
                ASSERT_TRUE(std::isfinite(d.total()) && d.total() >= 0 && d.total() <= 1) << a << " " << st << " " << eta;
                for (double rr : {0.0, 1e-6, 1e-3, 1.0, 1e3})
                    ASSERT_TRUE(std::isfinite(d.R(rr)) && d.R(rr) >= 0) << a << " " << st << " " << eta << " r " << rr;
                for (double th : kThick) {
                    const Slab s(sp, sa, th, eta, eta);
                    const double R = s.total_R(), T = s.total_T();
                    ASSERT_TRUE(std::isfinite(R) && std::isfinite(T)) << a << " " << st << " " << eta << " d " << th;
                    ASSERT_GE(R, -1e-12);
                    ASSERT_LE(R + T, 1 + 1e-9) << a << " " << st << " " << eta << " d " << th;
                    for (double k : {0.0, 1.0, 1e3, 1e6}) ASSERT_TRUE(std::isfinite(s.R_hat(k)) && std::isfinite(s.T_hat(k)));
                    for (double rr : {0.0, 1e-3, 1.0}) ASSERT_TRUE(std::isfinite(s.R(rr, 200)) && std::isfinite(s.T(rr, 200)));
                    ++cases;
                }
            }
    EXPECT_EQ(cases, 6 * 7 * 7 * 6);
}

TEST(Stability, FitsOverExtremeParameters) {
    // Fits (K = 3) over albedo x sigma_t' corners at eta 1.33, 3.5 and 0.5, all three channels different.
    int fits = 0;
    for (double a : kAlbedos)
        for (double st : {1e-3, 1.0, 1e3})
            for (double eta : {1.33, 3.5, 0.5}) {
                MaterialSpec m;
                m.model = ModelKind::Dipole;
                m.sigma_s_prime = {a * st, 0.5 * st, 0.99 * st};
                m.sigma_a = {(1 - a) * st, 0.5 * st, 0.01 * st};
                m.eta = eta;
                const RadialSamples s = sample_model(m);
                ASSERT_GT(s.size(), 8u);
                const FitResult f = fit_gaussians(s, 3);
                ASSERT_TRUE(finite_fit(f)) << a << " " << st << " " << eta;
                for (int c = 0; c < 3; ++c) ASSERT_LE(f.error[c], 1.0 + 1e-12);
                ++fits;
            }
    EXPECT_EQ(fits, 6 * 3 * 3);
}

TEST(Stability, LayerStacksOverThickness) {
    for (double th : kThick)
        for (double a : {0.0, 0.5, 1.0}) {
            LayerStack s;
            s.layers.push_back({"top", {50 * a, 50 * a, 50 * a}, {50 * (1 - a) + 1e-3, 2, 5}, th, 1.4});
            s.layers.push_back({"bottom", {4.5, 4.7, 4.8}, {0.085, 1.0, 25.0}, kInfinity, 1.4});
            const Rgb R = stack_total_R(s);
            for (double v : R) ASSERT_TRUE(std::isfinite(v) && v >= 0 && v <= 1) << th << " " << a;
            MaterialSpec m;
            m.model = ModelKind::Layered;
            m.stack = s;
            const RadialSamples smp = sample_model(m);
            for (int c = 0; c < 3; ++c)
                for (double v : smp.value[c]) ASSERT_TRUE(std::isfinite(v)) << th;
            ASSERT_TRUE(finite_fit(fit_gaussians(smp, 2))) << th << " " << a;
        }
}

TEST(Stability, MonteCarloAtExtremeAlbedos) {
    for (double a : kAlbedos)
        for (double eta : {1.0, 1.33, 3.5, 0.5}) {
            McOptions o = half_space(a, 1 - a, 0.0, eta);
            o.samples = 300;
            o.max_events = 20000;
            const McResult r = run_monte_carlo(o);
            ASSERT_TRUE(std::isfinite(r.total_reflectance) && std::isfinite(r.standard_error)) << a << " " << eta;
            ASSERT_GE(r.total_reflectance, 0);
            ASSERT_LE(r.total_reflectance, 1 + 1e-12);
            for (double v : r.profile) ASSERT_TRUE(std::isfinite(v));
        }
}

TEST(Stability, InvalidParametersGiveErrorsNamingThem) {
    auto message = [](auto f) {
        try {
            f();
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("<no error>");
    };
    EXPECT_NE(message([] { Dipole(-1, 0.1, 1.3); }).find("sigma_s_prime"), std::string::npos);
    EXPECT_NE(message([] { Dipole(1, std::nan(""), 1.3); }).find("sigma_a"), std::string::npos);
    EXPECT_NE(message([] { Dipole(1, 0.1, std::nan("")); }).find("eta"), std::string::npos);
    EXPECT_NE(message([] { Dipole(1, 0.1, -2); }).find("eta"), std::string::npos);
    EXPECT_NE(message([] { Dipole(0, 0, 1.3); }).find("sigma_t"), std::string::npos);
    EXPECT_NE(message([] { Slab(1, 0.1, -1, 1.3, 1.3); }).find("thickness"), std::string::npos);
    EXPECT_NE(message([] { Slab(1, 0.1, std::nan(""), 1.3, 1.3); }).find("thickness"), std::string::npos);
    EXPECT_NE(message([] {
                  McOptions o = half_space(0, 0, 0.0, 1.0);
                  run_monte_carlo(o);
              }).find("sigma_t"),
              std::string::npos);
    EXPECT_NE(message([] {
                  McOptions o = half_space(1, 0.1, 1.0, 1.0);
                  run_monte_carlo(o);
              }).find("g"),
              std::string::npos);
    EXPECT_NE(message([] { parse_layer_file_text("{\"layers\": [{\"sigma_a\": [1,1,1], \"sigma_s_prime\": [1,1,1], \"thickness_mm\": -1}]}", "f.json"); })
                  .find("layers[0].thickness_mm"),
              std::string::npos);
    EXPECT_NE(message([] { parse_layer_file_text("{\"layers\": [", "f.json"); }).find("malformed"), std::string::npos);
}

// Found by fuzz_profile: a number beyond the range of a double is nlohmann's out_of_range, not a
// parse_error; it must be the loader's one-line error, not an uncaught exception.
TEST(Stability, ProfileNumberOutOfRangeIsAOneLineError) {
    const std::string text = R"({"schema": "sss-profile/1", "units": "mm", "eta": 0.31E198777725412685, "gaussians": []})";
    try {
        sss::parse_profile_json(text, "overflow.json");
        FAIL() << "accepted a number out of range";
    } catch (const sss::Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("overflow.json: json: malformed JSON"), std::string::npos) << what;
        EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
}
