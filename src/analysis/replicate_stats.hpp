#pragma once
// Statistics over a drop weight test's replicates (its lumps, each sieved on its own): how far their size
// distributions and their scores against a measured distribution spread. Pure functions of the PSDs;
// summary.json's replicate_spread (io/drop_weight_summary.hpp) and the console table
// (runner/drop_weight_report.hpp) report them.
// Every spread is the mean and the sample standard deviation (n - 1; 0 for one replicate), as
// class_spread (analysis/psd.hpp) computes them, in the same order of operations.
#include "analysis/psd.hpp"
#include "analysis/score.hpp"

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

namespace ob {

/// Mean and sample standard deviation of one quantity.
struct ValueSpread {
    double mean = 0.0;
    double sd = 0.0;
};

/// The spread of `values`, with the bits of class_spread on one-value rows. Throws std::invalid_argument
/// when there are none.
ValueSpread value_spread(std::span<const double> values);

/// The spread of a test's replicates about each other.
struct ReplicateSpread {
    std::size_t replicates = 0;
    ClassSpread retained_pct;                    ///< %, per class: the sieves, then the pan
    ValueSpread largest_fragment_mm;             ///< mm (summary.json's unit; the sizes are scaled first)
    std::vector<std::optional<double>> t10_pct;  ///< %, per replicate (nullopt where t10 is not defined)
};

/// The spread of `per_replicate` (every PSD on the same sieves); t10 relative to `original_size` (m).
/// Throws std::invalid_argument on no replicates or PSDs of unequal class counts.
ReplicateSpread replicate_spread(std::span<const Psd> per_replicate, double original_size);

/// The spread of a test's replicates each scored on its own against the measured distribution.
struct ReplicateScoreSpread {
    ClassSpread paper_classes_pct;  ///< %, the simulated percentage of each of the paper's 8 classes
    ValueSpread paper_score;        ///< percentage points, the paper score (analysis/score.hpp)
};

/// Each replicate's retained % in place of series `series` of `simulated` (its sieves, energy and label),
/// scored against `measured` with score_psd, and the spread of the results. Throws as score_psd does.
ReplicateScoreSpread replicate_score_spread(const PsdTable& measured, const PsdTable& simulated,
                                            std::size_t series, std::span<const Psd> per_replicate);

}  // namespace ob
