#pragma once
// The sampling spread of a pooled PSD's paper score: a bootstrap of the simulated lumps into tests of the
// measured test's size (docs/models/drop_weight.md, "The score's band and the floor";
// ../shared/reference/dwt-validation.md, "The floor").
//
// The laboratory test pools n lumps (the seed paper: 10) and its measured PSD is one draw of such a pool.
// One resample draws n of the simulated lumps with replacement (each of the N lumps equally likely),
// pools them by mass as the run pools its lumps (per class the sum of the drawn lumps' retained masses,
// over the sum of their total masses: the same lump drawn twice counts twice) and scores the pooled
// retained % against the measured PSD with score_psd (analysis/score.hpp), exactly as the run's own
// pooled PSD is scored: the paper's 8 classes of the measured table as published and of the simulated
// sieves. B resamples give the score's band: its median and its 5th and 95th percentiles.
//
// The floor: the same resample draws a second n-lump pool, independent of the first, and scores the first
// against it with the same function, the second pool in the measured table's place (on the simulated
// sieves). Its median and 90 % band are the scores two repeat tests of the model itself get against each
// other: what a perfect model scores against a real test of n lumps, to sampling noise.
// The verdict compares the band's median with the floor's band: inside it the simulated tests score
// against the measured test as they score against each other, so the model is indistinguishable from
// the test at the test's own sample size; above it the difference is more than sampling explains; below
// it the simulated tests lie closer to the measured test than to each other.
//
// Percentiles: linear between order statistics, the p-th at position p (B - 1) of the sorted scores. The
// draws come from one Rng (core/rng.hpp) seeded with `seed`, in resample order, so the band is a function
// of the lumps and the settings alone (no threads).
#include "analysis/psd.hpp"
#include "analysis/score.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace ob {

/// How the lumps are resampled.
struct BootstrapSettings {
    std::size_t resamples = 2000;     ///< B, pools drawn
    std::size_t lumps_per_test = 10;  ///< n, lumps per pool (the measured test's)
    std::uint64_t seed = 1;
};

/// The median and the 90 % band of a resampled score (percentage points).
struct ScoreQuantiles {
    double median = 0.0;
    double p05 = 0.0;  ///< 5th percentile
    double p95 = 0.0;  ///< 95th percentile
};

/// Where a score lies against the floor's 90 % band.
enum class FloorVerdict {
    below_floor,   ///< below the floor's 5th percentile
    within_floor,  ///< between its 5th and 95th percentiles, both included: indistinguishable
    above_floor,   ///< above its 95th percentile: distinguishable from the test
};

/// The band of one test's score and its floor.
struct ScoreBand {
    std::size_t resamples = 0;
    std::size_t lumps_per_test = 0;
    ScoreQuantiles score;                               ///< n-lump pools against the measured PSD
    ScoreQuantiles floor;                               ///< two independent n-lump pools against each other
    FloorVerdict verdict = FloorVerdict::within_floor;  ///< of score.median against the floor's band
};

/// The p-th quantile (0 <= p <= 1) of `values` (see the header comment). Throws std::invalid_argument on
/// no values or p outside [0, 1].
double quantile(std::vector<double> values, double p);

/// Where `score` lies against the floor's band [p05, p95].
FloorVerdict floor_verdict(double score, const ScoreQuantiles& floor);

/// The band of series `series` of `simulated` (its sieves, energy and label; its pooled % is replaced by
/// each resample's) from the lumps `lumps` (their retained_mass on the simulated sieves), scored against
/// `measured`. Throws std::invalid_argument on no lumps, a lump without masses or with another class
/// count, a lump of zero mass, zero resamples or zero lumps per test; throws as score_psd does.
ScoreBand score_band(const PsdTable& measured, const PsdTable& simulated, std::size_t series,
                     std::span<const Psd> lumps, const BootstrapSettings& settings);

/// The 90 % band of the cumulative passing (%) at each of `sieves` sieves (the pan has no size) over
/// resampled n-lump pools of `lumps`, drawn the way score_band draws its pools, from an Rng of
/// `settings.seed` (one pool per resample, so not the same pools as score_band's): per sieve the 5th and
/// 95th percentiles of the pools' passing.
struct PassingBand {
    std::vector<double> p05;
    std::vector<double> p95;
};

/// Throws std::invalid_argument as score_band does (no lumps, a lump without masses on sieves + 1
/// classes or of zero mass, zero resamples or zero lumps per test).
PassingBand passing_band(std::span<const Psd> lumps, std::size_t sieves, const BootstrapSettings& settings);

}  // namespace ob
