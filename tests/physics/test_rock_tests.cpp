// Scenarios uniaxial_compression and brazilian (scenario/platen_test.hpp, docs/models/rock_tests.md).
//
// 1. Simple cubic lattice (closed form). Equal spheres of radius r on a cubic grid of spacing d = 2r, each
//    joined to its six nearest neighbours by a parallel bond of normal stiffness per area S_n and radius
//    R_B (contact suppressed while bonded: bonded_contact = bond_only, so the bonds alone carry the load).
//    Under a uniaxial stress along a lattice axis only the bonds along it stretch: each carries
//    F = S_n A d eps over a cell face d^2, so E = S_n pi R_B^2 / d; the lateral bonds and the shear
//    springs carry nothing, so nu = 0. The test reads E and nu from the specimen's strain gauges (the
//    middle third's fit; the platen strain also holds the platens' Hertz contacts, which are not part of
//    the lattice), secant at half the final stress, and matches E within 1 % and |nu| < 1e-3. The loading
//    lasts some 500 wave transits of the lattice and the bonds are lightly damped (5 % of critical), so
//    the platens' start rings at well under 0.5 % of the stress at half the peak.
// 2. Rate independence of the elastic part (regression of a physical property, no closed form): a small
//    random bonded cylinder (10 x 20 mm, 1 and 2 mm spheres) with strong bonds (none breaks below the
//    strain reached) loaded at 0.5 and 1 /s: the secant moduli at half the final stress agree within 2 %
//    (the loading lasts over a hundred wave transits of the height, so the platens' start rings at about a
//    percent of the stress at half the peak, and the contacts' damping takes most of it out).
// 3. Reproducibility: the same seed gives the same state hash; 1 and 2 threads give the same bits.
// 4. Brazilian arithmetic: BTS = 2 F / (pi D t) of the curve's peak load, for a disc case run through the
//    config layer.
// 6. `orebreak run` of both examples, shortened (a small specimen, a short strain): the outputs and summary
//    keys of docs/case_file.md exist, and config.resolved.toml is a valid case (contract, no tolerance).
// 5. Brazilian formula against the elastic disc's stress field (Hertz 1883 / Hondros 1959): a disc of
//    unbreakable bonds loaded to a small strain; the mean stress over a central cylinder of radius
//    r_m = rho R through the thickness, sigma = -(1/V) sum_c f_c (x) l_c over the bonds and contacts whose
//    midpoint lies in it (f_c the force on one end, l_c the branch vector from the other end to it;
//    tension positive). The plane-stress field of two diametral line loads P (along x) averaged over that
//    circle is sigma_yy = (2P / (pi D t)) (1 - rho^2) and sigma_xx = -(6P / (pi D t)) (1 - rho^2 / 3)
//    (at the centre, rho = 0: the Brazilian formula's 2P / (pi D t) and -6P / (pi D t)). The flat platens
//    spread P over an arc 2 alpha; Hondros' centre stress differs from the line load's by the factor
//    (sin 2 alpha - alpha) / alpha, above 0.99 for the alpha < 8 degrees the test also checks. With
//    rho = 1/3 the region holds some 70 particles of a random packing of 1 to 3 mm spheres; over seeds
//    1-4 the ratios to the reference were 0.97-1.04 (sigma_yy) and 0.99-1.03 (sigma_xx), hence 8 %.
#include "io/case_config.hpp"
#include "support/cli_runner.hpp"
#include "scenario/platen_test.hpp"
#include "scenario/specimen.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <iostream>

using namespace ob;

namespace {

constexpr double radius = 1.0e-3;  // m
constexpr double s_n = 1.0e13;     // N/m^3
constexpr double bond_radius_factor = 1.0;

MaterialTable lattice_materials() {
    Material ore{.name = "ore", .density = 2700.0, .youngs_modulus = 5.0e10, .poisson_ratio = 0.25};
    ore.restitution = 0.5;
    ore.friction = 0.5;
    Material steel{
        .name = "steel", .density = 0.0, .youngs_modulus = 0.0, .poisson_ratio = 0.25, .rigid = true};
    return MaterialTable({ore, steel}, {}, NormalDamping::no_tension);
}

/// nx x nx x nz spheres on a cubic grid of spacing 2r centred at the origin, bonded to their neighbours.
BuiltSpecimen cubic_lattice(int nx, int nz, std::vector<Material>& materials) {
    ImportedSpecimen spec;
    spec.types = {BasicType{"d2", 2.0 * radius, 0}};
    BondPairRule rule;
    rule.normal_stiffness = s_n;
    rule.shear_stiffness = 0.4 * s_n;
    rule.tensile_strength = 1.0e12;  // unbreakable at the strains reached
    rule.shear_strength = 1.0e12;
    rule.bond_radius_factor = bond_radius_factor;
    rule.damping_ratio = 0.05;
    spec.rules.pairs = {rule};
    const double d = 2.0 * radius;
    auto index = [&](int i, int j, int k) { return static_cast<std::uint32_t>((k * nx + j) * nx + i); };
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < nx; ++j)
            for (int i = 0; i < nx; ++i) {
                const Vec3 x((i - 0.5 * (nx - 1)) * d, (j - 0.5 * (nx - 1)) * d, (k - 0.5 * (nz - 1)) * d);
                spec.spheres.push_back({x, radius, 0});
                if (i > 0) spec.bonds.emplace_back(index(i - 1, j, k), index(i, j, k));
                if (j > 0) spec.bonds.emplace_back(index(i, j - 1, k), index(i, j, k));
                if (k > 0) spec.bonds.emplace_back(index(i, j, k - 1), index(i, j, k));
            }
    materials = {Material{.name = "ore", .density = 2700.0, .youngs_modulus = 5.0e10, .poisson_ratio = 0.25}};
    return build_imported_specimen(spec, materials);
}

PlatenTestSetup lattice_setup(double dt) {
    PlatenTestSetup s;
    s.test.test = PlatenTest::uniaxial_compression;
    s.test.platen_material = 1;
    s.test.max_strain = 1.0e-4;
    s.test.curve_interval_strain = 1.0e-6;
    s.test.rate_check = false;
    s.test.frame_interval_strain = 0.0;
    s.bonded_contact = BondedContact::bond_only;
    s.dt = dt;
    return s;
}

}  // namespace

TEST(SimpleCubicLattice, ModulusAndPoissonRatioMatchTheClosedForm) {
    const int nx = 5, nz = 9;
    std::vector<Material> mats;
    BuiltSpecimen lattice = cubic_lattice(nx, nz, mats);
    const MaterialTable mt = lattice_materials();
    const double d = 2.0 * radius;
    const double area = pi * std::pow(bond_radius_factor * radius, 2);
    const double e_closed = s_n * area / d;
    const double mass = 2700.0 * 4.0 / 3.0 * pi * std::pow(radius, 3);
    const Envelope env(Envelope::Shape::prism, Vec3(nx * d, nx * d, nz * d));
    PlatenTestSetup setup = lattice_setup(0.0);
    const double dt = platen_test_time_step(lattice, mt, setup.test, env, TimeStepSettings{}).stable;
    setup.dt = dt;
    // ~500 transits of the lattice's height at c = sqrt(E / rho_bulk) over the loading to max_strain.
    const double c = std::sqrt(e_closed / (mass / (d * d * d)));
    const double transit = nz * d / c;
    setup.test.strain_rate = setup.test.max_strain / (500.0 * transit);
    const PlatenTestResult r = run_platen_test(std::move(lattice), mt, env, setup);
    std::cout << "lattice: E_mid " << r.youngs_modulus_mid << " Pa, closed form " << e_closed << " Pa, nu "
              << r.poisson_ratio << ", E_platen " << r.youngs_modulus << " Pa, " << r.steps << " steps\n";
    EXPECT_EQ(r.end_reason, "max_strain");
    EXPECT_EQ(r.broken_tension + r.broken_shear, 0u);
    EXPECT_NEAR(r.youngs_modulus_mid / e_closed, 1.0, 0.01)
        << "E_mid " << r.youngs_modulus_mid << " closed " << e_closed;
    EXPECT_LT(std::abs(r.poisson_ratio), 1.0e-3);
    // The platen strain holds the end contacts' compliance too: the platen modulus is lower.
    EXPECT_LT(r.youngs_modulus, r.youngs_modulus_mid);
}

namespace {

/// A small random bonded cylinder (10 x 20 mm, 1 and 2 mm spheres, rock-like bonds) from the config layer.
CaseSpec small_ucs_case(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> o{"specimen.diameter_mm=10",
                               "specimen.height_mm=20",
                               "specimen.counts.d1=400",
                               "specimen.counts.d2=160",
                               "specimen.counts.d3=0",
                               "uniaxial_compression.rate_check=false",
                               "uniaxial_compression.frame_interval_strain=0"};
    o.insert(o.end(), extra.begin(), extra.end());
    return load_case(std::string(OREBREAK_SOURCE_DIR) + "/examples/rock_tests/ucs.toml", o);
}

PlatenTestResult run_case_spec(const CaseSpec& spec, int threads) {
    const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    const PlatenCase& pc = std::get<PlatenCase>(spec.scenario);
    Specimen sp = build_specimen(pc.recipe.specimen, pc.recipe.types, mt, pc.recipe.bond_rules, threads);
    BuiltSpecimen b{std::move(sp.particles), std::move(sp.bonds)};
    const TimeStepReport report =
        platen_test_time_step(b, mt, pc.platen_test, sp.envelope, spec.time.criteria);
    return run_platen_test(std::move(b), mt, sp.envelope, platen_test_setup(spec, report.stable, threads));
}

}  // namespace

TEST(UniaxialCompression, ElasticPartDoesNotDependOnTheStrainRate) {
    const std::vector<std::string> elastic{"bonds.strength_scale=1e6",
                                           "uniaxial_compression.max_strain=1e-3"};
    std::vector<std::string> slow = elastic;
    slow.push_back("uniaxial_compression.strain_rate_per_s=0.5");
    std::vector<std::string> fast = elastic;
    fast.push_back("uniaxial_compression.strain_rate_per_s=1.0");
    const PlatenTestResult a = run_case_spec(small_ucs_case(slow), 1);
    const PlatenTestResult b = run_case_spec(small_ucs_case(fast), 1);
    std::cout << "rate: E " << a.youngs_modulus << " / " << b.youngs_modulus << " Pa, E_mid "
              << a.youngs_modulus_mid << " / " << b.youngs_modulus_mid << " Pa at 0.5 / 1 per s, v/c "
              << a.speed_ratio << "\n";
    ASSERT_EQ(a.broken_tension + a.broken_shear, 0u);
    ASSERT_EQ(b.broken_tension + b.broken_shear, 0u);
    ASSERT_GT(a.youngs_modulus, 0.0);
    EXPECT_NEAR(b.youngs_modulus / a.youngs_modulus, 1.0, 0.02)
        << "E at 0.5/s " << a.youngs_modulus << ", at 1/s " << b.youngs_modulus;
    EXPECT_NEAR(b.youngs_modulus_mid / a.youngs_modulus_mid, 1.0, 0.02);
    EXPECT_LT(a.speed_ratio, 1e-4);
}

TEST(UniaxialCompression, SameSeedSameBitsOnOneAndTwoThreads) {
    const CaseSpec spec = small_ucs_case({"uniaxial_compression.max_strain=1e-3"});
    const PlatenTestResult one = run_case_spec(spec, 1);
    const PlatenTestResult again = run_case_spec(spec, 1);
    const PlatenTestResult two = run_case_spec(spec, 2);
    EXPECT_EQ(one.state_hash, again.state_hash);
    EXPECT_EQ(one.state_hash, two.state_hash);
    EXPECT_EQ(one.peak_stress, two.peak_stress);
    const PlatenTestResult other =
        run_case_spec(small_ucs_case({"uniaxial_compression.max_strain=1e-3", "specimen.seed=2"}), 1);
    EXPECT_NE(one.state_hash, other.state_hash);
}

TEST(Brazilian, TensileStrengthIsTwiceThePeakLoadOverPiDT) {
    const CaseSpec spec =
        load_case(std::string(OREBREAK_SOURCE_DIR) + "/examples/rock_tests/brazilian.toml",
                  {"specimen.diameter_mm=16", "specimen.height_mm=8", "specimen.counts.d1=600",
                   "specimen.counts.d2=140", "specimen.counts.d3=0", "brazilian.rate_check=false",
                   "brazilian.frame_interval_strain=0", "brazilian.max_strain=0.05"});
    const PlatenTestResult r = run_case_spec(spec, 1);
    EXPECT_DOUBLE_EQ(r.geometry.diameter, 0.016);
    EXPECT_DOUBLE_EQ(r.geometry.thickness, 0.008);
    std::cout << "brazilian: BTS " << r.peak_stress << " Pa, peak load " << r.peak_force << " N, " << r.steps
              << " steps\n";
    ASSERT_GT(r.peak_force, 0.0);
    EXPECT_NEAR(r.peak_stress, 2.0 * r.peak_force / (pi * 0.016 * 0.008), 1e-9 * r.peak_stress);
    EXPECT_GT(r.broken_tension + r.broken_shear, 0u);
}

namespace {

/// The mean stress tensor (tension positive) of the bonds and contacts whose midpoint lies within
/// `radius` of the disc's axis (z), over the cylinder of that radius through the thickness `t`.
Eigen::Matrix3d centre_stress(const Simulation& sim, double radius_m, double t) {
    const ParticleStore& p = sim.particles();
    const BondStore& b = sim.bonds();
    Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
    auto add = [&](std::size_t i, std::size_t j, const Vec3& f_on_i) {
        const Vec3 mid = 0.5 * (p.position[i] + p.position[j]);
        if (std::hypot(mid.x(), mid.y()) > radius_m) return;
        sum -= f_on_i * (p.position[i] - p.position[j]).transpose();
    };
    for (std::size_t k = 0; k < b.size(); ++k)
        if (b.intact[k]) add(b.index_a[k], b.index_b[k], sim.bond_force(k));
    const VerletList& n = sim.neighbors();
    for (std::size_t k = 0; k < n.size(); ++k) {
        const std::uint32_t i = n.pair_i[k], j = n.pair_j[k];
        Vec3 f = sim.pair_force(k);
        // A bonded pair's record holds its bond's force too (counted above): keep its contact only.
        const std::int64_t bond = b.find_intact(i, j);
        if (bond >= 0)
            f -= b.index_a[static_cast<std::size_t>(bond)] == i ? sim.bond_force(bond)
                                                                : Vec3(-sim.bond_force(bond));
        add(i, j, f);
    }
    return sum / (pi * radius_m * radius_m * t);
}

}  // namespace

TEST(Brazilian, CentreStressOfAnElasticDiscMatchesHondros) {
    const CaseSpec spec =
        load_case(std::string(OREBREAK_SOURCE_DIR) + "/examples/rock_tests/brazilian.toml",
                  {"bonds.strength_scale=1e6", "brazilian.rate_check=false", "brazilian.strain_rate_per_s=2",
                   "brazilian.max_strain=6e-3", "brazilian.frame_interval_strain=1e-3"});
    const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    const PlatenCase& pc = std::get<PlatenCase>(spec.scenario);
    Specimen sp = build_specimen(pc.recipe.specimen, pc.recipe.types, mt, pc.recipe.bond_rules, 1);
    const double d = sp.envelope.size.x(), t = sp.envelope.size.z();
    BuiltSpecimen b{std::move(sp.particles), std::move(sp.bonds)};
    const TimeStepReport report =
        platen_test_time_step(b, mt, pc.platen_test, sp.envelope, spec.time.criteria);
    struct Frame {
        double load = 0.0;
        double alpha = 0.0;  // half the loaded arc (rad)
        Eigen::Matrix3d stress = Eigen::Matrix3d::Zero();
    };
    std::vector<Frame> frames;
    const PlatenFrameWriter capture = [&](int, const Simulation& sim) {
        Frame f;
        for (std::size_t k = 0; k < sim.particles().size(); ++k)
            f.load += 0.5 * (sim.wall_contact(0, k).force.x() - sim.wall_contact(1, k).force.x());
        f.stress = centre_stress(sim, d / 6.0, t);  // rho = 1/3
        // The loaded arc: the farthest centre from the loaded diameter among the particles on a platen.
        double half_width = 0.0;
        const ParticleStore& pp = sim.particles();
        for (std::size_t k = 0; k < pp.size(); ++k)
            if (sim.wall_contact(0, k).overlap > 0.0 || sim.wall_contact(1, k).overlap > 0.0)
                half_width = std::max(half_width, std::abs(pp.position[k].y()));
        f.alpha = std::asin(std::min(1.0, half_width / (0.5 * d)));
        frames.push_back(f);
    };
    const PlatenTestResult r =
        run_platen_test(std::move(b), mt, sp.envelope, platen_test_setup(spec, report.stable, 1), capture);
    ASSERT_EQ(r.broken_tension + r.broken_shear, 0u);
    ASSERT_GE(frames.size(), 3u);
    const double rho = 1.0 / 3.0;
    const Frame& last = frames.back();
    const double nominal = 2.0 * last.load / (pi * d * t);
    const double syy = last.stress(1, 1) / (nominal * (1.0 - rho * rho));
    const double sxx = last.stress(0, 0) / (-3.0 * nominal * (1.0 - rho * rho / 3.0));
    std::cout << "hondros: load " << last.load << " N, alpha " << last.alpha * 180.0 / pi
              << " deg, sigma_yy / reference " << syy << ", sigma_xx / reference " << sxx << "\n";
    ASSERT_GT(nominal, 0.0);
    EXPECT_LT(last.alpha, 8.0 * pi / 180.0);
    EXPECT_NEAR(syy, 1.0, 0.08);
    EXPECT_NEAR(sxx, 1.0, 0.08);
}

TEST(RockTestRuns, WriteTheCurvesPlotsFramesAndSummaryKeys) {
    struct Case {
        std::string file, table;
        std::vector<std::string> sets, keys;
    };
    const std::vector<Case> cases{
        {"ucs.toml",
         "uniaxial_compression",
         {"specimen.diameter_mm=10", "specimen.height_mm=20", "specimen.counts.d1=400",
          "specimen.counts.d2=160", "specimen.counts.d3=0"},
         {"ucs_pa", "youngs_modulus_pa", "youngs_modulus_mid_pa", "poisson_ratio", "strain_at_peak",
          "platen_speed_to_wave_speed", "wave_speed_m_s", "cross_section_m2"}},
        {"brazilian.toml",
         "brazilian",
         {"specimen.diameter_mm=16", "specimen.height_mm=8", "specimen.counts.d1=600",
          "specimen.counts.d2=140", "specimen.counts.d3=0"},
         {"bts_pa", "disc", "strain_at_peak"}}};
    for (const Case& c : cases) {
        const std::string out = test::temp_dir("ob_rock_" + c.table).string();
        std::vector<std::string> args{"run",
                                      std::string(OREBREAK_SOURCE_DIR) + "/examples/rock_tests/" + c.file,
                                      "--out",
                                      out,
                                      "--overwrite",
                                      "--set",
                                      c.table + ".max_strain=1e-3",
                                      "--set",
                                      c.table + ".frame_interval_strain=5e-4"};
        for (const std::string& set : c.sets) {
            args.push_back("--set");
            args.push_back(set);
        }
        const auto r = test::cli(args);
        ASSERT_EQ(r.code, 0) << r.err;
        for (const char* f :
             {"curve.csv", "curve_plot.gp", "frames.pvd", "frames/f_00000.vtu", "config.resolved.toml"})
            EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(out) / f)) << c.table << ": " << f;
        const std::string csv = test::read_text(out + "/curve.csv");
        EXPECT_EQ(csv.rfind("time_s,travel_m,platen_strain,force_moving_n,force_fixed_n,stress_pa,", 0), 0u);
        const nlohmann::json j = nlohmann::json::parse(test::read_text(out + "/summary.json"));
        for (const std::string& k : c.keys) EXPECT_TRUE(j.contains(k)) << c.table << ": " << k;
        for (const char* k :
             {"bonds", "bonds_broken", "end_reason", "rate_check", "state_hash", "peak_force_n"})
            EXPECT_TRUE(j.contains(k)) << c.table << ": " << k;
        EXPECT_TRUE(j["rate_check"].contains("peak_change"));
        EXPECT_EQ(j["end_reason"], "max_strain");
        // Stopped at 1e-3 strain, long before failure: no strength, only the largest stress, said so.
        EXPECT_EQ(j["peak_reached"], false) << c.table;
        EXPECT_GT(j["largest_stress_pa"].get<double>(), 0.0) << c.table;
        EXPECT_TRUE(j[c.keys.front()].is_null()) << c.table << ": " << c.keys.front();
        EXPECT_NE(r.out.find(c.table == "brazilian" ? "no BTS" : "no UCS"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("raise " + c.table + ".max_strain"), std::string::npos) << r.out;
        const auto again = test::cli({"check", out + "/config.resolved.toml"});
        EXPECT_EQ(again.code, 0) << again.err;
        std::filesystem::remove_all(out);
    }
}
