// Checkpoint / restart of `orebreak run` (drop_weight) and interruption by signals, end to end.
//
// What is verified: a run stopped at a step chosen by a seeded random draw (and stopped again after the
// resume), then resumed to the end, leaves the same outputs as the uninterrupted run, byte for byte:
// summary.json (with each replicate's final-state hash; only the wall-time values, which measure the
// machine, are left out), psd.csv, the fragment CSVs, the ParaView frames and collections, the resolved
// case. Reference: the uninterrupted run at the same thread count. Tolerance: none (a resumed run must be
// bit-identical). Also: resuming from the previous checkpoint when the newest is damaged, damaged /
// truncated / mismatched checkpoints (exit code 2, a message naming the problem, never a crash), and
// SIGTERM on the real executable (exit code 143, status "interrupted", then resume).
#include "core/error.hpp"
#include "core/rng.hpp"
#include "io/checkpoint.hpp"
#include "support/cli_runner.hpp"
#include "support/process_runner.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

using namespace ob;
namespace fs = std::filesystem;

namespace {

const std::string small_case = std::string(OREBREAK_SOURCE_DIR) + "/examples/drop_weight/small_dwt.toml";

/// The small example shortened to seconds: two energies x two replicates of 0.45 ms impacts (the hammer
/// starts touching, so bonds break within it), frames of both lumps every 0.15 ms, a checkpoint every 400
/// steps, the lumps one at a time (so a checkpoint holds the impact in progress).
std::vector<std::string> short_case(int threads) {
    return {"--threads",
            std::to_string(threads),
            "--set",
            "drop_weight.lumps_at_once=1",
            "--set",
            "drop_weight.frame_replicates=2",
            "--set",
            "drop_weight.max_time_s=0.00045",
            "--set",
            "drop_weight.replicates=2",
            "--set",
            "drop_weight.start_gap_mm=0",
            "--set",
            "drop_weight.frame_interval_s=0.00015",
            "--set",
            "drop_weight.tests=[{ecs_kwh_t = 1.00, hammer_mass_kg = 49.91}, "
            "{ecs_kwh_t = 0.25, hammer_mass_kg = 14.95}]",
            "--set",
            "checkpoint.every_steps=400"};
}

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

/// Every output file of a run directory (relative path -> bytes), without the files that are about the
/// process rather than the result (status.json, checkpoints, the gnuplot image) and without the
/// wall-time values in summary.json.
std::map<std::string, std::string> outputs(const fs::path& dir) {
    std::map<std::string, std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        if (!e.is_regular_file()) continue;
        const std::string rel = fs::relative(e.path(), dir).string();
        if (rel == "status.json" || rel.rfind("checkpoint", 0) == 0 || rel == "psd_plot.png") continue;
        std::string text = slurp(e.path());
        if (rel == "summary.json") {
            std::string kept;
            std::istringstream in(text);
            for (std::string l; std::getline(in, l);)
                if (l.find("\"wall_time_s\"") == std::string::npos) kept += l + "\n";
            text = kept;
        }
        out[rel] = text;
    }
    return out;
}

/// B's outputs are A's, byte for byte; `expected` are some of the files that must be among them.
void expect_same_outputs(const fs::path& a, const fs::path& b, const std::vector<std::string>& expected) {
    const auto oa = outputs(a), ob_ = outputs(b);
    std::vector<std::string> names_a, names_b;
    for (const auto& [k, v] : oa) names_a.push_back(k);
    for (const auto& [k, v] : ob_) names_b.push_back(k);
    ASSERT_EQ(names_a, names_b) << "the resumed run wrote other files";
    for (const auto& [k, v] : oa) EXPECT_TRUE(v == ob_.at(k)) << k << " differs from the uninterrupted run's";
    for (const std::string& f : expected) EXPECT_EQ(oa.count(f), 1u) << f << " is missing";
}

const std::vector<std::string> short_case_files{"summary.json",
                                                "psd.csv",
                                                "config.resolved.toml",
                                                "E1.00/fragments_r1.csv",
                                                "E0.25/fragments_r0.csv",
                                                "E0.25/drop_weight_r1.pvd",
                                                "E0.25/frames/r1_00003.vtu",
                                                "E0.25/frames/r1_00003_hammer.vtu",
                                                "E0.25/hammer_r1.csv"};

std::string status_of(const fs::path& dir) {
    return nlohmann::json::parse(slurp(dir / "status.json"))["status"].get<std::string>();
}

std::uint64_t total_steps(const fs::path& dir) {
    const nlohmann::json j = nlohmann::json::parse(slurp(dir / "summary.json"));
    std::uint64_t n = 0;
    for (const auto& t : j["tests"])
        for (const auto& r : t["replicates"]) n += r["steps"].get<std::uint64_t>();
    return n;
}

fs::path fresh(const std::string& name) {
    const fs::path d = test::temp_dir(name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

class CheckpointResume : public ::testing::TestWithParam<int> {};

// Run A straight through; run B stopped at step k1, resumed and stopped again at k2, resumed to the end
// (k1 < k2 drawn with a fixed seed per thread count, printed). B's outputs must be A's, byte for byte.
// With one thread also run C: stopped at k1, its newest checkpoint damaged, resumed from the previous
// one (the note says so), and again A's outputs.
TEST_P(CheckpointResume, StoppedAtRandomStepsAndResumedIsBitIdentical) {
    const int threads = GetParam();
    const fs::path root = fresh("orebreak_ckpt_resume_t" + std::to_string(threads));
    const fs::path a = root / "A", b = root / "B", c = root / "C";
    const auto ra = test::cli(concat({"run", small_case, "--out", a.string()}, short_case(threads)));
    ASSERT_EQ(ra.code, 0) << ra.err;
    const std::uint64_t total = total_steps(a);
    ASSERT_GT(total, 100u);
    const nlohmann::json sa = nlohmann::json::parse(slurp(a / "summary.json"));
    EXPECT_GT(sa["tests"][0]["replicates"][0]["bonds_broken"]["total"].get<int>(), 0)
        << "no bond broke: a weak test";

    Rng rng(20251213u + static_cast<std::uint64_t>(threads));
    const std::uint64_t k1 = 1 + rng.next() % (total / 2);
    const std::uint64_t k2 = k1 + 1 + rng.next() % (total - k1 - 2);
    std::cout << "threads " << threads << ": stopping at steps " << k1 << " and " << k2 << " of " << total
              << "\n";

    const auto b1 =
        test::cli(concat({"run", small_case, "--out", b.string(), "--stop-after-steps", std::to_string(k1)},
                         short_case(threads)));
    ASSERT_EQ(b1.code, 75) << b1.err;
    EXPECT_NE(b1.err.find("orebreak run --resume " + b.string()), std::string::npos) << b1.err;
    EXPECT_EQ(status_of(b), "interrupted");
    EXPECT_TRUE(fs::exists(b / checkpoint_file));
    EXPECT_FALSE(fs::exists(b / "summary.json"));
    const auto fresh_run = test::cli(concat({"run", small_case, "--out", b.string()}, short_case(threads)));
    EXPECT_EQ(fresh_run.code, 2) << "an interrupted run's directory is not taken over by a new run";
    EXPECT_NE(fresh_run.err.find("orebreak run --resume " + b.string()), std::string::npos) << fresh_run.err;
    const auto b2 = test::cli({"run", "--resume", b.string(), "--threads", std::to_string(threads),
                               "--stop-after-steps", std::to_string(k2)});
    ASSERT_EQ(b2.code, 75) << b2.err;
    EXPECT_NE(b2.out.find("resuming " + b.string() + " at step " + std::to_string(k1)), std::string::npos)
        << b2.out;
    const auto b3 = test::cli({"run", "--resume", b.string(), "--threads", std::to_string(threads)});
    ASSERT_EQ(b3.code, 0) << b3.err;
    EXPECT_EQ(status_of(b), "complete");
    EXPECT_FALSE(fs::exists(b / checkpoint_file)) << "a complete run removes its checkpoints";
    EXPECT_EQ(nlohmann::json::parse(slurp(b / "status.json"))["resumed"].get<int>(), 2);
    expect_same_outputs(a, b, short_case_files);

    if (threads != 1) return;
    const std::uint64_t kc = std::max<std::uint64_t>(k1, 1200);  // past a few periodic checkpoints
    const auto c1 =
        test::cli(concat({"run", small_case, "--out", c.string(), "--stop-after-steps", std::to_string(kc)},
                         short_case(threads)));
    ASSERT_EQ(c1.code, 75) << c1.err;
    ASSERT_TRUE(fs::exists(c / checkpoint_prev_file));
    {
        std::string bytes = slurp(c / checkpoint_file);
        bytes[bytes.size() / 2] ^= 0x20;
        std::ofstream(c / checkpoint_file, std::ios::binary) << bytes;
    }
    const auto c2 = test::cli({"run", "--resume", c.string(), "--threads", "1"});
    ASSERT_EQ(c2.code, 0) << c2.err;
    EXPECT_NE(c2.err.find("resuming from the previous checkpoint"), std::string::npos) << c2.err;
    EXPECT_NE(c2.err.find("checksum"), std::string::npos) << c2.err;
    expect_same_outputs(a, c, short_case_files);
}

INSTANTIATE_TEST_SUITE_P(Threads, CheckpointResume, ::testing::Values(1, 2));

// Lumps side by side (two single-thread lumps at once on two threads): a checkpoint holds the finished
// lumps only, and a resumed run starts the unfinished ones again from their seeds. Run A straight through,
// run B stopped in the first test's lumps and again in the second's, resumed to the end: B's outputs are
// A's, byte for byte (each lump is a function of its seed alone, whatever ran beside it).
TEST(CheckpointResume, LumpsSideBySideResumeFromTheirFinishedLumps) {
    const fs::path root = fresh("orebreak_ckpt_side_by_side");
    const fs::path a = root / "A", b = root / "B";
    std::vector<std::string> side = short_case(2);
    side.erase(side.begin() + 2, side.begin() + 4);  // not one at a time
    const auto ra = test::cli(concat({"run", small_case, "--out", a.string()}, side));
    ASSERT_EQ(ra.code, 0) << ra.err;
    const nlohmann::json sa = nlohmann::json::parse(slurp(a / "summary.json"));
    const std::uint64_t first_test = sa["tests"][0]["replicates"][0]["steps"].get<std::uint64_t>() +
                                     sa["tests"][0]["replicates"][1]["steps"].get<std::uint64_t>();
    const auto b1 = test::cli(
        concat({"run", small_case, "--out", b.string(), "--stop-after-steps", std::to_string(first_test / 2)},
               side));
    ASSERT_EQ(b1.code, 75) << b1.err;
    EXPECT_EQ(status_of(b), "interrupted");
    const auto b2 = test::cli({"run", "--resume", b.string(), "--threads", "2", "--stop-after-steps",
                               std::to_string(first_test + first_test / 4)});
    ASSERT_EQ(b2.code, 75) << b2.err;
    const auto b3 = test::cli({"run", "--resume", b.string(), "--threads", "2"});
    ASSERT_EQ(b3.code, 0) << b3.err;
    EXPECT_EQ(status_of(b), "complete");
    expect_same_outputs(a, b, {"summary.json", "psd.csv", "E1.00/fragments_r1.csv", "E0.25/hammer_r1.csv"});
}

// Crushable grains (docs/models/particle_crushing.md) keep their state through a checkpoint: the short case
// with grains weak enough (sigma0 = 5 MPa at 1 mm: the example's bonds are Table 3's, soft) to crush within
// its impacts, stopped half way and resumed: A's outputs, byte for byte, with crushes among them.
TEST(CheckpointResume, CrushedGrainsResumeBitIdentical) {
    const fs::path root = fresh("orebreak_ckpt_crush");
    const fs::path a = root / "A", b = root / "B";
    const std::vector<std::string> crush =
        concat(short_case(1), {"--set", "materials.gold_ore.crush_strength_mpa=5", "--set",
                               "materials.gold_ore.crush_reference_diameter_mm=1", "--set",
                               "materials.gold_ore.crush_weibull_modulus=6"});
    const auto ra = test::cli(concat({"run", small_case, "--out", a.string()}, crush));
    ASSERT_EQ(ra.code, 0) << ra.err;
    const nlohmann::json sa = nlohmann::json::parse(slurp(a / "summary.json"));
    EXPECT_GT(sa["tests"][0]["replicates"][0]["crushing"]["crushes"].get<int>(), 0) << "nothing crushed";
    // The fragments file marks each crushed grain (its one-particle fragment) with its first diameter.
    {
        std::istringstream csv(slurp(a / "E1.00/fragments_r1.csv"));
        std::string line;
        std::getline(csv, line);
        ASSERT_TRUE(line.ends_with(",crushed_diameter_m")) << line;
        int marked = 0;
        while (std::getline(csv, line)) {
            const double d = std::stod(line.substr(line.rfind(',') + 1));
            if (d == 0.0) continue;
            ++marked;
            EXPECT_EQ(line.substr(line.find(',') + 1, 2), "1,") << "a crushed grain is a single particle";
            EXPECT_TRUE(d == 1e-3 || d == 2e-3 || d == 3e-3) << "not a basic diameter: " << line;
        }
        int checked = 0;
        for (const auto& t : sa["tests"])
            if (t["label"] == "1.00" && ++checked)
                EXPECT_EQ(marked, t["replicates"][1]["crushing"]["particles_crushed"].get<int>());
        EXPECT_EQ(checked, 1);
        EXPECT_GT(marked, 0);
    }
    const auto b1 = test::cli(concat(
        {"run", small_case, "--out", b.string(), "--stop-after-steps", std::to_string(total_steps(a) / 3)},
        crush));
    ASSERT_EQ(b1.code, 75) << b1.err;
    const auto b2 = test::cli({"run", "--resume", b.string(), "--threads", "1"});
    ASSERT_EQ(b2.code, 0) << b2.err;
    expect_same_outputs(a, b, {"summary.json", "psd.csv", "E1.00/fragments_r1.csv"});
}

// The spectral bond step (time.bond_step = "spectral") with bonds stiff enough that it governs: the set-up
// network's omega_max^2 travels in the checkpoint (without it the running checks would fall back to
// Gershgorin's shorter step), so a stopped and resumed run is the straight one, byte for byte.
TEST(CheckpointResume, SpectralBondStepResumesBitIdentical) {
    const fs::path root = fresh("orebreak_ckpt_spectral");
    const fs::path a = root / "A", b = root / "B";
    const std::vector<std::string> spectral =
        concat(short_case(1), {"--set", "time.bond_step=\"spectral\"", "--set", "bonds.stiffness_scale=1e6",
                               "--set", "bonds.strength_scale=6000"});
    const auto ra = test::cli(concat({"run", small_case, "--out", a.string()}, spectral));
    ASSERT_EQ(ra.code, 0) << ra.err;
    const auto b1 = test::cli(concat({"run", small_case, "--out", b.string(), "--stop-after-steps",
                                      std::to_string(total_steps(a) * 3 / 4)},
                                     spectral));
    ASSERT_EQ(b1.code, 75) << b1.err;
    const auto b2 = test::cli({"run", "--resume", b.string(), "--threads", "1"});
    ASSERT_EQ(b2.code, 0) << b2.err;
    expect_same_outputs(a, b,
                        {"summary.json", "psd.csv", "E1.00/fragments_r1.csv", "E0.25/fragments_r1.csv"});
}

/// A stopped run of the short case, one replicate of one energy at 0.2 ms (two impacts' worth of
/// records: the first finished, the second in progress).
fs::path stopped_run(const std::string& name, const std::string& case_file = small_case) {
    const fs::path dir = fresh(name) / "run";
    const auto r =
        test::cli({"run", case_file, "--out", dir.string(), "--threads", "1", "--stop-after-steps", "2000",
                   "--set", "drop_weight.max_time_s=0.0002", "--set", "drop_weight.start_gap_mm=0"});
    EXPECT_EQ(r.code, 75) << r.err;
    return dir;
}

// Damaged checkpoints: each gives exit code 2 and a message naming the problem, and leaves the directory
// resumable once the damage is undone. Reference: the format's checks (io/checkpoint.hpp).
TEST(Checkpoint, DamagedTruncatedOrMismatchedCheckpointsAreBadInput) {
    const fs::path dir = stopped_run("orebreak_ckpt_damaged");
    const fs::path now = dir / checkpoint_file, prev = dir / checkpoint_prev_file;
    ASSERT_TRUE(fs::exists(now));
    ASSERT_TRUE(fs::exists(dir / checkpoint_runs_dir / "t0_r0.bin"));
    const std::string good = slurp(now);
    fs::remove(prev);  // so that each damage below is the only candidate
    auto resume_with = [&](const std::string& bytes, const std::string& expected) {
        std::ofstream(now, std::ios::binary | std::ios::trunc) << bytes;
        const auto r =
            test::cli({"run", "--resume", dir.string(), "--threads", "1", "--stop-after-steps", "2001"});
        EXPECT_EQ(r.code, 2) << expected << ": " << r.err;
        EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(now.string()), std::string::npos) << "the message names the file: " << r.err;
    };
    resume_with(good.substr(0, 20), "truncated checkpoint (the header is incomplete)");
    resume_with(good.substr(0, good.size() - 1000), "truncated checkpoint");
    resume_with("not a checkpoint at all, just text", "not an orebreak checkpoint");
    std::string flipped = good;
    flipped[good.size() - 500] ^= 1;
    resume_with(flipped, "the checksum does not match");
    std::string version = good;
    const std::uint32_t v99 = 99;
    std::memcpy(version.data() + 8, &v99, 4);
    resume_with(version, "checkpoint format version 99");
    std::string kind = good;
    const std::uint32_t k2 = 2;
    std::memcpy(kind.data() + 12, &k2, 4);
    resume_with(kind, "another kind");
    std::string tail = good + "x";
    resume_with(tail, "bytes after the payload");

    // A finished impact's record that is not the one the checkpoint refers to.
    std::ofstream(now, std::ios::binary | std::ios::trunc) << good;
    const fs::path rec = dir / checkpoint_runs_dir / "t0_r0.bin";
    const std::string rec_good = slurp(rec);
    std::string rec_bad = rec_good;
    rec_bad[rec_bad.size() / 2] ^= 4;
    std::ofstream(rec, std::ios::binary | std::ios::trunc) << rec_bad;
    auto r = test::cli({"run", "--resume", dir.string(), "--threads", "1", "--stop-after-steps", "2001"});
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("its checksum differs"), std::string::npos) << r.err;
    std::ofstream(rec, std::ios::binary | std::ios::trunc) << rec_good;

    // No checkpoint at all.
    fs::remove(now);
    r = test::cli({"run", "--resume", dir.string()});
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("no usable checkpoint"), std::string::npos) << r.err;

    // Undamaged again: resumes and stops at the next step.
    std::ofstream(now, std::ios::binary | std::ios::trunc) << good;
    r = test::cli({"run", "--resume", dir.string(), "--threads", "1", "--stop-after-steps", "2001"});
    EXPECT_EQ(r.code, 75) << r.err;

    // Usage errors.
    r = test::cli({"run", small_case, "--resume", dir.string()});
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("--resume"), std::string::npos) << r.err;
    r = test::cli({"run", "--resume", (dir / "nowhere").string()});
    EXPECT_EQ(r.code, 2);
    r = test::cli({"run"});
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("a case file (or --resume DIR) is required"), std::string::npos) << r.err;
}

// Every truncation of a real checkpoint's payload (with a header that vouches for it) is refused with
// InputError by the payload parser: lengths are checked against what is left, never trusted.
TEST(Checkpoint, EveryTruncatedPayloadIsRefusedNotACrash) {
    const fs::path dir = stopped_run("orebreak_ckpt_truncated");
    const std::string good = slurp(dir / checkpoint_file);
    ASSERT_NO_THROW(decode_checkpoint(good, "good"));
    const std::string payload = good.substr(32);
    int refused = 0;
    for (std::size_t cut = 0; cut < payload.size(); cut += 1 + cut / 3) {
        const std::string p = payload.substr(0, cut);
        std::string bytes = good.substr(0, 16);
        const std::uint64_t size = p.size(), sum = fnv1a64(p);
        bytes.append(reinterpret_cast<const char*>(&size), 8);
        bytes.append(reinterpret_cast<const char*>(&sum), 8);
        bytes += p;
        try {
            decode_checkpoint(bytes, "cut");
            ADD_FAILURE() << "a payload cut at " << cut << " was accepted";
        } catch (const InputError& e) {
            ++refused;
            EXPECT_NE(std::string(e.what()).find("corrupt checkpoint"), std::string::npos) << e.what();
        }
    }
    EXPECT_GT(refused, 20);
}

// A data file the case reads changed between the stop and the resume: the run cannot continue bit for
// bit, so it is refused (exit code 2) naming the reason.
TEST(Checkpoint, ResumeRefusesAChangedDataFile) {
    const fs::path root = fresh("orebreak_ckpt_changed");
    const std::string shared = OREBREAK_SHARED_DIR;
    fs::copy_file(shared + "/data/dwt_gold_ore_table2.csv", root / "measured.csv");
    std::string text = test::edited(small_case, "../../../shared/data/bond_parameters_table3.csv",
                                    shared + "/data/bond_parameters_table3.csv");
    const std::string paper = "../../../shared/data/paper_simulated_psd_table6.csv";
    text.replace(text.find(paper), paper.size(), shared + "/data/paper_simulated_psd_table6.csv");
    const auto pos = text.find("../../../shared/data/dwt_gold_ore_table2.csv");
    ASSERT_NE(pos, std::string::npos);
    text.replace(pos, std::strlen("../../../shared/data/dwt_gold_ore_table2.csv"),
                 (root / "measured.csv").string());
    std::ofstream(root / "case.toml") << text;
    const fs::path dir = stopped_run("orebreak_ckpt_changed_run", (root / "case.toml").string());
    std::ofstream(root / "measured.csv", std::ios::app) << "\n";
    const auto r = test::cli({"run", "--resume", dir.string()});
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("no longer resolves as it did"), std::string::npos) << r.err;
}

// [checkpoint] is checked like every table: unknown keys list the valid ones; other scenarios refuse it.
TEST(Checkpoint, CheckpointTableIsValidated) {
    auto r = test::cli({"check", small_case, "--set", "checkpoint.every_step=5"});
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("every_steps"), std::string::npos) << r.err;
    r = test::cli({"check", small_case, "--set", "checkpoint.every_wall_s=-1"});
    EXPECT_EQ(r.code, 2);
    const std::string impact = std::string(OREBREAK_SOURCE_DIR) + "/examples/chung_ooi/test1_glass.toml";
    r = test::cli({"check", impact, "--set", "checkpoint.every_steps=5"});
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("drop_weight"), std::string::npos) << r.err;
}

// SIGTERM to the real executable mid-run: it finishes the step, writes a checkpoint, marks the directory
// "interrupted", says how to resume and exits with 143; the resumed run then equals the uninterrupted one.
TEST(Checkpoint, SigtermStopsWithACheckpointAndTheResumeIsBitIdentical) {
    const fs::path root = fresh("orebreak_ckpt_sigterm");
    const fs::path a = root / "A", b = root / "B";
    // A periodic checkpoint at step 1,000 of the impact's ~25,000 shows the run is under way; the signal
    // goes right after it, so the run is always interrupted mid-impact, however fast the machine.
    const std::vector<std::string> args = {
        "--threads", "1",
        "--set",     "drop_weight.max_time_s=0.003",
        "--set",     "drop_weight.start_gap_mm=0",
        "--set",     "checkpoint.every_steps=1000",
        "--set",     "drop_weight.tests=[{ecs_kwh_t = 1.00, hammer_mass_kg = 49.91}]"};
    const auto ra = test::cli(concat({"run", small_case, "--out", a.string()}, args));
    ASSERT_EQ(ra.code, 0) << ra.err;

    test::ChildProcess child =
        test::start_process(OREBREAK_BINARY, concat({"run", small_case, "--out", b.string()}, args));
    for (int i = 0; i < 12000 && !fs::exists(b / checkpoint_file); ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ASSERT_TRUE(fs::exists(b / checkpoint_file)) << "no periodic checkpoint within 60 s";
    ::kill(child.pid, SIGTERM);
    const test::ProcessResult rb = test::wait_process(child, 120.0);
    ASSERT_EQ(rb.code, 143) << "the run was not interrupted: " << rb.err;
    EXPECT_NE(rb.err.find("interrupted by SIGTERM"), std::string::npos) << rb.err;
    EXPECT_NE(rb.err.find("orebreak run --resume " + b.string()), std::string::npos) << rb.err;
    EXPECT_EQ(status_of(b), "interrupted");
    EXPECT_EQ(nlohmann::json::parse(slurp(b / "status.json"))["exit_code"].get<int>(), 143);

    const auto rr =
        test::run_process(OREBREAK_BINARY, {"run", "--resume", b.string(), "--threads", "1"}, 300.0);
    ASSERT_EQ(rr.code, 0) << rr.err;
    expect_same_outputs(a, b, {"summary.json", "psd.csv", "E1.00/fragments_r0.csv"});
}

}  // namespace
