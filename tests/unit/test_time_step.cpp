// Unit tests of the stable time-step criteria (integrate/time_step.hpp) against verification.md §1.2
// and §5. Expected values are recomputed here from the closed-form Hertz solution or taken from the
// document's tables, never from the code's output.
#include "integrate/time_step.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace {

constexpr double pi = std::numbers::pi;
constexpr double inf = std::numeric_limits<double>::infinity();

double sphere_mass(double radius, double density) {
    return 4.0 / 3.0 * pi * radius * radius * radius * density;
}

/// Maximum overlap of an elastic Hertz impact at relative speed v (verification.md §1.2).
double hertz_delta_max(double m_star, double r_star, double e_star, double v) {
    return std::pow(15.0 * m_star * v * v / (16.0 * e_star * std::sqrt(r_star)), 0.4);
}

/// Exact Hertz contact duration 2.9432751 delta_max / v (verification.md §1.2).
double hertz_duration_exact(double m_star, double r_star, double e_star, double v) {
    return 2.9432751 * hertz_delta_max(m_star, r_star, e_star, v) / v;
}

// Rayleigh step of the worked example (R = 0.5 mm, rho = 2700, E = 50 GPa, nu = 0.25): T_R = 0.629 us
// and 0.2 T_R = 0.126 us. Reference: verification.md §5. Tolerance 0.5 %: the document prints 3 digits.
TEST(TimeStep, RayleighWorkedExample) {
    const double e = 50e9;
    const double nu = 0.25;
    const double g = e / (2.0 * (1.0 + nu));
    const double t_r = ob::rayleigh_time_step(0.5e-3, 2700.0, g, nu);
    EXPECT_NEAR(t_r, 0.629e-6, 0.005 * 0.629e-6);
    EXPECT_NEAR(0.2 * t_r, 0.126e-6, 0.005 * 0.126e-6);
}

// The Rayleigh step follows T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766): linear in R, in sqrt(rho/G).
// Reference: verification.md §5 formula. Tolerance 1e-14 relative: same formula, round-off only.
TEST(TimeStep, RayleighScaling) {
    for (double r : {1e-4, 2.5e-3, 0.1})
        for (double nu : {0.0, 0.2, 0.35}) {
            const double rho = 3000.0;
            const double g = 1.5e10;
            const double expected = pi * r * std::sqrt(rho / g) / (0.1631 * nu + 0.8766);
            EXPECT_NEAR(ob::rayleigh_time_step(r, rho, g, nu), expected, 1e-14 * expected);
        }
}

// t_c = 2.87 (m*^2/(R* E*^2 v))^{1/5} agrees with the exact 2.9432751 delta_max / v over the Chung & Ooi
// cases and the worked example. Reference: verification.md §1.2. Tolerance 0.1 %: 2.87 is the exact
// coefficient 2.9432751 (15/16)^{2/5} = 2.8683 rounded (0.06 % off).
TEST(TimeStep, HertzDurationMatchesClosedForm) {
    struct Case {
        double m_star, r_star, e_star, v;
    };
    const double e_ore = 50e9 / (2.0 * (1.0 - 0.25 * 0.25));  // two equal ore spheres
    const Case cases[] = {
        {sphere_mass(0.01, 2800.0) / 2.0, 0.005, 2.5e10, 20.0},     // T1 glass
        {sphere_mass(0.01, 2500.0) / 2.0, 0.005, 1.0667e10, 20.0},  // T1 limestone
        {sphere_mass(0.1, 2699.0), 0.1, 7.692e10, 0.2},             // T2 Al alloy on a rigid wall
        {sphere_mass(0.0025, 4000.0), 0.0025, 4.012e11, 3.9},       // T3 Al oxide on a rigid wall
        {sphere_mass(0.5e-3, 2700.0) / 2.0, 0.25e-3, e_ore, 5.0},   // worked example, §5
        {sphere_mass(0.5e-3, 2700.0) / 2.0, 0.25e-3, e_ore, 1e-3},
    };
    for (const Case& c : cases) {
        const double expected = hertz_duration_exact(c.m_star, c.r_star, c.e_star, c.v);
        EXPECT_NEAR(ob::hertz_contact_duration(c.m_star, c.r_star, c.e_star, c.v), expected, 1e-3 * expected)
            << "m* = " << c.m_star << ", v = " << c.v;
    }
}

// Table values: T1 glass (R = 0.01, rho = 2800, E* = 2.5e10, v = 20) has delta_max = 274.1 um and
// t_c = 40.34 us; the worked example at 5 m/s has t_c = 2.56 us. Reference: verification.md §1.2 and §5.
// Tolerance 0.5 % for t_c (3-4 printed digits plus the rounded 2.87); 0.05 % for delta_max (4 digits,
// checks this test's own closed form).
TEST(TimeStep, HertzDurationTableValues) {
    const double m_star = sphere_mass(0.01, 2800.0) / 2.0;  // two equal spheres
    const double r_star = 0.01 / 2.0;
    EXPECT_NEAR(hertz_delta_max(m_star, r_star, 2.5e10, 20.0), 274.1e-6, 5e-4 * 274.1e-6);
    EXPECT_NEAR(ob::hertz_contact_duration(m_star, r_star, 2.5e10, 20.0), 40.34e-6, 5e-3 * 40.34e-6);

    const double e_ore = 50e9 / (2.0 * (1.0 - 0.25 * 0.25));
    const double t_ore = ob::hertz_contact_duration(sphere_mass(0.5e-3, 2700.0) / 2.0, 0.25e-3, e_ore, 5.0);
    EXPECT_NEAR(t_ore, 2.56e-6, 5e-3 * 2.56e-6);
}

// No impact speed means no Hertz limit: the criterion is infinite. Reference: time_step.hpp contract.
TEST(TimeStep, HertzDurationWithoutSpeedIsInfinite) {
    EXPECT_EQ(ob::hertz_contact_duration(1e-3, 1e-3, 1e10, 0.0), inf);
    EXPECT_EQ(ob::hertz_contact_duration(1e-3, 1e-3, 1e10, -1.0), inf);
}

// finalise() takes the smallest criterion, names it, and applies the safety factor; infinite criteria
// never govern. Reference: dt = S min(criteria), verification.md §5. Exact: one multiplication.
TEST(TimeStep, FinalisePicksMinimumTimesSafety) {
    ob::TimeStepReport r;
    r.safety_factor = 0.8;
    r.criteria = {{"rayleigh", 0.126e-6, ""},
                  {"hertz", 0.051e-6, ""},
                  {"bond", inf, "no bonds"},
                  {"bond_rotational", 0.074e-6, ""}};
    ob::finalise(r);
    EXPECT_EQ(r.governing, "hertz");
    EXPECT_EQ(r.stable, 0.8 * 0.051e-6);

    // An infinite criterion placed first is ignored as well.
    r.criteria = {{"hertz", inf, "v = 0"}, {"rayleigh", 0.126e-6, ""}, {"bond", 0.19e-6, ""}};
    ob::finalise(r);
    EXPECT_EQ(r.governing, "rayleigh");
    EXPECT_EQ(r.stable, 0.8 * 0.126e-6);

    // Criteria are reported before the safety factor: it is applied once, not accumulated.
    ob::finalise(r);
    EXPECT_EQ(r.stable, 0.8 * 0.126e-6);
}

// With no finite criterion there is no limit: stable stays infinite and nothing governs (the caller
// must then require an explicit dt). Reference: time_step.hpp contract; exact.
TEST(TimeStep, FinaliseWithoutFiniteCriteria) {
    ob::TimeStepReport r;
    r.safety_factor = 0.5;
    r.governing = "stale";
    r.criteria = {{"hertz", inf, ""}};
    ob::finalise(r);
    EXPECT_EQ(r.stable, inf);
    EXPECT_TRUE(r.governing.empty());

    r.criteria.clear();
    ob::finalise(r);
    EXPECT_EQ(r.stable, inf);
    EXPECT_TRUE(r.governing.empty());
}

}  // namespace
