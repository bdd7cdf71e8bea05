// A binary head-on collision of two identical spheres under the linear spring-dashpot law, run through the
// engine (scenario impact, examples/contact_laws/linear_spring_binary.toml). The law's normal equation
// m* d'' + c_n d' + k_n d = 0 has closed forms for the contact (Cundall & Strack 1979; Tsuji et al. 1992):
//   t_c = pi / sqrt(k_n/m* - (c_n / 2m*)^2),   e = exp(-c_n t_c / (2 m*)),
// with c_n = 2 beta sqrt(m* k_n) and beta from the materials' e, so the measured restitution must be the
// input e and the duration t_c. The case's step is 0.8 t_c0 / 100 (over 100 steps per contact; at least 50
// are required). Gates: the duration to 1 % (its zero crossings are interpolated); the restitution to
// 2 beta w_0 dt + 1e-3, the velocity error of the dashpot force's jumps at the two ends of the contact,
// which fall between steps (derived below). The restitution error falls at least in proportion to dt
// (steps_per_contact = 100, 200, 400 at e = 0.3): it is the step's, not the law's.
#include "support/impact_case.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace ob;
using namespace ob::test;

namespace {

class LinearSpringImpact : public ::testing::TestWithParam<double> {};

TEST_P(LinearSpringImpact, RestitutionAndDurationMatchTheClosedForm) {
    const double e = GetParam();
    CaseSpec spec = load_case(example("contact_laws/linear_spring_binary.toml"), {});
    ASSERT_TRUE(std::holds_alternative<LinearSpring>(spec.contact));
    spec.materials[0].restitution = e;
    const double k_n = std::get<LinearSpring>(spec.contact).normal_stiffness;
    const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    const TimeStepReport report = impact_time_step(spec, mt);
    EXPECT_EQ(report.governing, "linear_contact");
    for (const TimeStepCriterion& c : report.criteria) EXPECT_NE(c.name, "rayleigh");
    const ImpactResult r = run_impact(spec, mt, report.stable, 1);
    ASSERT_TRUE(r.separated);

    const double m = sphere_mass(2800.0, 0.010);
    const double m_star = 0.5 * m;
    const double l = std::log(e);
    const double beta = e < 1.0 ? -l / std::sqrt(l * l + pi * pi) : 0.0;
    const double c_n = 2.0 * beta * std::sqrt(m_star * k_n);
    const double t_c = pi / std::sqrt(k_n / m_star - std::pow(c_n / (2.0 * m_star), 2));
    const double e_closed = std::exp(-c_n * t_c / (2.0 * m_star));
    ASSERT_NEAR(e_closed, e, 1e-12);  // the mapping inverts the closed form
    EXPECT_GE(t_c / r.dt, 50.0);
    // The dashpot force jumps at both ends of the contact (to c_n v0 at the first touch, from -c_n v_e at
    // separation), between steps: each end's impulse is off by up to half a step of it, c_n dt / (2 m*) =
    // beta w_0 dt of the velocity, so e is held to 2 beta w_0 dt (plus 1e-3 of rounding and phase error).
    const double w0_dt = std::sqrt(k_n / m_star) * r.dt;
    EXPECT_NEAR(r.restitution_normal, e, e * (2.0 * beta * w0_dt + 1e-3));
    // The duration from the interpolated zero crossings: 1 %, far above their error at this resolution.
    EXPECT_NEAR(r.contact_duration, t_c, 0.01 * t_c);
    // The spheres are identical and head-on: no tangential force, equal and opposite rebounds.
    EXPECT_NEAR(r.rebound_velocity.z(), -r.target_rebound_velocity.z(),
                1e-9 * std::abs(r.rebound_velocity.z()));
}

INSTANTIATE_TEST_SUITE_P(Restitutions, LinearSpringImpact, ::testing::Values(0.3, 0.7, 1.0));

}  // namespace
