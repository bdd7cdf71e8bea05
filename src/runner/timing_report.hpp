#pragma once
// A run's step-time breakdown (Simulation::timing()) as a summary.json object and as a table for the
// console, in the manner of LAMMPS's end-of-run timing breakdown.
#include "engine/simulation.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace ob {

/// {"steps", "wall_s", "teams_s", "neighbor_builds", "neighbor_build_s", "other_s",
///  "threads": [{"first_pass_s", "pairs_bonds_s", "gather_s", "waiting_s"}, ...]}.
nlohmann::json timing_json(const StepTiming& t);

/// One line per thread with its seconds and share of the step time in each pass, then the list rebuilds
/// and the rest; empty when no step was timed.
std::string timing_table(const StepTiming& t);

}  // namespace ob
