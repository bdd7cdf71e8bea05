#pragma once
// Scenarios uniaxial_compression and brazilian as `orebreak run` and `check` do them: the specimen built
// (scenario/specimen_build), the step chosen, the test run (and, with rate_check, run again at half the
// strain rate), and the outputs: curve.csv, curve_plot.gp (+ .png with gnuplot), frames/ (ParaView),
// config.resolved.toml and summary.json.
#include "scenario/case_spec.hpp"

#include <iosfwd>
#include <string>

namespace ob {

int check_platen_test_case(const CaseSpec& spec, const std::string& case_file, std::ostream& out);

int run_platen_test_case(const CaseSpec& spec, const std::string& case_file, const std::string& out_dir,
                         int threads, std::ostream& out, std::ostream& err);

}  // namespace ob
