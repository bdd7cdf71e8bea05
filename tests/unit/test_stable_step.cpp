// The running step limit (engine/stable_step.hpp) against its closed form: two touching spheres at a
// known overlap, a sphere pressed on a wall, and a bonded chain (where it must equal the set-up bond
// criteria of integrate/time_step.hpp, which use the same Gershgorin sums). Expected values are computed
// here from the Hertz tangent stiffness k_n = 2 E* sqrt(R* delta), k_t = 8 G* sqrt(R* delta) (and the linear
// spring's own k_n, k_t); the tolerance is rounding (1e-12).
#include "engine/stable_step.hpp"
#include "integrate/bond_spectrum.hpp"
#include "integrate/time_step.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace ob;

namespace {

constexpr double R = 1e-3, RHO = 2700.0, E = 5e10, NU = 0.25;

MaterialTable ore() {
    Material m{.name = "ore",
               .density = RHO,
               .youngs_modulus = E,
               .poisson_ratio = NU,
               .restitution = 0.5,
               .friction = 0.5};
    Material steel{.name = "anvil", .rigid = true};
    return MaterialTable({m, steel}, {}, NormalDamping::no_tension);
}

TEST(RunningStepLimits, TwoTouchingSpheresMatchTheHertzTangentStiffness) {
    const double delta = 2e-6;
    ParticleStore p;
    p.add({.position = Vec3(0, 0, 0), .radius = R, .density = RHO});
    p.add({.position = Vec3(2 * R - delta, 0, 0), .radius = R, .density = RHO});
    SimulationSettings s;
    s.dt = 1e-9;
    Simulation sim(p, ore(), s);
    sim.refresh_forces();
    const MaterialTable mt = ore();
    const PairCoefficients& c = mt.pair(0, 0);
    const double a = std::sqrt(0.5 * R * delta);
    const double kn = 2.0 * c.effective_youngs * a, kt = 8.0 * c.effective_shear * a;
    const RunningStepLimits l = running_step_limits(sim);
    const double m = sim.particles().mass[0], inertia = sim.particles().inertia[0];
    EXPECT_NEAR(l.translational, std::sqrt(2.0 * m / std::max(kn, kt)), 1e-12 * l.translational);
    EXPECT_NEAR(l.rotational, std::sqrt(2.0 * inertia / (kt * R * R)), 1e-12 * l.rotational);
    EXPECT_NEAR(l.deepest_overlap_ratio, delta / R, 1e-9);
    // The contacts' own bound on omega^2, for the spectral bond criterion: the larger row, 2 k / m or
    // 2 k_t R^2 / I; limit() takes the larger step of Gershgorin's and 2 / sqrt(bonds' + contacts').
    const double w2 = std::max(2.0 * std::max(kn, kt) / m, 2.0 * kt * R * R / inertia);
    EXPECT_NEAR(l.contact_omega_squared, w2, 1e-12 * w2);
    EXPECT_EQ(l.limit(0.0), l.min());
    // With contacts alone the rows give 2 / sqrt(w2), so any bond term shortens the spectral sum below it.
    EXPECT_NEAR(l.min(), 2.0 / std::sqrt(w2), 1e-12 * l.min());
    EXPECT_EQ(l.limit(1e-3 * w2), l.min());
    // Deeper overlap, stiffer contact: the limit falls as delta^(-1/4).
    ParticleStore& q = sim.particles_for_setup();
    q.position[1] = Vec3(2 * R - 16 * delta, 0, 0);
    sim.refresh_forces();
    EXPECT_NEAR(running_step_limits(sim).translational, 0.5 * l.translational, 1e-9 * l.translational);
}

// Under the linear spring law the sums take its own k_n and k_t, whatever the overlap and the materials'
// moduli: sqrt(2 m / max(k_n, k_t)) and sqrt(2 I / (k_t R^2)); a Hertz stiffness here would give another
// value, so a wrong stiffness in the step check fails this test. Tolerance: rounding.
TEST(RunningStepLimits, TheLinearSpringLawUsesItsOwnStiffness) {
    const double delta = 2e-6, kn = 3e6, ratio = 0.4;
    ParticleStore p;
    p.add({.position = Vec3(0, 0, 0), .radius = R, .density = RHO});
    p.add({.position = Vec3(2 * R - delta, 0, 0), .radius = R, .density = RHO});
    SimulationSettings s;
    s.dt = 1e-9;
    s.contact = LinearSpring{.normal_stiffness = kn, .tangential_stiffness_ratio = ratio};
    Simulation sim(p, ore(), s);
    sim.refresh_forces();
    const RunningStepLimits l = running_step_limits(sim);
    const double m = sim.particles().mass[0], inertia = sim.particles().inertia[0];
    EXPECT_NEAR(l.translational, std::sqrt(2.0 * m / kn), 1e-12 * l.translational);
    EXPECT_NEAR(l.rotational, std::sqrt(2.0 * inertia / (ratio * kn * R * R)), 1e-12 * l.rotational);
    ParticleStore& q = sim.particles_for_setup();
    q.position[1] = Vec3(2 * R - 16 * delta, 0, 0);
    sim.refresh_forces();
    EXPECT_NEAR(running_step_limits(sim).translational, l.translational, 1e-12 * l.translational);
}

TEST(RunningStepLimits, ASpherePressedOnAWallUsesItsOwnRadius) {
    const double delta = 3e-6;
    ParticleStore p;
    p.add({.position = Vec3(0, 0, R - delta), .radius = R, .density = RHO});
    SimulationSettings s;
    s.dt = 1e-9;
    Simulation sim(p, ore(), s);
    sim.add_wall(PlaneWall{.name = "anvil", .normal = Vec3::UnitZ(), .material = 1});
    sim.refresh_forces();
    const MaterialTable mt = ore();
    const PairCoefficients& c = mt.pair(0, 1);
    const double a = std::sqrt(R * delta);
    const double kn = 2.0 * c.effective_youngs * a, kt = 8.0 * c.effective_shear * a;
    const RunningStepLimits l = running_step_limits(sim);
    EXPECT_NEAR(l.translational, std::sqrt(2.0 * sim.particles().mass[0] / std::max(kn, kt)),
                1e-12 * l.translational);
    EXPECT_NEAR(l.deepest_overlap_ratio, delta / R, 1e-9);
}

TEST(RunningStepLimits, ABondedChainWithoutContactsMatchesTheSetUpBondCriteria) {
    ParticleStore p;
    const double gap = 1e-5;  // apart: only the bonds count
    for (int k = 0; k < 4; ++k)
        p.add({.position = Vec3(k * (2 * R + gap), 0, 0), .radius = R, .density = RHO});
    BondStore b;
    const BondParameters bp{.radius = 0.8 * R,
                            .normal_stiffness = 2e13,
                            .shear_stiffness = 8e12,
                            .tensile_strength = 1e9,
                            .shear_strength = 1e9};
    for (int k = 0; k < 3; ++k) b.add(k, k + 1, bp);
    SimulationSettings s;
    s.dt = 1e-9;
    Simulation sim(p, ore(), s);
    sim.set_bonds(b);
    sim.refresh_forces();
    const RunningStepLimits l = running_step_limits(sim);
    const BondStepLimits set_up = bond_time_step_limits(sim.particles(), sim.bonds());
    EXPECT_NEAR(l.translational, set_up.translational, 1e-12 * set_up.translational);
    EXPECT_NEAR(l.rotational, set_up.rotational, 1e-12 * set_up.rotational);
    EXPECT_EQ(l.deepest_overlap_ratio, 0.0);
    EXPECT_EQ(l.contact_omega_squared, 0.0);
    // Bonds only: with the network's own omega_max^2 the limit is its critical step, here longer than
    // Gershgorin's rows give; a bound looser than the rows is not taken.
    const double w2 = bond_network_spectrum(sim.particles(), sim.bonds()).omega_max_squared;
    ASSERT_GT(2.0 / std::sqrt(w2), 1.05 * l.min());
    EXPECT_NEAR(l.limit(w2), 2.0 / std::sqrt(w2), 1e-12 * l.min());
    EXPECT_EQ(l.limit(1e3 * w2), l.min());
}

}  // namespace
