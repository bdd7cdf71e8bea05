// Validation (opt-in, label `validation`; tens of minutes): the main job, the seed paper's drop weight
// test on its 6,000-sphere specimen at 0.10 / 0.25 / 1.00 kWh/t with ten lumps per energy
// (examples/drop_weight/paper_dwt.toml), run through the command line exactly as the README's first
// command runs it.
//
// Checked against the paper, the measured test (Tables 2, 4, 6) and the full-stroke requirements:
//   - every output is written and summary.json holds the three energies with ten lumps each;
//   - physics bookkeeping per lump: the specific energy is the requested one (1e-9), the ledger closes
//     within 2 % of the input, the fragments' masses add up to the lumps' (1e-9);
//   - every lump ends on the hammer's criterion (at rest or rebounding, breakage stopped), not on
//     max_time nor on a kept numerical failure, and the hammer delivers at least 90 % of the input;
//   - breakage grows with energy: bonds broken and t10 increase, the largest fragment does not grow;
//   - the score (mean |delta %| over the paper's 8 classes) at each energy is at most k_max_score.
// The screened defaults do not meet all of these yet (docs/models/drop_weight.md, "Bond stiffness and
// strength of the paper example" and "Overlaps and ejected particles"): this test states the target.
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
        ASSERT_EQ(t["replicates"].size(), 10u);
        double mass = 0.0, broken = 0.0;
        for (const nlohmann::json& run : t["replicates"]) {
            SCOPED_TRACE("lump " + std::to_string(run["replicate"].get<int>()));
            EXPECT_NEAR(run["specific_energy_kwh_t"].get<double>(), ecs[k], 1e-9 * ecs[k]);
            EXPECT_LT(std::abs(run["energy_ledger"]["closure_fraction_of_input"].get<double>()), 0.02);
            EXPECT_TRUE(run["end_criterion_met"].get<bool>()) << run["end_reason"].get<std::string>();
            EXPECT_GE(run["delivered_fraction_of_input"].get<double>(), 0.9);
            mass += run["specimen_mass_kg"].get<double>();
            broken += run["bonds_broken"]["total"].get<double>();
        }
        EXPECT_NEAR(t["psd"]["total_mass_kg"].get<double>(), mass, 1e-9 * mass);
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
