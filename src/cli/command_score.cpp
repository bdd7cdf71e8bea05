#include "cli/command_score.hpp"

#include "analysis/score.hpp"
#include "io/psd_csv.hpp"

#include <fmt/format.h>

#include <ostream>

namespace ob {

CLI::App* add_score_command(CLI::App& app, ScoreOptions& options) {
    CLI::App* score = app.add_subcommand(
        "score",
        "Score a simulated fragment size distribution against a measured one (the paper's 8 classes)");
    score
        ->add_option("--measured", options.measured,
                     "Measured PSD CSV: sieve_mm, pct_E<e> retained per energy, optionally mass_g_E<e>; "
                     "the pan as sieve_mm = 0 (docs/models/fragments_and_sieving.md)")
        ->required();
    score
        ->add_option("--simulated", options.simulated,
                     "Simulated PSD CSV, the same layout (orebreak's psd.csv)")
        ->required();
    return score;
}

int run_score_command(const ScoreOptions& options, std::ostream& out) {
    const PsdTable measured = read_psd_csv(options.measured);
    const PsdTable simulated = read_psd_csv(options.simulated);
    const std::vector<EnergyScore> scores = score_psd(measured, simulated);

    out << fmt::format("score: {} (simulated) against {} (measured)\n", options.simulated, options.measured);
    out << "paper score = mean |simulated % - measured %| over 37.5, 26.5, 19.0, 13.2, 9.5, 6.7, 4.75 mm and "
           "< 4.75 mm\n";
    for (const EnergyScore& e : scores) {
        out << fmt::format("\nE = {} kWh/t\n", e.label);
        out << fmt::format("  {:<12} {:>11} {:>12} {:>8}\n", "class", "measured %", "simulated %", "|diff|");
        for (const ClassComparison& c : e.paper_classes) {
            const std::string name =
                c.aperture > 0.0
                    ? fmt::format("{:g} mm", c.aperture * 1e3)
                    : fmt::format("< {:g} mm", e.paper_classes[e.paper_classes.size() - 2].aperture * 1e3);
            out << fmt::format("  {:<12} {:>11.2f} {:>12.2f} {:>8.2f}\n", name, c.measured, c.simulated,
                               c.abs_diff);
        }
        out << fmt::format("  paper score (8 classes):            {:.2f} percentage points\n", e.paper_score);
        if (e.all_classes_score) {
            out << fmt::format("  all measured classes ({:>2} classes): {:.2f} percentage points\n",
                               e.measured_classes, *e.all_classes_score);
        } else {
            std::string lacks;
            for (const double a : e.simulated_lacks)
                lacks += (lacks.empty() ? "" : ", ") + fmt::format("{:g}", a * 1e3);
            out << fmt::format(
                "  all measured classes ({:>2} classes): not available (the simulated PSD lacks "
                "the sieves {} mm)\n",
                e.measured_classes, lacks);
        }
    }
    out << "\nsummary (paper score, percentage points):";
    for (const EnergyScore& e : scores) out << fmt::format("  {} kWh/t: {:.2f}", e.label, e.paper_score);
    out << "\n";
    return 0;
}

}  // namespace ob
