#pragma once
// The JSON of a breakage comparison (analysis/breakage_fit.hpp), as summary.json of a drop-weight run and
// of a calibration write it under "breakage_parameters": original_size_mm, then for "simulated" and
// "measured" the points (ecs_kwh_t, t10_pct) and either the fit (A, b, Ab, A_at_bound, se_A (null on the
// bound), se_b, se_Ab) or a note saying why there is none.
#include "analysis/breakage_fit.hpp"

#include <nlohmann/json.hpp>

namespace ob {

nlohmann::json breakage_comparison_json(const BreakageComparison& c);

}  // namespace ob
