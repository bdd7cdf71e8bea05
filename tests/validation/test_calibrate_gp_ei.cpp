#include "calibration/synthetic_calibration.hpp"
#include "support/cli_runner.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

using namespace ob;

namespace {

std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
}

// Opt-in (label validation, about 4 min on 2 busy cores: 12 evaluations of 2 specimens): the synthetic twin
// by Bayesian optimisation (algorithm = "GP_EI"): the same "measured" PSD (orebreak's own at strength_scale =
// 0.7, specimen seeds 1 and 2, which the calibration also uses: common random numbers) and the same box
// [0.3, 3.0] (log) as tests/calibration/test_calibrate.cpp's RecoversAKnownStrengthScaleAndResumes, searched
// by a design of 4 points and EI rounds for at most 10 evaluations. Reference: the known 0.7. Tolerance: +-15
// %, for the reason given there (every scanned point with an objective below 5 pp lies within -7 %/+11 % of
// 0.7, and the basin is rough). The answer is the evaluated point of smallest posterior mean, so its observed
// objective is checked to be below 5 pp too. Resume through the history file: the first call stops after 5
// evaluations (--max-evaluations), the second replays them unchanged (not recomputed) and continues the same
// sequence. (This run: 0.721, +3 %, observed 0.79 pp, posterior mean 1.78 +- 0.48 pp.)
TEST(CalibrateGpEi, RecoversAKnownStrengthScaleAndResumes) {
    const auto dir = test::temp_dir("orebreak_calibrate_gp_ei_twin");
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    test::write_synthetic_calibration(dir, 1);
    std::string calib_text = test::read_text((dir / "calib.toml").string());
    calib_text.erase(calib_text.find("[optimise]"));
    calib_text += R"([optimise]
algorithm = "GP_EI"
max_evaluations = 10
initial_points = 4
ei_tolerance = 0.05
patience = 2
seed = 1
)";
    std::ofstream(dir / "calib.toml") << calib_text;
    const std::string calib = (dir / "calib.toml").string(), out = (dir / "out").string();
    const auto first =
        test::cli({"calibrate", calib, "--out", out, "--threads", "2", "--max-evaluations", "5"});
    ASSERT_EQ(first.code, 0) << first.err;
    const std::vector<std::string> h1 = lines(test::read_text(out + "/history.csv"));
    ASSERT_EQ(h1.size(), 2u + 5u + 1u);  // comment, header, 5 evaluations, final
    const auto second = test::cli({"calibrate", calib, "--out", out, "--threads", "2"});
    ASSERT_EQ(second.code, 0) << second.err;
    for (int e = 1; e <= 5; ++e)
        EXPECT_NE(second.out.find("evaluation " + std::to_string(e) + " replayed"), std::string::npos)
            << second.out;
    const std::vector<std::string> h2 = lines(test::read_text(out + "/history.csv"));
    for (std::size_t k = 0; k + 1 < h1.size(); ++k)  // the first call's final row is not stage 2's
        EXPECT_EQ(h2[k], h1[k]) << "row " << k << " was recomputed";

    std::ifstream js(out + "/summary.json");
    const nlohmann::json s = nlohmann::json::parse(js);
    const double recovered = s["best"]["parameters"]["bonds.strength_scale"].get<double>();
    std::cout << "GP_EI synthetic calibration: true 0.7, recovered " << recovered << " after "
              << s["stage2"]["optimiser_calls"] << " evaluations (" << s["stage2"]["stop_reason"]
              << "), objective " << s["best"]["objective"] << ", GP mean "
              << s["stage2"]["gp"]["best_posterior_mean"] << " +- " << s["stage2"]["gp"]["best_posterior_sd"]
              << "\n";
    EXPECT_EQ(s["stage2"]["algorithm"], "GP_EI");
    EXPECT_LE(std::abs(recovered / 0.7 - 1.0), 0.15) << "recovered " << recovered;
    EXPECT_LT(s["best"]["objective"].get<double>(), 5.0);
    EXPECT_TRUE(s["stage2"]["gp"]["best_posterior_sd"].is_number());
    std::filesystem::remove_all(dir);
}

}  // namespace
