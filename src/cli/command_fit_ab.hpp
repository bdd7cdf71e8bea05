#pragma once
// `orebreak fit-ab`: the JKTech breakage parameters A, b and A·b from t10 at three or more specific
// energies (analysis/breakage_fit.hpp, docs/models/breakage_parameters.md). The t10 values come from a
// measured PSD CSV (--measured), a list (--points) or an `orebreak run` drop-weight summary (--simulated).
#include <CLI/CLI.hpp>

#include <iosfwd>
#include <optional>
#include <string>

namespace ob {

struct FitAbOptions {
    std::string measured;                    ///< PSD CSV (dwt_gold_ore_table2.csv layout)
    std::string points;                      ///< "Ecs:t10,..." (kWh/t : %)
    std::string simulated;                   ///< summary.json of a drop-weight run, or its directory
    std::optional<double> original_size_mm;  ///< t10 refers to original / 10
    std::string fraction_mm = "45,37.5";     ///< the test's size fraction: original = sqrt(upper * lower)
    double a_max = 100.0;                    ///< %, the bound on A
    std::string json;
};

CLI::App* add_fit_ab_command(CLI::App& app, FitAbOptions& options);
int run_fit_ab_command(const FitAbOptions& options, std::ostream& out);

}  // namespace ob
