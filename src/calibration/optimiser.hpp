#pragma once
// The optimiser wrapper: NLopt's derivative-free algorithms on the unit box. Each parameter p_i in
// [lo_i, hi_i] is mapped to u_i in [0, 1], linearly or (log scale) linearly in ln p, so the algorithms see
// one scale for all parameters and a step of `initial_step` is the same fraction of every range.
#include "calibration/calibration_spec.hpp"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace ob {

/// The physical value of u in [0, 1] for `p`, and back.
double from_unit(const CalibrationParameter& p, double u);
double to_unit(const CalibrationParameter& p, double value);

/// NLopt's name of an algorithm ("LN_BOBYQA", ...).
std::string optimiser_name(Optimiser a);

struct OptimiserOutcome {
    std::vector<double> u;  ///< best point found, unit box
    double value = 0.0;
    int calls = 0;  ///< objective calls NLopt made
    std::string stop_reason;
};

/// Minimises f over the unit box from u0. f returns nullopt to stop (the wall-time budget); NLopt's
/// random seed is set from `o.seed`, so runs (and replays after an interruption) are deterministic.
OptimiserOutcome minimise(const OptimiseSpec& o, const std::vector<double>& u0,
                          const std::function<std::optional<double>(const std::vector<double>&)>& f);

}  // namespace ob
