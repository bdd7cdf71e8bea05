// Load balance of the step's passes (engine/work_partition.hpp): the cost-proportional split and the
// shares that follow measured times. Reference: hand-computed splits and the fixed point of the update
// (share_t proportional to 1 / rate_t). Tolerance: exact for the splits, 1e-12 for single updates, and
// the update's own 3 % dead band for convergence.
#include "engine/work_partition.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

using namespace ob;

namespace {

// Seconds per step of a part with rate 1 and the whole work: short steps (a window is `window` of them).
constexpr double step_seconds = 1e-4;

// Feeds `windows` windows of steps in which part t takes rate[t] * share[t] * step_seconds per step.
void run_windows(WorkShares& w, const std::vector<double>& rate, int windows) {
    for (int k = 0; k < windows * WorkShares::window; ++k) {
        std::vector<double> s(rate.size());
        for (std::size_t t = 0; t < rate.size(); ++t) s[t] = rate[t] * w.shares()[t] * step_seconds;
        w.record(s);
    }
}

TEST(BalancedSplit, UniformCostGivesEqualRanges) {
    std::vector<std::size_t> b;
    balanced_split(
        12, {0.25, 0.25, 0.25, 0.25}, [](std::size_t) { return 1.0; }, b);
    EXPECT_EQ(b, (std::vector<std::size_t>{0, 3, 6, 9, 12}));
}

TEST(BalancedSplit, FollowsSharesAndCosts) {
    std::vector<std::size_t> b;
    balanced_split(
        8, {0.25, 0.75}, [](std::size_t) { return 1.0; }, b);
    EXPECT_EQ(b, (std::vector<std::size_t>{0, 2, 8}));
    // Costs 4,1,1,1,1: half of the total (8) is reached after the first item.
    balanced_split(
        5, {0.5, 0.5}, [](std::size_t i) { return i == 0 ? 4.0 : 1.0; }, b);
    EXPECT_EQ(b, (std::vector<std::size_t>{0, 1, 5}));
    balanced_split(
        0, {0.5, 0.5}, [](std::size_t) { return 1.0; }, b);
    EXPECT_EQ(b, (std::vector<std::size_t>{0, 0, 0}));
}

TEST(WorkShares, StartsEqualAndKeepsSharesForEqualThreads) {
    WorkShares w;
    w.ensure(2);
    EXPECT_EQ(w.shares(), (std::vector<double>{0.5, 0.5}));
    const auto v = w.version();
    run_windows(w, {1.0, 1.0}, 10);
    EXPECT_EQ(w.shares(), (std::vector<double>{0.5, 0.5}));
    EXPECT_EQ(w.version(), v);
}

TEST(WorkShares, MovesHalfWayThenSkipsTheWindowAfterAChange) {
    WorkShares w;
    w.ensure(2);
    const auto v0 = w.version();
    // Part 1 is twice as slow: equal rates need shares 2/3 and 1/3. The first window moves half way.
    run_windows(w, {1.0, 2.0}, 1);
    EXPECT_NEAR(w.shares()[0], 0.5 * (0.5 + 2.0 / 3.0), 1e-12);
    EXPECT_NEAR(w.shares()[0] + w.shares()[1], 1.0, 1e-12);
    EXPECT_EQ(w.version(), v0 + 1);
    // The next window is not used (its blocks are still moving between the caches).
    const std::vector<double> after_first = w.shares();
    run_windows(w, {1.0, 2.0}, 1);
    EXPECT_EQ(w.shares(), after_first);
    // Then it approaches the fixed point until equalising would gain less than 3 %: the slowest part takes
    // at most 1 / 0.97 of the equal time (2/3 per step here).
    run_windows(w, {1.0, 2.0}, 40);
    const double slowest = std::max(1.0 * w.shares()[0], 2.0 * w.shares()[1]);
    EXPECT_LE(slowest, (2.0 / 3.0) / 0.97);
    EXPECT_GT(w.shares()[0], after_first[0]);
}

TEST(WorkShares, IgnoresSmallGainsAndStalls) {
    WorkShares w;
    w.ensure(2);
    // 2 % slower: equalising would make the slowest part only 1 % faster, below the 3 % threshold.
    run_windows(w, {1.0, 1.02}, 5);
    EXPECT_EQ(w.shares(), (std::vector<double>{0.5, 0.5}));
    // A thread that did no work in a window (seconds 0) gives no rate: nothing changes.
    for (int k = 0; k < WorkShares::window; ++k) w.record({step_seconds, 0.0});
    EXPECT_EQ(w.shares(), (std::vector<double>{0.5, 0.5}));
    // A part stalled for a long time keeps at least about a fifth of an equal share.
    run_windows(w, {1.0, 1000.0}, 40);
    EXPECT_GE(w.shares()[1], 0.09);
}

TEST(WorkShares, LongStepsEndTheWindowEarly) {
    WorkShares w;
    w.ensure(2);
    const auto v0 = w.version();
    // Steps of a large block: part 1 busy 60 ms a step, part 0 30 ms. Two steps reach window_seconds
    // (0.1 s): the shares move half way after the second, not after 16.
    const std::vector<double> step{0.03, 0.06};
    EXPECT_FALSE(w.record(step));
    EXPECT_TRUE(w.record(step));
    EXPECT_EQ(w.version(), v0 + 1);
    EXPECT_NEAR(w.shares()[0], 0.5 * (0.5 + 2.0 / 3.0), 1e-12);
    // The next window (two steps again) is skipped, the one after it counts.
    EXPECT_FALSE(w.record(step));
    EXPECT_FALSE(w.record(step));
    EXPECT_FALSE(w.record(step));
    EXPECT_TRUE(w.record(step));
}

TEST(WorkShares, NewPartCountStartsOver) {
    WorkShares w;
    w.ensure(2);
    run_windows(w, {1.0, 2.0}, 3);
    const auto v = w.version();
    w.ensure(3);
    EXPECT_EQ(w.shares().size(), 3u);
    EXPECT_NEAR(w.shares()[0], 1.0 / 3.0, 1e-15);
    EXPECT_GT(w.version(), v);
    w.ensure(3);  // same count: kept
    EXPECT_NEAR(w.shares()[0], 1.0 / 3.0, 1e-15);
}

}  // namespace
