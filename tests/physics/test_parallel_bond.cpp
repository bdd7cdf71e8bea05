// Parallel bond verification (verification.md §2; reference set of §2.2: R = 1 mm, rho = 2650,
// E_b = 10 GPa, nu_b = 0.25 -> S_n = E_b/L = 5e12, S_t = G_b/L = 2e12 N/m^3, sigma_c = tau_c = 50 MPa,
// R_B = R). Every expected value is computed here from the formulas.
#include "analysis/bond_statistics.hpp"
#include "core/error.hpp"
#include "engine/simulation.hpp"
#include "integrate/time_step.hpp"
#include "scenario/bonding.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

using namespace ob;

namespace {

constexpr double R = 1e-3, RHO = 2650, EB = 10e9, NUB = 0.25;
constexpr double L = 2 * R;
const double SN = EB / L;
const double ST = EB / (2 * (1 + NUB)) / L;
constexpr double SIGMA_C = 50e6, TAU_C = 50e6;
const double A = M_PI * R * R, I = M_PI * std::pow(R, 4) / 4, J = M_PI * std::pow(R, 4) / 2;
const double MASS = RHO * 4.0 / 3.0 * M_PI * R * R * R;
const double IP = 0.4 * MASS * R * R;

BondParameters reference_bond() {
    return BondParameters{.radius = R,
                          .normal_stiffness = SN,
                          .shear_stiffness = ST,
                          .tensile_strength = SIGMA_C,
                          .shear_strength = TAU_C};
}

MaterialTable materials() {
    Material m{.name = "ore",
               .density = RHO,
               .youngs_modulus = EB,
               .poisson_ratio = NUB,
               .restitution = 1.0,
               .friction = 0.0};
    return MaterialTable({m}, {}, NormalDamping::no_tension);
}

/// A straight chain of n+1 touching spheres along x, bonded neighbour to neighbour.
Simulation chain(int n, double dt, std::uint8_t lock = dof_free, BondParameters bp = reference_bond(),
                 double local_damping = 0.0) {
    ParticleStore p;
    for (int k = 0; k <= n; ++k)
        p.add({.position = Vec3(k * L, 0, 0), .radius = R, .density = RHO, .dof_lock = lock});
    BondStore b;
    for (int k = 0; k < n; ++k) b.add(k, k + 1, bp);
    SimulationSettings s;
    s.dt = dt;
    s.bonded_contact = BondedContact::bond_only;
    s.local_damping = local_damping;
    Simulation sim(p, materials(), s);
    sim.set_bonds(b);
    return sim;
}

/// Two bonded spheres with both held at prescribed velocities (quasi-static element test).
Simulation prescribed_pair(const Vec3& v1, const Vec3& w0, const Vec3& w1, double dt = 1e-8) {
    Simulation sim = chain(1, dt, dof_lock_translation | dof_lock_rotation);
    ParticleStore& p = sim.particles_for_setup();
    p.velocity[1] = v1;
    p.angular_velocity[0] = w0;
    p.angular_velocity[1] = w1;
    sim.refresh_forces();
    return sim;
}

// Small-strain stiffness of the four modes, exactly (1e-9: only rounding of the incremental sums).
TEST(ParallelBond, SmallStrainStiffnessIsExact) {
    const double v = 1e-3, w = 0.1;
    const int steps = 1000;
    const double dt = 1e-8;
    {  // axial: F_n = -S_n A u (tension)
        Simulation s = prescribed_pair(Vec3(v, 0, 0), Vec3::Zero(), Vec3::Zero());
        s.run_steps(steps);
        const double u = v * steps * dt;
        EXPECT_NEAR(-s.bonds().state(0).normal_force / u, SN * A, 1e-9 * SN * A);
        EXPECT_NEAR(s.bond_force(0).x(), SN * A * u, 1e-9 * SN * A * u);  // pulls particle 0 towards +x
    }
    {  // shear, rotations held: |F_t| = S_t A u
        Simulation s = prescribed_pair(Vec3(0, v, 0), Vec3::Zero(), Vec3::Zero());
        s.run_steps(steps);
        const double u = v * steps * dt;
        EXPECT_NEAR(s.bonds().state(0).shear_force.norm() / u, ST * A, 1e-6 * ST * A);  // n turns by u/L
    }
    {  // bending, equal and opposite rotations about y: M = S_n I theta
        Simulation s = prescribed_pair(Vec3::Zero(), Vec3(0, -w, 0), Vec3(0, w, 0));
        s.run_steps(steps);
        const double theta = 2 * w * steps * dt;
        EXPECT_NEAR(s.bonds().state(0).bending_moment.norm() / theta, SN * I, 1e-9 * SN * I);
        EXPECT_EQ(s.bonds().state(0).shear_force.norm(), 0.0);  // contact points move together
    }
    {  // twist about the bond axis: M = S_t J theta
        Simulation s = prescribed_pair(Vec3::Zero(), Vec3(-w, 0, 0), Vec3(w, 0, 0));
        s.run_steps(steps);
        const double theta = 2 * w * steps * dt;
        EXPECT_NEAR(std::abs(s.bonds().state(0).twisting_moment) / theta, ST * J, 1e-9 * ST * J);
    }
}

// Failure at sigma_c A, tau_c A, sigma_c I/R_B and tau_c J/R_B (§2.2: 157.08 N, 157.08 N, 0.03927 N m,
// 0.07854 N m): intact on the step before, broken on the predicted step, transmitting nothing after.
struct FailureCase {
    const char* name;
    Vec3 v1, w0, w1;
    BondFailure mode;
};

class Failure : public ::testing::TestWithParam<FailureCase> {};

TEST_P(Failure, BreaksWithinOneStepOfTheStrength) {
    const FailureCase c = GetParam();
    const double dt = 1e-8;
    Simulation s = prescribed_pair(c.v1, c.w0, c.w1, dt);
    double sigma_prev = 0, tau_prev = 0;
    BondState before;
    while (s.bonds().intact[0] && s.step_count() < 2000000) {
        sigma_prev = s.bond_tensile_stress()[0];
        tau_prev = s.bond_shear_stress()[0];
        before = s.bonds().state(0);
        s.step();
    }
    ASSERT_FALSE(s.bonds().intact[0]) << c.name;
    EXPECT_EQ(s.bonds().failure[0], c.mode);
    ASSERT_EQ(s.bonds().breaks.size(), 1u);
    EXPECT_EQ(s.bonds().breaks[0].step, s.step_count());
    // Just below: the last intact step was under the strength; just above: the breaking step reached it.
    const bool tension = c.mode == BondFailure::tension;
    const double prev = tension ? sigma_prev : tau_prev;
    const double strength = tension ? SIGMA_C : TAU_C;
    EXPECT_LT(prev, strength);
    EXPECT_GE(tension ? s.bonds().breaks[0].tensile_stress : s.bonds().breaks[0].shear_stress, strength);
    // ... and within one step's increment of it.
    const double rate =
        (s.bonds().breaks[0].tensile_stress + s.bonds().breaks[0].shear_stress) - (sigma_prev + tau_prev);
    EXPECT_LT(strength - prev, std::abs(rate) + 1e-9 * strength);
    // Broken: nothing transmitted, before or after more steps.
    EXPECT_EQ(s.bond_force(0).norm(), 0.0);
    s.run_steps(10);
    EXPECT_EQ(s.bond_force(0).norm(), 0.0);
    EXPECT_EQ(s.particles().force[0].norm(), 0.0);
    // The load at the break: the reference values of §2.2.
    if (std::string(c.name) == "tension") {
        EXPECT_NEAR(-before.normal_force, SIGMA_C * A, SN * A * c.v1.norm() * dt * 1.0001);
    }
}

INSTANTIATE_TEST_SUITE_P(
    ParallelBond, Failure,
    ::testing::Values(
        FailureCase{"tension", Vec3(0.0123, 0, 0), Vec3::Zero(), Vec3::Zero(), BondFailure::tension},
        FailureCase{"shear", Vec3(0, 0.0311, 0), Vec3::Zero(), Vec3::Zero(), BondFailure::shear},
        FailureCase{"bending", Vec3::Zero(), Vec3(0, -3.1, 0), Vec3(0, 3.1, 0), BondFailure::tension},
        FailureCase{"twist", Vec3::Zero(), Vec3(-7.7, 0, 0), Vec3(7.7, 0, 0), BondFailure::shear}),
    [](const auto& info) { return std::string(info.param.name); });

// The exact break step of the linear cases: axial k* = ceil(sigma_c / (S_n v dt)); combined tension and
// bending superpose, sigma = S_n t (v + 2 w R_B) -> k* = ceil(sigma_c / (S_n dt (v + 2 w R_B))).
TEST(ParallelBond, BreakStepMatchesSuperposition) {
    const double dt = 1e-8, v = 0.0123, w = 2.9;
    auto break_step = [&](const Vec3& v1, const Vec3& w0, const Vec3& w1) {
        Simulation s = prescribed_pair(v1, w0, w1, dt);
        while (s.bonds().intact[0] && s.step_count() < 2000000) s.step();
        return s.step_count();
    };
    const auto k_axial = static_cast<std::uint64_t>(std::ceil(SIGMA_C / (SN * v * dt)));
    EXPECT_NEAR(static_cast<double>(break_step(Vec3(v, 0, 0), Vec3::Zero(), Vec3::Zero())), k_axial, 1.0);
    const auto k_comb = static_cast<std::uint64_t>(std::ceil(SIGMA_C / (SN * dt * (v + 2 * w * R))));
    EXPECT_NEAR(static_cast<double>(break_step(Vec3(v, 0, 0), Vec3(0, -w, 0), Vec3(0, w, 0))), k_comb, 1.0);
}

// Compression never breaks a bond: pushed to 10x the tensile strength's load, it stays intact.
TEST(ParallelBond, CompressionNeverBreaks) {
    const double dt = 1e-8, v = 0.05;
    Simulation s = prescribed_pair(Vec3(-v, 0, 0), Vec3::Zero(), Vec3::Zero(), dt);
    while (s.bonds().state(0).normal_force < 10 * SIGMA_C * A) {
        s.step();
        ASSERT_TRUE(s.bonds().intact[0]);
    }
    EXPECT_LT(s.bond_tensile_stress()[0], 0.0);
}

// Frame objectivity: a rigid translation gives exactly zero bond force; a rigid rotation carries a
// preloaded bond's shear force and bending moment with the pair (1e-10 relative) for a spin normal to
// the bond and about it; for an oblique spin the split into a tilt and a spin about n is exact only to
// second order in the step, so the error must fall 4x when dt halves.
TEST(ParallelBond, RigidMotionGivesNoBondForce) {
    Simulation s = prescribed_pair(Vec3(1, 2, 3), Vec3::Zero(), Vec3::Zero());
    for (int k = 0; k < 3; ++k) s.particles_for_setup().velocity[k % 2] = Vec3(1, 2, 3);
    s.refresh_forces();
    s.run_steps(5000);
    EXPECT_EQ(s.bond_force(0).norm(), 0.0);
    EXPECT_EQ(s.bonds().state(0).normal_force, 0.0);

    const ParallelBond law;
    const BondParameters bp = reference_bond();
    auto rotate = [&](const Vec3& omega, int steps) {
        BondState st;
        st.normal = Vec3::UnitX();
        st.normal_force = 3.0;
        st.shear_force = Vec3(0, 2.0, 1.0);
        st.twisting_moment = 0.01;
        st.bending_moment = Vec3(0, 0.002, -0.003);
        const double total = M_PI / 2;  // 90 degrees
        const double dt = total / omega.norm() / steps;
        BondKinematics k;
        k.mean_angular_velocity = omega;
        for (int s = 1; s <= steps; ++s) {
            k.normal = Eigen::AngleAxisd(omega.norm() * dt * s, omega.normalized()) * Vec3::UnitX();
            law.respond(k, bp, st, dt);
        }
        const Eigen::Matrix3d rot = Eigen::AngleAxisd(total, omega.normalized()).toRotationMatrix();
        return std::make_pair((st.shear_force - rot * Vec3(0, 2.0, 1.0)).norm() / 2.0,
                              (st.bending_moment - rot * Vec3(0, 0.002, -0.003)).norm() / 0.0036);
    };
    for (const Vec3& omega : {Vec3(0, 0, 3.0), Vec3(3.0, 0, 0), Vec3(0, 2.0, 2.0)}) {
        const auto e = rotate(omega, 10000);
        EXPECT_LT(e.first, 1e-10);
        EXPECT_LT(e.second, 1e-10);
    }
    const auto coarse = rotate(Vec3(1.0, 2.0, 0.5), 2000);
    const auto fine = rotate(Vec3(1.0, 2.0, 0.5), 4000);
    EXPECT_LT(fine.first, 1e-3);
    EXPECT_NEAR(coarse.first / fine.first, 4.0, 0.3);
}

// One update in which the normal turns by a large angle (no spin, no relative motion): the in-plane history
// must come out as the exact rotation R (Eigen's angle-axis about a x n) of the history, whatever the angle,
// and reversed where the normal reverses. Reference: the minimal rotation taking a to n (models.md §1);
// 1e-14 relative (a few roundings of unit-size terms).
TEST(ParallelBond, HistoryFollowsALargeTurnOfTheNormalExactly) {
    const ParallelBond law;
    const BondParameters bp = reference_bond();
    const Vec3 a = Vec3(1.0, 2.0, -0.5).normalized();
    const Vec3 u = a.unitOrthogonal() * 2.5 + a.cross(a.unitOrthogonal()) * 0.7;  // in the plane normal to a
    const Vec3 w = a.cross(u).normalized() * 0.003 - a.unitOrthogonal() * 0.001;
    for (const double angle : {1e-6, 0.3, 1.0, 2.0, 3.0}) {
        const Vec3 axis = a.cross(Vec3(0.3, -1.0, 0.2)).normalized();
        const Eigen::Matrix3d rot = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
        BondState st;
        st.normal = a;
        st.shear_force = u;
        st.bending_moment = w;
        BondKinematics k;
        k.normal = rot * a;
        law.respond(k, bp, st, 1e-9);
        EXPECT_LT((st.shear_force - rot * u).norm(), 1e-14 * u.norm()) << "angle " << angle;
        EXPECT_LT((st.bending_moment - rot * w).norm(), 1e-14 * w.norm()) << "angle " << angle;
    }
    BondState st;
    st.normal = a;
    st.shear_force = u;
    BondKinematics k;
    k.normal = -a;
    law.respond(k, bp, st, 1e-9);
    EXPECT_LT((st.shear_force + u).norm(), 1e-14 * u.norm());
}

/// Relaxes `sim` with local damping until the tip displacement settles.
void relax(Simulation& sim, std::size_t tip) {
    Vec3 last = sim.particles().position[sim.particles().index_of(tip)];
    for (int chunk = 0; chunk < 400; ++chunk) {
        sim.run_steps(5000);
        const Vec3 now = sim.particles().position[sim.particles().index_of(tip)];
        const double ke = sim.energy().kinetic_translational + sim.energy().kinetic_rotational;
        if ((now - last).norm() < 1e-13 * L && ke < 1e-30) return;
        last = now;
    }
}

double stable_bond_dt(Simulation& sim) {
    const BondStepLimits l = bond_time_step_limits(sim.particles(), sim.bonds());
    return 0.5 * std::min(l.translational, l.rotational);
}

// Cantilever chain (§2.3): particle 0 clamped, transverse force F on particle n. Exact discrete tip
// deflection F L_b^3 (n^3/3 - n/12)/EI + n F/K_t with EI = S_n I L_b (1e-6), tip rotation F L^2/(2 EI)
// (1e-6), and against Euler-Bernoulli + shear F L^3/(3 EI) + F L/(S_t A) within 0.3 % for n >= 10.
// F is chosen so the tip rotates by 1e-5 rad: geometric nonlinearity (~theta^2) stays far below 1e-6.
class Cantilever : public ::testing::TestWithParam<int> {};

TEST_P(Cantilever, MatchesDiscreteBeamSolution) {
    const int n = GetParam();
    Simulation sim = chain(n, 1.0, dof_free, reference_bond(), 0.7);
    SimulationSettings s = sim.settings();
    s.dt = stable_bond_dt(sim);
    ParticleStore p = sim.particles();
    p.dof_lock[0] = dof_lock_translation | dof_lock_rotation;
    const double ei = SN * I * L, len = n * L;
    const double force = 1e-5 * 2 * ei / (len * len);
    Simulation beam(p, materials(), s);
    beam.set_bonds(sim.bonds());
    beam.add_external_load({.particle = static_cast<ParticleId>(n), .force = Vec3(0, 0, force)});
    relax(beam, n);
    const std::size_t tip = beam.particles().index_of(n);
    const double deflection = beam.particles().position[tip].z();
    const double discrete =
        force * std::pow(L, 3) * (std::pow(n, 3) / 3.0 - n / 12.0) / ei + n * force / (ST * A);
    EXPECT_NEAR(deflection / discrete, 1.0, 1e-6) << "n = " << n;
    // Tip rotation about -y (z deflection along +x).
    const Eigen::AngleAxisd aa(beam.particles().orientation[tip]);
    const double rotation = aa.angle() * -aa.axis().y();
    EXPECT_NEAR(rotation / (force * len * len / (2 * ei)), 1.0, 1e-6);
    if (n >= 10) {
        const double eb = force * std::pow(len, 3) / (3 * ei) + force * len / (ST * A);
        EXPECT_NEAR(deflection / eb, 1.0, 3e-3);
    }
    // Static check: every free particle is in force balance.
    for (std::size_t k = 1; k < beam.particles().size(); ++k)
        EXPECT_LT(beam.particles().force[k].norm(), 1e-6 * force);
}

INSTANTIATE_TEST_SUITE_P(ParallelBond, Cantilever, ::testing::Values(1, 2, 5, 10, 20));

// Axial and torsion chains (§2.3): tip displacement n P / K_n and twist n T / K_tw, exactly (1e-9 is
// the relaxation tolerance reached, far below any modelling error).
TEST(ParallelBond, AxialAndTorsionChains) {
    const int n = 10;
    for (int mode = 0; mode < 2; ++mode) {
        Simulation sim = chain(n, 1.0, dof_free, reference_bond(), 0.7);
        SimulationSettings s = sim.settings();
        s.dt = stable_bond_dt(sim);
        ParticleStore p = sim.particles();
        p.dof_lock[0] = dof_lock_translation | dof_lock_rotation;
        Simulation c(p, materials(), s);
        c.set_bonds(sim.bonds());
        const double load = mode == 0 ? 1.0 : 1e-4;
        c.add_external_load({.particle = static_cast<ParticleId>(n),
                             .force = mode == 0 ? Vec3(load, 0, 0) : Vec3::Zero(),
                             .torque = mode == 1 ? Vec3(load, 0, 0) : Vec3::Zero()});
        relax(c, n);
        const std::size_t tip = c.particles().index_of(n);
        if (mode == 0) {
            EXPECT_NEAR((c.particles().position[tip].x() - n * L) / (n * load / (SN * A)), 1.0, 1e-9);
        } else {
            const Eigen::AngleAxisd aa(c.particles().orientation[tip]);
            EXPECT_NEAR(aa.angle() * aa.axis().x() / (n * load / (ST * J)), 1.0, 1e-9);
        }
    }
}

/// Period of a signal from its zero crossings (linear interpolation), over all full cycles recorded.
double period_from_crossings(const std::vector<double>& t, const std::vector<double>& y) {
    std::vector<double> cross;
    for (std::size_t k = 1; k < y.size(); ++k)
        if ((y[k - 1] < 0) != (y[k] < 0))
            cross.push_back(t[k - 1] + (t[k] - t[k - 1]) * y[k - 1] / (y[k - 1] - y[k]));
    return 2.0 * (cross.back() - cross.front()) / static_cast<double>(cross.size() - 1);
}

// Two-body free vibration (§2.2): axial 267.75 kHz, shear 169.3 kHz (rotations locked), bending
// 211.7 kHz, twist 189.3 kHz; here from omega = sqrt(K/m*) and sqrt(2 K/I_p). >= 20 cycles at >= 100
// steps per period: velocity-Verlet phase error (w dt)^2/24 < 1e-4, gate 0.1 %.
TEST(ParallelBond, TwoBodyFrequencies) {
    struct Mode {
        const char* name;
        double omega;
        Vec3 v1, w0, w1;
        std::uint8_t lock;
    };
    const std::vector<Mode> modes{
        {"axial", std::sqrt(2 * SN * A / MASS), Vec3(0.01, 0, 0), Vec3::Zero(), Vec3::Zero(), dof_free},
        {"shear", std::sqrt(2 * ST * A / MASS), Vec3(0, 0.01, 0), Vec3::Zero(), Vec3::Zero(),
         dof_lock_rotation},
        {"bending", std::sqrt(2 * SN * I / IP), Vec3::Zero(), Vec3(0, -1, 0), Vec3(0, 1, 0), dof_free},
        {"twist", std::sqrt(2 * ST * J / IP), Vec3::Zero(), Vec3(-1, 0, 0), Vec3(1, 0, 0), dof_free}};
    for (const Mode& m : modes) {
        const double period = 2 * M_PI / m.omega;
        Simulation s = chain(1, period / 200, m.lock);
        ParticleStore& p = s.particles_for_setup();
        p.velocity[1] = m.v1;
        p.angular_velocity[0] = m.w0;
        p.angular_velocity[1] = m.w1;
        s.refresh_forces();
        std::vector<double> t, y;
        while (s.time() < 25 * period) {
            s.step();
            const BondState st = s.bonds().state(0);
            t.push_back(s.time());
            y.push_back(std::string(m.name) == "axial"     ? st.normal_force
                        : std::string(m.name) == "shear"   ? st.shear_force.y()
                        : std::string(m.name) == "bending" ? st.bending_moment.y()
                                                           : st.twisting_moment);
        }
        EXPECT_NEAR(period_from_crossings(t, y) / period, 1.0, 1e-3) << m.name;
    }
    EXPECT_NEAR(std::sqrt(2 * SN * A / MASS) / (2 * M_PI), 267.75e3, 0.01e3);  // published value, 5 digits
}

// Chain wave speed (§2.4): c = L_b sqrt(K_n/m). A Gaussian velocity pulse (width 8 L_b, so the group
// velocity is within 0.1 % of c) starts at particle 40 and is timed between particles 60 and 120 of a
// 200-particle chain, before the half reflected at the free end can reach either probe. Gate 1 %.
TEST(ParallelBond, ChainWaveSpeed) {
    const int n = 200;
    const double kn = SN * A, c = L * std::sqrt(kn / MASS);
    Simulation s = chain(n, 1.0);
    SimulationSettings set = s.settings();
    set.dt = 0.1 * std::sqrt(MASS / kn);
    ParticleStore p = s.particles();
    for (int k = 0; k <= n; ++k) p.velocity[k] = Vec3(1e-3 * std::exp(-std::pow((k - 40.0) / 8.0, 2)), 0, 0);
    Simulation w(p, materials(), set);
    w.set_bonds(s.bonds());
    double t_peak[2] = {0, 0}, v_peak[2] = {0, 0};
    const int probe[2] = {60, 120};
    while (w.time() < 1.2 * (probe[1] - 40) * L / c) {
        w.step();
        for (int q = 0; q < 2; ++q) {
            const double v = w.particles().velocity[probe[q]].x();
            if (v > v_peak[q]) {
                v_peak[q] = v;
                t_peak[q] = w.time();
            }
        }
    }
    const double speed = (probe[1] - probe[0]) * L / (t_peak[1] - t_peak[0]);
    EXPECT_NEAR(speed / c, 1.0, 1e-2);
    EXPECT_NEAR(c, 2379.0, 1.0);  // §2.4's value for the reference set
}

// Undamped energy of a bonded cluster with random small motions: kinetic + bond strain energy stays
// bounded with no secular drift over 1e5 steps at w dt ~ 0.1 (gate 1e-6 relative drift, §2.5).
TEST(ParallelBond, UndampedEnergyHasNoDrift) {
    ParticleStore p;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int x = 0; x < 3; ++x)
        for (int y = 0; y < 3; ++y)
            for (int z = 0; z < 3; ++z)
                p.add({.position = Vec3(x * L, y * L, z * L),
                       .velocity = 1e-3 * Vec3(u(rng), u(rng), u(rng)),
                       .angular_velocity = Vec3(u(rng), u(rng), u(rng)),
                       .radius = R,
                       .density = RHO});
    BondFormationRules rules;
    rules.pairs.push_back(BondPairRule{.normal_modulus = EB,
                                       .shear_modulus = EB / 2.5,
                                       .tensile_strength = 1e12,
                                       .shear_strength = 1e12,
                                       .max_gap = 1e-6});
    BondStore b = form_bonds(p, rules);
    ASSERT_EQ(b.size(), 54u);  // simple cubic 3x3x3: 3 * 3 * 3 * 2 bonds
    const BondStepLimits lim = bond_time_step_limits(p, b);
    SimulationSettings s;
    s.dt = 0.1 * std::min(lim.translational, lim.rotational);
    s.bonded_contact = BondedContact::bond_only;
    Simulation sim(p, materials(), s);
    sim.set_bonds(b);
    sim.refresh_forces();
    const double e0 = sim.energy().balance();
    double early = 0, late = 0;
    const int n = 100000;
    for (int k = 0; k < n; ++k) {
        sim.step();
        const double err = std::abs(sim.energy().balance() - e0) / e0;
        if (k < n / 10) early = std::max(early, err);
        if (k >= n - n / 10) late = std::max(late, err);
    }
    EXPECT_LT(early, 1e-2);
    EXPECT_LT(late - early, 1e-6 + 0.1 * early);
}

// A bonded pair whose spheres also touch (the additive policy) feels the bond and the Hertz contact, which
// share one record (engine/simulation.hpp, m_records). Two spheres 0.2 R apart, bonded, the second driven
// at 1 m/s into the first until they overlap by 0.1 R. Reference: the bond's force from its state
// (bond_force) plus the contact's normal force (pair_normal_force; head-on, no damping, no friction),
// to 1e-12 of the force. And the same bits with a skin smaller than the gap (the pair unlisted at first,
// its bond then with records of its own) as with a skin that lists it from the start.
TEST(ParallelBond, BondedPairInContactFeelsBondPlusContactWhateverTheSkin) {
    auto pressed_pair = [](double skin) {
        constexpr std::uint8_t held = dof_lock_translation | dof_lock_rotation;
        ParticleStore p;
        p.add({.position = Vec3(0, 0, 0), .radius = R, .density = RHO, .dof_lock = held});
        p.add({.position = Vec3(L + 0.2 * R, 0, 0),
               .velocity = Vec3(-1.0, 0, 0),
               .radius = R,
               .density = RHO,
               .dof_lock = held});
        BondStore b;
        b.add(0, 1, reference_bond());
        SimulationSettings s;
        s.dt = 1e-8;
        s.neighbor.skin = skin;
        s.bonded_contact = BondedContact::additive;
        Simulation sim(p, materials(), s);
        sim.set_bonds(b);
        sim.refresh_forces();
        return sim;
    };
    Simulation narrow = pressed_pair(0.05 * R);
    Simulation wide = pressed_pair(1.0 * R);
    EXPECT_EQ(narrow.neighbors().size(), 0u);  // the bonded pair is not listed at first
    EXPECT_EQ(wide.neighbors().size(), 1u);
    auto force_on_first = [](const Simulation& sim) {
        return sim.particles().force[sim.particles().index_of(0)];
    };
    for (int k = 0; k < 30; ++k) {  // 0.3 R of travel: the last 0.1 R in contact
        narrow.run_steps(1000);
        wide.run_steps(1000);
        ASSERT_EQ(force_on_first(narrow), force_on_first(wide)) << "after " << (k + 1) * 1000 << " steps";
    }
    ASSERT_EQ(wide.neighbors().size(), 1u);
    const double contact = wide.pair_normal_force()[0];
    const Vec3 bond = wide.bond_force(0);
    const Vec3 f = force_on_first(wide);
    EXPECT_GT(contact, 0.01 * bond.norm());  // both matter
    EXPECT_LT(bond.x(), 0.0);                // compressed: pushes the first sphere away (-x)
    EXPECT_LT((f - (bond + Vec3(-contact, 0, 0))).norm(), 1e-12 * f.norm()) << f.transpose();
    EXPECT_EQ(wide.pair_force(0).norm(), f.norm());  // the pair's entry is the shared record
}

// Time-step guard (§2.5, DT-1): the two-body axial mode is unstable for w dt > 2. The stable step is
// below 2/w; a requested step above it is refused; forced at w dt = 2.1 the run blows up and stops.
TEST(ParallelBond, StepAboveStableIsRefusedAndBlowUpDetected) {
    const double omega = std::sqrt(2 * SN * A / MASS);
    Simulation probe = chain(1, 1.0);
    TimeStepReport report;
    report.safety_factor = 0.8;
    add_bond_criteria(report, probe.particles(), probe.bonds());
    EXPECT_LT(report.stable * omega, 2.0);
    EXPECT_THROW(choose_time_step(2.1 / omega, false, report), std::domain_error);
    EXPECT_EQ(choose_time_step(2.1 / omega, true, report), 2.1 / omega);
    BondParameters unbreakable = reference_bond();
    unbreakable.tensile_strength = unbreakable.shear_strength = 1e300;
    Simulation s = chain(1, 2.1 / omega, dof_free, unbreakable);
    s.particles_for_setup().velocity[1] = Vec3(0.01, 0, 0);
    s.refresh_forces();
    EXPECT_THROW(
        {
            for (int k = 0; k < 100000; ++k) s.step();
        },
        NumericalError);
}

// Break-event log: a two-layer block (bottom type 0, top type 1) whose top layer is pulled up while the
// bottom is held: exactly the 9 inter-layer (0-1) bonds break, all in tension; the in-layer bonds survive.
TEST(ParallelBond, BreakLogCountsByModeAndPair) {
    ParticleStore p;
    for (int z = 0; z < 2; ++z)
        for (int x = 0; x < 3; ++x)
            for (int y = 0; y < 3; ++y)
                p.add({.position = Vec3(x * L, y * L, z * L),
                       .velocity = Vec3(0, 0, z == 1 ? 0.05 : 0.0),
                       .radius = R,
                       .density = RHO,
                       .dof_lock = dof_lock_translation | dof_lock_rotation,
                       .type = static_cast<std::uint16_t>(z)});
    BondFormationRules rules;
    rules.type_names = {"bottom", "top"};
    for (auto [a, b] : {std::pair{0, 0}, std::pair{1, 1}, std::pair{0, 1}})
        rules.pairs.push_back(BondPairRule{.type_a = static_cast<std::uint16_t>(a),
                                           .type_b = static_cast<std::uint16_t>(b),
                                           .normal_stiffness = SN,
                                           .shear_stiffness = ST,
                                           .tensile_strength = SIGMA_C,
                                           .shear_strength = TAU_C});
    rules.contact_radius_offset = 1e-6;
    const BondStore b = form_bonds(p, rules);
    SimulationSettings s;
    s.dt = 1e-8;
    s.bonded_contact = BondedContact::bond_only;
    Simulation sim(p, materials(), s);
    sim.set_bonds(b);
    sim.run_steps(30000);  // 15 um of separation, > sigma_c / S_n = 10 um
    const BreakCounts c = count_breaks(sim.bonds(), sim.particles());
    EXPECT_EQ(c.formed_by_pair.at({0, 0}), 12u);
    EXPECT_EQ(c.formed_by_pair.at({1, 1}), 12u);
    EXPECT_EQ(c.formed_by_pair.at({0, 1}), 9u);
    EXPECT_EQ(c.total, 9u);
    EXPECT_EQ(c.tension, 9u);
    EXPECT_EQ(c.shear, 0u);
    EXPECT_EQ(c.by_pair.at({0, 1}).first, 9u);
    EXPECT_EQ(c.by_pair.count({0, 0}), 0u);
    ASSERT_EQ(sim.bonds().breaks.size(), 9u);
    for (const BondBreakEvent& e : sim.bonds().breaks) {
        EXPECT_EQ(e.mode, BondFailure::tension);
        EXPECT_GE(e.tensile_stress, SIGMA_C);
        EXPECT_NEAR(e.position.z(), 0.5 * L + 0.5 * (e.time * 0.05), 1e-9);  // the middle of the gap
        EXPECT_GT(e.energy_released, 0.0);
    }
    // A pair of types with no rule is an error naming the pair.
    BondFormationRules incomplete = rules;
    incomplete.pairs.pop_back();
    try {
        form_bonds(p, incomplete);
        FAIL() << "no error";
    } catch (const MissingBondRule& e) {
        EXPECT_NE(std::string(e.what()).find("bottom - top"), std::string::npos) << e.what();
    }
}

}  // namespace

namespace {

// Determinism with bonds and breaks: a random bonded block (a few thousand bonds) crushed by a moving
// wall gives bit-identical trajectories and the same break log on 1 and 2 threads.
Simulation crushed_block(int threads, ForceBackend backend = ForceBackend::batched) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0, 1);
    ParticleStore p;
    for (int x = 0; x < 12; ++x)
        for (int y = 0; y < 12; ++y)
            for (int z = 0; z < 12; ++z)
                p.add({.position = Vec3(x, y, z) * (2.05 * R) + Vec3(u(rng), u(rng), u(rng)) * 0.02 * R +
                                   Vec3::Constant(1.1 * R),
                       .radius = R * (0.9 + 0.1 * u(rng)),
                       .density = RHO,
                       .type = static_cast<std::uint16_t>((x + y + z) % 2)});
    BondFormationRules rules;
    for (auto [a, b] : {std::pair{0, 0}, std::pair{1, 1}, std::pair{0, 1}})
        rules.pairs.push_back(BondPairRule{.type_a = static_cast<std::uint16_t>(a),
                                           .type_b = static_cast<std::uint16_t>(b),
                                           .normal_stiffness = SN / 100,
                                           .shear_stiffness = ST / 100,
                                           .tensile_strength = 2e5,
                                           .shear_strength = 3e5,
                                           .max_gap = 0.4 * R});
    const BondStore b = form_bonds(p, rules, threads);
    SimulationSettings s;
    s.threads = threads;
    s.force_backend = backend;
    s.gravity = Vec3(0, 0, -9.81);
    const BondStepLimits lim = bond_time_step_limits(p, b);
    s.dt = 0.3 * std::min(lim.translational, lim.rotational);
    Simulation sim(p, materials(), s);
    sim.set_bonds(b);
    sim.add_wall(PlaneWall{.name = "floor", .normal = Vec3::UnitZ()});
    sim.add_wall(PlaneWall{.name = "press",
                           .point = Vec3(0, 0, 12 * 2.05 * R + 1.2 * R),
                           .normal = -Vec3::UnitZ(),
                           .velocity = Vec3(0, 0, -2.0)});
    return sim;
}

// Positions and angular velocities of two runs agree in every bit.
void expect_same_particles(const Simulation& a, const Simulation& b) {
    const auto& pa = a.particles().position;
    const auto& pb = b.particles().position;
    ASSERT_EQ(pa.size(), pb.size());
    EXPECT_EQ(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(Vec3)), 0);
    const auto& wa = a.particles().angular_velocity;
    const auto& wb = b.particles().angular_velocity;
    EXPECT_EQ(std::memcmp(wa.data(), wb.data(), wa.size() * sizeof(Vec3)), 0);
}

// Also on 3 threads (more threads than this machine's cores): the load balance moves the blocks between
// threads as it measures them (engine/work_partition.hpp), which must never change a bit.
TEST(ParallelBond, OneTwoAndThreeThreadsAreBitIdenticalWithBreaks) {
    Simulation a = crushed_block(1);
    a.run_steps(1500);
    ASSERT_GT(a.bonds().breaks.size(), 20u);  // the test exercises breakage
    for (int threads : {2, 3}) {
        Simulation b = crushed_block(threads);
        b.run_steps(1500);
        ASSERT_EQ(a.bonds().breaks.size(), b.bonds().breaks.size()) << threads << " threads";
        for (std::size_t k = 0; k < a.bonds().breaks.size(); ++k) {
            EXPECT_EQ(a.bonds().breaks[k].bond, b.bonds().breaks[k].bond);
            EXPECT_EQ(a.bonds().breaks[k].step, b.bonds().breaks[k].step);
        }
        expect_same_particles(a, b);
    }
}

// The batched backend evaluates undamped bonds four at a time (SIMD lanes, core/lanes.hpp) with the same
// generic update as the one-bond law. Reference: the reference force pass (serial, one bond at a time).
// Tolerance: none, every bit of every bond state, stress, break and particle state must agree (the lanes run
// the same IEEE operations).
TEST(ParallelBond, FourBondBatchesAreBitIdenticalToOneAtATime) {
    Simulation a = crushed_block(1, ForceBackend::batched);
    Simulation b = crushed_block(1, ForceBackend::reference);
    a.run_steps(1500);
    b.run_steps(1500);
    ASSERT_GT(a.bonds().breaks.size(), 20u);  // broken lanes inside batches are exercised too
    ASSERT_EQ(a.bonds().breaks.size(), b.bonds().breaks.size());
    for (std::size_t k = 0; k < a.bonds().breaks.size(); ++k) {
        EXPECT_EQ(a.bonds().breaks[k].bond, b.bonds().breaks[k].bond);
        EXPECT_EQ(a.bonds().breaks[k].step, b.bonds().breaks[k].step);
        EXPECT_EQ(a.bonds().breaks[k].mode, b.bonds().breaks[k].mode);
        EXPECT_EQ(a.bonds().breaks[k].tensile_stress, b.bonds().breaks[k].tensile_stress);
    }
    for (std::size_t k = 0; k < a.bonds().size(); ++k) {
        const BondState sa = a.bonds().state(k);
        const BondState sb = b.bonds().state(k);
        ASSERT_EQ(sa.normal_force, sb.normal_force) << "bond " << k;
        ASSERT_EQ(sa.twisting_moment, sb.twisting_moment) << "bond " << k;
        ASSERT_EQ(sa.shear_force, sb.shear_force) << "bond " << k;
        ASSERT_EQ(sa.bending_moment, sb.bending_moment) << "bond " << k;
        ASSERT_EQ(sa.normal, sb.normal) << "bond " << k;
        ASSERT_EQ(a.bond_tensile_stress()[k], b.bond_tensile_stress()[k]) << "bond " << k;
        ASSERT_EQ(a.bond_force(k), b.bond_force(k)) << "bond " << k;
    }
    expect_same_particles(a, b);
}

}  // namespace

namespace {

// Optional bond damping: a damped two-body axial oscillation decays by exp(-zeta w t) per unit time,
// zeta = damping_ratio (viscous, 2 zeta sqrt(m* k)); the amplitude ratio over 5 periods is checked within
// 2 % (velocity Verlet, the damping at the mid-step velocity; w dt = 2 pi / 200). The lost energy is
// booked as bond damping and the ledger closes to 1e-3 of the initial energy.
TEST(ParallelBond, BondDampingDecaysAtTheRequestedRatio) {
    BondParameters damped = reference_bond();
    damped.damping_ratio = 0.02;
    const double omega = std::sqrt(2 * SN * A / MASS);
    const double period = 2 * M_PI / omega;
    Simulation s = chain(1, period / 200, dof_free, damped);
    s.particles_for_setup().velocity[1] = Vec3(0.01, 0, 0);
    s.refresh_forces();
    const double e0 = s.energy().balance();
    auto amplitude = [&](double from, double to) {
        double a = 0;
        while (s.time() < to) {
            s.step();
            if (s.time() >= from) a = std::max(a, std::abs(s.bonds().state(0).normal_force));
        }
        return a;
    };
    const double a1 = amplitude(0, period);
    const double a6 = amplitude(5 * period, 6 * period);
    EXPECT_NEAR(a6 / a1, std::exp(-0.02 * omega * 5 * period), 0.02 * std::exp(-0.02 * omega * 5 * period));
    EXPECT_GT(s.energy().dissipated_bond, 0.3 * e0);
    EXPECT_LT(std::abs(s.energy().balance() - e0), 1e-3 * e0);
}

}  // namespace

namespace {

/// One free mode of a damped bonded pair: its frequency and effective mass (or inertia), and the
/// particles' initial velocities (opposite, so the centre of mass stays at rest and all the energy is the
/// mode's).
struct DampedMode {
    const char* name;
    double omega;   ///< undamped angular frequency sqrt(k / m*) (rad/s)
    double m_star;  ///< m* (kg) or I* (kg m^2)
    double rate0;   ///< initial rate of the mode coordinate (m/s or rad/s)
    Vec3 v0, v1, w0, w1;
    std::uint8_t lock;
};

std::vector<DampedMode> damped_modes() {
    const double v = 0.01, w = 1.0;
    return {{"axial", std::sqrt(2 * SN * A / MASS), MASS / 2, v, Vec3(-v / 2, 0, 0), Vec3(v / 2, 0, 0),
             Vec3::Zero(), Vec3::Zero(), dof_free},
            {"shear", std::sqrt(2 * ST * A / MASS), MASS / 2, v, Vec3(0, -v / 2, 0), Vec3(0, v / 2, 0),
             Vec3::Zero(), Vec3::Zero(), dof_lock_rotation},
            {"bending", std::sqrt(2 * SN * I / IP), IP / 2, w, Vec3::Zero(), Vec3::Zero(), Vec3(0, -w / 2, 0),
             Vec3(0, w / 2, 0), dof_free},
            {"twist", std::sqrt(2 * ST * J / IP), IP / 2, w, Vec3::Zero(), Vec3::Zero(), Vec3(-w / 2, 0, 0),
             Vec3(w / 2, 0, 0), dof_free}};
}

Simulation damped_pair(const DampedMode& m, double zeta, double dt) {
    BondParameters bp = reference_bond();
    bp.damping_ratio = zeta;
    Simulation s = chain(1, dt, m.lock, bp);
    ParticleStore& p = s.particles_for_setup();
    p.velocity[0] = m.v0;
    p.velocity[1] = m.v1;
    p.angular_velocity[0] = m.w0;
    p.angular_velocity[1] = m.w1;
    s.refresh_forces();
    return s;
}

double mechanical_energy(const Simulation& s) {
    const EnergyLedger e = s.energy();
    return e.kinetic_translational + e.kinetic_rotational + e.bond_elastic;
}

// Bond damping (beta_b = zeta = 0.2, 2 zeta sqrt(m* k) per mode), each of the four modes of a free pair
// alone. Reference: the damped oscillator m* q'' + c q' + k q = 0 from q(0) = 0, q'(0) = rate0, whose
// energy is E(t) = m*/2 q'^2 + k/2 q^2 with q = rate0/w_d exp(-zeta w t) sin(w_d t).
// 1. The set-up criterion is the damped stable step (2/w)(sqrt(1 + zeta^2) - zeta) of the pair's fastest
//    mode, the axial one (exact for a pair, to rounding).
// 2. At w dt = 2 pi / 400, E(t) over three periods (E falls to 5e-4 of E0) within 2.5 zeta w dt of E0: the
//    damping reads the mid-step velocity, a first-order lag that with the ledger's end-of-step kinetic
//    energy leaves |E - E_analytic| ~ 2 zeta w dt E0 (the same scheme in isolation: 1.99 zeta w dt).
// 3. At 0.95 of that criterion (w dt = 1.56 for the axial mode, 0.98-1.23 for the others): the oscillation
//    decays (E below 1e-12 E0 within 4000 steps) and the booked bond damping equals the energy lost to
//    1e-6 of E0 (the work F_d . v of the applied damping force over its two kicks is exact; rounding and
//    the geometric terms of the tiny motion are far smaller). Booking F_d . v_d at the damping velocity
//    instead books several times E0 at this step; the end-of-step velocity estimate is unstable there.
TEST(ParallelBond, DampedPairMatchesTheDampedOscillatorAndBooksWhatItLoses) {
    const double zeta = 0.2;
    const double f = std::sqrt(1 + zeta * zeta) - zeta;
    BondParameters bp = reference_bond();
    bp.damping_ratio = zeta;
    Simulation probe = chain(1, 1.0, dof_free, bp);
    const BondStepLimits lim = bond_time_step_limits(probe.particles(), probe.bonds());
    const double axial = damped_modes()[0].omega;
    EXPECT_NEAR(lim.translational, 2 / axial * f, 1e-12 * lim.translational);
    EXPECT_LE(lim.rotational, 2 / damped_modes()[2].omega * f);  // the rows add the lever's shear stiffness
    for (const DampedMode& m : damped_modes()) {
        const double e0 = 0.5 * m.m_star * m.rate0 * m.rate0;
        const double k = m.m_star * m.omega * m.omega;
        {
            const double wdt = 2 * M_PI / 400;
            Simulation s = damped_pair(m, zeta, wdt / m.omega);
            ASSERT_NEAR(mechanical_energy(s), e0, 1e-12 * e0) << m.name;
            const double wd = m.omega * std::sqrt(1 - zeta * zeta);
            double worst = 0;
            for (int step = 0; step < 3 * 400; ++step) {
                s.step();
                const double t = s.time();
                const double decay = std::exp(-zeta * m.omega * t);
                const double q = m.rate0 / wd * decay * std::sin(wd * t);
                const double qd =
                    m.rate0 * decay * (std::cos(wd * t) - zeta * m.omega / wd * std::sin(wd * t));
                const double analytic = 0.5 * m.m_star * qd * qd + 0.5 * k * q * q;
                worst = std::max(worst, std::abs(mechanical_energy(s) - analytic));
            }
            EXPECT_LT(worst, 2.5 * zeta * wdt * e0) << m.name;
        }
        {
            Simulation s = damped_pair(m, zeta, 0.95 * lim.translational);
            for (int step = 0; step < 4000 && mechanical_energy(s) > 1e-12 * e0; ++step) s.step();
            const double left = mechanical_energy(s);
            EXPECT_LT(left, 1e-12 * e0) << m.name;
            EXPECT_NEAR(s.energy().dissipated_bond, e0 - left, 1e-6 * e0) << m.name;
        }
    }
}

}  // namespace
