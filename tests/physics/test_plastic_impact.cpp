// A sphere of an elastic-perfectly plastic material striking a rigid wall (the elastic-plastic option of the
// contact law, docs/models/hertz_mindlin.md): the coefficient of restitution against Thornton's (1997)
// closed form
//   e = sqrt(6 sqrt(3) / 5) sqrt(1 - x^2 / 6) [x / (x + 2 sqrt(6/5 - x^2 / 5))]^{1/4},   x = V_y / V_i,
//   V_y = 1.56 sqrt(p_y^5 / (E*^4 rho)),
// and the largest overlap against the energy balance 1/2 m V_i^2 = W(d_max) along the loading curve.
// The case is Chung & Ooi's Test 2 sphere (examples/chung_ooi/test2_al_alloy.toml: R = 0.1 m, E = 70 GPa,
// nu = 0.3, no viscous damping, 100 steps per Hertz contact) with a limiting pressure that puts V_y at 0.02
// m/s. Gates: 0.1 % on e and on d_max (both are met to 3e-5 at this step), above the step's error (the
// plastic force has kinks at yield and at the turn); V_y is computed exactly (pi^2 / sqrt(40), the 1.56).
#include "support/impact_case.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace ob;
using namespace ob::test;

namespace {

double thornton_restitution(double x) {
    return std::sqrt(6.0 * std::sqrt(3.0) / 5.0) * std::sqrt(1.0 - x * x / 6.0) *
           std::pow(x / (x + 2.0 * std::sqrt(6.0 / 5.0 - x * x / 5.0)), 0.25);
}

}  // namespace

class PlasticImpact : public ::testing::TestWithParam<double> {};

TEST_P(PlasticImpact, RestitutionMatchesThornton) {
    const double ratio = GetParam();  // V_i / V_y
    const double e = 7.0e10, nu = 0.3, rho = 2699.0, radius = 0.1;
    const double e_star = e / (1.0 - nu * nu);
    const double v_y = 0.02;
    const double p_y = std::pow(std::pow(v_y / 1.56, 2) * std::pow(e_star, 4) * rho, 0.2);
    const double v_i = ratio * v_y;
    CaseSpec spec = load_case(example("chung_ooi/test2_al_alloy.toml"),
                              {"impact.projectile.velocity_m_s=[0.0, 0.0, -" + std::to_string(v_i) + "]"});
    spec.materials[0].contact_yield_pressure = p_y;
    const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    ASSERT_EQ(mt.pair(0, 1).yield_pressure, p_y);
    const TimeStepReport report = impact_time_step(spec, mt);
    const ImpactResult r = run_impact(spec, mt, report.stable, 1);
    ASSERT_TRUE(r.separated);

    const double v_y_exact =
        pi * pi / std::sqrt(40.0) * std::sqrt(std::pow(p_y, 5) / (std::pow(e_star, 4) * rho));
    EXPECT_NEAR(r.restitution_normal, thornton_restitution(v_y_exact / v_i),
                1e-3 * thornton_restitution(v_y_exact / v_i));

    // d_max from 1/2 m V_i^2 = W(d_max) (bisection on the loading curve's work).
    const double m = sphere_mass(rho, radius);
    const double d_y = radius * std::pow(pi * p_y / (2.0 * e_star), 2);
    const double f_y = 4.0 / 3.0 * e_star * std::sqrt(radius) * std::pow(d_y, 1.5);
    auto work = [&](double d) {
        return d <= d_y ? 8.0 / 15.0 * e_star * std::sqrt(radius) * std::pow(d, 2.5)
                        : 0.4 * f_y * d_y + f_y * (d - d_y) + 0.5 * pi * p_y * radius * (d - d_y) * (d - d_y);
    };
    double lo = 0.0, hi = radius;
    for (int k = 0; k < 200; ++k) {
        const double mid = 0.5 * (lo + hi);
        (work(mid) < 0.5 * m * v_i * v_i ? lo : hi) = mid;
    }
    EXPECT_NEAR(r.max_overlap, lo, 1e-3 * lo);
}

INSTANTIATE_TEST_SUITE_P(Thornton1997, PlasticImpact, ::testing::Values(2.0, 5.0, 10.0, 30.0));
