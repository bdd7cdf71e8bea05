// Chung & Ooi (2011) particle-impact benchmarks, Tests 1-8, run from the example case files.
// References and tolerances: shared/reference/verification.md §1 (gates of §1.4). Expected values are
// recomputed here from the closed-form Hertz solution and the rigid-body gross-sliding relations.
#include "support/impact_case.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace ob;
using namespace ob::test;

namespace {

double rel(double sim, double ref) { return std::abs(sim - ref) / std::abs(ref); }
std::string num(double v) {
    char b[64];
    std::snprintf(b, sizeof b, "%.17g", v);
    return b;
}
std::string vec3(double x, double y, double z) { return "[" + num(x) + "," + num(y) + "," + num(z) + "]"; }

double e_star_pair(double e1, double nu1, double e2, double nu2) {
    return 1.0 / ((1 - nu1 * nu1) / e1 + (1 - nu2 * nu2) / e2);
}
double e_star_wall(double e, double nu) { return e / (1 - nu * nu); }

// Tests 1 and 2: elastic normal impact, 0.5 % gate at 100 steps per contact (the files' setting).
struct ElasticCase {
    const char* file;
    double e, nu, rho, r, v_rel;
    bool wall;
};

class ElasticImpact : public ::testing::TestWithParam<ElasticCase> {};

TEST_P(ElasticImpact, MatchesClosedFormHertz) {
    const ElasticCase c = GetParam();
    const double m = sphere_mass(c.rho, c.r);
    const Hertz h = c.wall ? hertz_closed_form(m, c.r, e_star_wall(c.e, c.nu), c.v_rel)
                           : hertz_closed_form(m / 2, c.r / 2, e_star_pair(c.e, c.nu, c.e, c.nu), c.v_rel);
    const ImpactResult r = run_example(c.file);
    ASSERT_TRUE(r.separated);
    EXPECT_LT(rel(r.max_overlap, h.overlap), 5e-3);
    EXPECT_LT(rel(r.max_normal_force, h.force), 5e-3);
    EXPECT_LT(rel(r.contact_duration, h.duration), 5e-3);
    EXPECT_NEAR(r.restitution_normal, 1.0, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(
    ChungOoi, ElasticImpact,
    ::testing::Values(ElasticCase{"chung_ooi/test1_glass.toml", 4.8e10, 0.20, 2800, 0.01, 20.0, false},
                      ElasticCase{"chung_ooi/test1_limestone.toml", 2.0e10, 0.25, 2500, 0.01, 20.0, false},
                      ElasticCase{"chung_ooi/test2_al_alloy.toml", 7.0e10, 0.30, 2699, 0.10, 0.2, true},
                      ElasticCase{"chung_ooi/test2_mg_alloy.toml", 4.0e10, 0.35, 1800, 0.10, 0.2, true}));

// The published table values for Test 1 glass, as a cross-check of the closed form above
// (verification.md §1.2: 274.1 um, 10.697 kN, 40.34 us; printed to 4 digits, hence 0.1 %).
TEST(ChungOoi, Test1GlassMatchesPublishedTable) {
    const ImpactResult r = run_example("chung_ooi/test1_glass.toml");
    EXPECT_LT(rel(r.max_overlap, 274.1e-6), 1e-3);
    EXPECT_LT(rel(r.max_normal_force, 10.697e3), 1e-3);
    EXPECT_LT(rel(r.contact_duration, 40.34e-6), 1e-3);
}

// Second-order convergence of velocity Verlet on the Hertz impact: the peak-force and peak-overlap
// errors fall ~4x when the step halves (verification.md §1.4 table: 0.87 % -> 0.20 % from 10 to 20
// steps per contact). Coarse steps are used so the error is far above rounding.
TEST(ChungOoi, Test1ConvergesAtSecondOrder) {
    const double m = sphere_mass(2800, 0.01);
    const Hertz h = hertz_closed_form(m / 2, 0.005, e_star_pair(4.8e10, 0.2, 4.8e10, 0.2), 20.0);
    const std::string file = "chung_ooi/test1_glass.toml";
    const double dt10 = h.duration / 10.0;
    const ImpactResult a = run_example(file, {"time.dt_s=" + num(dt10), "time.force_dt=true"});
    const ImpactResult b = run_example(file, {"time.dt_s=" + num(dt10 / 2), "time.force_dt=true"});
    const ImpactResult c = run_example(file, {"time.dt_s=" + num(dt10 / 4), "time.force_dt=true"});
    for (auto pick : {&ImpactResult::max_normal_force, &ImpactResult::max_overlap}) {
        const double ref = pick == &ImpactResult::max_normal_force ? h.force : h.overlap;
        const double ea = std::abs(a.*pick - ref), eb = std::abs(b.*pick - ref), ec = std::abs(c.*pick - ref);
        EXPECT_GT(ea / eb, 3.0);
        EXPECT_LT(ea / eb, 5.5);
        EXPECT_GT(eb / ec, 3.0);
        EXPECT_LT(eb / ec, 5.5);
    }
}

// Test 3: restitution recovered for e_in = 0.2 ... 1 (default no-tension convention: exact e by
// construction of the damping ratio; gate 1e-3 from §1.4).
class Restitution : public ::testing::TestWithParam<std::tuple<const char*, double>> {};

TEST_P(Restitution, OutputEqualsInput) {
    const auto [file, e] = GetParam();
    const ImpactResult r = run_example(file, {"materials.0.restitution=" + num(e)});
    ASSERT_TRUE(r.separated);
    EXPECT_NEAR(r.restitution_normal, e, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(ChungOoiTest3, Restitution,
                         ::testing::Combine(::testing::Values("chung_ooi/test3_al_oxide.toml",
                                                              "chung_ooi/test3_cast_iron.toml"),
                                            ::testing::Values(0.2, 0.4, 0.5, 0.6, 0.8, 0.9, 0.98, 1.0)));

// The EDEM conventions of verification.md §1.2: with the attractive tail kept, e_out = e_in; with the
// EDEM damping clipped at zero force, e_out follows the "clipped" column, which is recomputed here by an
// independent RK4 integration of the dimensional one-degree-of-freedom contact (t_c/160000 steps).
double clipped_edem_restitution(double e_in, double m, double r, double e_star, double v0) {
    const double beta = -std::log(e_in) / std::sqrt(std::log(e_in) * std::log(e_in) + M_PI * M_PI);
    const double tc = hertz_closed_form(m, r, e_star, v0).duration;
    const double h = tc / 160000.0;
    auto acc = [&](double d, double v) {
        if (d <= 0) return 0.0;
        const double sn = 2 * e_star * std::sqrt(r * d);
        double f = 4.0 / 3.0 * e_star * std::sqrt(r) * std::pow(d, 1.5) +
                   2 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(sn * m) * v;
        return -std::max(f, 0.0) / m;
    };
    double d = 0, v = v0;
    for (int k = 0; k < 10000000; ++k) {
        const double k1d = v, k1v = acc(d, v);
        const double k2d = v + h / 2 * k1v, k2v = acc(d + h / 2 * k1d, v + h / 2 * k1v);
        const double k3d = v + h / 2 * k2v, k3v = acc(d + h / 2 * k2d, v + h / 2 * k2v);
        const double k4d = v + h * k3v, k4v = acc(d + h * k3d, v + h * k3v);
        const double dn = d + h / 6 * (k1d + 2 * k2d + 2 * k3d + k4d);
        const double vn = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
        if (k > 0 && dn <= 0) return -(v + (vn - v) * d / (d - dn)) / v0;
        d = dn;
        v = vn;
    }
    return 0;
}

TEST(ChungOoiTest3, EdemConventions) {
    const double m = sphere_mass(4000, 0.0025);
    const double es = e_star_wall(3.8e11, 0.23);
    for (double e : {0.2, 0.5, 0.8}) {
        const ImpactResult tail =
            run_example("chung_ooi/test3_al_oxide.toml",
                        {"materials.0.restitution=" + num(e), "contact.normal_damping=edem"});
        // (the example runs at 200 steps per contact: the damping force grows as d^{1/4} from the
        // start of contact, which limits the scheme to order 1.25 in e; 1e-3 needs >= 100 steps)
        EXPECT_NEAR(tail.restitution_normal, e, 1e-3) << "e = " << e;
        const ImpactResult clip =
            run_example("chung_ooi/test3_al_oxide.toml",
                        {"materials.0.restitution=" + num(e), "contact.normal_damping=edem_clipped"});
        const double ref = clipped_edem_restitution(e, m, 0.0025, es, 3.9);
        EXPECT_NEAR(clip.restitution_normal, ref, 1e-3) << "e = " << e;
        EXPECT_GT(clip.restitution_normal, e + 0.005);  // clipping raises the restitution
    }
    // The independent oracle reproduces the published clipped column (0.3249 at e = 0.2, 4 digits).
    EXPECT_NEAR(clipped_edem_restitution(0.2, m, 0.0025, es, 3.9), 0.3249, 2e-4);
}

// Test 4: oblique impact at constant speed; gross sliding for theta >= 32.5 deg. Analytic rigid-body
// values (verification.md §1.3), gate 1 %. Spin sign: our +x motion gives w_y > 0.
class Oblique : public ::testing::TestWithParam<double> {};

TEST_P(Oblique, GrossSlidingMatchesRigidBody) {
    const double theta = GetParam();
    const ImpactResult r = run_example("chung_ooi/test4_oblique_al_oxide.toml",
                                       {"impact.projectile.incidence_angle_deg=" + num(theta)});
    const double mu = 0.092, e = 0.98, v = 3.9, radius = 0.0025;
    const double vn = v * std::cos(theta * M_PI / 180), vt = v * std::sin(theta * M_PI / 180);
    const double vt_out = vt - mu * (1 + e) * vn;
    const double w_out = 2.5 * mu * (1 + e) * vn / radius;
    EXPECT_LT(rel(r.rebound_velocity.x() / vt, vt_out / vt), 1e-2);
    EXPECT_LT(rel(r.rebound_angular_velocity.y(), w_out), 1e-2);
    // Contact-point rebound angle, tan = (v_t' - R w') / v_n'.
    const double angle = std::atan((r.rebound_velocity.x() - radius * r.rebound_angular_velocity.y()) /
                                   r.rebound_velocity.z());
    const double angle_ref = std::atan((vt_out - radius * w_out) / (e * vn));
    EXPECT_LT(rel(angle, angle_ref), 1e-2);
}

INSTANTIATE_TEST_SUITE_P(ChungOoiTest4, Oblique, ::testing::Values(40.0, 50.0, 60.0, 70.0, 80.0, 85.0));

// Test 4, the published analytic table as a cross-check (verification.md §1.3, 4 digits): e_t at 50 deg.
TEST(ChungOoiTest4, PublishedTable50Degrees) {
    const ImpactResult r = run_example("chung_ooi/test4_oblique_al_oxide.toml");
    EXPECT_NEAR(r.rebound_velocity.x() / (3.9 * std::sin(50 * M_PI / 180)), 0.8471, 2e-3);
    EXPECT_NEAR(r.rebound_angular_velocity.y(), 456.7, 0.01 * 456.7);
}

// Test 5: constant normal velocity, varying tangential velocity; gross sliding for psi1 >= 7 gives
// psi2 = psi1 - 7 and R w'/(mu v_n) = 5. Gate 1 % of psi1 on psi2 (psi2 is a difference and passes
// through small values). The torque uses the lever arm from the centre to the contact point, R - d: for
// steel d/R < 0.7 % and the 1 % gates hold; polyethylene reaches d/R = 2.7 % at 5 m/s, which lowers
// R w' by up to that fraction against the rigid-body formula (which assumes d = 0), so its spin is gated
// at 3 % and its psi2 (which contains R w'/(mu v_n) = 5) at 1 % of psi1 plus 5 x 2.7 %.
class TangentialSweep : public ::testing::TestWithParam<std::tuple<const char*, double>> {};

TEST_P(TangentialSweep, GrossSliding) {
    const auto [file, psi1] = GetParam();
    const double mu = 0.3, vn = 5.0, radius = 1e-5;
    const double vt = psi1 * mu * vn;
    const ImpactResult r = run_example(file, {"impact.projectile.velocity_m_s=" + vec3(vt, 0, -vn)});
    const double v_contact = r.rebound_velocity.x() - radius * r.rebound_angular_velocity.y();
    const double psi2 = v_contact / (mu * r.rebound_velocity.z());
    const bool steel = std::string(file).find("steel") != std::string::npos;
    EXPECT_NEAR(psi2, psi1 - 7.0, 1e-2 * psi1 + (steel ? 0.0 : 5.0 * 0.027));
    const double spin = radius * r.rebound_angular_velocity.y() / (mu * vn);
    EXPECT_NEAR(spin, 5.0, (steel ? 1e-2 : 3e-2) * 5.0);
    EXPECT_NEAR(r.rebound_velocity.x(), vt - 2 * mu * vn, 1e-2 * vt);
}

INSTANTIATE_TEST_SUITE_P(ChungOoiTest5, TangentialSweep,
                         ::testing::Combine(::testing::Values("chung_ooi/test5_steel.toml",
                                                              "chung_ooi/test5_polyethylene.toml"),
                                            ::testing::Values(8.0, 10.0, 12.96, 20.0)));

// Tests 6 and 8: spin against a plane or a much larger, heavier, stiffer sphere; gross sliding
// (chi <= 1) gives beta = chi - 1 and tan(recoil) = (tan(theta) - 3.5 mu (1 + e)) / e. Gate: 1 % of
// the incident contact-point speed.
class Spin : public ::testing::TestWithParam<std::tuple<const char*, double>> {};

TEST_P(Spin, GrossSliding) {
    const auto [file, chi] = GetParam();
    const double mu = 0.4, e = 0.5, vn = 0.2, radius = 0.1;
    const double v_st = 3.5 * mu * (1 + e) * vn / chi;  // contact-point speed, along +x
    const double wy = -v_st / radius;
    const ImpactResult r = run_example(file, {"impact.projectile.angular_velocity_rad_s=" + vec3(0, wy, 0)});
    // Contact-point velocity after impact, relative to the (almost immobile) target surface.
    Vec3 target_point = r.target_rebound_velocity;
    if (std::string(file).find("two_sizes") != std::string::npos)
        target_point += r.target_rebound_angular_velocity.cross(Vec3(0, 0, 0.5));
    const double v_st_out =
        (r.rebound_velocity.x() - radius * r.rebound_angular_velocity.y()) - target_point.x();
    const double beta = -v_st_out / v_st;
    EXPECT_NEAR(beta, chi - 1.0, 1e-2);
    const double tan_in = v_st / vn;
    const double tan_out = v_st_out / (r.rebound_velocity.z() - r.target_rebound_velocity.z());
    EXPECT_NEAR(tan_out, (tan_in - 3.5 * mu * (1 + e)) / e, 1e-2 * tan_in);
}

INSTANTIATE_TEST_SUITE_P(ChungOoiTest6And8, Spin,
                         ::testing::Combine(::testing::Values("chung_ooi/test6_spin_al_alloy.toml",
                                                              "chung_ooi/test8_two_sizes.toml"),
                                            ::testing::Values(0.2, 0.5, 0.8, 1.0)));

// Test 7: equal and opposite spins of identical spheres give no slip: the tangential velocity stays
// exactly 0 and the spins are unchanged, for any spin (exact symmetry; gate 1e-10 relative).
class OppositeSpins : public ::testing::TestWithParam<std::tuple<std::string, double>> {};

TEST_P(OppositeSpins, NoSlipExactly) {
    const auto [material, w] = GetParam();
    std::vector<std::string> sets{"impact.projectile.angular_velocity_rad_s=" + vec3(0, w, 0),
                                  "impact.target_sphere.angular_velocity_rad_s=" + vec3(0, -w, 0)};
    if (material == "copper")
        sets.insert(sets.end(), {"materials.0.density_kg_m3=8900", "materials.0.youngs_modulus_pa=1.2e11",
                                 "materials.0.poisson_ratio=0.35"});
    const ImpactResult r = run_example("chung_ooi/test7_spins_al_alloy.toml", sets);
    ASSERT_TRUE(r.separated);
    EXPECT_LE(std::abs(r.rebound_velocity.x()), 1e-10 * 0.2);
    EXPECT_LE(std::abs(r.rebound_angular_velocity.y() - w), 1e-10 * w);
    EXPECT_LE(std::abs(r.target_rebound_angular_velocity.y() + w), 1e-10 * w);
}

INSTANTIATE_TEST_SUITE_P(ChungOoiTest7, OppositeSpins,
                         ::testing::Combine(::testing::Values(std::string("al_alloy"), std::string("copper")),
                                            ::testing::Values(0.175, 1.75, 8.0, 22.9)));

}  // namespace
