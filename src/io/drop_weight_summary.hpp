#pragma once
// summary.json of `orebreak run` on a drop weight case: written from a typed DropWeightSummary
// (runner/drop_weight_run.cpp fills it) and read back for its t10 results (`fit-ab`).
//
// Written: scenario, case_file, threads and per test tests[i]: label, hammer_mass_kg, psd (the pooled
// replicates: sieve_mm, retained_pct, passing_pct, total_mass_kg, largest_fragment_mm, fragments), t10,
// t_family {t2, t4, t10, t25, t50, t75} (%, null where the PSD does not reach the size), original_size_mm,
// largest_fragment_mm, replicates[r] (each lump: set-up, energies, ledger, breakage, steps, end, state
// hash; docs/models/drop_weight.md), replicate_spread (per class mean and sd of the replicates' retained
// %, of their largest fragment, their t10s) and, when the test was scored against a measured PSD,
// score_paper_classes, score_all_classes and (more than one replicate) replicate_spread's
// paper_classes_sd_pct, score_paper_classes_mean and score_paper_classes_sd; when scored with more than
// one replicate and drop_weight.bootstrap_samples > 0, the band of the score of resampled tests
// (analysis/score_band.hpp): score_band {median, p05, p95, samples, lumps_per_test}, floor {median, p05,
// p95} and floor_verdict ("below_floor", "within_floor", "above_floor"). At the top level,
// breakage_parameters (io/breakage_json.hpp): the tests' t10 against their Ecs (the mean specific input
// energy of their replicates) and its A, b fit beside the measured table's.
//
// Read back: per test tests[i].label, tests[i].t10, tests[i].t_family, tests[i].original_size_mm and per
// replicate tests[i].replicates[r].specific_energy_kwh_t. The test's Ecs is the mean over its replicates
// of the delivered specific input energy. Errors are InputError naming the file and the JSON key (e.g.
// "tests[1].replicates[0].specific_energy_kwh_t").
#include "analysis/breakage_fit.hpp"
#include "analysis/psd.hpp"
#include "analysis/replicate_stats.hpp"
#include "analysis/score.hpp"
#include "analysis/score_band.hpp"
#include "scenario/drop_weight.hpp"

#include <optional>
#include <string>
#include <vector>

namespace ob {

/// What summary.json records of one test besides the results themselves.
struct DropWeightTestSummary {
    const DropWeightResult* result = nullptr;     ///< the test, its runs and PSDs (not owned)
    std::vector<std::string> final_state_hashes;  ///< per replicate (runner/drop_weight_run.hpp's state_hash)
    ReplicateSpread spread;
    std::optional<EnergyScore> score;                  ///< when the test was scored against a measured PSD
    std::optional<ReplicateScoreSpread> score_spread;  ///< scored, with more than one replicate
    std::optional<ScoreBand> score_band;  ///< scored, more than one replicate, bootstrap_samples > 0
};

/// Everything summary.json holds.
struct DropWeightSummary {
    std::string case_file;
    int threads = 1;
    double original_size = 0.0;           ///< m, the size t_n refers to
    std::vector<std::string> type_names;  ///< particle types by index (bonds_broken.by_pair's keys)
    std::vector<DropWeightTestSummary> tests;
    BreakageComparison breakage;  ///< t10 against Ecs, simulated beside measured (drop_weight_breakage)
};

/// The tests' t10 against their Ecs, fitted, beside the `measured` table's (when there is one).
BreakageComparison drop_weight_breakage(const DropWeightSummary& summary, const PsdTable* measured);

/// summary.json's name of a verdict: "below_floor", "within_floor", "above_floor".
const char* floor_verdict_name(FloorVerdict v);

/// summary.json's text (2-space indented, keys sorted, a final newline).
std::string drop_weight_summary_json(const DropWeightSummary& summary);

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
