// Scenario wall_press and the import of text packings (bench/peer_case, the peer benchmark's case).
//
// Import: malformed sphere and bond lines are input errors (exit 2) naming file and line; spheres are
// matched to [[particle_types]] by diameter.
// Physics (regression only, no published reference): a short run of the peer case, the shared
// 6,000-sphere packing with its 14,072 listed bonds, with weakened bonds (sigma_c = tau_c = 30 kPa instead
// of 1 MPa so that some break within 300 steps, 0.26 mm of top-plane travel):
//   - the particle and bond counts are those of the files;
//   - the top plane has moved speed x time, it pushes on the specimen, and bonds have broken;
//   - the energy ledger closes: the change of the balance (kinetic + potential + elastic + dissipated +
//     released - boundary work) stays within 3 % of the work the top plane has done. The contact
//     dissipation is integrated at first order in the step (as in the drop weight test's 2 % bound), and
//     the spheres under the plane are struck at 4.4 m/s;
//   - 1 and 2 threads give bit-identical states (hash of every position and velocity).
#include "io/case_config.hpp"
#include "scenario/wall_press.hpp"
#include "support/cli_runner.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace ob;

namespace {

const std::string peer_case = std::string(OREBREAK_SOURCE_DIR) + "/bench/peer_case/bonded.toml";

struct ShortRun {
    WallPressSummary summary;
    double balance_start = 0.0;
    double travel_expected = 0.0;
    std::size_t list_builds = 0;
    std::size_t list_builds_in_run = 0;
    StepTiming timing;
};

ShortRun run_peer_case(int threads, std::uint64_t steps, const std::string& skin = "3e-4") {
    const CaseSpec spec =
        load_case(peer_case, {"import.bond.tensile_strength_pa=3e4", "import.bond.shear_strength_pa=3e4",
                              "neighbor.skin_m=" + skin});
    BuiltSpecimen sp =
        build_imported_specimen(std::get<WallPressCase>(spec.scenario).import.specimen, spec.materials);
    MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    const WallPressSetup setup = wall_press_setup(spec, *spec.time.dt, threads);
    const double top = wall_press_top(std::get<WallPressCase>(spec.scenario).wall_press, sp.particles);
    auto sim = make_wall_press(std::move(sp), std::move(mt), setup);
    ShortRun r;
    sim->refresh_forces();
    r.balance_start = sim->energy().balance();
    const std::size_t builds_before = sim->neighbors().builds();
    sim->run_steps(steps);
    r.list_builds_in_run = sim->neighbors().builds() - builds_before;
    r.timing = sim->timing();
    r.summary = summarise_wall_press(*sim, top);
    r.list_builds = sim->neighbors().builds();
    r.travel_expected =
        std::get<WallPressCase>(spec.scenario).wall_press.top_speed * setup.dt * static_cast<double>(steps);
    return r;
}

TEST(WallPress, PeerCaseShortRunBreaksBondsClosesTheLedgerAndIsThreadIndependent) {
    const ShortRun one = run_peer_case(1, 300);
    const WallPressSummary& s = one.summary;
    EXPECT_EQ(s.particles, 6000u);
    EXPECT_EQ(s.bonds, 14072u);
    EXPECT_NEAR(s.top_travel, one.travel_expected, 1e-12);
    EXPECT_GT(s.top_force, 0.0);
    EXPECT_GT(s.bonds_broken_tension + s.bonds_broken_shear, 0u);
    EXPECT_EQ(s.bonds_intact + s.bonds_broken_tension + s.bonds_broken_shear, s.bonds);
    EXPECT_GT(s.energy.boundary_work, 0.0);
    const double drift = s.energy.balance() - one.balance_start;
    EXPECT_LT(std::abs(drift), 0.03 * s.energy.boundary_work) << "ledger drift " << drift << " J";

    const ShortRun two = run_peer_case(2, 300);
    EXPECT_EQ(two.summary.state_hash, s.state_hash);
    EXPECT_EQ(two.summary.bonds_intact, s.bonds_intact);
    EXPECT_EQ(two.summary.energy.dissipated_contact, s.energy.dissipated_contact);
}

// The neighbour skin changes what is listed and how often the list is rebuilt, not the result: a pair
// that stops touching loses its history whether or not it stays listed, and touching pairs are evaluated
// and summed in index order either way. Reference: the run with the peers' 0.3 mm skin; exact (state
// hash), for the automatic skin (0.2 mm here), 0.05 mm (rebuilt more often: the particles faster than the
// reference get speed-scaled margins, so not in proportion to the skin) and 1 mm.
TEST(WallPress, ResultDoesNotDependOnTheNeighbourSkin) {
    const ShortRun base = run_peer_case(1, 300);
    for (const std::string skin : {"\"auto\"", "5e-5", "1e-3"}) {
        const ShortRun other = run_peer_case(2, 300, skin);
        EXPECT_EQ(other.summary.state_hash, base.summary.state_hash) << "skin " << skin;
        EXPECT_EQ(other.summary.bonds_intact, base.summary.bonds_intact) << "skin " << skin;
        if (skin == "5e-5") {
            EXPECT_GT(other.list_builds, base.list_builds);
        }
    }
}

// The step-time breakdown accounts for every step and every second of step() once: per thread its three
// passes and its waiting make up the teams' time, and with the rebuilds and the rest the steps' wall time.
TEST(WallPress, TimingAccountsForEveryStepAndThread) {
    const std::uint64_t steps = 300;
    const ShortRun r = run_peer_case(2, steps, "5e-5");  // a thin skin: the list is rebuilt in the run
    const StepTiming& t = r.timing;
    EXPECT_EQ(t.steps, steps);
    ASSERT_EQ(t.parts.size(), 2u);
    EXPECT_EQ(t.neighbor_builds, r.list_builds_in_run);
    EXPECT_GT(t.neighbor_builds, 0u);
    EXPECT_GT(t.neighbor_build, 0.0);
    EXPECT_GT(t.wall, 0.0);
    for (std::size_t k = 0; k < t.parts.size(); ++k) {
        const StepTiming::Part& p = t.parts[k];
        EXPECT_GT(p.first_pass, 0.0);
        EXPECT_GT(p.pairs_bonds, 0.0);
        EXPECT_GT(p.gather, 0.0);
        // A thread's passes lie inside the teams' time; only two cores' clocks may differ a little:
        EXPECT_GE(t.waiting(k), -1e-6 * static_cast<double>(steps)) << "part " << k;  // 1 us a step
    }
    // The teams and the rebuilds lie inside step(), timed on the same thread.
    EXPECT_GE(t.other(), -1e-9);
    EXPECT_LE(t.teams + t.neighbor_build, t.wall * (1.0 + 1e-9));
}

TEST(WallPress, RunPrintsOneResultLine) {
    const std::string out = (ob::test::temp_dir("ob_wall_press_result")).string();
    const auto r = test::cli({"run", std::string(OREBREAK_SOURCE_DIR) + "/bench/peer_case/hertz.toml",
                              "--threads", "1", "--out", out, "--set", "wall_press.steps=20"});
    ASSERT_EQ(r.code, 0) << r.err;
    std::istringstream lines(r.out);
    std::string line, result;
    int count = 0;
    while (std::getline(lines, line))
        if (line.rfind("RESULT ", 0) == 0) {
            ++count;
            result = line;
        }
    EXPECT_EQ(count, 1) << r.out;
    std::istringstream f(result);
    std::string tag, code, physics;
    int threads = 0;
    long particles = 0, steps = 0;
    double seconds = 0.0, rate = 0.0;
    f >> tag >> code >> physics >> threads >> particles >> steps >> seconds >> rate;
    EXPECT_EQ(code, "orebreak");
    EXPECT_EQ(physics, "hertz-mindlin");
    EXPECT_EQ(threads, 1);
    EXPECT_EQ(particles, 6000);
    EXPECT_EQ(steps, 20);
    EXPECT_GT(seconds, 0.0);
    const nlohmann::json j = nlohmann::json::parse(test::read_text(out + "/summary.json"));
    // The line rounds seconds to 1 ms and the rate to 4 significant digits.
    const double loop = j["loop_seconds"].get<double>();
    EXPECT_NEAR(seconds, loop, 0.0005 + 1e-9);
    EXPECT_NEAR(rate, 6000.0 * 20 / loop, 1e-3 * rate);
    EXPECT_EQ(j["timed_steps"], 20);
    EXPECT_EQ(j["steps_total"], 21);  // one untimed first step, as the peers time it
    // The breakdown covers the timed steps only, one thread, and is printed after the RESULT line.
    EXPECT_EQ(j["timing"]["steps"], 20);
    EXPECT_EQ(j["timing"]["threads"].size(), 1u);
    EXPECT_LE(j["timing"]["wall_s"].get<double>(), loop + 1e-6);
    EXPECT_NE(r.out.find("timing: 20 steps"), std::string::npos) << r.out;
    std::filesystem::remove_all(out);
}

class ImportFiles : public ::testing::Test {
protected:
    std::filesystem::path dir = ob::test::temp_dir("ob_import_test");
    void SetUp() override { std::filesystem::create_directories(dir); }
    void TearDown() override { std::filesystem::remove_all(dir); }
    void write(const std::string& name, const std::string& text) { std::ofstream(dir / name) << text; }
    std::string case_text(const std::string& extra) {
        return "scenario = \"wall_press\"\n"
               "[[materials]]\nname = \"ore\"\ndensity_kg_m3 = 2700\nyoungs_modulus_pa = 1e8\npoisson_ratio "
               "= 0.25\n"
               "restitution = 0.5\nfriction = 0.5\n"
               "[[materials]]\nname = \"platen\"\nrigid = true\n"
               "[time]\ndt_s = 2e-7\n" +
               extra + "[wall_press]\nwall_material = \"platen\"\ntop_speed_m_s = 1.0\nsteps = 2\n";
    }
    test::CliResult check(const std::string& toml) {
        write("case.toml", toml);
        return test::cli({"check", (dir / "case.toml").string()});
    }
};

const std::string two_spheres = "# x y z r\n0 0 0.001 0.001\n0.002 0 0.001 0.001\n";
const std::string import_both =
    "[import]\nspheres_txt = \"s.txt\"\nbonds_txt = \"b.txt\"\nmaterial = \"ore\"\n"
    "[import.bond]\nnormal_modulus_pa = 1e8\nshear_modulus_pa = 4e7\ntensile_strength_pa = 1e6\n"
    "shear_strength_pa = 1e6\n";

TEST_F(ImportFiles, ValidFilesPass) {
    write("s.txt", two_spheres);
    write("b.txt", "0 1\n");
    const auto r = check(case_text(import_both));
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("2 spheres, 1 bonds"), std::string::npos) << r.out;
}

TEST_F(ImportFiles, MalformedSphereLineNamesFileAndLine) {
    write("s.txt", "# header\n0 0 0.001 0.001\n0.002 0 0.001\n");
    write("b.txt", "0 1\n");
    const auto r = check(case_text(import_both));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("s.txt:3: expected 4 numbers"), std::string::npos) << r.err;
    write("s.txt", "0 0 0.001 0.001\n0.002 0 abc 0.001\n");
    const auto r2 = check(case_text(import_both));
    EXPECT_EQ(r2.code, 2);
    EXPECT_NE(r2.err.find("s.txt:2: field 3 (\"abc\") is not a finite number"), std::string::npos) << r2.err;
    write("s.txt", "0 0 0.001 0.001\n0.002 0 0.001 -1\n");
    const auto r3 = check(case_text(import_both));
    EXPECT_EQ(r3.code, 2);
    EXPECT_NE(r3.err.find("s.txt:2: the radius must be positive"), std::string::npos) << r3.err;
}

TEST_F(ImportFiles, MalformedBondLinesNameFileAndLine) {
    write("s.txt", two_spheres);
    write("b.txt", "0 1\n1 2\n");
    auto r = check(case_text(import_both));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("b.txt:2: sphere index 2 is out of range"), std::string::npos) << r.err;
    write("b.txt", "0 1\n1 0\n");
    r = check(case_text(import_both));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("b.txt:2: the bond 1 - 0 is listed twice (first on line 1)"), std::string::npos)
        << r.err;
    write("b.txt", "0 -1\n");
    r = check(case_text(import_both));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("b.txt:1: field 2 (\"-1\") is not a non-negative integer"), std::string::npos)
        << r.err;
    write("b.txt", "1 1\n");
    r = check(case_text(import_both));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("b.txt:1: a bond needs two different spheres"), std::string::npos) << r.err;
    write("b.txt", "0 1 2\n");
    r = check(case_text(import_both));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("b.txt:1: expected 2 sphere indices"), std::string::npos) << r.err;
}

TEST_F(ImportFiles, MissingFileAndMissingParametersAreInputErrors) {
    auto r = check(case_text("[import]\nspheres_txt = \"nope.txt\"\nmaterial = \"ore\"\n"));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("nope.txt: cannot open the file"), std::string::npos) << r.err;
    write("s.txt", two_spheres);
    write("b.txt", "0 1\n");
    r = check(case_text("[import]\nspheres_txt = \"s.txt\"\nbonds_txt = \"b.txt\"\nmaterial = \"ore\"\n"));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("import.bonds_txt: the listed bonds need parameters"), std::string::npos) << r.err;
    r = check(case_text("[import]\nspheres_txt = \"s.txt\"\nmaterial = \"ore\"\nspeed = 1\n"));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("speed"), std::string::npos) << r.err;
}

TEST_F(ImportFiles, ParticleTypesMatchByDiameterAndGiveTheBondRules) {
    write("s.txt", "0 0 0.001 0.001\n0.0025 0 0.0015 0.0015\n");
    write("b.txt", "0 1\n");
    const std::string types =
        "[[particle_types]]\nname = \"d2\"\ndiameter_mm = 2\nmaterial = \"ore\"\n"
        "[[particle_types]]\nname = \"d3\"\ndiameter_mm = 3\nmaterial = \"ore\"\n"
        "[bonds]\n"
        "[[bonds.pairs]]\ntypes = [\"d2\", \"d2\"]\nnormal_modulus_pa = 1e8\nshear_modulus_pa = 4e7\n"
        "tensile_strength_pa = 1e6\nshear_strength_pa = 1e6\n"
        "[[bonds.pairs]]\ntypes = [\"d2\", \"d3\"]\nnormal_modulus_pa = 2e8\nshear_modulus_pa = 4e7\n"
        "tensile_strength_pa = 1e6\nshear_strength_pa = 1e6\n"
        "[[bonds.pairs]]\ntypes = [\"d3\", \"d3\"]\nnormal_modulus_pa = 1e8\nshear_modulus_pa = 4e7\n"
        "tensile_strength_pa = 1e6\nshear_strength_pa = 1e6\n";
    const std::string imp = "[import]\nspheres_txt = \"s.txt\"\nbonds_txt = \"b.txt\"\n";
    const auto ok = check(case_text(imp + types));
    ASSERT_EQ(ok.code, 0) << ok.err;
    const CaseSpec spec = load_case((dir / "case.toml").string(), {});
    const BuiltSpecimen b =
        build_imported_specimen(std::get<WallPressCase>(spec.scenario).import.specimen, spec.materials);
    ASSERT_EQ(b.bonds.size(), 1u);
    EXPECT_DOUBLE_EQ(b.bonds.params[0].normal_stiffness,
                     2e8 / 0.0025);  // S = E_b / (r_i + r_j), the d2-d3 rule
    EXPECT_EQ(b.particles.type[b.particles.index_of(1)], 1);

    write("s.txt", "0 0 0.001 0.001\n0.0025 0 0.0015 0.0012\n");
    const auto bad = check(case_text(imp + types));
    EXPECT_EQ(bad.code, 2);
    EXPECT_NE(bad.err.find("s.txt:2: sphere of diameter 2.4 mm matches no [[particle_types]] diameter"),
              std::string::npos)
        << bad.err;
}

}  // namespace
