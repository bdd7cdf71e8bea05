#pragma once
// `orebreak calibrate CALIB.toml --out DIR`: screening of bond parameter groups, then optimisation (NLopt)
// or a sweep of a declared parameter space against the measured PSD, a hold-out score, best_case.toml and
// summary.json (docs/calibration.md). Under mpirun the evaluations' jobs are spread over the ranks.
#include <CLI/CLI.hpp>

#include <iosfwd>
#include <optional>
#include <string>

namespace ob {

struct CalibrateOptions {
    std::string file;
    std::string out_dir;
    std::optional<int> threads;                 ///< per rank; default: the cores / ranks
    std::optional<int> at_once;                 ///< jobs side by side in one process; default: threads
    std::optional<int> max_evaluations;         ///< overrides optimise.max_evaluations
    std::optional<int> polish_max_evaluations;  ///< overrides optimise.polish_max_evaluations
};

CLI::App* add_calibrate_command(CLI::App& app, CalibrateOptions& options);
int run_calibrate_command(const CalibrateOptions& options, std::ostream& out, std::ostream& err);

}  // namespace ob
