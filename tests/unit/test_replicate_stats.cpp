// Replicate statistics (analysis/replicate_stats.hpp): the spread of a drop weight test's replicates.
// References: sample means and standard deviations by hand; class_spread (tested in test_psd) for the
// bits of value_spread; the paper's Table 6 scored against its Table 2 (1.96 = 15.71 / 8 at 0.10 kWh/t,
// test_score) for the per-replicate scores. Tolerances are rounding of a few operations, or none where the
// functions must agree bit for bit (summary.json records these values in full).
#include "analysis/replicate_stats.hpp"
#include "io/psd_csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

using namespace ob;

namespace {

/// A PSD on 10 and 5 mm sieves of fragments (size m, mass kg).
Psd psd_of(const std::vector<SizedMass>& fragments) {
    const std::vector<double> sieves{0.010, 0.005};
    return sieve_fragments(fragments, sieves);
}

// 1, 2, 3, 4: mean 2.5, sd = sqrt((2.25 + 0.25 + 0.25 + 2.25) / 3) = sqrt(5/3); the same bits as
// class_spread on one-value rows; one value: no spread; none: an error.
TEST(ReplicateStats, ValueSpreadIsTheSampleMeanAndStandardDeviation) {
    const std::vector<double> v{1.0, 2.0, 3.0, 4.0};
    const ValueSpread s = value_spread(v);
    EXPECT_DOUBLE_EQ(s.mean, 2.5);
    EXPECT_NEAR(s.sd, std::sqrt(5.0 / 3.0), 1e-15);
    const std::vector<double> odd{0.1, 0.7, 1e-3, 33.3, 2.0 / 3.0};
    std::vector<std::vector<double>> rows;
    for (double x : odd) rows.push_back({x});
    const ClassSpread c = class_spread(rows);
    EXPECT_EQ(value_spread(odd).mean, c.mean[0]);
    EXPECT_EQ(value_spread(odd).sd, c.sd[0]);
    EXPECT_EQ(value_spread(std::vector<double>{7.0}).sd, 0.0);
    EXPECT_THROW(value_spread(std::vector<double>{}), std::invalid_argument);
}

// Two replicates: retained % per class (sieves, then the pan) as class_spread of their rows, the largest
// fragment in mm, and each replicate's t10 (its own t_n, nullopt below the finest sieve).
TEST(ReplicateStats, ReplicateSpreadOfRetainedLargestAndT10) {
    const Psd a = psd_of({{0.012, 1.0}, {0.006, 1.0}, {0.002, 2.0}});  // 25 / 25 / 50 %
    const Psd b = psd_of({{0.011, 3.0}, {0.007, 1.0}});                // 75 / 25 / 0 %
    const std::vector<Psd> reps{a, b};
    const double original = 0.06;  // t10 at 6 mm: between the sieves
    const ReplicateSpread s = replicate_spread(reps, original);
    EXPECT_EQ(s.replicates, 2u);
    ASSERT_EQ(s.retained_pct.mean.size(), 3u);
    EXPECT_NEAR(s.retained_pct.mean[0], 50.0, 1e-12);
    EXPECT_NEAR(s.retained_pct.mean[1], 25.0, 1e-12);
    EXPECT_NEAR(s.retained_pct.mean[2], 25.0, 1e-12);
    EXPECT_NEAR(s.retained_pct.sd[0], 25.0 * std::sqrt(2.0), 1e-12);  // |75 - 25| / sqrt(2)
    EXPECT_NEAR(s.retained_pct.sd[1], 0.0, 1e-12);
    EXPECT_NEAR(s.largest_fragment_mm.mean, 11.5, 1e-12);
    EXPECT_NEAR(s.largest_fragment_mm.sd, std::sqrt(0.5), 1e-12);
    ASSERT_EQ(s.t10_pct.size(), 2u);
    EXPECT_EQ(s.t10_pct[0], t_n(a, original, 10.0));
    EXPECT_EQ(s.t10_pct[1], t_n(b, original, 10.0));
    EXPECT_TRUE(s.t10_pct[0].has_value());
    // t10 at 1 mm lies below the finest sieve: not defined.
    EXPECT_FALSE(replicate_spread(reps, 0.01).t10_pct[0].has_value());
    EXPECT_THROW(replicate_spread(std::vector<Psd>{}, original), std::invalid_argument);
}

// The paper's Table 6 at 0.10 kWh/t as every replicate: each scores 1.96 (15.71 / 8) and nothing
// spreads; with its 0.25 kWh/t distribution as a second replicate the mean and sd are those of the two
// scores score_psd gives each alone, and the classes' sd is |difference| / sqrt(2).
TEST(ReplicateStats, ReplicateScoreSpreadScoresEachReplicateAlone) {
    const PsdTable measured = read_psd_csv(OREBREAK_SHARED_DIR "/data/dwt_gold_ore_table2.csv");
    const PsdTable table6 = read_psd_csv(OREBREAK_SHARED_DIR "/data/paper_simulated_psd_table6.csv");
    PsdTable simulated = table6;
    simulated.series = {table6.series[0]};
    Psd p0, p1;
    p0.retained_pct = table6.series[0].retained_pct;
    p1.retained_pct = table6.series[1].retained_pct;
    const std::vector<Psd> same{p0, p0, p0};
    const ReplicateScoreSpread s = replicate_score_spread(measured, simulated, 0, same);
    EXPECT_NEAR(s.paper_score.mean, 15.71 / 8, 1e-12);
    EXPECT_NEAR(s.paper_score.sd, 0.0, 1e-12);
    ASSERT_EQ(s.paper_classes_pct.mean.size(), 8u);
    for (std::size_t c = 0; c < 8; ++c) {
        EXPECT_NEAR(s.paper_classes_pct.mean[c], table6.series[0].retained_pct[c], 1e-12);
        EXPECT_NEAR(s.paper_classes_pct.sd[c], 0.0, 1e-12);
    }

    const std::vector<Psd> two{p0, p1};
    const ReplicateScoreSpread t = replicate_score_spread(measured, simulated, 0, two);
    PsdTable alone = simulated;
    alone.series[0].retained_pct = p1.retained_pct;
    const double second = score_psd(measured, alone).front().paper_score;
    EXPECT_NEAR(t.paper_score.mean, (15.71 / 8 + second) / 2.0, 1e-12);
    EXPECT_NEAR(t.paper_score.sd, std::abs(15.71 / 8 - second) / std::sqrt(2.0), 1e-12);
    for (std::size_t c = 0; c < 8; ++c)
        EXPECT_NEAR(t.paper_classes_pct.sd[c],
                    std::abs(p0.retained_pct[c] - p1.retained_pct[c]) / std::sqrt(2.0), 1e-12);
    EXPECT_THROW(replicate_score_spread(measured, simulated, 0, std::vector<Psd>{}), std::invalid_argument);
}

}  // namespace
