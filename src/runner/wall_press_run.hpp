#pragma once
// `orebreak run CASE.toml` / `orebreak check CASE.toml` for scenario wall_press: an imported specimen
// pressed by a moving top plane. `run` prints one line
//   RESULT orebreak <physics> <threads> <particles> <steps> <seconds> <particle-steps/s>
// (the format of the peer benchmark, shared bench/peers/run_all.sh), timing the step loop only, and
// writes summary.json and config.resolved.toml.
#include "scenario/case_spec.hpp"

#include <iosfwd>
#include <string>

namespace ob {

int run_wall_press_case(const CaseSpec& spec, const std::string& case_file, const std::string& out_dir,
                        int threads, std::ostream& out);
int check_wall_press_case(const CaseSpec& spec, const std::string& case_file, std::ostream& out);

}  // namespace ob
