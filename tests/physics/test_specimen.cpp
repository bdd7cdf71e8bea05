// Specimen builder (issue: dense random packing, bonded and ready to test). Checks: exact counts, fill
// fraction, containment, overlap limits, reproducibility, isotropy, bond/coordination consistency, the
// density rule, the file round trip, and bad specs. Tolerances are the (fill fraction 0.005,
// fabric eigenvalue ratio 1.2, overlap 2 % max / 0.5 % mean).
#include "analysis/specimen_stats.hpp"
#include "cli/cli.hpp"
#include "io/specimen_config.hpp"
#include "io/specimen_io.hpp"

#include <gtest/gtest.h>

#include "support/cli_runner.hpp"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace ob;
using namespace ob::test;

namespace {

std::vector<BasicType> three_sizes() { return {{"d1", 1e-3, 0}, {"d2", 2e-3, 0}, {"d3", 3e-3, 0}}; }

MaterialTable ore() {
    Material m{.name = "ore",
               .density = 2700,
               .youngs_modulus = 1e9,
               .poisson_ratio = 0.25,
               .restitution = 0.5,
               .friction = 0.5};
    return MaterialTable({m}, {}, NormalDamping::no_tension);
}

BondFormationRules rules(double offset = 1e-4) {
    BondFormationRules r;
    r.type_names = {"d1", "d2", "d3"};
    r.contact_radius_offset = offset;
    for (std::uint16_t a = 0; a < 3; ++a)
        for (std::uint16_t b = a; b < 3; ++b)
            r.pairs.push_back(BondPairRule{.type_a = a,
                                           .type_b = b,
                                           .normal_stiffness = 5e7,
                                           .shear_stiffness = 2e7,
                                           .tensile_strength = 3e4,
                                           .shear_strength = 3e4,
                                           .bond_radius_factor = 1.0});
    return r;
}

SpecimenSpec small_prism(std::uint64_t seed = 3) {
    SpecimenSpec s;
    s.envelope = Envelope{Envelope::Shape::prism, Vec3(0.016, 0.016, 0.016)};
    s.counts = {150, 90, 120};  // the paper's 1/2/3 mm mix by number, at a fill fraction of 0.525
    s.seed = seed;
    return s;
}

void check_specimen(const Specimen& sp, const SpecimenSpec& spec, const BondFormationRules& r) {
    const SpecimenStats st = specimen_stats(sp.particles, sp.bonds);
    // Counts exact.
    std::vector<std::size_t> counts(3, 0);
    for (std::size_t k = 0; k < sp.particles.size(); ++k) ++counts[sp.particles.type[k]];
    EXPECT_EQ(counts, spec.counts);
    // No centre or surface outside the envelope (in its own frame).
    for (std::size_t k = 0; k < sp.particles.size(); ++k) {
        const Vec3 x = sp.rotation.conjugate() * sp.particles.position[k];
        EXPECT_LE(spec.envelope.protrusion(x, sp.particles.radius[k]), 1e-12);
    }
    // Overlap limits.
    EXPECT_LE(st.max_overlap_ratio, 0.02);
    EXPECT_LE(st.mean_overlap_ratio, 0.005);
    // Bonds: Z = 2 B / N, and every bond within the contact-radius rule.
    EXPECT_DOUBLE_EQ(st.coordination_number, 2.0 * sp.bonds.size() / sp.particles.size());
    for (std::size_t k = 0; k < sp.bonds.size(); ++k) {
        const std::size_t i = sp.particles.index_of(sp.bonds.id_a[k]),
                          j = sp.particles.index_of(sp.bonds.id_b[k]);
        const double gap = (sp.particles.position[i] - sp.particles.position[j]).norm() -
                           sp.particles.radius[i] - sp.particles.radius[j];
        EXPECT_LE(gap, 2 * r.contact_radius_offset + 1e-15);
    }
    EXPECT_GT(st.coordination_number, 3.0);
}

TEST(Specimen, SmallPrismMeetsEveryRequirement) {
    const SpecimenSpec spec = small_prism();
    const Specimen sp = build_specimen(spec, three_sizes(), ore(), rules(), 1);
    check_specimen(sp, spec, rules());
}

// Isotropy needs enough bonds for the statistics: the fabric tensor of ~2000 bond normals has sampling
// noise ~ 1/sqrt(N) ~ 2 %, far below the 1.2 gate. Walls order the first layer, so a 1 mm mix is used.
TEST(Specimen, RandomAndIsotropic) {
    SpecimenSpec spec = small_prism();
    spec.envelope.size = Vec3(0.018, 0.018, 0.017);  // fill fraction 0.548
    spec.counts = {1200, 300, 80};
    const Specimen sp = build_specimen(spec, three_sizes(), ore(), rules(), 1);
    const SpecimenStats st = specimen_stats(sp.particles, sp.bonds);
    EXPECT_LT(st.fabric_eigenvalues[0] / st.fabric_eigenvalues[2], 1.2);
    // No lattice order: the bond-angle distribution is broad (a lattice would put all normals on a few
    // directions); check that no axis carries more than 40 % of the normals within 10 degrees.
    std::size_t aligned = 0;
    for (std::size_t k = 0; k < sp.bonds.size(); ++k) {
        const Vec3 n = (sp.particles.position[sp.particles.index_of(sp.bonds.id_a[k])] -
                        sp.particles.position[sp.particles.index_of(sp.bonds.id_b[k])])
                           .normalized();
        if (n.cwiseAbs().maxCoeff() > std::cos(10 * M_PI / 180)) ++aligned;
    }
    EXPECT_LT(static_cast<double>(aligned) / sp.bonds.size(), 0.4);
}

TEST(Specimen, SameSeedSameSpecimenBitForBitAnyThreads) {
    SpecimenSpec parallel = small_prism(5);
    parallel.packing.parallel_threshold = 0;  // force the threaded sweeps even for this small specimen
    const Specimen a = build_specimen(small_prism(5), three_sizes(), ore(), rules(), 1);
    const Specimen b = build_specimen(parallel, three_sizes(), ore(), rules(), 2);
    const Specimen c = build_specimen(small_prism(6), three_sizes(), ore(), rules(), 1);
    ASSERT_EQ(a.particles.size(), b.particles.size());
    EXPECT_EQ(std::memcmp(a.particles.position.data(), b.particles.position.data(),
                          a.particles.size() * sizeof(Vec3)),
              0);
    EXPECT_EQ(a.bonds.size(), b.bonds.size());
    EXPECT_NE(std::memcmp(a.particles.position.data(), c.particles.position.data(),
                          a.particles.size() * sizeof(Vec3)),
              0);
    // A random rotation gives a new replicate with the same internal geometry.
    SpecimenSpec rot = small_prism(5);
    rot.random_rotation = true;
    const Specimen r = build_specimen(rot, three_sizes(), ore(), rules(), 1);
    EXPECT_GT(std::abs(Eigen::AngleAxisd(r.rotation).angle()), 1e-3);
    EXPECT_EQ(r.bonds.size(), a.bonds.size());
    check_specimen(r, rot, rules());
}

TEST(Specimen, SphereAndCylinderEnvelopes) {
    for (auto shape : {Envelope::Shape::sphere, Envelope::Shape::cylinder}) {
        SpecimenSpec spec = small_prism();
        spec.envelope = shape == Envelope::Shape::sphere ? Envelope{shape, Vec3(0.02, 0.02, 0.02)}
                                                         : Envelope{shape, Vec3(0.018, 0.018, 0.016)};
        const double v = spec.envelope.volume();
        // The same mix at a fill fraction of 0.55.
        spec.counts = counts_from_fractions(spec.envelope, three_sizes(), {0.05, 0.2, 0.75}, 0.55);
        const Specimen sp = build_specimen(spec, three_sizes(), ore(), rules(), 1);
        check_specimen(sp, spec, rules());
        const SpecimenStats st = specimen_stats(sp.particles, sp.bonds);
        EXPECT_NEAR(st.solid_volume / v, 0.55, 0.005);
    }
}

TEST(Specimen, DensityFromOreDensityGivesTheLumpMass) {
    SpecimenSpec spec = small_prism();
    spec.ore_density = 2700;
    const Specimen sp = build_specimen(spec, three_sizes(), ore(), rules(), 1);
    const SpecimenStats st = specimen_stats(sp.particles, sp.bonds);
    EXPECT_NEAR(st.mass, 2700 * spec.envelope.volume(), 1e-12 * st.mass);
    EXPECT_EQ(sp.density_basis, "ore_density");
}

TEST(Specimen, FilesRoundTripBitForBit) {
    const Specimen sp = build_specimen(small_prism(), three_sizes(), ore(), rules(), 1);
    const auto dir = ob::test::temp_dir("orebreak_specimen_rt");
    write_specimen(dir, sp, specimen_stats(sp.particles, sp.bonds), three_sizes(), {"ore"}, 0.0);
    const LoadedSpecimen back = read_specimen(dir, [](const std::string& n) -> std::optional<MaterialIndex> {
        if (n == "ore") return 0;
        return std::nullopt;
    });
    ASSERT_EQ(back.particles.size(), sp.particles.size());
    EXPECT_EQ(std::memcmp(back.particles.position.data(), sp.particles.position.data(),
                          sp.particles.size() * sizeof(Vec3)),
              0);
    EXPECT_EQ(std::memcmp(back.particles.mass.data(), sp.particles.mass.data(),
                          sp.particles.size() * sizeof(double)),
              0);
    ASSERT_EQ(back.bonds.size(), sp.bonds.size());
    for (std::size_t k = 0; k < sp.bonds.size(); ++k) {
        EXPECT_EQ(back.bonds.id_a[k], sp.bonds.id_a[k]);
        EXPECT_EQ(back.bonds.params[k].radius, sp.bonds.params[k].radius);
        EXPECT_EQ(back.bonds.params[k].normal_stiffness, sp.bonds.params[k].normal_stiffness);
    }
    for (const char* f : {"specimen.json", "specimen.vtu"}) EXPECT_TRUE(std::filesystem::exists(dir / f));
}

const std::string paper = std::string(OREBREAK_SOURCE_DIR) + "/examples/specimen/paper_prism.toml";

// The paper's target (§5.1, Table 5): 2500 / 1500 / 2000 spheres of 1 / 2 / 3 mm in 40 x 40 x 39 mm at a fill
// fraction >= 0.574, through the command line, with specimen.json carrying every reported field.
TEST(Specimen, PaperPrismThroughTheCommandLine) {
    const auto dir = ob::test::temp_dir("orebreak_paper_prism");
    std::filesystem::remove_all(dir);
    const CliResult r = cli({"specimen", paper, "--out", dir.string(), "--threads", "2"});
    ASSERT_EQ(r.code, 0) << r.err;
    std::ifstream in(dir / "specimen.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_GE(j["fill_fraction"].get<double>(), 0.574);
    EXPECT_EQ(j["count_by_diameter_mm"]["1"], 2500);
    EXPECT_EQ(j["count_by_diameter_mm"]["2"], 1500);
    EXPECT_EQ(j["count_by_diameter_mm"]["3"], 2000);
    for (const char* key :
         {"mass_kg", "envelope_volume_m3", "coordination_number", "bonds_total", "bonds_by_pair",
          "max_overlap_ratio", "mean_overlap_ratio", "fabric_eigenvalues", "density_basis"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_LE(j["max_overlap_ratio"].get<double>(), 0.02);
    EXPECT_LE(j["mean_overlap_ratio"].get<double>(), 0.005);
    const auto ev = j["fabric_eigenvalues"].get<std::vector<double>>();
    EXPECT_LT(ev[0] / ev[2], 1.2);
    EXPECT_EQ(j["bonds_by_pair"].size(), 6u);
}

// Bad specs: exit code 2 with a message naming the key.
TEST(Specimen, BadSpecsAreInputErrors) {
    auto with = [](const std::string& from, const std::string& to) {
        const std::string text = edited(paper, from, to);
        const auto f = std::filesystem::path(OREBREAK_SOURCE_DIR) / "examples/specimen/bad_spec.tmp.toml";
        std::ofstream(f) << text;
        CliResult r =
            cli({"specimen", f.string(), "--out", ob::test::temp_dir("orebreak_bad_spec").string()});
        std::filesystem::remove(f);
        return r;
    };
    struct Bad {
        std::string from, to, key;
    };
    for (const Bad& b : std::vector<Bad>{
             {"size_mm = [40.0, 40.0, 39.0]", "size_mm = [40.0, 40.0, 2.5]", "shape"},  // diameter > envelope
             {"counts = { d1 = 2500, d2 = 1500, d3 = 2000 }", "counts = { d1 = 2500, d2 = 1500, d3 = 2800 }",
              "counts"},  // ff > 0.64
             {"counts = { d1 = 2500, d2 = 1500, d3 = 2000 }", "counts = { d1 = 0, d2 = 0, d3 = 0 }",
              "counts"},
             {"counts = { d1 = 2500, d2 = 1500, d3 = 2000 }",
              "volume_fractions = { d1 = 0.5, d3 = 0.5 }\nfill_fraction = 0.7", "fill_fraction"},
             {"counts = { d1 = 2500, d2 = 1500, d3 = 2000 }", "counts = { d1 = 2500, d4 = 1 }", "d4"},
             {"shape = \"prism\"", "shape = \"cube\"", "shape"},
             {"group = 2", "group = 7", "group"}}) {
        const CliResult r = with(b.from, b.to);
        EXPECT_EQ(r.code, 2) << b.to << "\n" << r.err;
        EXPECT_NE(r.err.find(b.key), std::string::npos) << r.err;
    }
}

}  // namespace

namespace {

// `specimen --out` never replaces a previous build unless asked (exit 2 naming --overwrite), and a build
// that fails (here the packing cannot relax in one sweep: exit 3) leaves status.json "failed" and no
// specimen.json. A small 16 mm cube keeps it fast. Exact contracts, no tolerance.
TEST(Specimen, OutputDirectoryIsClaimedAndFailuresAreMarked) {
    const auto dir = ob::test::temp_dir("orebreak_specimen_twice");
    std::filesystem::remove_all(dir);
    const std::vector<std::string> small{"--set",     "specimen.size_mm=[16,16,16]",
                                         "--set",     "specimen.counts={d1=150,d2=90,d3=120}",
                                         "--threads", "1"};
    auto run = [&](std::vector<std::string> args) {
        args.insert(args.begin(), {"specimen", paper, "--out", dir.string()});
        args.insert(args.end(), small.begin(), small.end());
        return cli(args);
    };
    ASSERT_EQ(run({}).code, 0);
    EXPECT_EQ(nlohmann::json::parse(read_text((dir / "status.json").string()))["status"], "complete");
    const CliResult again = run({});
    EXPECT_EQ(again.code, 2) << again.err;
    EXPECT_NE(again.err.find("--overwrite"), std::string::npos) << again.err;
    EXPECT_EQ(run({"--overwrite"}).code, 0);

    const CliResult failed = run({"--overwrite", "--set", "specimen.packing.max_sweeps=1"});
    EXPECT_EQ(failed.code, 3) << failed.err;
    const nlohmann::json status = nlohmann::json::parse(read_text((dir / "status.json").string()));
    EXPECT_EQ(status["status"], "failed");
    EXPECT_EQ(status["exit_code"], 3);
    EXPECT_FALSE(std::filesystem::exists(dir / "specimen.json"));
}

}  // namespace

namespace {

// A polyhedron envelope (specimen.shape = "polyhedron", a 16-18 mm fraction): the counts follow the drawn
// volume by the scaling rule (the 150 / 90 / 120 proportions at the prism's solid fraction 0.525, each
// count to rounding), every packed sphere lies inside the drawn polyhedron, the overlap limits hold, the
// lump weighs ore density x the polyhedron's volume, and the same seed gives the same specimen while
// another seed gives another shape. Tolerances: the overlap limits; counts within half a particle
// (rounding); the mass to rounding.
TEST(Specimen, PolyhedronEnvelopeFollowsTheScalingRule) {
    SpecimenSpec spec = small_prism(4);
    spec.envelope = Envelope{};
    spec.envelope.shape = Envelope::Shape::polyhedron;
    spec.envelope.polyhedron_spec.sieve_min = 0.016;
    spec.envelope.polyhedron_spec.sieve_max = 0.018;
    const std::vector<double> weights{150, 90, 120};
    const double solid = pi / 6.0 * (150 * 1e-9 + 90 * 8e-9 + 120 * 27e-9);
    spec.count_scaling = CountScaling{weights, solid / std::pow(0.016, 3), true};
    spec.ore_density = 2700.0;
    const Specimen sp = build_specimen(spec, three_sizes(), ore(), rules(), 1);
    ASSERT_TRUE(sp.envelope.polyhedron);
    const double v = sp.envelope.volume();
    for (std::size_t k = 0; k < 3; ++k)
        EXPECT_NEAR(static_cast<double>(sp.counts[k]),
                    weights[k] * spec.count_scaling->solid_fraction * v / solid, 0.5);
    SpecimenSpec as_counts = spec;
    as_counts.count_scaling.reset();
    as_counts.counts = sp.counts;
    as_counts.envelope = sp.envelope;  // the drawn polyhedron
    check_specimen(sp, as_counts, rules());
    const SpecimenStats st = specimen_stats(sp.particles, sp.bonds);
    EXPECT_NEAR(st.mass, 2700.0 * v, 1e-12 * 2700.0 * v);
    const Specimen again = build_specimen(spec, three_sizes(), ore(), rules(), 1);
    ASSERT_EQ(again.particles.size(), sp.particles.size());
    EXPECT_EQ(std::memcmp(again.particles.position.data(), sp.particles.position.data(),
                          sp.particles.size() * sizeof(Vec3)),
              0);
    SpecimenSpec other = spec;
    other.seed = 5;
    EXPECT_NE(build_specimen(other, three_sizes(), ore(), rules(), 1).envelope.volume(), v);
}

}  // namespace
