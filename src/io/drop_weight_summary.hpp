#pragma once
// Reading back the t10 results of `orebreak run` on a drop weight case (its summary.json, written by
// cli/command_drop_weight.cpp): per test tests[i].label, tests[i].t10 (%, null when the PSD does not
// reach one tenth of the original size), tests[i].t_family {t2, t4, t10, t25, t50, t75} (%),
// tests[i].original_size_mm and per replicate tests[i].replicates[r].specific_energy_kwh_t.
// The test's Ecs is the mean over its replicates of the delivered specific input energy.
// Errors are InputError naming the file and the JSON key (e.g.
// "tests[1].replicates[0].specific_energy_kwh_t").
#include "analysis/psd.hpp"

#include <optional>
#include <string>
#include <vector>

namespace ob {

struct SimulatedBreakage {
    std::string label;       ///< the test's label (its energy as written in the case)
    double ecs_kwh_t = 0.0;  ///< kWh/t, mean over the replicates
    std::size_t replicates = 0;
    double original_size_mm = 0.0;  ///< mm, the size t_n refers to
    TFamily t;                      ///< %, t2 .. t75 (nullopt where not defined)
};

/// Reads `path`: a summary.json, or a run directory holding one.
std::vector<SimulatedBreakage> read_drop_weight_summary(const std::string& path);

/// The same from JSON text; `file` names it in messages.
std::vector<SimulatedBreakage> parse_drop_weight_summary(const std::string& text, const std::string& file);

}  // namespace ob
