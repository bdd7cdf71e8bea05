#pragma once
// `orebreak score --measured M.csv --simulated S.csv`: the seed paper's PSD score (mean |Δ%| over its 8
// classes) and the score over all measured classes, per specific energy (analysis/score.hpp).
#include <CLI/CLI.hpp>

#include <iosfwd>
#include <string>

namespace ob {

struct ScoreOptions {
    std::string measured;   ///< measured PSD CSV (dwt_gold_ore_table2.csv layout)
    std::string simulated;  ///< simulated PSD CSV (paper_simulated_psd_table6.csv layout)
};

/// Adds the `score` subcommand to `app`, writing its options into `options` (which must outlive parsing).
CLI::App* add_score_command(CLI::App& app, ScoreOptions& options);

/// Runs it: prints per energy the 8-class table and both scores. Throws InputError on bad input.
int run_score_command(const ScoreOptions& options, std::ostream& out);

}  // namespace ob
