#pragma once
// `orebreak run CASE.toml` for scenario drop_weight: runs every test of the case, writes the outputs and
// prints a Table 6 style comparison with the measured distribution.
#include "scenario/case_spec.hpp"

#include <iosfwd>
#include <string>

namespace ob {

int run_drop_weight_case(const CaseSpec& spec, const std::string& case_file, const std::string& out_dir, int threads,
                         std::ostream& out, std::ostream& err);

}  // namespace ob
