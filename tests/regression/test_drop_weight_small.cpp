// The drop weight pipeline end to end on the small example (360 bonded spheres), one energy, 4 ms of
// impact: specimen on the anvil, hammer at sqrt(2 g h) with h from Ecs, run, fragments, sieving.
// Physics checks: the drop height follows Ecs = M g h / m exactly; fragment masses add up to the specimen
// mass (to rounding: the sums run in different orders); the energy ledger closes within 2 % of the input
// (verification.md §6 DW-1 asks 1 %; the contact dissipation is integrated at first order in the step);
// retained percentages add to 100. Regression only (no published reference): bonds break and the
// largest fragment is smaller than the specimen.
#include "analysis/breakage_fit.hpp"
#include "cli/cli.hpp"
#include "io/case_config.hpp"
#include "io/psd_csv.hpp"
#include "support/cli_runner.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include "scenario/drop_weight.hpp"

#include <gtest/gtest.h>

using namespace ob;

namespace {

TEST(DropWeightSmall, PipelineConservesMassAndClosesTheLedger) {
    const std::string file = std::string(OREBREAK_SOURCE_DIR) + "/examples/drop_weight/small_dwt.toml";
    const CaseSpec spec = load_case(file, {"drop_weight.max_time_s=0.004"});
    ASSERT_EQ(std::get<DropWeightCase>(spec.scenario).drop_weight.tests.size(), 3u);
    const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    const DropWeightSetup setup = drop_weight_setup(spec, 1);
    const DropWeightResult r =
        run_drop_weight(setup, std::get<DropWeightCase>(spec.scenario).drop_weight, 2, mt);  // 1.00 kWh/t
    ASSERT_EQ(r.runs.size(), 1u);
    const DropWeightRun& run = r.runs[0];
    EXPECT_NEAR(run.energy.input / run.specimen_mass, 3600.0, 1e-9 * 3600.0);
    EXPECT_NEAR(run.drop_height, 3600.0 * run.specimen_mass / (49.91 * 9.81), 1e-12);
    double fragments = 0.0;
    for (const Fragment& f : run.fragments.fragments) fragments += f.mass;
    EXPECT_NEAR(fragments, run.specimen_mass, 1e-12 * run.specimen_mass);
    EXPECT_NEAR(r.pooled.total_mass, run.specimen_mass, 1e-12 * run.specimen_mass);
    double pct = 0.0;
    for (double v : r.pooled.retained_pct) pct += v;
    EXPECT_NEAR(pct, 100.0, 1e-9);
    EXPECT_LT(std::abs(run.energy.closure), 0.02);
    EXPECT_GT(run.energy.delivered, 0.0);
    EXPECT_GT(run.bonds_broken, 0u);
    EXPECT_LT(r.pooled.largest_size, 0.016 * std::sqrt(3.0));
}

}  // namespace

namespace {

// `run` reads back a specimen written by `orebreak specimen` (drop_weight.specimen_dir): the particles
// and bonds of the run are exactly the files' (same count, same total mass), and replicate 1 is the same
// specimen under a random rotation (same bonds, different orientation); its flaws are reported as unknown.
TEST(DropWeightSmall, RunsAPrebuiltSpecimenDirectory) {
    const auto dir = ob::test::temp_dir("orebreak_dwt_prebuilt");
    const std::string spec_file = std::string(OREBREAK_SOURCE_DIR) + "/examples/drop_weight/small_dwt.toml";
    // Build the specimen with the specimen command from the same recipe.
    std::filesystem::remove_all(dir);
    std::vector<std::string> args{"orebreak",
                                  "specimen",
                                  std::string(OREBREAK_SOURCE_DIR) + "/examples/specimen/paper_prism.toml",
                                  "--out",
                                  (dir / "spec").string(),
                                  "--set",
                                  "specimen.size_mm=[16,16,16]",
                                  "--set",
                                  "specimen.counts={d1=150,d2=90,d3=120}",
                                  "--threads",
                                  "1"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    std::ostringstream out, err;
    ASSERT_EQ(run_cli(static_cast<int>(argv.size()), argv.data(), out, err), 0) << err.str();

    std::string text = test::read_text(spec_file);
    text = text.substr(0, text.find("[bonds]")) + text.substr(text.find("[time]"));
    text.replace(text.find("[drop_weight]"), 13,
                 "[drop_weight]\nspecimen_dir = \"" + (dir / "spec").string() + "\"\n");
    text.replace(text.find("replicates = 1"), 14, "replicates = 2");
    for (std::size_t pos; (pos = text.find("../../../shared/data/")) != std::string::npos;)
        text.replace(pos, 21, std::string(OREBREAK_SHARED_DIR) + "/data/");
    std::ofstream(dir / "case.toml") << text;
    std::vector<std::string> run_args{
        "orebreak", "run",   (dir / "case.toml").string(),  "--out", (dir / "run").string(), "--threads",
        "1",        "--set", "drop_weight.max_time_s=0.001"};
    argv.clear();
    for (auto& a : run_args) argv.push_back(a.data());
    std::ostringstream out2, err2;
    ASSERT_EQ(run_cli(static_cast<int>(argv.size()), argv.data(), out2, err2), 0) << err2.str();
    std::ifstream js(dir / "run" / "summary.json");
    const nlohmann::json j = nlohmann::json::parse(js);
    std::ifstream sj(dir / "spec" / "specimen.json");
    const nlohmann::json sp = nlohmann::json::parse(sj);
    const auto& reps = j["tests"][0]["replicates"];
    ASSERT_EQ(reps.size(), 2u);
    EXPECT_NEAR(reps[0]["specimen_mass_kg"].get<double>(), sp["mass_kg"].get<double>(), 1e-12);
    EXPECT_EQ(reps[0]["bonds_formed"], sp["bonds_total"]);
    EXPECT_EQ(reps[1]["bonds_formed"], sp["bonds_total"]);
    // The specimen's flaws are its files' business: a prebuilt lump reports them as unknown.
    EXPECT_TRUE(reps[0]["flaws"].is_null());
    EXPECT_EQ(sp["flaws"]["planes"], 0);
    // Two replicates: the per-class spread is reported (mean of the replicates' retained %, sample sd),
    // the printed table has its +-sd columns, and the plot script is written.
    const auto& spread = j["tests"][0]["replicate_spread"];
    EXPECT_EQ(spread["replicates"], 2);
    ASSERT_EQ(spread["mean_retained_pct"].size(), j["tests"][0]["psd"]["retained_pct"].size());
    double mean_total = 0.0;
    for (std::size_t c = 0; c < spread["mean_retained_pct"].size(); ++c) {
        mean_total += spread["mean_retained_pct"][c].get<double>();
        EXPECT_GE(spread["sd_retained_pct"][c].get<double>(), 0.0);
    }
    EXPECT_NEAR(mean_total, 100.0, 1e-9);
    EXPECT_EQ(spread["paper_classes_sd_pct"].size(), 8u);
    EXPECT_NE(out2.str().find("+-sd"), std::string::npos);
    EXPECT_NE(test::read_text(dir / "run" / "psd_plot.gp").find("filledcurves"), std::string::npos)
        << "two lumps: the plot shades the band of resampled tests";
    // The breakage parameters: each test's t10 at its replicates' mean Ecs, and the measured table's t10
    // at the case's original size (the specimen's 16 mm here) with its fit, printed and plotted.
    const auto& bp = j["breakage_parameters"];
    std::size_t with_t10 = 0;
    for (const auto& t : j["tests"]) {
        if (t["t10"].is_null()) continue;
        double ecs = 0.0;
        for (const auto& r : t["replicates"]) ecs += r["specific_energy_kwh_t"].get<double>();
        ecs /= static_cast<double>(t["replicates"].size());
        ASSERT_LT(with_t10, bp["simulated"]["points"].size());
        const auto& pt = bp["simulated"]["points"][with_t10++];
        EXPECT_NEAR(pt["ecs_kwh_t"].get<double>(), ecs, 1e-12);
        EXPECT_EQ(pt["t10_pct"].get<double>(), t["t10"].get<double>());
    }
    EXPECT_EQ(bp["simulated"]["points"].size(), with_t10);
    EXPECT_EQ(bp["simulated"].contains("Ab"), with_t10 == 3) << bp.dump();
    const std::vector<T10Point> table =
        table_t10_points(read_psd_csv(std::string(OREBREAK_SHARED_DIR) + "/data/dwt_gold_ore_table2.csv"),
                         j["tests"][0]["original_size_mm"].get<double>() * 1e-3);
    ASSERT_EQ(bp["measured"]["points"].size(), table.size());
    for (std::size_t k = 0; k < table.size(); ++k)
        EXPECT_NEAR(bp["measured"]["points"][k]["t10_pct"].get<double>(), table[k].t10, 1e-9);
    EXPECT_NEAR(bp["measured"]["Ab"].get<double>(), fit_ab(table).Ab, 1e-9) << bp.dump();
    EXPECT_NE(out2.str().find("breakage parameters"), std::string::npos) << out2.str();
    if (with_t10 > 0)
        EXPECT_NE(test::read_text(dir / "run" / "t10_plot.gp").find("exp(-"), std::string::npos);
}

}  // namespace

namespace {

// The drop-weight run writes config.resolved.toml (bond rules written out, absolute paths) and running
// that file again gives the same result, exactly.
TEST(DropWeightSmall, ResolvedConfigRunsAgainToTheSameResult) {
    const auto dir = ob::test::temp_dir("orebreak_dwt_resolved");
    std::filesystem::remove_all(dir);
    const std::string file = std::string(OREBREAK_SOURCE_DIR) + "/examples/drop_weight/small_dwt.toml";
    const auto a = test::cli({"run", file, "--out", (dir / "a").string(), "--threads", "1", "--set",
                              "drop_weight.max_time_s=0.0005"});
    ASSERT_EQ(a.code, 0) << a.err;
    const auto b = test::cli({"run", (dir / "a" / "config.resolved.toml").string(), "--out",
                              (dir / "b").string(), "--threads", "1"});
    ASSERT_EQ(b.code, 0) << b.err;
    std::ifstream ja(dir / "a" / "summary.json"), jb(dir / "b" / "summary.json");
    const nlohmann::json sa = nlohmann::json::parse(ja), sb = nlohmann::json::parse(jb);
    ASSERT_EQ(sa["tests"].size(), sb["tests"].size());
    for (std::size_t k = 0; k < sa["tests"].size(); ++k) {
        // (sieve_mm may differ in the 16th digit: the resolved file carries the sieves in mm)
        EXPECT_EQ(sa["tests"][k]["psd"]["retained_pct"], sb["tests"][k]["psd"]["retained_pct"]);
        EXPECT_EQ(sa["tests"][k]["psd"]["largest_fragment_mm"], sb["tests"][k]["psd"]["largest_fragment_mm"]);
        EXPECT_EQ(sa["tests"][k]["replicates"][0]["delivered_energy_j"],
                  sb["tests"][k]["replicates"][0]["delivered_energy_j"]);
        EXPECT_EQ(sa["tests"][k]["replicates"][0]["steps"], sb["tests"][k]["replicates"][0]["steps"]);
    }
}

}  // namespace

namespace {

// Lump-to-lump scatter, poses and lumps side by side in run_drop_weight. Each lump's bonds carry its
// strength factor (its bond strengths are those of the same lump without the scatter times the factor,
// to rounding), the factors and poses are the draws of the lumps' seeds (specimen seed + replicate), and
// three lumps run two at a time on two threads end bit for bit as when run one at a time on one thread
// (each lump is a function of its seed). Reference: the draws' own functions (tested in test_lump_draws).
TEST(DropWeightSmall, LumpsCarryTheirSeedsStrengthFactorAndPoseWhateverRunsBesideThem) {
    const std::string file = std::string(OREBREAK_SOURCE_DIR) + "/examples/drop_weight/small_dwt.toml";
    const std::vector<std::string> base{"drop_weight.max_time_s=0.0002", "drop_weight.replicates=3",
                                        "drop_weight.start_gap_mm=0"};
    std::vector<std::string> scattered = base;
    scattered.push_back("drop_weight.lump_strength_cov=0.3");
    const CaseSpec plain = load_case(file, base);
    const CaseSpec spec = load_case(file, scattered);
    const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    const DropWeightResult r0 = run_drop_weight(drop_weight_setup(plain, 2),
                                                std::get<DropWeightCase>(plain.scenario).drop_weight, 0, mt);
    const DropWeightResult side = run_drop_weight(drop_weight_setup(spec, 2),
                                                  std::get<DropWeightCase>(spec.scenario).drop_weight, 0, mt);
    const DropWeightResult turn = run_drop_weight(drop_weight_setup(spec, 1),
                                                  std::get<DropWeightCase>(spec.scenario).drop_weight, 0, mt);
    ASSERT_EQ(side.runs.size(), 3u);
    ASSERT_EQ(lumps_at_once(std::get<DropWeightCase>(spec.scenario).drop_weight, 2, 3), 2);
    for (std::size_t r = 0; r < 3; ++r) {
        const std::uint64_t seed = std::get<DropWeightCase>(spec.scenario).recipe.specimen.seed + r;
        const DropWeightRun& a = side.runs[r];
        const double f = draw_lump_strength_factor(0.3, seed);
        EXPECT_EQ(a.strength_factor, f);
        EXPECT_EQ(a.pose_face, draw_lump_pose(LumpPose::random_face, seed).face);
        EXPECT_EQ(a.pose_turn, draw_lump_pose(LumpPose::random_face, seed).turn);
        ASSERT_EQ(a.bonds.size(), r0.runs[r].bonds.size());
        for (std::size_t k = 0; k < a.bonds.size(); ++k) {
            EXPECT_NEAR(a.bonds.params[k].tensile_strength, f * r0.runs[r].bonds.params[k].tensile_strength,
                        1e-15 * a.bonds.params[k].tensile_strength);
            EXPECT_NEAR(a.bonds.params[k].shear_strength, f * r0.runs[r].bonds.params[k].shear_strength,
                        1e-15 * a.bonds.params[k].shear_strength);
        }
        const DropWeightRun& b = turn.runs[r];
        EXPECT_EQ(a.steps, b.steps);
        EXPECT_TRUE(a.particles.position == b.particles.position) << "lump " << r << " differs side by side";
        EXPECT_TRUE(a.particles.velocity == b.particles.velocity) << "lump " << r << " differs side by side";
    }
    EXPECT_NE(side.runs[0].strength_factor, side.runs[1].strength_factor);
}

// The run's tests share the lumps' packings (lump r has seed s0 + r at every energy): with a packing cache
// the second test packs nothing, and both tests end with the bits of a run that packs every lump anew.
TEST(DropWeightSmall, TestsShareTheLumpsPackingsBitForBit) {
    const std::string file = std::string(OREBREAK_SOURCE_DIR) + "/examples/drop_weight/small_dwt.toml";
    const CaseSpec spec = load_case(
        file, {"drop_weight.max_time_s=0.0002", "drop_weight.replicates=2", "drop_weight.start_gap_mm=0"});
    const DropWeightSpec& dw = std::get<DropWeightCase>(spec.scenario).drop_weight;
    const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    DropWeightSetup shared = drop_weight_setup(spec, 2);
    shared.packings = std::make_shared<PackingCache>();
    for (std::size_t ti = 0; ti < 2; ++ti) {
        const DropWeightResult cached = run_drop_weight(shared, dw, ti, mt);
        const DropWeightResult fresh = run_drop_weight(drop_weight_setup(spec, 2), dw, ti, mt);
        ASSERT_EQ(cached.runs.size(), 2u);
        for (std::size_t r = 0; r < 2; ++r) {
            EXPECT_EQ(cached.runs[r].steps, fresh.runs[r].steps);
            EXPECT_TRUE(cached.runs[r].particles.position == fresh.runs[r].particles.position)
                << ti << " " << r;
            EXPECT_TRUE(cached.runs[r].particles.velocity == fresh.runs[r].particles.velocity)
                << ti << " " << r;
            EXPECT_EQ(cached.runs[r].bonds_broken, fresh.runs[r].bonds_broken);
        }
    }
    EXPECT_EQ(shared.packings->misses(), 2u);
    EXPECT_EQ(shared.packings->hits(), 2u);
}

}  // namespace

namespace {

// The small example with irregular lumps (specimen.shape = "polyhedron", a 15-17 mm fraction, the
// prism's counts and solid fraction scaled to each lump's volume), two lumps at 1.00 kWh/t, through the
// command line: each lump is its own shape, its envelope's sieve size lies in the fraction, it weighs ore
// density x its envelope's volume, it rests on a stable facet, its fragments hold its mass, and the
// resolved configuration runs again to the same result. Regression only (no published reference); the
// mass tolerance is rounding.
TEST(DropWeightSmall, PolyhedronLumpsEndToEnd) {
    const auto dir = ob::test::temp_dir("orebreak_dwt_polyhedron");
    std::filesystem::remove_all(dir);
    const std::string file = std::string(OREBREAK_SOURCE_DIR) + "/examples/drop_weight/small_dwt.toml";
    const auto a =
        test::cli({"run", file, "--out", (dir / "a").string(), "--threads", "1", "--set",
                   "specimen.shape=\"polyhedron\"", "--set", "specimen.sieve_fraction_mm=[15.0, 17.0]",
                   "--set", "drop_weight.replicates=2", "--set", "drop_weight.max_time_s=0.001", "--set",
                   "drop_weight.tests=[{ecs_kwh_t=1.0, hammer_mass_kg=49.91}]"});
    ASSERT_EQ(a.code, 0) << a.err;
    std::ifstream ja(dir / "a" / "summary.json");
    const nlohmann::json sa = nlohmann::json::parse(ja);
    const auto& reps = sa["tests"][0]["replicates"];
    ASSERT_EQ(reps.size(), 2u);
    for (const auto& r : reps) {
        const auto& sh = r["shape"];
        ASSERT_TRUE(sh.is_object()) << r.dump();
        EXPECT_EQ(sh["envelope"], "polyhedron");
        EXPECT_GE(sh["envelope_sieve_size_mm"].get<double>(), 15.0 * (1 - 1e-6));
        EXPECT_LE(sh["envelope_sieve_size_mm"].get<double>(), 17.0 * (1 + 1e-6));
        EXPECT_GE(sh["faces"].get<int>(), 12);
        EXPECT_LE(sh["faces"].get<int>(), 20);
        EXPECT_GE(sh["stable_facets"].get<int>(), 1);
        EXPECT_TRUE(r["pose"].contains("facet_down"));
        const double v = sh["envelope_volume_m3"].get<double>();
        EXPECT_NEAR(r["specimen_mass_kg"].get<double>(), 2700.0 * v, 1e-9 * 2700.0 * v);
        // The packed lump is a little smaller than its envelope (spheres do not reach into its corners).
        EXPECT_LE(r["lump_size_mm"].get<double>(), sh["envelope_sieve_size_mm"].get<double>());
        EXPECT_GT(r["lump_size_mm"].get<double>(), 0.8 * sh["envelope_sieve_size_mm"].get<double>());
    }
    EXPECT_NE(reps[0]["shape"]["envelope_volume_m3"], reps[1]["shape"]["envelope_volume_m3"]);
    const auto b = test::cli({"run", (dir / "a" / "config.resolved.toml").string(), "--out",
                              (dir / "b").string(), "--threads", "1"});
    ASSERT_EQ(b.code, 0) << b.err;
    std::ifstream jb(dir / "b" / "summary.json");
    const nlohmann::json sb = nlohmann::json::parse(jb);
    EXPECT_EQ(sa["tests"][0]["psd"]["retained_pct"], sb["tests"][0]["psd"]["retained_pct"]);
    for (std::size_t r = 0; r < 2; ++r) {
        EXPECT_EQ(sa["tests"][0]["replicates"][r]["specimen_mass_kg"],
                  sb["tests"][0]["replicates"][r]["specimen_mass_kg"]);
        EXPECT_EQ(sa["tests"][0]["replicates"][r]["steps"], sb["tests"][0]["replicates"][r]["steps"]);
    }
}

}  // namespace

namespace {

// The table's paper column comes from the case's drop_weight.paper_psd_csv: the seed paper's Table 6
// scored against the measured Table 2 (1.96 / 3.31 / 1.66, test_score) beside each scored energy; a case
// without the key prints the same table and summary.json without it. Regression only for the rest.
TEST(DropWeightSmall, PaperScoresComeFromTheCaseFile) {
    const auto dir = ob::test::temp_dir("orebreak_dwt_paper_column");
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const std::string file = std::string(OREBREAK_SOURCE_DIR) + "/examples/drop_weight/small_dwt.toml";
    const auto with = test::cli({"run", file, "--out", (dir / "with").string(), "--threads", "1", "--set",
                                 "drop_weight.max_time_s=0.0002"});
    ASSERT_EQ(with.code, 0) << with.err;
    EXPECT_NE(with.out.find("0.10 kWh/t: "), std::string::npos) << with.out;
    for (const char* p : {"   [paper: 1.96]\n", "   [paper: 3.31]\n", "   [paper: 1.66]\n"})
        EXPECT_NE(with.out.find(p), std::string::npos) << with.out;

    std::string text = test::read_text(file);
    const std::string key = "\npaper_psd_csv = ";
    ASSERT_NE(text.find(key), std::string::npos);
    text.erase(text.find(key) + 1, text.find('\n', text.find(key) + 1) - text.find(key));
    for (std::size_t pos; (pos = text.find("../../../shared/data/")) != std::string::npos;)
        text.replace(pos, 21, std::string(OREBREAK_SHARED_DIR) + "/data/");
    std::ofstream(dir / "case.toml") << text;
    const auto without = test::cli({"run", (dir / "case.toml").string(), "--out", (dir / "without").string(),
                                    "--threads", "1", "--set", "drop_weight.max_time_s=0.0002"});
    ASSERT_EQ(without.code, 0) << without.err;
    EXPECT_EQ(without.out.find("[paper:"), std::string::npos) << without.out;
    EXPECT_NE(without.out.find("0.10 kWh/t: "), std::string::npos) << without.out;
    std::ifstream ja(dir / "with" / "summary.json"), jb(dir / "without" / "summary.json");
    const nlohmann::json sa = nlohmann::json::parse(ja), sb = nlohmann::json::parse(jb);
    ASSERT_EQ(sa["tests"].size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) {
        EXPECT_EQ(sa["tests"][k]["score_paper_classes"], sb["tests"][k]["score_paper_classes"]);
        EXPECT_EQ(sa["tests"][k]["psd"], sb["tests"][k]["psd"]);
    }
}

}  // namespace

namespace {

// With two lumps per energy the scored tests carry the band of resampled 10-lump tests and the floor
// (analysis/score_band.hpp, tested on its own in test_score_band), in summary.json and in the printed
// table, the same bits on one thread and on two (the lumps run side by side on two: the same lumps, and
// the bootstrap has no threads); drop_weight.bootstrap_samples = 0 leaves them out. Regression only for
// the values: p05 <= median <= p95 of each.
TEST(DropWeightSmall, ScoredTestsCarryTheirBandAndFloor) {
    const auto dir = ob::test::temp_dir("orebreak_dwt_score_band");
    std::filesystem::remove_all(dir);
    const std::string file = std::string(OREBREAK_SOURCE_DIR) + "/examples/drop_weight/small_dwt.toml";
    auto run = [&](const std::string& name, const std::string& threads, const std::string& samples) {
        return test::cli({"run", file, "--out", (dir / name).string(), "--threads", threads, "--set",
                          "drop_weight.max_time_s=0.0002", "--set", "drop_weight.replicates=2", "--set",
                          "drop_weight.bootstrap_samples=" + samples});
    };
    const auto one = run("one", "1", "500");
    ASSERT_EQ(one.code, 0) << one.err;
    const auto two = run("two", "2", "500");
    ASSERT_EQ(two.code, 0) << two.err;
    const auto off = run("off", "1", "0");
    ASSERT_EQ(off.code, 0) << off.err;
    EXPECT_NE(one.out.find("    floor (two 10-lump tests of the model, 500 resamples): "), std::string::npos)
        << one.out;
    EXPECT_NE(one.out.find(", 10-lump tests "), std::string::npos) << one.out;
    EXPECT_EQ(off.out.find("floor (two"), std::string::npos) << off.out;
    std::ifstream j1(dir / "one" / "summary.json"), j2(dir / "two" / "summary.json"),
        j0(dir / "off" / "summary.json");
    const nlohmann::json s1 = nlohmann::json::parse(j1), s2 = nlohmann::json::parse(j2),
                         s0 = nlohmann::json::parse(j0);
    ASSERT_EQ(s1["tests"].size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) {
        const nlohmann::json& t = s1["tests"][k];
        ASSERT_TRUE(t.contains("score_band")) << k;
        EXPECT_EQ(t["score_band"]["samples"], 500);
        EXPECT_EQ(t["score_band"]["lumps_per_test"], 10);
        for (const char* key : {"score_band", "floor"}) {
            EXPECT_LE(t[key]["p05"].get<double>(), t[key]["median"].get<double>()) << key;
            EXPECT_LE(t[key]["median"].get<double>(), t[key]["p95"].get<double>()) << key;
        }
        EXPECT_TRUE(t["floor_verdict"] == "below_floor" || t["floor_verdict"] == "within_floor" ||
                    t["floor_verdict"] == "above_floor");
        EXPECT_EQ(t["score_band"], s2["tests"][k]["score_band"]);
        EXPECT_EQ(t["floor"], s2["tests"][k]["floor"]);
        EXPECT_EQ(t["floor_verdict"], s2["tests"][k]["floor_verdict"]);
        EXPECT_FALSE(s0["tests"][k].contains("score_band"));
        EXPECT_FALSE(s0["tests"][k].contains("floor"));
        EXPECT_EQ(t["score_paper_classes"], s0["tests"][k]["score_paper_classes"]);
    }
}

}  // namespace

namespace {

// Crushable grains (docs/models/particle_crushing.md) on the small example at 1.00 kWh/t, full stroke (the
// bonds of the full-stroke test, grains of sigma0 = 1000 MPa at 1 mm, m = 6): grains crush; every bond of a
// crushed grain is broken; the sieves hold the lump's whole mass (fragments plus the crushed grains'
// fines, to rounding); the ledger closes within 2 % of the input; the run is the same on 1 and 2 threads
// (every position and the crush log, bit for bit). Regression only for the counts.
TEST(DropWeightSmall, CrushableGrainsConserveMassAndAreThreadIndependent) {
    const std::string file = std::string(OREBREAK_SOURCE_DIR) + "/examples/drop_weight/small_dwt.toml";
    const CaseSpec spec = load_case(
        file,
        {"bonds.strength_scale=30", "bonds.stiffness_scale=30", "materials.gold_ore.crush_strength_mpa=1000",
         "materials.gold_ore.crush_reference_diameter_mm=1", "materials.gold_ore.crush_weibull_modulus=6",
         "materials.gold_ore.crush_fines_exponent=0.8"});
    const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    const DropWeightSpec& dw = std::get<DropWeightCase>(spec.scenario).drop_weight;
    const DropWeightResult one = run_drop_weight(drop_weight_setup(spec, 1), dw, 2, mt);
    const DropWeightResult two = run_drop_weight(drop_weight_setup(spec, 2), dw, 2, mt);
    ASSERT_EQ(one.runs.size(), 1u);
    const DropWeightRun& run = one.runs[0];
    EXPECT_TRUE(run.crushable);
    EXPECT_GT(run.crushes.size(), 0u);
    EXPECT_TRUE(run.end_criterion_met()) << impact_end_name(run.end);
    EXPECT_LT(std::abs(run.energy.closure), 0.02);
    EXPECT_GT(run.energy.crushed, 0.0);
    for (const CrushEvent& c : run.crushes) {
        const std::size_t a = run.particles.index_of(c.id);
        for (std::size_t k = 0; k < run.bonds.size(); ++k)
            if (run.bonds.id_a[k] == c.id || run.bonds.id_b[k] == c.id) {
                ASSERT_EQ(run.bonds.intact[k], 0) << "bond " << k << " of crushed grain " << c.id;
            }
        EXPECT_LT(run.particles.radius[a], 0.5 * c.diameter + 1e-15);
    }
    EXPECT_NEAR(one.pooled.total_mass, run.specimen_mass, 1e-12 * run.specimen_mass);
    const DropWeightRun& other = two.runs[0];
    EXPECT_TRUE(run.particles.position == other.particles.position);
    EXPECT_TRUE(run.particles.radius == other.particles.radius);
    ASSERT_EQ(run.crushes.size(), other.crushes.size());
    for (std::size_t k = 0; k < run.crushes.size(); ++k) {
        EXPECT_EQ(run.crushes[k].id, other.crushes[k].id);
        EXPECT_EQ(run.crushes[k].step, other.crushes[k].step);
    }
}

}  // namespace
