// Validation (opt-in, label `validation`; several minutes): the main job, the seed paper's drop weight
// test on its 6,000-sphere specimen at 0.10 / 0.25 / 1.00 kWh/t (examples/drop_weight/paper_dwt.toml),
// run through the command line exactly as the README's first command runs it.
//
// Checked against the paper and the measured test (Tables 2, 4, 6):
//   - every output is written and summary.json holds the three energies;
//   - physics bookkeeping: the fragments' masses add up to the specimen mass (1e-9), the energy ledger
//     closes within 2 % of the input (issue: 1-2 %), Ecs of the model equals the requested energy (1e-9);
//   - breakage grows with energy: bonds broken and t10 increase, the largest fragment does not grow;
//   - the largest fragment at 0.10 kWh/t lies in the test's coarse classes (>= 19 mm; the paper's
//     Table 4 criterion is the 26.5-37.5 mm class, the paper's own model reached 30.78 mm);
//   - the score (mean |delta %| over the paper's 8 classes) at each energy is at most k_max_score.
//     The paper's EDEM model scored 1.96 / 3.31 / 1.66; orebreak's defaults are not yet calibrated to
//     that level (see docs/models/drop_weight.md, "How close we are"), so this bound guards against
//     regressions of the calibrated defaults rather than claiming the paper's agreement.
#include "support/cli_runner.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

using namespace ob;
using namespace ob::test;

namespace {

constexpr double k_max_score = 15.0;  // percentage points, per energy

TEST(PaperDropWeight, MainJobReproducesTheTestWithinTheStatedBounds) {
    const auto dir = temp_dir("orebreak_paper_dwt");
    std::filesystem::remove_all(dir);
    const std::string file = std::string(OREBREAK_SOURCE_DIR) + "/examples/drop_weight/paper_dwt.toml";
    const CliResult r = cli({"run", file, "--out", dir.string(), "--threads", "2"});
    ASSERT_EQ(r.code, 0) << r.err;
    std::cout << r.out;
    for (const char* f : {"summary.json", "psd.csv", "psd_plot.gp", "config.resolved.toml"})
        EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
    std::ifstream in(dir / "summary.json");
    const nlohmann::json s = nlohmann::json::parse(in);
    ASSERT_EQ(s["tests"].size(), 3u);
    double prev_broken = -1.0, prev_t10 = -1.0, prev_largest = 1e9;
    const double ecs[3] = {0.10, 0.25, 1.00};
    for (std::size_t k = 0; k < 3; ++k) {
        const nlohmann::json& t = s["tests"][k];
        SCOPED_TRACE("E = " + t["label"].get<std::string>());
        const nlohmann::json& run = t["replicates"][0];
        EXPECT_NEAR(run["specific_energy_kwh_t"].get<double>(), ecs[k], 1e-9 * ecs[k]);
        EXPECT_NEAR(t["psd"]["total_mass_kg"].get<double>(), run["specimen_mass_kg"].get<double>(),
                    1e-9 * run["specimen_mass_kg"].get<double>());
        EXPECT_LT(std::abs(run["energy_ledger"]["closure_fraction_of_input"].get<double>()), 0.02);
        const double broken = run["bonds_broken"]["total"].get<double>();
        const double t10 = t["t10"].is_null() ? 0.0 : t["t10"].get<double>();
        const double largest = t["largest_fragment_mm"].get<double>();
        EXPECT_GT(broken, prev_broken);
        EXPECT_GE(t10, prev_t10);
        EXPECT_LE(largest, prev_largest + 1e-9);
        prev_broken = broken;
        prev_t10 = t10;
        prev_largest = largest;
        if (k == 0) EXPECT_GE(largest, 19.0);
        EXPECT_LE(t["score_paper_classes"].get<double>(), k_max_score);
    }
}

}  // namespace
