// `orebreak calibrate` against rock test targets (docs/calibration.md, "Rock targets"): synthetic truths on
// the small uniaxial compression cylinder of tests/physics/test_rock_tests.cpp (10 x 20 mm, 400 + 160
// spheres of 1 and 2 mm, examples/rock_tests/ucs.toml's bonds), and the resume.
#include "calibration/calibrate.hpp"
#include "calibration/evaluation.hpp"
#include "io/case_config.hpp"
#include "support/cli_runner.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

using namespace ob;

namespace {

const std::string ucs_case = std::string(OREBREAK_SOURCE_DIR) + "/examples/rock_tests/ucs.toml";
const std::vector<std::string> small_cylinder{"specimen.diameter_mm=10", "specimen.height_mm=20",
                                              "specimen.counts.d1=400", "specimen.counts.d2=160",
                                              "specimen.counts.d3=0"};

/// What the small cylinder reports with `overrides` (the calibration's own rock evaluation).
RockResult truth(const std::vector<std::string>& overrides) {
    CaseSource source;
    source.load_file = [](const std::string& f, const std::vector<std::string>& o) {
        return load_case(f, o);
    };
    LocalExecutor exec;
    EvaluationSettings settings;
    std::vector<PointOutcome> po(1);
    evaluate_rock_cases({overrides}, {RockCase{ucs_case, small_cylinder, true}}, settings, source, exec, po);
    EXPECT_TRUE(po[0].ok) << po[0].message;
    return po[0].rock.at(0);
}

std::string toml_list(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "\"" : ", \"") + x + "\"";
    return "[" + s + "]";
}

/// A rock-only sweep calibration of `key` over [lo, hi] in `steps` against one target.
std::string write_sweep(const std::filesystem::path& dir, const std::string& quantity, double measured,
                        const std::string& key, double lo, double hi, int steps) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const std::string file = (dir / "calib.toml").string();
    std::ofstream(file) << fmt::format(
        "mode = \"sweep\"\n[[rock_targets]]\ncase = \"{}\"\nset = {}\nquantity = \"{}\"\nmeasured = {:.17g}\n"
        "[[parameters]]\nkey = \"{}\"\nmin = {:.17g}\nmax = {:.17g}\n[sweep]\nsteps = [{}]\n",
        ucs_case, toml_list(small_cylinder), quantity, measured, key, lo, hi, steps);
    return file;
}

nlohmann::json summary(const std::string& out) {
    std::ifstream js(out + "/summary.json");
    return nlohmann::json::parse(js);
}

/// The numbers of one history.csv column, in row order (NaN for an empty field).
std::vector<double> column(const std::string& csv, const std::string& name) {
    std::istringstream in(csv);
    std::string line, field;
    std::getline(in, line);  // the comment
    std::getline(in, line);
    std::vector<std::string> cols;
    for (std::istringstream hs(line); std::getline(hs, field, ',');) cols.push_back(field);
    const auto c = static_cast<std::size_t>(std::find(cols.begin(), cols.end(), name) - cols.begin());
    EXPECT_LT(c, cols.size()) << "no column " << name << " in " << line;
    std::vector<double> out;
    while (std::getline(in, line)) {
        std::vector<std::string> f;
        for (std::istringstream ls(line); std::getline(ls, field, ',');) f.push_back(field);
        out.push_back(c < f.size() && !f[c].empty() ? std::stod(f[c]) : std::nan(""));
    }
    return out;
}

std::size_t count(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
    return n;
}

// Synthetic truth: the UCS of the small cylinder at the hidden strength scale s* = 2900 is the "measured"
// target; a sweep of 5 strength scales over [2000, 4000] (step 500) must recover s*.
// Reference: the known s*. Tolerance: half a grid step, |s_best - s*| <= 250 (the grid point nearest s* is
// 3000). Why: the sweep uses the case's specimen seed at every point (common random numbers), so the
// objective is a deterministic function of s. With the UCS rising in s and UCS(2500) < UCS* < UCS(3000),
// the farther points miss by more than their neighbours, so the pick is 2500 or 3000. The bond strengths
// scale with s, so the UCS nearly does: write UCS(s) / s = (1 + e(s)) UCS* / s*. A grid point's relative
// UCS error is then (s / s*)(1 + e) - 1, and 3000 beats 2500 whenever
// 0.0345 + 1.0345 e(3000) < 0.1379 - 0.8621 e(2500), which |e| < 5 % at both guarantees. The test checks
// these premises on the sweep (the deviation e from proportionality is the small specimen's roughness, and
// it is larger towards the strong end of the range: only the two neighbours are held to 5 %). Then the
// resume: a rerun with the same --out replays all five records without running a test and leaves
// history.csv unchanged.
TEST(CalibrateRock, RecoversAStrengthScaleFromAUcsTargetAndResumes) {
    const double s_true = 2900.0;
    const RockResult t = truth({fmt::format("bonds.strength_scale={}", s_true)});
    ASSERT_TRUE(t.ucs) << "the small cylinder has no peak at the truth";
    const auto dir = test::temp_dir("orebreak_calibrate_rock_ucs");
    const std::string calib =
        write_sweep(dir, "ucs_mpa", *t.ucs / 1e6, "bonds.strength_scale", 2000.0, 4000.0, 5);
    const std::string out = (dir / "out").string();
    const auto first = test::cli({"calibrate", calib, "--out", out, "--threads", "1"});
    ASSERT_EQ(first.code, 0) << first.err << first.out;
    const nlohmann::json s = summary(out);
    const double recovered = s["best"]["parameters"]["bonds.strength_scale"].get<double>();
    std::cout << first.out << "UCS target " << *t.ucs / 1e6 << " MPa at s* = " << s_true << ": recovered "
              << recovered << ", objective " << s["best_objective"] << "\n";
    EXPECT_LE(std::abs(recovered - s_true), 250.0);
    EXPECT_EQ(s["base_case"], nullptr);
    EXPECT_FALSE(s.contains("breakage_parameters"));
    ASSERT_EQ(s["final"]["rock_targets"].size(), 1u);
    EXPECT_EQ(s["final"]["rock_targets"][0]["quantity"], "ucs_mpa");
    EXPECT_NEAR(s["final"]["rock_targets"][0]["measured"].get<double>(), *t.ucs / 1e6, 1e-9);
    EXPECT_FALSE(std::filesystem::exists(out + "/best_case.toml"));

    // The premise: the UCS rises with s over the sweep (history.csv's rock1_ucs_pa, in sweep order).
    const std::string h1 = test::read_text(out + "/history.csv");
    const std::vector<double> ucs = column(h1, "rock1_ucs_pa");
    ASSERT_EQ(ucs.size(), 5u);  // five sweep points; the final record is the best one's (no drop weight case)
    for (std::size_t k = 1; k < ucs.size(); ++k) EXPECT_GT(ucs[k], ucs[k - 1]) << "UCS not rising at " << k;
    ASSERT_LT(ucs[1], *t.ucs);
    ASSERT_GT(ucs[2], *t.ucs);
    for (std::size_t k : {1u, 2u}) {
        const double sk = 2000.0 + 500.0 * static_cast<double>(k);
        const double e = (ucs[k] / sk) / (*t.ucs / s_true) - 1.0;
        std::cout << "  s = " << sk << ": UCS " << ucs[k] / 1e6 << " MPa, e = " << e << "\n";
        EXPECT_LT(std::abs(e), 0.05) << "UCS far from proportional to s at s = " << sk;
    }

    const auto second = test::cli({"calibrate", calib, "--out", out, "--threads", "1"});
    ASSERT_EQ(second.code, 0) << second.err;
    EXPECT_NE(second.out.find("resuming: 5 evaluation(s)"), std::string::npos) << second.out;
    EXPECT_EQ(count(second.out, "replayed (in the history)"), 5u) << second.out;
    EXPECT_EQ(second.out.find("(ok, "), std::string::npos) << "an evaluation was recomputed:\n" << second.out;
    EXPECT_EQ(test::read_text(out + "/history.csv"), h1);
    EXPECT_EQ(summary(out)["best"], s["best"]);
    std::filesystem::remove_all(dir);
}

// Synthetic truth for Young's modulus: the E of the small cylinder at the hidden bond stiffness scale
// k* = 1.4e5 is the target; a sweep of 3 stiffness scales 1e5, 1.5e5, 2e5 must pick 1.5e5. Both moduli a
// target can name are held to it: on the platen strain and on the middle third's.
// Reference: the known k*. Tolerance: the nearest grid point, |k_best - k*| <= 1e4. Why: with common random
// numbers E is a deterministic function of k, and a rising, nearly linear one: the bonds' springs (in
// proportion to k) act beside the contacts' at a bonded pair and in series with the unbonded contacts along
// the load paths (on the platen strain, also the ends' seating), which bends it down; the middle third's
// modulus is straighter. For a rising E the best grid point is one of the two around k* (1e5, 1.5e5). With
// the sweep's increments D1 (1e5 to 1.5e5) and D2 (to 2e5), the parabola through the three points (an
// approximation of E between them, not a bound) puts E* at E(1e5) + 0.8 D1 - 0.08 (D2 - D1); when
// D2 < 1.5 D1 that is at least E(1e5) + 0.76 D1, past the middle of the first step, so 1.5e5 misses E* by
// less than 1e5 does. The test checks both premises on the sweep (rising, D2 < 1.5 D1).
void recovers_stiffness_scale(const std::string& quantity, const std::string& column_name,
                              std::optional<double> RockResult::*field) {
    const double k_true = 1.4e5;
    const RockResult t = truth({fmt::format("bonds.stiffness_scale={}", k_true)});
    ASSERT_TRUE(t.*field) << "the small cylinder has no peak at the truth";
    const auto dir = test::temp_dir("orebreak_calibrate_rock_" + quantity);
    const std::string calib =
        write_sweep(dir, quantity, *(t.*field) / 1e9, "bonds.stiffness_scale", 1e5, 2e5, 3);
    const std::string out = (dir / "out").string();
    const auto run = test::cli({"calibrate", calib, "--out", out, "--threads", "1"});
    ASSERT_EQ(run.code, 0) << run.err << run.out;
    const nlohmann::json s = summary(out);
    const double recovered = s["best"]["parameters"]["bonds.stiffness_scale"].get<double>();
    std::cout << run.out << quantity << " target " << *(t.*field) / 1e9 << " GPa at k* = " << k_true
              << ": recovered " << recovered << "\n";
    EXPECT_LE(std::abs(recovered - k_true), 1e4 * (1.0 + 1e-9));
    const std::vector<double> e = column(test::read_text(out + "/history.csv"), column_name);
    ASSERT_EQ(e.size(), 3u);
    for (std::size_t k = 1; k < e.size(); ++k) EXPECT_GT(e[k], e[k - 1]) << "E not rising at " << k;
    EXPECT_LT(e[2] - e[1], 1.5 * (e[1] - e[0])) << "E bends up too much over the sweep";
    std::filesystem::remove_all(dir);
}

TEST(CalibrateRock, RecoversAStiffnessScaleFromAYoungsModulusTarget) {
    recovers_stiffness_scale("youngs_modulus_gpa", "rock1_youngs_modulus_pa", &RockResult::youngs_modulus);
}

TEST(CalibrateRock, RecoversAStiffnessScaleFromAMiddleThirdModulusTarget) {
    recovers_stiffness_scale("youngs_modulus_mid_gpa", "rock1_youngs_modulus_mid_pa",
                             &RockResult::youngs_modulus_mid);
}

// Beside a PSD: a drop weight base case (the small cube, short impacts at 1.00 kWh/t) and a UCS target, one
// sweep point. The objective is the sum of the PSD score and the rock term, and the rock case takes the
// point's parameter but not the base case's own `set`. Reference: the definitions
// (calibration/calibrate.hpp); tolerance: 1e-12 relative (one sum of two doubles, re-added here).
TEST(CalibrateRock, PsdScoreAndRockTermsAdd) {
    const auto dir = test::temp_dir("orebreak_calibrate_rock_psd");
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const std::string calib = (dir / "calib.toml").string(), out = (dir / "out").string();
    std::ofstream(calib) << fmt::format(
        "base_case = \"{}/examples/drop_weight/small_dwt.toml\"\nset = [\"drop_weight.max_time_s=0.001\"]\n"
        "fit_energies_kwh_t = [1.00]\nmode = \"sweep\"\n[[rock_targets]]\ncase = \"{}\"\nset = {}\n"
        "quantity = \"ucs_mpa\"\nmeasured = 70.0\nweight = 2.0\n[[parameters]]\n"
        "key = \"materials.gold_ore.friction\"\nmin = 0.4\nmax = 0.6\n[[sweep.points]]\nvalues = [0.45]\n",
        OREBREAK_SOURCE_DIR, ucs_case, toml_list(small_cylinder));
    const auto run = test::cli({"calibrate", calib, "--out", out, "--threads", "1"});
    ASSERT_EQ(run.code, 0) << run.err << run.out;
    const nlohmann::json s = summary(out);
    const nlohmann::json& f = s["final"];
    const double score = f["score_by_energy_kwh_t"]["1.00"].get<double>();
    const double term = f["rock_targets"][0]["term"].get<double>();
    const double rel = f["rock_targets"][0]["relative_error"].get<double>();
    EXPECT_NEAR(term, 2.0 * 100.0 * rel * rel, 1e-12 * term);
    EXPECT_NEAR(f["objective"].get<double>(), score + term, 1e-12 * (score + term));
    EXPECT_EQ(f["objective"], s["best"]["objective"]);  // the final rerun repeats the point bit for bit
    // The rock run is the target's case with the point's friction, without drop_weight.max_time_s.
    const RockResult t = truth({"materials.gold_ore.friction=0.45000000000000001"});
    ASSERT_TRUE(t.ucs);
    EXPECT_EQ(f["rock_targets"][0]["simulated"].get<double>(), *t.ucs / 1e6);
    EXPECT_TRUE(std::filesystem::exists(out + "/best_case.toml"));
    std::filesystem::remove_all(dir);
}

}  // namespace
