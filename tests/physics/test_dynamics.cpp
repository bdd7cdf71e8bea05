// Whole-engine dynamics: free fall, bounce, incline, energy, determinism, the guided hammer and
// blow-up detection. Each test states its reference and why its tolerance is what it is.
#include "core/error.hpp"
#include "engine/simulation.hpp"
#include "integrate/time_step.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

using namespace ob;

namespace {

Material ore(double e = 0.5, double mu = 0.5, double young = 1e8) {
    return Material{.name = "ore",
                    .density = 2500,
                    .youngs_modulus = young,
                    .poisson_ratio = 0.3,
                    .restitution = e,
                    .friction = mu,
                    .rolling_friction = 0.0};
}
Material rigid() { return Material{.name = "wall", .rigid = true}; }

MaterialTable table(std::vector<Material> m) {
    return MaterialTable(std::move(m), {}, NormalDamping::no_tension);
}

double stable_dt(double radius, const Material& m, double speed) {
    const double mass = m.density * 4.0 / 3.0 * M_PI * std::pow(radius, 3);
    const double es = m.youngs_modulus / (1 - m.poisson_ratio * m.poisson_ratio);
    return std::min(0.2 * rayleigh_time_step(radius, m.density, m.shear_modulus(), m.poisson_ratio),
                    hertz_contact_duration(mass, radius, es, speed) / 50.0);
}

// Free fall: velocity Verlet integrates a constant force exactly, so x(t) = x0 + 1/2 g t^2 to rounding.
TEST(Dynamics, FreeFallIsExact) {
    ParticleStore p;
    p.add({.position = Vec3(0, 0, 1), .radius = 0.01, .density = 2500});
    SimulationSettings s;
    s.dt = 1e-4;
    s.gravity = Vec3(0, 0, -9.81);
    Simulation sim(p, table({ore()}), s);
    sim.run_steps(1000);
    const double t = sim.time();
    EXPECT_NEAR(sim.particles().position[0].z(), 1.0 - 0.5 * 9.81 * t * t, 1e-12);
    EXPECT_NEAR(sim.particles().velocity[0].z(), -9.81 * t, 1e-12);
}

// Bounce: dropped from rest at height h onto a rigid floor, the sphere rises to e^2 h (the restitution
// is speed-independent for this damping form). Gravity acts during the ~0.1 ms contact, which shifts
// the apex by O(g t_c / v) ~ 1e-4 relative; the gate is 0.5 %.
TEST(Dynamics, BounceHeightIsRestitutionSquared) {
    const double r = 0.005, h = 0.05, e = 0.6;
    ParticleStore p;
    p.add({.position = Vec3(0, 0, r + h), .radius = r, .density = 2500, .material = 0});
    SimulationSettings s;
    s.gravity = Vec3(0, 0, -9.81);
    s.dt = stable_dt(r, ore(e), std::sqrt(2 * 9.81 * h));
    Simulation sim(p, table({ore(e), rigid()}), s);
    sim.add_wall(PlaneWall{.name = "floor", .normal = Vec3::UnitZ(), .material = 1});
    bool touched = false;
    double apex = 0.0;
    while (sim.time() < 1.0) {
        sim.step();
        const double z = sim.particles().position[0].z() - r;
        if (z < 0) touched = true;
        if (touched && sim.particles().velocity[0].z() > 0) apex = std::max(apex, z);
        if (touched && apex > 0 && sim.particles().velocity[0].z() < 0) break;
    }
    EXPECT_NEAR(apex / h, e * e, 5e-3 * e * e);
}

// Sphere on an incline (no rolling resistance): it rolls without slip and accelerates at 5/7 g sin(t)
// while tan(t) < 3.5 mu; above that it slides with g (sin(t) - mu cos(t)). With rotation locked it
// behaves as a block: stick below tan(t) = mu, slide above. Acceleration is fitted from the speed over
// 20 ms after a 5 ms settling transient; the Mindlin spring adds micro-slip oscillations of ~1e-3
// relative, so the gate is 1 %.
struct InclineCase {
    double angle_deg, mu;
    bool lock_rotation;
    double expected_accel_factor;  // a / g
};

class Incline : public ::testing::TestWithParam<InclineCase> {};

TEST_P(Incline, StickRollOrSlide) {
    const InclineCase c = GetParam();
    const double r = 0.005, g = 9.81, th = c.angle_deg * M_PI / 180;
    ParticleStore p;
    const Vec3 normal(-std::sin(th), 0, std::cos(th));  // plane through the origin, tilted about y
    p.add({.position = r * normal,
           .radius = r,
           .density = 2500,
           .material = 0,
           .dof_lock = static_cast<std::uint8_t>(c.lock_rotation ? dof_lock_rotation : dof_free)});
    SimulationSettings s;
    s.gravity = Vec3(0, 0, -g);
    s.dt = stable_dt(r, ore(0.3, c.mu), 0.5);
    Simulation sim(p, table({ore(0.3, c.mu), rigid()}), s);
    sim.add_wall(PlaneWall{.name = "incline", .normal = normal, .material = 1});
    const Vec3 down_slope(-std::cos(th), 0, -std::sin(th));
    auto speed = [&] { return sim.particles().velocity[0].dot(down_slope); };
    while (sim.time() < 0.005) sim.step();
    const double t0 = sim.time(), v0 = speed();
    const Vec3 x0 = sim.particles().position[0];
    while (sim.time() < 0.025) sim.step();
    const double a = (speed() - v0) / (sim.time() - t0);
    if (c.expected_accel_factor == 0.0) {
        EXPECT_LT((sim.particles().position[0] - x0).norm(), 1e-6);  // stuck: microns at most
    } else {
        EXPECT_NEAR(a / g, c.expected_accel_factor, 1e-2 * c.expected_accel_factor);
    }
}

const double mu = 0.3;
INSTANTIATE_TEST_SUITE_P(
    Dynamics, Incline,
    ::testing::Values(
        // rolling: tan(20 deg) = 0.36 < 3.5 mu = 1.05
        InclineCase{20, mu, false, 5.0 / 7.0 * std::sin(20 * M_PI / 180)},
        // sliding while rolling: tan(50 deg) = 1.19 > 1.05
        InclineCase{50, mu, false, std::sin(50 * M_PI / 180) - mu* std::cos(50 * M_PI / 180)},
        // block-like (rotation locked): stick at tan(10 deg) = 0.18 < mu, slide at tan(25 deg) = 0.47 > mu
        InclineCase{10, mu, true, 0.0},
        InclineCase{25, mu, true, std::sin(25 * M_PI / 180) - mu* std::cos(25 * M_PI / 180)}));

// Undamped, frictionless energy conservation: a sphere oscillating on a floor under gravity without
// ever leaving it (smooth Hertz potential) is integrated symplectically: the energy error stays
// bounded, of order (w dt)^2, with no secular drift over 2e5 steps.
TEST(Dynamics, UndampedEnergyHasNoDrift) {
    const double r = 0.005;
    ParticleStore p;
    // Start below the static overlap so the sphere oscillates in permanent contact.
    const double m = 2500 * 4.0 / 3.0 * M_PI * r * r * r;
    const double es = 1e8 / (1 - 0.09);
    const double d_static = std::pow(m * 9.81 / (4.0 / 3.0 * es * std::sqrt(r)), 2.0 / 3.0);
    p.add({.position = Vec3(0, 0, r - 1.8 * d_static), .radius = r, .density = 2500, .material = 0});
    SimulationSettings s;
    s.gravity = Vec3(0, 0, -9.81);
    s.dt = stable_dt(r, ore(1.0, 0.0), 0.1);
    Simulation sim(p, table({ore(1.0, 0.0), rigid()}), s);
    sim.add_wall(PlaneWall{.name = "floor", .normal = Vec3::UnitZ(), .material = 1});
    sim.refresh_forces();
    const double e0 = sim.energy().balance();
    double early = 0.0, late = 0.0;
    const int n = 200000;
    for (int k = 0; k < n; ++k) {
        sim.step();
        const double err = std::abs(sim.energy().balance() - e0) / std::abs(e0);
        ASSERT_LT(sim.particles().position[0].z(), r) << "left the floor";
        if (k < n / 10) early = std::max(early, err);
        if (k >= n - n / 10) late = std::max(late, err);
    }
    EXPECT_LT(early, 1e-4);
    EXPECT_LT(late, 1.5 * early + 1e-12);  // bounded: the late window is no worse than the early one
}

// A polydisperse pile falling into a box with damping, friction and rolling resistance; with a limiting
// contact pressure p_y > 0 (Pa) its contacts are elastic-plastic.
Simulation make_pile(int threads, RollingModel rolling, int n = 3000, double yield_pressure = 0.0) {
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(0, 1);
    ParticleStore p;
    const int side = static_cast<int>(std::ceil(std::cbrt(n)));
    for (int k = 0; k < n; ++k) {
        const int ix = k % side, iy = (k / side) % side, iz = k / (side * side);
        const double rad = 0.0005 + 0.001 * u(rng);
        // One draw per declarator, in the order GCC evaluated the former Vec3(u(rng), ...) arguments
        // (right to left): argument order is unspecified and clang's differs, which changed the pile.
        const double jz = u(rng), jy = u(rng), jx = u(rng);
        const Vec3 jitter(0.0002 * jx, 0.0002 * jy, 0.0002 * jz);
        const double vy = u(rng), vx = u(rng);
        p.add({.position = Vec3(0.0016 + 0.0032 * ix, 0.0016 + 0.0032 * iy, 0.0016 + 0.0032 * iz) + jitter,
               .velocity = Vec3(0.1 * (vx - 0.5), 0.1 * (vy - 0.5), -0.2),
               .radius = rad,
               .density = 2700,
               .material = 0});
    }
    Material m = ore(0.5, 0.5, 5e8);
    m.rolling_friction = 0.05;
    m.contact_yield_pressure = yield_pressure;
    SimulationSettings s;
    s.gravity = Vec3(0, 0, -9.81);
    s.threads = threads;
    s.dt = stable_dt(0.0005, m, 1.0);
    HertzMindlin law;
    law.rolling = rolling;
    law.rolling_viscous_ratio = 0.3;
    s.contact = law;
    Simulation sim(p, table({m, rigid()}), s);
    const double L = 0.0032 * side;
    for (const auto& w : box_walls("box", Vec3::Zero(), Vec3(L, L, 2 * L), 1)) sim.add_wall(w);
    return sim;
}

template <class T>
bool bitwise_equal(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// Determinism: forces are reduced per particle in a fixed order, so 1 and 2 threads give bit-identical
// trajectories (exact comparison, no tolerance), for both rolling models.
TEST(Dynamics, OneAndTwoThreadsAreBitIdentical) {
    for (RollingModel rm : {RollingModel::none, RollingModel::constant_torque, RollingModel::epsd}) {
        Simulation a = make_pile(1, rm);
        Simulation b = make_pile(2, rm);
        a.run_steps(400);
        b.run_steps(400);
        EXPECT_GT(a.neighbors().builds(), 1u);
        EXPECT_TRUE(bitwise_equal(a.particles().position, b.particles().position));
        EXPECT_TRUE(bitwise_equal(a.particles().velocity, b.particles().velocity));
        EXPECT_TRUE(bitwise_equal(a.particles().angular_velocity, b.particles().angular_velocity));
        const double ea = a.energy().balance(), eb = b.energy().balance();
        EXPECT_EQ(std::memcmp(&ea, &eb, sizeof ea), 0);
    }
}

// A lattice of 14^3 spheres squeezed into a box: every neighbour pair starts overlapped (up to 10 % of a
// radius) and the random velocities make contacts stick and slide as the lattice relaxes.
Simulation squeezed_lattice(ForceBackend backend) {
    constexpr int side = 14;
    constexpr double r_max = 0.001, spacing = 1.9 * r_max;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    ParticleStore p;
    for (int k = 0; k < side * side * side; ++k) {
        const int ix = k % side, iy = (k / side) % side, iz = k / (side * side);
        const double rad = r_max * (0.95 + 0.05 * u(rng));
        const double vx = u(rng), vy = u(rng), vz = u(rng);
        p.add({.position = Vec3(0.5 + ix, 0.5 + iy, 0.5 + iz) * spacing,
               .velocity = Vec3(vx - 0.5, vy - 0.5, vz - 0.5),
               .radius = rad,
               .density = 2700,
               .material = 0});
    }
    const Material m = ore(0.5, 0.5, 5e8);
    SimulationSettings s;
    s.gravity = Vec3(0, 0, -9.81);
    s.force_backend = backend;
    s.dt = stable_dt(0.95 * r_max, m, 2.0);
    Simulation sim(p, table({m, rigid()}), s);
    const double L = side * spacing;
    for (const auto& w : box_walls("box", Vec3::Zero(), Vec3(L, L, L), 1)) sim.add_wall(w);
    return sim;
}

// The batched backend evaluates touching Hertz-Mindlin pairs (no rolling resistance) four at a time with the
// same generic law and kinematics as the one-pair kernel. Reference: the reference force pass (serial, one
// pair at a time). Tolerance: none, every bit of the particle states, the pair forces and the energy ledger
// must agree.
TEST(Dynamics, FourPairBatchesAreBitIdenticalToOneAtATime) {
    Simulation a = squeezed_lattice(ForceBackend::batched);
    Simulation b = squeezed_lattice(ForceBackend::reference);
    a.run_steps(1000);
    b.run_steps(1000);
    std::size_t touching = 0;
    for (double d : a.pair_overlap()) touching += d > 0.0 ? 1 : 0;
    EXPECT_GT(touching, 2000u);  // the batches are exercised
    EXPECT_TRUE(bitwise_equal(a.particles().position, b.particles().position));
    EXPECT_TRUE(bitwise_equal(a.particles().velocity, b.particles().velocity));
    EXPECT_TRUE(bitwise_equal(a.particles().angular_velocity, b.particles().angular_velocity));
    EXPECT_TRUE(bitwise_equal(a.pair_normal_force(), b.pair_normal_force()));
    const EnergyLedger ea = a.energy(), eb = b.energy();
    EXPECT_GT(ea.dissipated_contact, 0.0);
    EXPECT_EQ(std::memcmp(&ea.dissipated_contact, &eb.dissipated_contact, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&ea.contact_elastic, &eb.contact_elastic, sizeof(double)), 0);
}

// Energy ledger with dissipation: kinetic + gravitational + elastic + dissipated (damping, friction,
// rolling) stays equal to the initial energy. The dissipation is integrated with the step, so the
// balance closes to O(dt) of the dissipated energy; gate 1 % of the initial energy.
TEST(Dynamics, EnergyLedgerCloses) {
    Simulation sim = make_pile(2, RollingModel::epsd, 1000);
    sim.refresh_forces();
    const double e0 = sim.energy().balance();
    sim.run_steps(4000);
    const EnergyLedger e = sim.energy();
    EXPECT_GT(e.dissipated_contact, 0.05 * std::abs(e0));  // the test is not vacuous
    EXPECT_LT(std::abs(e.balance() - e0), 1e-2 * std::abs(e0));
}

// The same with elastic-plastic contacts (p_y = 20 MPa, yield at an overlap of about 1.4 % of R*: most
// contacts of the settling pile yield; the overlaps of the start are taken as built, on their unloading
// curves): the plastic work is booked as contact dissipation, and the ledger closes to 5e-4 of the
// energy (measured: 8e-5; the kinks of the law at yield and at each turn are integrated to first order).
// Without rolling resistance, so that the pairs go four at a time.
TEST(Dynamics, EnergyLedgerClosesWithPlasticContacts) {
    Simulation sim = make_pile(2, RollingModel::none, 1000, 2.0e7);
    sim.refresh_forces();
    const double e0 = sim.energy().balance();
    sim.run_steps(4000);
    const EnergyLedger e = sim.energy();
    EXPECT_GT(e.dissipated_contact, 0.03 * std::abs(e0));  // the test is not vacuous
    EXPECT_LT(std::abs(e.balance() - e0), 5e-4 * std::abs(e0));
}

// The guided hammer: free fall along its axis is exact, and a flat-face impact on a free sphere (no
// gravity) is a sphere-plane Hertz impact with m* = m M/(m + M): peak force within 0.5 % of the
// closed form at 100 steps per contact; the hammer moves only along its axis and momentum along the
// axis is conserved to rounding.
TEST(Hammer, FreeFallAndFlatFaceImpact) {
    const double r = 0.005, v = 2.0, mass_h = 0.05;
    Material sphere = ore(1.0, 0.0, 5e9);
    Material lead{.name = "lead",
                  .density = 11340,
                  .youngs_modulus = 1.6e10,
                  .poisson_ratio = 0.44,
                  .restitution = 1.0,
                  .friction = 0.0};
    ParticleStore p;
    p.add({.position = Vec3(0, 0, 0), .radius = r, .density = 2500, .material = 0});
    const double m = 2500 * 4.0 / 3.0 * M_PI * r * r * r;
    const double ms = m * mass_h / (m + mass_h);
    const double es = 1.0 / ((1 - 0.09) / 5e9 + (1 - 0.44 * 0.44) / 1.6e10);
    const double d = std::pow(15 * ms * v * v / (16 * es * std::sqrt(r)), 0.4);
    const double f_max = 4.0 / 3.0 * es * std::sqrt(r) * std::pow(d, 1.5);
    const double tc = 2.9432751 * d / v;
    SimulationSettings s;
    s.dt = tc / 100;
    Simulation sim(p, table({sphere, lead}), s);
    sim.set_hammer(GuidedCylinder{.base_centre = Vec3(0, 0, r + 1e-6),
                                  .axis = Vec3::UnitZ(),
                                  .radius = 0.02,
                                  .height = 0.01,
                                  .mass = mass_h,
                                  .velocity = -v,
                                  .material = 1});
    double peak = 0.0;
    const double p0 = mass_h * -v;
    for (int k = 0; k < 400; ++k) {
        sim.step();
        peak = std::max(peak, sim.hammer_axial_force());
        const double momentum = mass_h * sim.hammer()->velocity + m * sim.particles().velocity[0].z();
        ASSERT_NEAR(momentum, p0, 1e-12 * std::abs(p0));
        ASSERT_EQ(sim.particles().velocity[0].x(), 0.0);
    }
    EXPECT_NEAR(peak, f_max, 5e-3 * f_max);
    EXPECT_EQ(sim.hammer()->base_centre.x(), 0.0);

    // Free fall under gravity with nothing below: exact.
    ParticleStore none;
    none.add({.position = Vec3(1, 1, 0), .radius = r, .density = 2500, .material = 0});
    SimulationSettings g;
    g.dt = 1e-5;
    g.gravity = Vec3(0, 0, -9.81);
    Simulation fall(none, table({sphere, lead}), g);
    fall.set_hammer(GuidedCylinder{.base_centre = Vec3(0, 0, 1),
                                   .axis = Vec3::UnitZ(),
                                   .radius = 0.02,
                                   .height = 0.01,
                                   .mass = 1.0,
                                   .velocity = 0.0,
                                   .material = 1});
    fall.run_steps(1000);
    const double t = fall.time();
    EXPECT_NEAR(fall.hammer()->base_centre.z(), 1 - 0.5 * 9.81 * t * t, 1e-12);
}

// Rim and mantle contacts: the force acts along the line from the closest point of the cylinder to the
// sphere centre; the hammer only takes its axial component (zero for a frictionless mantle contact).
TEST(Hammer, RimAndMantleContactGeometry) {
    const double r = 0.002, R = 0.01;
    Material sphere = ore(1.0, 0.0, 5e8);
    Material lead{.name = "lead",
                  .density = 11340,
                  .youngs_modulus = 1.6e10,
                  .poisson_ratio = 0.44,
                  .restitution = 1.0,
                  .friction = 0.0};
    GuidedCylinder h{.base_centre = Vec3::Zero(),
                     .axis = Vec3::UnitZ(),
                     .radius = R,
                     .height = 0.02,
                     .mass = 1.0,
                     .velocity = 0.0,
                     .material = 1};
    // Rim: sphere centre below and outside the edge, at 45 degrees, overlapping by 1e-5.
    const double dist = r - 1e-5;
    const Vec3 rim_centre(R + dist / std::sqrt(2.0), 0, -dist / std::sqrt(2.0));
    // Mantle: beside the side face.
    const Vec3 mantle_centre(R + dist, 0, 0.01);
    for (const Vec3& c : {rim_centre, mantle_centre}) {
        ParticleStore p;
        p.add({.position = c, .radius = r, .density = 2500, .material = 0});
        SimulationSettings s;
        s.dt = 1e-8;
        Simulation sim(p, table({sphere, lead}), s);
        sim.set_hammer(h);
        sim.refresh_forces();
        const BoundaryContactState& st = sim.hammer_contact(0);
        EXPECT_NEAR(st.overlap, 1e-5, 1e-12);
        const Vec3 closest = c == rim_centre ? Vec3(R, 0, 0) : Vec3(R, 0, 0.01);
        const Vec3 n = (c - closest).normalized();
        EXPECT_LT((st.force.normalized() - n).norm(), 1e-12);
        EXPECT_NEAR(sim.hammer_axial_force(), -st.force.z(), 1e-12 * st.force.norm());
        if (c == mantle_centre) {
            EXPECT_NEAR(sim.hammer_axial_force(), 0.0, 1e-12 * st.force.norm());
        }
    }
}

// Blow-up detection: a step far above the stable one drives particles into each other; the run stops
// with NumericalError naming the cause, and a particle leaving the domain is caught too.
TEST(Dynamics, BlowUpIsDetected) {
    Simulation sim = make_pile(1, RollingModel::none, 300);
    SimulationSettings s = sim.settings();
    ParticleStore p = sim.particles();
    s.dt *= 200.0;
    Simulation bad(p, sim.materials(), s);
    for (const auto& w : sim.walls()) bad.add_wall(w);
    EXPECT_THROW(
        {
            for (int k = 0; k < 2000; ++k) bad.step();
        },
        NumericalError);

    ParticleStore one;
    one.add({.position = Vec3(0, 0, 0), .velocity = Vec3(100, 0, 0), .radius = 0.001, .density = 2500});
    SimulationSettings d;
    d.dt = 1e-4;
    d.domain_lo = Vec3::Constant(-0.1);
    d.domain_hi = Vec3::Constant(0.1);
    Simulation out(one, table({ore()}), d);
    try {
        out.run_steps(100);
        FAIL() << "no error";
    } catch (const NumericalError& e) {
        EXPECT_NE(std::string(e.what()).find("left the domain"), std::string::npos) << e.what();
    }
}

}  // namespace
