// The score's band and its floor (analysis/score_band.hpp): a bootstrap of a test's lumps into pools of
// the measured test's size, each scored against the measured PSD and against a second pool.
// References: identical lumps (every pool the same, so the band has no width and the floor is zero); a
// two-type mixture whose pooled PSD and score follow from the binomial count of one type in a pool
// (below); the quantile's definition by hand. Tolerances: 1e-9 percentage points where a value is an
// exact atom of the distribution up to the rounding of summing ten lumps in another order; none where
// the same draws must give the same bits.
#include "analysis/score_band.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <stdexcept>
#include <vector>

using namespace ob;

namespace {

constexpr double k_energy = 360.0;  // J/kg, 0.10 kWh/t

/// A one-series table on the test's sieve series (37.5 .. 0.3 mm and the pan) with `pct` retained.
PsdTable table_of(const std::vector<double>& pct, const std::string& source) {
    PsdTable t;
    t.source = source;
    t.aperture = dwt_sieve_series();
    PsdSeries s;
    s.energy = k_energy;
    s.label = "0.10";
    s.column = "pct_E0.10";
    s.retained_pct = pct;
    t.series.push_back(s);
    return t;
}

/// A lump sieved on the test's series from its fragments (size m, mass kg).
Psd lump_of(const std::vector<SizedMass>& fragments) {
    return sieve_fragments(fragments, dwt_sieve_series());
}

/// Type A: 0.10 kg, coarse; type B: 0.08 kg, finer. Their pooled % differ in most of the paper's classes.
Psd lump_a() { return lump_of({{0.040, 0.05}, {0.010, 0.03}, {0.001, 0.02}}); }
Psd lump_b() { return lump_of({{0.020, 0.04}, {0.005, 0.03}, {0.0002, 0.01}}); }

/// The paper score of `pct` against `measured`.
double score_of(const PsdTable& measured, const std::vector<double>& pct) {
    return score_psd(measured, table_of(pct, "simulated")).front().paper_score;
}

/// A measured PSD unlike either type (some mass on every paper class).
std::vector<double> measured_pct() {
    std::vector<double> pct(16, 0.0);
    const double v[8] = {5.0, 10.0, 15.0, 20.0, 15.0, 10.0, 5.0, 20.0};
    for (int k = 0; k < 8; ++k) pct[static_cast<std::size_t>(k)] = v[k];
    return pct;
}

// The quantile by hand: linear between order statistics at position p (n - 1).
TEST(ScoreBand, QuantileIsLinearBetweenOrderStatistics) {
    const std::vector<double> v{4.0, 1.0, 3.0, 2.0, 5.0};
    EXPECT_EQ(quantile(v, 0.5), 3.0);
    EXPECT_EQ(quantile(v, 0.0), 1.0);
    EXPECT_EQ(quantile(v, 1.0), 5.0);
    EXPECT_DOUBLE_EQ(quantile(v, 0.05), 1.2);  // position 0.2
    EXPECT_DOUBLE_EQ(quantile(v, 0.95), 4.8);  // position 3.8
    EXPECT_EQ(quantile({7.0}, 0.95), 7.0);
    EXPECT_THROW(quantile({}, 0.5), std::invalid_argument);
    EXPECT_THROW(quantile(v, 1.5), std::invalid_argument);
}

// Ten identical lumps: every pool is the lump itself, so the band has no width and equals the lump's own
// score, and two pools score exactly zero against each other (the same masses summed the same number of
// times: the same bits).
TEST(ScoreBand, IdenticalLumpsGiveAZeroWidthBandAndAZeroFloor) {
    const PsdTable measured = table_of(measured_pct(), "measured");
    const std::vector<Psd> lumps(10, lump_a());
    const PsdTable simulated = table_of(lumps[0].retained_pct, "simulated");
    const ScoreBand b = score_band(measured, simulated, 0, lumps, {500, 10, 7});
    const double single = score_of(measured, lumps[0].retained_pct);
    EXPECT_GT(single, 1.0);
    EXPECT_EQ(b.score.p05, b.score.median);
    EXPECT_EQ(b.score.p95, b.score.median);
    EXPECT_NEAR(b.score.median, single, 1e-9);
    EXPECT_EQ(b.floor.median, 0.0);
    EXPECT_EQ(b.floor.p05, 0.0);
    EXPECT_EQ(b.floor.p95, 0.0);
    EXPECT_EQ(b.resamples, 500u);
    EXPECT_EQ(b.lumps_per_test, 10u);
    // The band's median is not the floor's zero: the lump is far from the measured PSD.
    EXPECT_EQ(b.verdict, FloorVerdict::above_floor);
}

// A known mixture: of the 10 lumps 2 are type A and 8 type B, so a pool of 10 drawn with replacement
// holds k ~ Binomial(10, 0.2) lumps of type A. Pooled by mass, its retained % is w pct_A + (1 - w) pct_B
// with w = k m_A / (k m_A + (10 - k) m_B), so against the measured PSD = pct_B its paper score is
// S(k) = w(k) S_AB (S_AB: pct_A against pct_B), increasing in k. The binomial CDF at k = 0..4 is
// 0.107, 0.376, 0.678, 0.879, 0.967, so the 5th percentile is S(0) = 0, the median S(2) and the 95th
// percentile S(4). The floor is |w(k1) - w(k2)| S_AB over two independent counts: its distribution puts
// 0.224 on zero and crosses 0.5 inside the atom |w(2) - w(1)| (CDF 0.386 below it, 0.548 with it).
// B = 4000: the empirical CDF's standard deviation at 0.95 is 0.0034, so the nearest boundary (0.95 vs
// 0.967) lies 5 of them away; the others lie further.
TEST(ScoreBand, TwoTypeMixtureMatchesTheBinomialPool) {
    const Psd a = lump_a(), b = lump_b();
    std::vector<Psd> lumps{a, a};
    for (int k = 0; k < 8; ++k) lumps.push_back(b);
    const PsdTable measured = table_of(b.retained_pct, "measured");
    const PsdTable simulated = table_of(b.retained_pct, "simulated");
    const ScoreBand band = score_band(measured, simulated, 0, lumps, {4000, 10, 11});

    const double s_ab = score_of(measured, a.retained_pct);
    auto w = [&](int k) { return k * a.total_mass / (k * a.total_mass + (10 - k) * b.total_mass); };
    EXPECT_NEAR(band.score.p05, 0.0, 1e-9);
    EXPECT_NEAR(band.score.median, w(2) * s_ab, 1e-9);
    EXPECT_NEAR(band.score.p95, w(4) * s_ab, 1e-9);
    EXPECT_NEAR(band.floor.p05, 0.0, 1e-9);
    EXPECT_NEAR(band.floor.median, (w(2) - w(1)) * s_ab, 1e-9);
    EXPECT_EQ(band.verdict, FloorVerdict::within_floor);
}

// The same seed draws the same pools (the same bits); another seed other pools. There are no threads in
// the bootstrap, so the band is the same whatever the run's thread count (the lumps themselves are,
// test_drop_weight_small).
TEST(ScoreBand, ReproducibleBySeed) {
    std::vector<Psd> lumps;
    for (int r = 0; r < 10; ++r)
        lumps.push_back(lump_of({{0.030 - 0.002 * r, 0.05 + 0.003 * r},
                                 {0.008 + 0.0005 * r, 0.03},
                                 {0.003, 0.01 + 0.002 * r},
                                 {0.0004, 0.005}}));
    const PsdTable measured = table_of(measured_pct(), "measured");
    const PsdTable simulated = table_of(lumps[0].retained_pct, "simulated");
    const ScoreBand x = score_band(measured, simulated, 0, lumps, {300, 10, 5});
    const ScoreBand y = score_band(measured, simulated, 0, lumps, {300, 10, 5});
    const ScoreBand z = score_band(measured, simulated, 0, lumps, {300, 10, 6});
    EXPECT_EQ(x.score.median, y.score.median);
    EXPECT_EQ(x.score.p05, y.score.p05);
    EXPECT_EQ(x.score.p95, y.score.p95);
    EXPECT_EQ(x.floor.median, y.floor.median);
    EXPECT_EQ(x.floor.p05, y.floor.p05);
    EXPECT_EQ(x.floor.p95, y.floor.p95);
    EXPECT_TRUE(x.score.median != z.score.median || x.floor.median != z.floor.median);
    EXPECT_LT(x.score.p05, x.score.p95);
    EXPECT_LT(x.floor.p05, x.floor.p95);
}

// The verdict: the floor's band [p05, p95] with both ends inside.
TEST(ScoreBand, VerdictAgainstTheFloorsBand) {
    const ScoreQuantiles floor{1.0, 0.5, 2.0};
    EXPECT_EQ(floor_verdict(0.49, floor), FloorVerdict::below_floor);
    EXPECT_EQ(floor_verdict(0.5, floor), FloorVerdict::within_floor);
    EXPECT_EQ(floor_verdict(1.3, floor), FloorVerdict::within_floor);
    EXPECT_EQ(floor_verdict(2.0, floor), FloorVerdict::within_floor);
    EXPECT_EQ(floor_verdict(2.01, floor), FloorVerdict::above_floor);
    EXPECT_EQ(floor_verdict(0.0, {0.0, 0.0, 0.0}), FloorVerdict::within_floor);
}

/// Cumulative % passing of a lump at each sieve of the test's series.
std::vector<double> passing_of(const Psd& p) {
    std::vector<double> out;
    double retained = 0.0;
    for (std::size_t c = 0; c + 1 < p.retained_pct.size(); ++c) {
        retained += p.retained_pct[c];
        out.push_back(std::clamp(100.0 - retained, 0.0, 100.0));
    }
    return out;
}

// The passing band: identical lumps give a band of zero width on their curve; two types drawn one lump at
// a time (n = 1) give the two curves as the band's edges (each is drawn in far more than 5 % of 4,000
// pools); with 10-lump pools the band lies inside them and narrows.
TEST(ScoreBand, PassingBandOfResampledPools) {
    const std::size_t sieves = dwt_sieve_series().size();
    const std::vector<double> a = passing_of(lump_a()), b = passing_of(lump_b());
    const std::vector<Psd> same(4, lump_a());
    const PassingBand zero = passing_band(same, sieves, {500, 10, 3});
    ASSERT_EQ(zero.p05.size(), sieves);
    for (std::size_t c = 0; c < sieves; ++c) {
        EXPECT_NEAR(zero.p05[c], a[c], 1e-9) << c;
        EXPECT_NEAR(zero.p95[c], a[c], 1e-9) << c;
    }
    const std::vector<Psd> mix{lump_a(), lump_b()};
    const PassingBand one = passing_band(mix, sieves, {4000, 1, 3});
    const PassingBand ten = passing_band(mix, sieves, {4000, 10, 3});
    for (std::size_t c = 0; c < sieves; ++c) {
        EXPECT_NEAR(one.p05[c], std::min(a[c], b[c]), 1e-9) << c;
        EXPECT_NEAR(one.p95[c], std::max(a[c], b[c]), 1e-9) << c;
        EXPECT_GE(ten.p05[c], one.p05[c] - 1e-9) << c;
        EXPECT_LE(ten.p95[c], one.p95[c] + 1e-9) << c;
        EXPECT_LE(ten.p05[c], ten.p95[c]) << c;
        if (a[c] != b[c]) EXPECT_LT(ten.p95[c] - ten.p05[c], one.p95[c] - one.p05[c]) << c;
    }
    EXPECT_THROW(passing_band({}, sieves, {}), std::invalid_argument);
    EXPECT_THROW(passing_band(mix, sieves, {0, 10, 1}), std::invalid_argument);
    EXPECT_THROW(passing_band(mix, sieves, {100, 0, 1}), std::invalid_argument);
    EXPECT_THROW(passing_band(mix, sieves + 1, {}), std::invalid_argument);
}

// Lumps the bootstrap cannot pool, and settings it cannot use.
TEST(ScoreBand, RejectsLumpsWithoutMassesAndEmptySettings) {
    const PsdTable measured = table_of(measured_pct(), "measured");
    const std::vector<Psd> lumps(3, lump_a());
    const PsdTable simulated = table_of(lumps[0].retained_pct, "simulated");
    EXPECT_THROW(score_band(measured, simulated, 0, {}, {}), std::invalid_argument);
    EXPECT_THROW(score_band(measured, simulated, 0, lumps, {0, 10, 1}), std::invalid_argument);
    EXPECT_THROW(score_band(measured, simulated, 0, lumps, {100, 0, 1}), std::invalid_argument);
    std::vector<Psd> no_mass = lumps;
    no_mass[1].retained_mass.clear();
    EXPECT_THROW(score_band(measured, simulated, 0, no_mass, {}), std::invalid_argument);
}

}  // namespace
