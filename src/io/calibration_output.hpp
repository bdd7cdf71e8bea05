#pragma once
// The calibration's files (docs/calibration.md): history.csv (every evaluation; read back to resume),
// screening in summary.json, best_case.toml (the base case with the best overrides, ready to run) and
// summary.json (best scores per energy, hold-out score, parameters, A, b and A·b simulated vs measured).
#include "calibration/calibrate.hpp"
#include "io/calibration_config.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace ob {

/// history.csv: evaluation, stage, candidate, one column per parameter (its key), score_E<label> per
/// energy, (with objective = passing_score) passing_E<label> per energy, objective, largest_mm_E<label>,
/// t10_E<label>, wall_time_s, status, overrides. Numbers are written with 17 significant digits, so a replay
/// reproduces them exactly; text fields have ',' and '%' percent-encoded.
std::string history_csv(const CalibrationSpec& spec, const CalibrationPlan& plan, const History& history);
/// Reads a history.csv written for the same calibration (same columns: InputError naming the file otherwise).
History parse_history_csv(const std::string& text, const std::string& file, const CalibrationSpec& spec,
                          const CalibrationPlan& plan);

/// The base case file's TOML with `overrides` applied and its file paths made absolute, as text.
std::string best_case_toml(const CalibrationInput& in, const std::vector<std::string>& overrides);

nlohmann::json calibration_summary(const CalibrationInput& in, const CalibrationOutcome& out,
                                   const History& history);

}  // namespace ob
