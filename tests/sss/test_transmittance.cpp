// Slab transmittance tables (issue 10): the multipole's diffuse transmittance, its table, the
// profile JSON field, and the layered slab reducing to the homogeneous one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "sss/diffusion.h"
#include "sss/model.h"
#include "sss/profile.h"

using namespace sss;

namespace {

// Jensen et al. 2001 skin1 (1/mm), the default scene's medium.
MaterialSpec skin1_medium() {
    MaterialSpec m;
    m.model = ModelKind::Multipole;
    m.sigma_s_prime = {0.74, 0.88, 1.01};
    m.sigma_a = {0.032, 0.17, 0.48};
    m.eta = 1.3;
    return m;
}

}  // namespace

TEST(Transmittance, IsTheMultipoleTotalWithTheUncollidedBeam) {
    const MaterialSpec m = skin1_medium();
    for (double d : {0.5, 2.0, 8.0}) {
        const Rgb T = slab_transmittance(m, d);
        for (int c = 0; c < 3; ++c) {
            const Slab s(m.sigma_s_prime[c], m.sigma_a[c], d, m.eta, m.eta);
            const Ballistic b = ballistic_bounces((m.sigma_s_prime[c] + m.sigma_a[c]) * d, m.eta, m.eta);
            EXPECT_NEAR(T[c], s.T_hat(0.0), 1e-15) << "d " << d << " channel " << c;
            EXPECT_GT(T[c], b.T);  // more than the uncollided beam alone
        }
    }
    // Without absorption nothing is lost: R + T = 1 [DJ05 energy identity; ballistic parts included].
    MaterialSpec clear = m;
    clear.sigma_a = {0, 0, 0};
    for (int c = 0; c < 3; ++c) {
        const Slab s(clear.sigma_s_prime[c], 0.0, 3.0, clear.eta, clear.eta);
        EXPECT_NEAR(slab_transmittance(clear, 3.0)[c] + s.total_R(), 1.0, 1e-9);
    }
}

TEST(Transmittance, LayerStackOfOneMediumIsTheHomogeneousSlab) {
    // Three index-matched layers of skin1 (0.3 mm, 1 mm, semi-infinite) cut at d: the uncut slab.
    const MaterialSpec h = skin1_medium();
    MaterialSpec layered;
    layered.model = ModelKind::Layered;
    for (double t : {0.3, 1.0, kInfinity}) {
        Layer l;
        l.sigma_s_prime = h.sigma_s_prime;
        l.sigma_a = h.sigma_a;
        l.thickness_mm = t;
        l.eta = h.eta;
        layered.stack.layers.push_back(l);
    }
    layered.eta = h.eta;
    for (double d : {0.2, 1.0, 4.0, 12.0}) {
        const Rgb a = slab_transmittance(h, d), b = slab_transmittance(layered, d);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(b[c], a[c], 1e-6 * a[c] + 1e-15) << "d " << d << " channel " << c;
    }
}

TEST(Transmittance, TableEndsWhereTransmittanceFallsBelowTheCutoffAndMatchesAtItsEntries) {
    const MaterialSpec m = skin1_medium();
    const Rgb R = model_total_reflectance(m);
    const TransmittanceTable t = make_transmittance_table(m, R);
    for (int c = 0; c < 3; ++c) {
        const double dmax = t.thickness_max_mm[c];
        ASSERT_GT(dmax, 0.0);
        EXPECT_GE(slab_transmittance(m, dmax)[c], t.cutoff * R[c]);
        EXPECT_LT(slab_transmittance(m, dmax * 1.001)[c], t.cutoff * R[c]);
        EXPECT_LT(slab_transmittance(m, dmax * 4)[c], t.cutoff * R[c]);
        for (int j = 0; j < int(t.values[c].size()); ++j) {
            const double d = dmax * j / double(t.values[c].size() - 1);
            EXPECT_NEAR(t.evaluate(c, d), slab_transmittance(m, d)[c], 1e-12);
        }
        EXPECT_EQ(t.evaluate(c, dmax * 1.01), 0.0);
        EXPECT_EQ(t.evaluate(c, -1.0), 0.0);
        ASSERT_TRUE(t.fit_error);
        std::printf("[transmittance] skin1 channel %d: reach %.3f mm, lookup error %.3e\n", c, dmax, (*t.fit_error)[c]);
    }
    // Red reaches farthest (least absorbed).
    EXPECT_GT(t.thickness_max_mm[0], t.thickness_max_mm[1]);
    EXPECT_GT(t.thickness_max_mm[1], t.thickness_max_mm[2]);
}

TEST(Transmittance, ProfileJsonRoundTripAndOlderFilesLoad) {
    DiffusionProfile p;
    p.eta = 1.3;
    p.gaussians = {{1.0, {0.2, 0.1, 0.05}}};
    p.source = {{"sigma_s_prime", {0.74, 0.88, 1.01}}, {"sigma_a", {0.032, 0.17, 0.48}}, {"eta", 1.3}};
    const auto medium = profile_medium(p, ModelKind::Multipole, "test");
    ASSERT_TRUE(medium);
    p.transmittance = make_transmittance_table(*medium, p.weight_sum(), 32);
    const DiffusionProfile q = parse_profile_json(profile_to_json(p), "test");
    ASSERT_TRUE(q.transmittance);
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(q.transmittance->thickness_max_mm[c], p.transmittance->thickness_max_mm[c]);
        EXPECT_EQ(q.transmittance->values[c], p.transmittance->values[c]);
    }
    // Without the field (older files) the profile loads and has no table; a profile without a medium
    // in its source gives none.
    DiffusionProfile old = p;
    old.transmittance.reset();
    EXPECT_FALSE(parse_profile_json(profile_to_json(old), "old").transmittance);
    DiffusionProfile published = old;
    published.source = {{"citation", "typed in"}};
    EXPECT_FALSE(profile_medium(published, ModelKind::Multipole, "published"));
    // Malformed tables are refused with the field named.
    auto j = nlohmann::json::parse(profile_to_json(p));
    j["transmittance"]["per_channel"][1].push_back(0.5);
    try {
        parse_profile_json(j.dump(), "bad");
        FAIL() << "accepted channels of different lengths";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("transmittance.per_channel[1]"), std::string::npos) << e.what();
    }
}
