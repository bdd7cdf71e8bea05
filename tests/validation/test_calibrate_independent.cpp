// Opt-in (label validation, ~3 min on 2 cores): the synthetic calibration of
// tests/calibration/test_calibrate.cpp with the "measured" PSD made from *other* specimens than the
// calibration's (truth: specimen seeds 3 and 4; calibration: 1 and 2), as a real test's lumps are not the
// model's. Reference: the known strength scale 0.7. Tolerance: +-15 % (|recovered / 0.7 - 1| <= 0.15) and a
// best objective below 6 percentage points. Why: without common random numbers the objective has no exact
// zero; its scan (docs/calibration.md, "Noise", column "independent 2: passing") has its minimum 1.7 pp at
// 0.72, 3.1-4.9 pp over 0.65-0.78 and 8.4 or more outside 0.65-0.78; for other seed pairs the minimum moves
// to 0.66 or 0.72 and the rough bottom of the V (within 3-4 pp of the minimum) spans 0.55-0.74 or 0.65-0.85:
// two 360-sphere specimens determine the strength to about +-15 %, so that is the tolerance; below 6 pp the
// scanned points of this pair all lie in 0.65-0.78. (This run: 0.655 at 4.97 pp.)
#include "calibration/synthetic_calibration.hpp"
#include "support/cli_runner.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

using namespace ob;

namespace {

TEST(CalibrateIndependent, RecoversAKnownStrengthScaleFromOtherSpecimens) {
    const auto dir = test::temp_dir("orebreak_calibrate_independent");
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const std::string calib = test::write_synthetic_calibration(dir, 3);
    const std::string out = (dir / "out").string();
    const auto r = test::cli({"calibrate", calib, "--out", out, "--threads", "2"});
    ASSERT_EQ(r.code, 0) << r.err;
    std::ifstream js(out + "/summary.json");
    const nlohmann::json s = nlohmann::json::parse(js);
    const double recovered = s["best"]["parameters"]["bonds.strength_scale"].get<double>();
    std::cout << "synthetic calibration, independent specimens: true 0.7, recovered " << recovered
              << " after " << s["evaluations"] << " evaluations, objective " << s["best_objective"] << "\n";
    EXPECT_LE(std::abs(recovered / 0.7 - 1.0), 0.15) << "recovered " << recovered;
    EXPECT_LT(s["best_objective"].get<double>(), 6.0);
    std::filesystem::remove_all(dir);
}

}  // namespace
