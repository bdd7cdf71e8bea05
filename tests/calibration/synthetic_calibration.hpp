#pragma once
// The synthetic calibration of docs/calibration.md ("Noise"), shared by tests/calibration/test_calibrate.cpp
// (common random numbers, in CI) and tests/validation/test_calibrate_independent.cpp (independent specimens):
// the "measured" PSD is orebreak's own pooled PSD at 1.00 kWh/t (3 ms impacts on the small example, 360
// bonded spheres) of 2 replicates with bonds.strength_scale = 0.7, and the calibration file searches
// strength_scale in [0.3, 3.0] (log scale, so the box's centre, 0.95, is not the answer) with the passing
// score, 2 replicates (specimen seeds 1 and 2) per evaluation, GN_DIRECT_L for 5 evaluations and an
// LN_NELDERMEAD polish of 5.
#include "io/case_config.hpp"
#include "io/psd_csv.hpp"
#include "scenario/drop_weight.hpp"

#include <filesystem>
#include <fstream>
#include <string>

namespace ob::test {

inline const std::string small_dwt_case =
    std::string(OREBREAK_SOURCE_DIR) + "/examples/drop_weight/small_dwt.toml";

/// Writes `dir`/measured.csv (the truth: strength scale 0.7, `replicates` replicates from specimen seed
/// `truth_seed`) and `dir`/calib.toml (the same number of replicates per evaluation); returns the
/// calibration file's path.
inline std::string write_synthetic_calibration(const std::filesystem::path& dir, std::uint64_t truth_seed,
                                               int replicates = 2) {
    CaseSpec truth = load_case(small_dwt_case, {"drop_weight.max_time_s=0.003", "bonds.strength_scale=0.7"});
    std::get<DropWeightCase>(truth.scenario).drop_weight.replicates = replicates;
    std::get<DropWeightCase>(truth.scenario).recipe.specimen.seed = truth_seed;
    const MaterialTable mt(truth.materials, truth.material_pairs, truth.normal_damping);
    const DropWeightResult r = run_drop_weight(drop_weight_setup(truth, 2),
                                               std::get<DropWeightCase>(truth.scenario).drop_weight, 2, mt);
    const std::vector<PsdAtEnergy> psd{{3600.0, r.pooled}};
    std::ofstream(dir / "measured.csv")
        << psd_csv(psd, {"synthetic: small_dwt, strength_scale 0.7, " + std::to_string(replicates) +
                         " replicate(s) from seed " + std::to_string(truth_seed)});
    std::ofstream(dir / "calib.toml") << "base_case = \"" << small_dwt_case << "\"\n"
                                      << "measured_psd_csv = \"measured.csv\"\n"
                                      << R"(set = ["drop_weight.max_time_s=0.003"]
fit_energies_kwh_t = [1.00]
objective = "passing_score"
replicates = )" << replicates << R"(
seed = 1
[[parameters]]
key = "bonds.strength_scale"
min = 0.3
max = 3.0
log = true
[optimise]
algorithm = "GN_DIRECT_L"
max_evaluations = 5
polish = "LN_NELDERMEAD"
polish_max_evaluations = 5
)";
    return (dir / "calib.toml").string();
}

}  // namespace ob::test
