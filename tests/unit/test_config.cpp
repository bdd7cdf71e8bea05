// Config layer and CLI contract: bad input never crashes; each case gives exit code 2 and a message
// naming the file, line and key (issue contract; verification.md §6 IN-1..n). --set overrides use
// the same validation as the file.
#include "cli/cli.hpp"
#include "io/case_config.hpp"
#include "io/config_names.hpp"
#include "io/config_reader.hpp"
#include "integrate/time_step.hpp"
#include "physics/material.hpp"
#include "scenario/impact.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/cli_runner.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace ob;
using namespace ob::test;

namespace {

std::string example(const std::string& name) {
    return std::string(OREBREAK_SOURCE_DIR) + "/examples/" + name;
}

std::string temp_case(const std::string& name, const std::string& text) {
    const auto dir = ob::test::temp_dir("orebreak_test_config");
    std::filesystem::create_directories(dir);
    const auto path = dir / name;
    std::ofstream(path) << text;
    return path.string();
}

/// Replaces the first occurrence of `from` in the glass example with `to`.
std::string glass_with(const std::string& from, const std::string& to) {
    std::string text = read_text(example("chung_ooi/test1_glass.toml"));
    const auto pos = text.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    text.replace(pos, from.size(), to);
    return text;
}

struct BadCase {
    const char* name;
    const char* from;
    const char* to;
    const char* key;      // must appear in the message
    const char* message;  // must appear in the message
};

class BadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInput, ExitCode2NamingFileLineAndKey) {
    const BadCase c = GetParam();
    const std::string path = temp_case(std::string(c.name) + ".toml", glass_with(c.from, c.to));
    for (const char* sub : {"run", "check"}) {
        std::vector<std::string> args{sub, path};
        if (std::string(sub) == "run")
            args.insert(args.end(), {"--out", ob::test::temp_dir("orebreak_bad").string()});
        const CliResult r = cli(args);
        EXPECT_EQ(r.code, 2) << r.err;
        EXPECT_NE(r.err.find(path + ":"), std::string::npos) << r.err;  // file:line
        EXPECT_NE(r.err.find(c.key), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    }
}

INSTANTIATE_TEST_SUITE_P(
    Table, BadInput,
    ::testing::Values(
        BadCase{"unknown_key", "friction = 0.35", "friction = 0.35\nfriktion = 0.3", "materials[0].friktion",
                "unknown key"},
        BadCase{"unknown_key_lists_valid", "steps_per_contact = 100", "step_per_contact = 100",
                "time.step_per_contact", "steps_per_contact"},
        BadCase{"wrong_type", "radius_m = 0.010", "radius_m = \"ten\"", "impact.projectile.radius_m",
                "expected a number"},
        BadCase{"radius_zero", "radius_m = 0.010", "radius_m = 0.0", "impact.projectile.radius_m",
                "positive"},
        BadCase{"radius_negative", "radius_m = 0.010", "radius_m = -0.01", "impact.projectile.radius_m",
                "positive"},
        BadCase{"youngs_zero", "youngs_modulus_pa = 4.8e10", "youngs_modulus_pa = 0",
                "materials[0].youngs_modulus_pa", "positive"},
        BadCase{"youngs_negative", "youngs_modulus_pa = 4.8e10", "youngs_modulus_pa = -4.8e10",
                "materials[0].youngs_modulus_pa", "positive"},
        BadCase{"poisson_high", "poisson_ratio = 0.20", "poisson_ratio = 0.5", "materials[0].poisson_ratio",
                "(-1, 0.5)"},
        BadCase{"poisson_low", "poisson_ratio = 0.20", "poisson_ratio = -1.0", "materials[0].poisson_ratio",
                "(-1, 0.5)"},
        BadCase{"restitution_zero", "restitution = 1.0", "restitution = 0.0", "materials[0].restitution",
                "(0, 1]"},
        BadCase{"restitution_high", "restitution = 1.0", "restitution = 1.2", "materials[0].restitution",
                "(0, 1]"},
        BadCase{"nan", "density_kg_m3 = 2800.0", "density_kg_m3 = nan", "materials[0].density_kg_m3",
                "finite"},
        BadCase{"overlap_at_start", "target = \"sphere\"", "target = \"sphere\"\ngap_m = -1e-4",
                "impact.gap_m", "overlap"},
        BadCase{"dt_above_stable", "dt_s = \"auto\"", "dt_s = 1e-5", "time.dt_s", "above the stable step"},
        BadCase{"unknown_material", "material = \"glass\"", "material = \"glas\"",
                "impact.projectile.material", "unknown material"},
        BadCase{"unknown_scenario", "scenario = \"impact\"", "scenario = \"impakt\"", "scenario",
                "is not one of"},
        BadCase{"missing_section", "[impact.target_sphere]", "[impact.target_ball]", "impact.target_sphere",
                "missing"},
        BadCase{"syntax_error", "radius_m = 0.010", "radius_m = = 0.010", "", "TOML syntax error"}));

TEST(Config, ValidCaseChecksAndPrintsCriteria) {
    const CliResult r = cli({"check", example("chung_ooi/test1_glass.toml")});
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("rayleigh"), std::string::npos);
    EXPECT_NE(r.out.find("hertz_contact"), std::string::npos);
    EXPECT_NE(r.out.find("chosen step"), std::string::npos);
}

// A case with law = "linear_spring" checks (its step criterion is the law's: linear_contact, no Rayleigh),
// runs, and its config.resolved.toml names the law with its parameters and reads back to the same law.
// Reference: the example's values. Exact.
TEST(Config, LinearSpringCaseChecksRunsAndResolvesAgain) {
    const std::string f = example("contact_laws/linear_spring_binary.toml");
    const CliResult c = cli({"check", f});
    EXPECT_EQ(c.code, 0) << c.err;
    EXPECT_NE(c.out.find("linear_contact"), std::string::npos) << c.out;
    EXPECT_EQ(c.out.find("name = 'rayleigh'"), std::string::npos) << c.out;  // not among the criteria
    const auto out = ob::test::temp_dir("orebreak_linear_spring_run");
    std::filesystem::remove_all(out);
    const CliResult r = cli({"run", f, "--out", out.string()});
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string resolved = (out / "config.resolved.toml").string();
    const CaseSpec again = read_case(parse_toml_text(read_text(resolved), resolved), resolved);
    ASSERT_TRUE(std::holds_alternative<LinearSpring>(again.contact));
    EXPECT_EQ(std::get<LinearSpring>(again.contact).normal_stiffness, 1.0e7);
    EXPECT_EQ(std::get<LinearSpring>(again.contact).tangential_stiffness_ratio, 0.2857142857142857);
    std::filesystem::remove_all(out);
}

// bonds.law: "parallel_bond" when absent or given, written back to config.resolved.toml; another name is
// an input error listing the valid ones (the malformed-input table holds its file:line).
TEST(Config, BondLawKeyIsReadAndWrittenBack) {
    const std::string f = example("drop_weight/small_dwt.toml");
    const CaseSpec s = load_case(f, {"bonds.law=\"parallel_bond\""});
    EXPECT_EQ(kind_of(s.bond_law), BondLawKind::parallel_bond);
    std::ostringstream text;
    text << resolved_case_table(s, TimeStepReport{}, 0.0) << "\n";
    EXPECT_NE(text.str().find("law = 'parallel_bond'"), std::string::npos) << text.str();
    try {
        load_case(f, {"bonds.law=\"hertz_mindlin\""});
        ADD_FAILURE() << "an unknown bond law was accepted";
    } catch (const InputError& e) {
        EXPECT_EQ(e.key(), "bonds.law");
        EXPECT_NE(std::string(e.what()).find("\"parallel_bond\""), std::string::npos) << e.what();
    }
}

// time.bond_step is read (default "gershgorin"), written back to the resolved case, and "spectral" puts the
// bond_spectral criterion in `check`'s report in place of Gershgorin's two.
TEST(Config, BondStepKeyIsReadWrittenBackAndReported) {
    const std::string f = example("drop_weight/small_dwt.toml");
    EXPECT_EQ(load_case(f, {}).time.criteria.bond_step, BondStepMethod::gershgorin);
    const CaseSpec s = load_case(f, {"time.bond_step=\"spectral\""});
    EXPECT_EQ(s.time.criteria.bond_step, BondStepMethod::spectral);
    std::ostringstream text;
    text << resolved_case_table(s, TimeStepReport{}, 0.0) << "\n";
    EXPECT_NE(text.str().find("bond_step = 'spectral'"), std::string::npos) << text.str();
    const CliResult r = cli({"check", f, "--set", "time.bond_step=\"spectral\""});
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("bond_spectral"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("bond_rotational"), std::string::npos) << r.out;
}

TEST(Config, SetOverridesAreValidatedLikeTheFile) {
    const std::string f = example("chung_ooi/test1_glass.toml");
    const CaseSpec s = load_case(f, {"impact.projectile.radius_m=0.02", "materials.0.restitution=0.5"});
    EXPECT_EQ(std::get<ImpactCase>(s.scenario).impact.projectile.radius, 0.02);
    EXPECT_EQ(*s.materials[0].restitution, 0.5);
    const CliResult bad = cli({"check", f, "--set", "impact.projectile.radius_m=-1"});
    EXPECT_EQ(bad.code, 2);
    EXPECT_NE(bad.err.find("--set"), std::string::npos) << bad.err;
    EXPECT_NE(bad.err.find("impact.projectile.radius_m"), std::string::npos) << bad.err;
    const CliResult unknown = cli({"check", f, "--set", "time.bogus=1"});
    EXPECT_EQ(unknown.code, 2);
    EXPECT_NE(unknown.err.find("time.bogus"), std::string::npos) << unknown.err;
    const CliResult str = cli({"check", f, "--set", "scenario=impakt"});  // unquoted string value
    EXPECT_EQ(str.code, 2);
    EXPECT_NE(str.err.find("impakt"), std::string::npos) << str.err;
}

// A pair property is the mean of the two materials' values; for the largest finite values the sum
// overflows, so the mean must not be formed as (a + b) / 2 (a libFuzzer finding: friction = 1e308 read,
// but the resolved case then said friction = inf and did not read again). Reference: the input value
// itself (the mean of two equal values). Tolerance: exact.
TEST(Config, PairMeanOfHugeValuesStaysFiniteAndTheResolvedCaseReadsAgain) {
    const CaseSpec s = load_case(example("chung_ooi/test1_glass.toml"), {"materials.0.friction=1e308"});
    const MaterialTable mt(s.materials, s.material_pairs, s.normal_damping);
    EXPECT_EQ(mt.pair(0, 0).friction, 1e308);
    const TimeStepReport report = impact_time_step(s, mt);
    const double dt = choose_time_step(s.time.dt, s.time.force_dt, report);
    std::ostringstream text;
    text << resolved_case_table(s, report, dt) << "\n";
    const CaseSpec again =
        read_case(parse_toml_text(text.str(), "config.resolved.toml"), "config.resolved.toml");
    EXPECT_EQ(*again.materials[0].friction, 1e308);
}

TEST(Config, ForcedTimeStepIsAccepted) {
    const std::string f = example("chung_ooi/test1_glass.toml");
    const CliResult r = cli({"check", f, "--set", "time.dt_s=1e-6", "--set", "time.force_dt=true"});
    EXPECT_EQ(r.code, 0) << r.err;
}

TEST(Config, MissingAndBinaryFilesAreInputErrors) {
    EXPECT_EQ(cli({"check", "/nonexistent/case.toml"}).code, 2);
    const std::string bin = temp_case("binary.toml", std::string("scen\0\x01\x02ario", 11));
    const CliResult r = cli({"run", bin});
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find(bin), std::string::npos);
    EXPECT_EQ(cli({"check", temp_case("empty.toml", "")}).code, 2);
}

TEST(Config, BadCommandLineIsExitCode2) {
    EXPECT_EQ(cli({"run"}).code, 2);
    EXPECT_EQ(cli({"frobnicate"}).code, 2);
    EXPECT_EQ(cli({"run", example("chung_ooi/test1_glass.toml"), "--threads", "0"}).code, 2);
    EXPECT_EQ(cli({"--help"}).code, 0);
}

// A run writes summary.json, config.resolved.toml and the time series; the resolved file is itself a
// valid case that gives the same result.
TEST(Config, RunWritesOutputsAndResolvedConfigRunsAgain) {
    const auto dir = ob::test::temp_dir("orebreak_test_run");
    std::filesystem::remove_all(dir);
    const CliResult r = cli({"run", example("chung_ooi/test2_al_alloy.toml"), "--out", dir.string()});
    ASSERT_EQ(r.code, 0) << r.err;
    for (const char* f : {"summary.json", "config.resolved.toml", "impact_series.csv"})
        EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
    const std::string summary = read_text((dir / "summary.json").string());
    for (const char* key : {"contact_duration_s", "max_overlap_m", "max_normal_force_n", "restitution_normal",
                            "rebound_velocity_m_s", "rebound_angular_velocity_rad_s"})
        EXPECT_NE(summary.find(key), std::string::npos) << key;
    const auto dir2 = dir / "again";
    const CliResult again = cli({"run", (dir / "config.resolved.toml").string(), "--out", dir2.string()});
    ASSERT_EQ(again.code, 0) << again.err;
    auto strip = [](std::string s) {  // wall time and file name differ
        std::string out;
        std::istringstream in(s);
        for (std::string line; std::getline(in, line);)
            if (line.find("wall_time_s") == std::string::npos && line.find("case_file") == std::string::npos)
                out += line + "\n";
        return out;
    };
    EXPECT_EQ(strip(summary), strip(read_text((dir2 / "summary.json").string())));
}

// Blow-up when a step far above the stable one is forced: exit code 3 and a message naming the cause.
// The partial outputs are marked: status.json says "failed" with the exit code and the reason, and no
// summary.json is written.
TEST(Config, ForcedUnstableStepIsANumericalFailure) {
    const auto dir = ob::test::temp_dir("orebreak_blowup");
    std::filesystem::remove_all(dir);
    const CliResult r = cli({"run", example("chung_ooi/test1_glass.toml"), "--out", dir.string(), "--set",
                             "time.dt_s=2e-4", "--set", "time.force_dt=true"});
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_NE(r.err.find("time step"), std::string::npos) << r.err;
    const nlohmann::json status = nlohmann::json::parse(read_text((dir / "status.json").string()));
    EXPECT_EQ(status["status"], "failed");
    EXPECT_EQ(status["exit_code"], 3);
    EXPECT_NE(status["reason"].get<std::string>().find("time step"), std::string::npos);
    EXPECT_FALSE(std::filesystem::exists(dir / "summary.json"));
}

// A run never replaces another run's results unless asked: a second run into the same directory is bad
// input (exit 2, naming the directory and --overwrite) and leaves the first run's files as they were;
// with --overwrite it runs. status.json records "complete" after the last output.
TEST(Config, OutputDirectoryOfAPreviousRunIsRefusedWithoutOverwrite) {
    const auto dir = ob::test::temp_dir("orebreak_test_twice");
    std::filesystem::remove_all(dir);
    const std::string f = example("chung_ooi/test1_glass.toml");
    ASSERT_EQ(cli({"run", f, "--out", dir.string(), "--set", "impact.time_series=false"}).code, 0);
    const nlohmann::json status = nlohmann::json::parse(read_text((dir / "status.json").string()));
    EXPECT_EQ(status["status"], "complete");
    EXPECT_EQ(status["command"], "run");
    const std::string summary = read_text((dir / "summary.json").string());

    const CliResult again = cli({"run", f, "--out", dir.string(), "--set", "impact.time_series=false"});
    EXPECT_EQ(again.code, 2) << again.err;
    EXPECT_NE(again.err.find(dir.string()), std::string::npos) << again.err;
    EXPECT_NE(again.err.find("--overwrite"), std::string::npos) << again.err;
    EXPECT_NE(again.err.find("complete"), std::string::npos) << again.err;
    EXPECT_EQ(read_text((dir / "summary.json").string()), summary);

    // A directory with only a summary.json (a run from before status files) is a previous run too.
    std::filesystem::remove(dir / "status.json");
    EXPECT_EQ(cli({"run", f, "--out", dir.string()}).code, 2);

    const CliResult forced =
        cli({"run", f, "--out", dir.string(), "--overwrite", "--set", "impact.time_series=false"});
    EXPECT_EQ(forced.code, 0) << forced.err;
    EXPECT_EQ(nlohmann::json::parse(read_text((dir / "status.json").string()))["status"], "complete");
}

// An I/O error part way through a run (here: impact_series.csv cannot replace a directory of that name)
// is exit code 4, and the directory is marked failed without a summary.json.
TEST(Config, IoErrorDuringARunIsMarkedFailed) {
    const auto dir = ob::test::temp_dir("orebreak_test_io_failure");
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir / "impact_series.csv" / "blocker");
    const CliResult r = cli({"run", example("chung_ooi/test1_glass.toml"), "--out", dir.string()});
    EXPECT_EQ(r.code, 4) << r.err;
    const nlohmann::json status = nlohmann::json::parse(read_text((dir / "status.json").string()));
    EXPECT_EQ(status["status"], "failed");
    EXPECT_EQ(status["exit_code"], 4);
    EXPECT_FALSE(std::filesystem::exists(dir / "summary.json"));
}

}  // namespace

namespace {

// An output directory that cannot be created is an I/O error: exit code 4 with a message naming it.
TEST(Config, UnwritableOutputIsExitCode4) {
    const CliResult r =
        cli({"run", example("chung_ooi/test1_glass.toml"), "--out", "/proc/orebreak_cannot_write"});
    EXPECT_EQ(r.code, 4) << r.err;
    EXPECT_NE(r.err.find("/proc/orebreak_cannot_write"), std::string::npos) << r.err;
}

}  // namespace

namespace {

// The enum name tables (io/config_names.hpp). What is verified: every name reads as its value and every
// value writes back as its name (the reader and the config.resolved.toml writer share the table), names
// and values are unique, and every enumerator has a name. Reference: the names docs/case_file.md lists.
// Exact (strings and enums).
template <class E, std::size_t N>
void expect_round_trip(const NameTable<E, N>& table, std::initializer_list<E> every_value) {
    EXPECT_EQ(every_value.size(), N) << "a value without a name, or a name for a value not listed here";
    for (E v : every_value) EXPECT_EQ(value_of(table, name_of(table, v)), v) << name_of(table, v);
    for (std::size_t a = 0; a < N; ++a) {
        EXPECT_EQ(name_of(table, table[a].second), table[a].first);
        for (std::size_t b = a + 1; b < N; ++b) {
            EXPECT_NE(table[a].first, table[b].first);
            EXPECT_NE(table[a].second, table[b].second);
        }
    }
    EXPECT_FALSE(value_of(table, "no such name"));
    EXPECT_FALSE(value_of(table, ""));
}

TEST(ConfigNames, EveryNameRoundTrips) {
    expect_round_trip(scenario_names, {Scenario::impact, Scenario::drop_weight, Scenario::wall_press,
                                       Scenario::uniaxial_compression, Scenario::brazilian});
    expect_round_trip(normal_damping_names,
                      {NormalDamping::no_tension, NormalDamping::edem, NormalDamping::edem_clipped});
    expect_round_trip(rolling_model_names,
                      {RollingModel::none, RollingModel::constant_torque, RollingModel::epsd});
    expect_round_trip(bonded_contact_names, {BondedContact::additive, BondedContact::bond_only});
    expect_round_trip(bond_step_names, {BondStepMethod::gershgorin, BondStepMethod::spectral});
    using D = StrengthScatter::Distribution;
    expect_round_trip(strength_distribution_names, {D::none, D::weibull, D::lognormal});
    using S = Envelope::Shape;
    expect_round_trip(envelope_shape_names, {S::prism, S::sphere, S::cylinder, S::polyhedron});
    expect_round_trip(lump_pose_names, {LumpPose::as_built, LumpPose::random_face, LumpPose::random_3d});
    expect_round_trip(size_measure_names, {SizeMeasure::sieve, SizeMeasure::obb_intermediate,
                                           SizeMeasure::equivalent_volume, SizeMeasure::feret_max});
    expect_round_trip(calibration_mode_names, {CalibrationMode::optimise, CalibrationMode::sweep});
    expect_round_trip(objective_score_names, {ObjectiveScore::paper_score, ObjectiveScore::passing_score});
    // The scenario names are the config's (and summary.json's) words.
    EXPECT_EQ(scenario_name(Scenario::uniaxial_compression), "uniaxial_compression");
    EXPECT_EQ(name_of(normal_damping_names, NormalDamping::edem_clipped), "edem_clipped");
}

// A name not in the table is an InputError at file:line:key whose message gives the bad value and lists
// every allowed name; an absent key takes the caller's default. Reference: the message format of
// ConfigReader::choice (tests/unit/test_malformed_inputs.cpp checks the same form for strings).
TEST(ConfigNames, ABadNameListsTheAllowedOnes) {
    const toml::table root = parse_toml_text("a = 1\n[contact]\nrolling = \"epsdd\"\n", "names.toml");
    ConfigReader r(root, "", "names.toml");
    ConfigReader c = r.table("contact");
    try {
        c.choice("rolling", rolling_model_names);
        FAIL() << "no error";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_EQ(e.file(), "names.toml");
        EXPECT_EQ(e.line(), 3);
        EXPECT_EQ(e.key(), "contact.rolling");
        const std::string expected = R"("epsdd" is not one of "none", "constant_torque", "epsd")";
        EXPECT_NE(m.find(expected), std::string::npos) << m;
    }
    EXPECT_EQ(c.choice_or("normal_damping", normal_damping_names, NormalDamping::edem), NormalDamping::edem);
    EXPECT_THROW(r.choice("a", scenario_names), InputError);  // not a string

    // Through a case file: the key named with its --set origin, every scenario listed.
    try {
        load_case(example("chung_ooi/test1_glass.toml"), {"scenario=impakt"});
        FAIL() << "no error";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_EQ(e.key(), "scenario");
        for (const auto& [name, value] : scenario_names)
            EXPECT_NE(m.find("\"" + std::string(name) + "\""), std::string::npos) << m;
    }
    try {
        load_case(example("drop_weight/small_dwt.toml"), {"drop_weight.size_measure=feret"});
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(e.key(), "drop_weight.size_measure");
        const std::string m = e.what();
        EXPECT_NE(m.find("\"sieve\", \"obb_intermediate\", \"equivalent_volume\", \"feret_max\""),
                  std::string::npos)
            << m;
    }
}

// The scenario is read once into its alternative (named by scenario_of), for every scenario, and the
// resolved case writes its name back (and reads again as the same scenario). Reference: the examples'
// `scenario` keys. Exact.
TEST(ConfigNames, ScenarioParsesToItsEnum) {
    EXPECT_EQ(scenario_of(load_case(example("chung_ooi/test1_glass.toml"), {})), Scenario::impact);
    EXPECT_EQ(scenario_of(load_case(example("drop_weight/small_dwt.toml"), {})), Scenario::drop_weight);
    EXPECT_EQ(scenario_of(load_case(example("rock_tests/ucs.toml"), {})), Scenario::uniaxial_compression);
    EXPECT_EQ(scenario_of(load_case(example("rock_tests/brazilian.toml"), {})), Scenario::brazilian);
    // Both platen tests are the one alternative PlatenCase, told apart by the test it holds.
    EXPECT_TRUE(
        std::holds_alternative<PlatenCase>(load_case(example("rock_tests/brazilian.toml"), {}).scenario));
    EXPECT_TRUE(std::holds_alternative<PlatenCase>(load_case(example("rock_tests/ucs.toml"), {}).scenario));
    EXPECT_FALSE(
        std::holds_alternative<PlatenCase>(load_case(example("drop_weight/small_dwt.toml"), {}).scenario));

    const auto dir = ob::test::temp_dir("orebreak_test_scenario");
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "s.txt") << "# x y z r\n0 0 0.001 0.001\n0.002 0 0.001 0.001\n";
    const std::string press =
        temp_case("press.toml",
                  "scenario = \"wall_press\"\n"
                  "[[materials]]\nname = \"ore\"\ndensity_kg_m3 = 2700\nyoungs_modulus_pa = 1e8\n"
                  "poisson_ratio = 0.25\nrestitution = 0.5\nfriction = 0.5\n"
                  "[[materials]]\nname = \"platen\"\nrigid = true\n"
                  "[import]\nspheres_txt = \"" +
                      (dir / "s.txt").string() +
                      "\"\nmaterial = \"ore\"\n"
                      "[wall_press]\nwall_material = \"platen\"\ntop_speed_m_s = 1.0\nsteps = 2\n");
    EXPECT_EQ(scenario_of(load_case(press, {})), Scenario::wall_press);

    const CaseSpec s = load_case(example("chung_ooi/test1_glass.toml"), {});
    const MaterialTable mt(s.materials, s.material_pairs, s.normal_damping);
    const TimeStepReport report = impact_time_step(s, mt);
    const toml::table resolved = resolved_case_table(s, report, report.stable);
    EXPECT_EQ(resolved["scenario"].value<std::string>(), "impact");
    std::ostringstream text;
    text << resolved;
    EXPECT_EQ(
        scenario_of(read_case(parse_toml_text(text.str(), "config.resolved.toml"), "config.resolved.toml")),
        Scenario::impact);
}

}  // namespace
