// `orebreak calibrate` end to end on the small example (360 bonded spheres, short impacts at 1.00 kWh/t).
#include "calibration/evaluation.hpp"
#include "calibration/synthetic_calibration.hpp"
#include "io/case_config.hpp"
#include "io/psd_csv.hpp"
#include "scenario/drop_weight.hpp"
#include "support/cli_runner.hpp"
#include "support/process_runner.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <csignal>
#include <iostream>
#include <sstream>
#include <thread>

using namespace ob;

namespace {

const std::string small_case = std::string(OREBREAK_SOURCE_DIR) + "/examples/drop_weight/small_dwt.toml";

std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
}

// An evaluation splits a point into one job per replicate (seed s0 + r) and pools them; the pooled PSD must
// be exactly the one run_drop_weight gives with the same replicates in one call (what `orebreak run`
// reports). Reference: run_drop_weight itself; tolerance: none (same arithmetic in the same order), also with
// two energies' jobs two at a time (LocalExecutor(2), one thread each) and the packings kept.
TEST(Calibrate, ReplicateJobsPoolToTheDropWeightRunsPsd) {
    const std::vector<std::string> ov{"drop_weight.max_time_s=0.001"};
    const CaseSpec spec = load_case(small_case, ov);
    CaseSpec two = spec;
    std::get<DropWeightCase>(two.scenario).drop_weight.replicates = 2;
    const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    const DropWeightResult ref =
        run_drop_weight(drop_weight_setup(two, 1), std::get<DropWeightCase>(two.scenario).drop_weight, 2, mt);

    CaseSource source;
    source.load = [](const std::vector<std::string>& o) { return load_case(small_case, o); };
    const PsdTable measured = read_psd_csv(std::get<DropWeightCase>(spec.scenario).measured_psd_csv);
    LocalExecutor exec;
    EvaluationSettings settings;
    settings.replicates = 2;
    const auto po = evaluate_points({ov}, {3600.0}, settings, source, measured, exec);
    ASSERT_EQ(po.size(), 1u);
    ASSERT_TRUE(po[0].ok) << po[0].message;
    const EnergyOutcome& e = po[0].energies.front();
    EXPECT_EQ(e.pooled.retained_mass, ref.pooled.retained_mass);
    EXPECT_EQ(e.pooled.retained_pct, ref.pooled.retained_pct);
    EXPECT_EQ(e.pooled.largest_size, ref.pooled.largest_size);
    ASSERT_EQ(e.per_replicate.size(), 2u);
    EXPECT_EQ(e.per_replicate[1].retained_pct, ref.per_replicate[1].retained_pct);
    ASSERT_TRUE(e.score.has_value());

    // Two energies, their jobs two at a time (the highest energy's first) on one thread each, the packings
    // kept between them: each energy's pool is still run_drop_weight's.
    const DropWeightResult ref_025 =
        run_drop_weight(drop_weight_setup(two, 1), std::get<DropWeightCase>(two.scenario).drop_weight, 1, mt);
    LocalExecutor two_at_once(2);
    settings.threads = 2;
    settings.packings = std::make_shared<PackingCache>();
    const auto side = evaluate_points({ov}, {900.0, 3600.0}, settings, source, measured, two_at_once);
    ASSERT_TRUE(side[0].ok) << side[0].message;
    ASSERT_EQ(side[0].energies.size(), 2u);
    EXPECT_EQ(side[0].energies[0].pooled.retained_mass, ref_025.pooled.retained_mass);
    EXPECT_EQ(side[0].energies[0].per_replicate[1].retained_pct, ref_025.per_replicate[1].retained_pct);
    EXPECT_EQ(side[0].energies[1].pooled.retained_mass, e.pooled.retained_mass);
    EXPECT_EQ(side[0].energies[1].per_replicate[1].retained_pct, ref.per_replicate[1].retained_pct);
    EXPECT_EQ(side[0].energies[1].score, e.score);
    EXPECT_EQ(settings.packings->misses(), 2u);  // lumps 0 and 1, packed once for both energies
    EXPECT_EQ(settings.packings->hits(), 2u);
}

}  // namespace

namespace {

// Synthetic calibration (the "identity calibration" of STYLE.md; synthetic_calibration.hpp): the truth is
// strength_scale = 0.7 with the calibration's own specimen seeds 1 and 2 (common random numbers), searched
// in [0.3, 3.0] by GN_DIRECT_L (5 evaluations) and an LN_NELDERMEAD polish (5) on the passing score.
// Reference: the known 0.7. Tolerance: +-15 % (|recovered / 0.7 - 1| <= 0.15), best objective below 5
// percentage points.
// Why: the common random numbers make the objective a deterministic function of the parameter with its
// exact zero at 0.7; what is left is the roughness of chaotic fragmentation. A scan of this very objective
// (docs/calibration.md, "Noise") gives 0 at 0.70, 1.9-5.3 pp at 0.65-0.78 (-7 % to +11 %), 6.9-7.3 at
// 0.60-0.62, 12.6 at 0.80 and rises monotonically outside (14.6 at 0.5, 18.5 at 1.0, 20.9 at 1.4): every
// scanned point below 5 pp lies within -7 %/+11 %, so an objective below 5 pp means a recovery within
// +-15 %, and the roughness inside the basin (1.9 at 0.68 next to 4.1 at 0.66) is why not tighter. (This
// run: DIRECT's best of 5 is 0.57 at 10.4 pp, the polish reaches 0.676 at 2.1 pp.) The paper score is no
// good here: it is 4-16 pp everywhere in 0.5-0.78 except at 0.7 itself. The same recovery from independent
// specimens is the opt-in validation test CalibrateIndependent.
// Resume: the first call stops after 2 evaluations (and a polish of 1, its start); the second must replay
// those rows unchanged (their wall times too: they were not recomputed) and continue.
TEST(Calibrate, RecoversAKnownStrengthScaleAndResumes) {
    const auto dir = test::temp_dir("orebreak_calibrate_synthetic");
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    test::write_synthetic_calibration(dir, 1);
    const std::string calib = (dir / "calib.toml").string(), out = (dir / "out").string();
    const auto first = test::cli({"calibrate", calib, "--out", out, "--threads", "2", "--max-evaluations",
                                  "2", "--polish-max-evaluations", "1"});
    ASSERT_EQ(first.code, 0) << first.err;
    const std::vector<std::string> h1 = lines(test::read_text(out + "/history.csv"));
    // comment, header, 2 optimiser evaluations, final (the polish's one evaluation is the best point: taken
    // from the history, not recomputed)
    ASSERT_EQ(h1.size(), 2u + 3u);

    const auto second = test::cli({"calibrate", calib, "--out", out, "--threads", "2"});
    ASSERT_EQ(second.code, 0) << second.err;
    EXPECT_NE(second.out.find("resuming: 3 evaluation(s)"), std::string::npos) << second.out;
    const std::vector<std::string> h2 = lines(test::read_text(out + "/history.csv"));
    ASSERT_GT(h2.size(), h1.size());
    for (std::size_t k = 0; k < h1.size(); ++k) EXPECT_EQ(h2[k], h1[k]) << "row " << k << " was recomputed";
    for (int e = 1; e <= 2; ++e)
        EXPECT_NE(second.out.find("evaluation " + std::to_string(e) + " replayed"), std::string::npos)
            << second.out;

    std::ifstream js(out + "/summary.json");
    const nlohmann::json s = nlohmann::json::parse(js);
    const double recovered = s["best"]["parameters"]["bonds.strength_scale"].get<double>();
    std::cout << "synthetic calibration: true 0.7, recovered " << recovered << " after " << s["evaluations"]
              << " evaluations, objective " << s["best_objective"] << "\n";
    EXPECT_LE(std::abs(recovered / 0.7 - 1.0), 0.15) << "recovered " << recovered;
    EXPECT_LT(s["best_objective"].get<double>(), 5.0);
    EXPECT_EQ(s["objective"], "passing_score");
    EXPECT_EQ(s["stage2"]["polish"]["algorithm"], "LN_NELDERMEAD");
    // The final record is the best point rerun with the same seeds: the same objective, exactly.
    EXPECT_EQ(s["final"]["objective"], s["best"]["objective"]);
    // best_case.toml loads as a case and carries the recovered value.
    const CaseSpec best = load_case(out + "/best_case.toml", {});
    EXPECT_EQ(std::get<DropWeightCase>(best.scenario).drop_weight.tests.size(), 3u);
    EXPECT_NE(test::read_text(out + "/best_case.toml").find("strength_scale = "), std::string::npos);
    std::filesystem::remove_all(dir);
}

// The synthetic twin by GP_EI, cut to CI size: as RecoversAKnownStrengthScaleAndResumes, but one replicate
// (specimen seed 1) for the truth and for every evaluation, and a design of 4 points with EI rounds for at
// most 8 evaluations. Reference: the known 0.7. Tolerance: +-15 %. Why: the scan of this very objective
// (docs/calibration.md, "Noise", column "1 replicate: passing") is 0 at 0.70, 4.7-5.1 pp at 0.65 and 0.75
// and 8.8 pp or more at 0.60 and below and at 0.80 and above, rising outside; an answer observed below
// 8 pp therefore lies in (0.60, 0.80), within -14 %/+14 % of 0.7. The answer is the evaluated point of
// smallest posterior mean, so its observed objective is checked too. The 2-replicate version with a
// resume is the opt-in validation test CalibrateGpEi. (This run: 0.713, +1.9 %, observed 1.82 pp.)
TEST(Calibrate, GpEiRecoversAKnownStrengthScale) {
    const auto dir = test::temp_dir("orebreak_calibrate_gp_ei_twin1");
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    test::write_synthetic_calibration(dir, 1, 1);
    std::string calib_text = test::read_text((dir / "calib.toml").string());
    calib_text.erase(calib_text.find("[optimise]"));
    calib_text += R"([optimise]
algorithm = "GP_EI"
max_evaluations = 8
initial_points = 4
ei_tolerance = 0.05
patience = 2
seed = 1
)";
    std::ofstream(dir / "calib.toml") << calib_text;
    const std::string calib = (dir / "calib.toml").string(), out = (dir / "out").string();
    const auto run = test::cli({"calibrate", calib, "--out", out, "--threads", "2"});
    ASSERT_EQ(run.code, 0) << run.err;
    std::ifstream js(out + "/summary.json");
    const nlohmann::json s = nlohmann::json::parse(js);
    const double recovered = s["best"]["parameters"]["bonds.strength_scale"].get<double>();
    std::cout << "GP_EI synthetic calibration, 1 replicate: true 0.7, recovered " << recovered << " after "
              << s["stage2"]["optimiser_calls"] << " evaluations (" << s["stage2"]["stop_reason"]
              << "), objective " << s["best"]["objective"] << ", GP mean "
              << s["stage2"]["gp"]["best_posterior_mean"] << " +- " << s["stage2"]["gp"]["best_posterior_sd"]
              << "\n";
    EXPECT_LE(std::abs(recovered / 0.7 - 1.0), 0.15) << "recovered " << recovered;
    EXPECT_LT(s["best"]["objective"].get<double>(), 8.0);
    std::filesystem::remove_all(dir);
}

// GP_EI through the driver and the history file, on impacts too short to calibrate anything (0.8 ms, one
// replicate): a design of 3 points and EI rounds for at most 5 evaluations. The first call stops after 3
// (--max-evaluations, the design), the second replays them unchanged (not recomputed) and continues;
// summary.json reports the GP at the answer, which is one of the evaluated points. Regression of the
// wiring only (reference: the history resume); the recovery is the validation test CalibrateGpEi.
TEST(Calibrate, GpEiResumesFromTheHistory) {
    const auto dir = test::temp_dir("orebreak_calibrate_gp_ei");
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "calib.toml")
        << "base_case = \"" << small_case << "\"\n"
        << R"(set = ["drop_weight.max_time_s=0.0008", "drop_weight.start_gap_mm=0"]
fit_energies_kwh_t = [1.00]
objective = "passing_score"
[[parameters]]
key = "bonds.strength_scale"
min = 0.5
max = 2.0
log = true
[optimise]
algorithm = "GP_EI"
max_evaluations = 5
initial_points = 3
ei_tolerance = 0
)";
    const std::string calib = (dir / "calib.toml").string(), out = (dir / "out").string();
    const auto first =
        test::cli({"calibrate", calib, "--out", out, "--threads", "2", "--max-evaluations", "3"});
    ASSERT_EQ(first.code, 0) << first.err;
    EXPECT_NE(first.out.find("one process, up to 2 job(s) at once on 2 thread(s)"), std::string::npos)
        << first.out;
    const auto crowded = test::cli({"calibrate", calib, "--out", out, "--threads", "2", "--at-once", "3"});
    EXPECT_EQ(crowded.code, 2);
    EXPECT_NE(crowded.err.find("--at-once"), std::string::npos) << crowded.err;
    const std::vector<std::string> h1 = lines(test::read_text(out + "/history.csv"));
    ASSERT_EQ(h1.size(), 2u + 3u + 1u);  // comment, header, the design, final
    const auto second = test::cli({"calibrate", calib, "--out", out, "--threads", "2"});
    ASSERT_EQ(second.code, 0) << second.err;
    for (int e = 1; e <= 3; ++e)
        EXPECT_NE(second.out.find("evaluation " + std::to_string(e) + " replayed"), std::string::npos)
            << second.out;
    const std::vector<std::string> h2 = lines(test::read_text(out + "/history.csv"));
    // 2 new evaluations, and a final unless the best point is the first call's (its final row replayed)
    ASSERT_GE(h2.size(), h1.size() + 2u);
    ASSERT_LE(h2.size(), h1.size() + 3u);
    for (std::size_t k = 0; k < h1.size(); ++k) EXPECT_EQ(h2[k], h1[k]) << "row " << k << " was recomputed";
    EXPECT_NE(second.out.find("GP posterior at the best point"), std::string::npos) << second.out;
    // Each of the two rounds logs its decision before its point (the progress log's [gp] lines).
    for (const char* round : {"[gp] round 1: best posterior mean", "[gp] round 2: best posterior mean"})
        EXPECT_NE(second.out.find(round), std::string::npos) << second.out;
    // Here round 1 asks for evaluation 3's point again (replayed) and round 2 for the new evaluation 5.
    const std::size_t round2 = second.out.find("[gp] round 2:"), fresh = second.out.find("evaluation 5 ");
    ASSERT_NE(fresh, std::string::npos) << second.out;
    EXPECT_LT(round2, fresh) << second.out;

    std::ifstream js(out + "/summary.json");
    const nlohmann::json s = nlohmann::json::parse(js);
    EXPECT_EQ(s["stage2"]["algorithm"], "GP_EI");
    EXPECT_EQ(s["stage2"]["optimiser_calls"], 5);
    EXPECT_EQ(s["stage2"]["stop_reason"], "evaluation budget reached");
    EXPECT_TRUE(s["stage2"]["gp"]["best_posterior_mean"].is_number());
    EXPECT_GE(s["stage2"]["gp"]["best_posterior_sd"].get<double>(), 0.0);
    EXPECT_EQ(s["stage2"]["gp"]["max_expected_improvement_per_round"].size(), 2u);
    EXPECT_EQ(s["final"]["objective"], s["best"]["objective"]);  // the same seeds: the same value
    std::filesystem::remove_all(dir);
}

}  // namespace

namespace {

// dir/calib.toml: a sweep of bonds.strength_scale over [0.5, 2] (log) in `steps` points on the small case
// at 1.00 kWh/t, each impact cut at 0.8 ms: about a second an evaluation.
void write_short_sweep(const std::filesystem::path& dir, int steps) {
    std::ofstream(dir / "calib.toml")
        << "base_case = \"" << small_case << "\"\n"
        << R"(set = ["drop_weight.max_time_s=0.0008", "drop_weight.start_gap_mm=0"]
mode = "sweep"
fit_energies_kwh_t = [1.00]
[[parameters]]
key = "bonds.strength_scale"
min = 0.5
max = 2.0
log = true
[sweep]
steps = [)"
        << steps << "]\n";
}

// SIGINT during `orebreak calibrate` (the real executable): the evaluation in progress is abandoned,
// history.csv keeps the finished ones as a valid file, the exit code is 130 and the message says how to
// resume; the rerun replays them (their rows, wall times included, unchanged: not recomputed) and
// finishes the sweep with no evaluation done twice. Reference: the history resume (regression only).
TEST(Calibrate, InterruptedBySigintKeepsTheHistoryAndTheRerunReplays) {
    const auto dir = test::temp_dir("orebreak_calibrate_sigint");
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    write_short_sweep(dir, 5);
    const std::string calib = (dir / "calib.toml").string(), out = (dir / "out").string();
    const std::string history = out + "/history.csv";
    test::ChildProcess child =
        test::start_process(OREBREAK_BINARY, {"calibrate", calib, "--out", out, "--threads", "1"});
    // Signal once the first evaluation is recorded (comment, header and one row).
    for (int i = 0; i < 24000 && lines(test::read_text(history)).size() < 3; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // into the next evaluation
    ::kill(child.pid, SIGINT);
    const test::ProcessResult first = test::wait_process(child, 300.0);
    if (first.code == 0) GTEST_SKIP() << "the calibration finished before the signal arrived";
    ASSERT_EQ(first.code, 130) << first.err;
    EXPECT_NE(first.err.find("calibration interrupted by SIGINT"), std::string::npos) << first.err;
    EXPECT_NE(first.err.find("Resume with the same command"), std::string::npos) << first.err;
    const std::vector<std::string> h1 = lines(test::read_text(history));
    ASSERT_GE(h1.size(), 3u);
    const std::size_t done = h1.size() - 2;
    ASSERT_LT(done, 6u);
    EXPECT_NE(first.err.find(std::to_string(done) + " finished evaluation(s)"), std::string::npos)
        << first.err;

    const auto second = test::cli({"calibrate", calib, "--out", out, "--threads", "1"});
    ASSERT_EQ(second.code, 0) << second.err;
    EXPECT_NE(second.out.find("resuming: " + std::to_string(done) + " evaluation(s)"), std::string::npos)
        << second.out;
    for (std::size_t e = 1; e <= done; ++e)
        EXPECT_NE(second.out.find("evaluation " + std::to_string(e) + " replayed"), std::string::npos)
            << second.out;
    const std::vector<std::string> h2 = lines(test::read_text(history));
    ASSERT_EQ(h2.size(), 2u + 5u + 1u);  // comment, header, 5 sweep points, final
    for (std::size_t k = 0; k < h1.size(); ++k) EXPECT_EQ(h2[k], h1[k]) << "row " << k << " was recomputed";
}

// A stop file (`--out`/stop) ends `orebreak calibrate` after the evaluation in progress: that evaluation
// is recorded, the file is removed, the exit code is 75 and the message says how to resume; the rerun
// replays the recorded rows unchanged and finishes the sweep. The file is there from the start, so the
// run stops after its first evaluation exactly; one left when nothing is left to compute is removed.
// Reference: the history resume (regression only).
TEST(Calibrate, StopFileEndsTheRunAfterTheEvaluationInProgress) {
    const auto dir = test::temp_dir("orebreak_calibrate_stop_file");
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir / "out");
    write_short_sweep(dir, 3);
    const std::string calib = (dir / "calib.toml").string(), out = (dir / "out").string();
    std::ofstream(dir / "out" / "stop") << "";
    const auto first = test::cli({"calibrate", calib, "--out", out, "--threads", "1"});
    ASSERT_EQ(first.code, 75) << first.err;
    EXPECT_NE(first.err.find("calibration stopped by " + out + "/stop after evaluation 1"), std::string::npos)
        << first.err;
    EXPECT_NE(first.err.find("Resume with the same command"), std::string::npos) << first.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out" / "stop"));
    EXPECT_FALSE(std::filesystem::exists(dir / "out" / "summary.json"));
    const std::vector<std::string> h1 = lines(test::read_text(out + "/history.csv"));
    ASSERT_EQ(h1.size(), 3u);  // comment, header, the one evaluation

    const auto second = test::cli({"calibrate", calib, "--out", out, "--threads", "1"});
    ASSERT_EQ(second.code, 0) << second.err;
    EXPECT_NE(second.out.find("evaluation 1 replayed"), std::string::npos) << second.out;
    const std::vector<std::string> h2 = lines(test::read_text(out + "/history.csv"));
    ASSERT_EQ(h2.size(), 2u + 3u + 1u);  // comment, header, 3 sweep points, final
    for (std::size_t k = 0; k < h1.size(); ++k) EXPECT_EQ(h2[k], h1[k]) << "row " << k << " was recomputed";
    // A stop file that finds nothing left to compute (every point replayed) is removed when the run ends,
    // so that it cannot stop the next calibration in this directory.
    std::ofstream(dir / "out" / "stop") << "";
    const auto third = test::cli({"calibrate", calib, "--out", out, "--threads", "1"});
    ASSERT_EQ(third.code, 0) << third.err;
    EXPECT_NE(third.out.find("removed: the calibration had finished"), std::string::npos) << third.out;
    EXPECT_FALSE(std::filesystem::exists(dir / "out" / "stop"));
    std::filesystem::remove_all(dir);
}

}  // namespace
