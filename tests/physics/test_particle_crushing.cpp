// Crushable basic particles (physics/particle_crushing.hpp, engine/crushing.cpp,
// docs/models/particle_crushing.md).
// - The strength law: the quantile force and the survival probability invert each other (to rounding),
//   and the characteristic strength follows the size effect d^(-3/m) exactly.
// - The per-particle draws: Kolmogorov-Smirnov against the Weibull survival of each size, critical value
//   1.63 / sqrt(n) at alpha = 0.01; reproducible by seed.
// - The fines: a crushed grain's sieve items add up to its mass and give the Schuhmann curve
//   100 (x / d)^alpha at every sieve below d (to rounding).
// - The engine: a sphere squeezed between a floor and a descending platen crushes when the contact force
//   reaches its crushing force (within the force's rise over one step), goes on as a remnant of the same
//   mass and half the radius that crushes again at a quarter of the force, and then turns to dust that no
//   wall touches; its bond to a neighbour breaks as
//   BondFailure::crushed; each crush books the contact energy it released and moves the ledger's balance by
//   less than 1e-3 of it; over the run the balance stays within 1e-3 of the platen's work (the engine's
//   first-order booking of a moving wall's work).
#include "analysis/psd.hpp"
#include "engine/simulation.hpp"
#include "integrate/time_step.hpp"
#include "scenario/lump_draws.hpp"

#include "support/ks_statistic.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

using namespace ob;
using ob::test::ks_statistic;

namespace {

ParticleCrushing gold_grains() {
    return ParticleCrushing{.characteristic_strength = 300e6,
                            .reference_diameter = 1e-3,
                            .weibull_modulus = 6.0,
                            .fines_exponent = 0.8,
                            .remnant_ratio = 0.5};
}

TEST(ParticleCrushingLaw, QuantileAndSurvivalInvertEachOther) {
    const ParticleCrushing c = gold_grains();
    for (double d : {0.5e-3, 1e-3, 3e-3})
        for (double u : {0.01, 0.2, 0.5, 0.9, 0.999})
            EXPECT_NEAR(c.survival(d, c.crushing_force(d, u)), 1.0 - u, 1e-12) << d << " " << u;
    // The size effect: the characteristic strength of a grain 3 x larger is 3^(-3/m) times as high.
    EXPECT_NEAR(c.characteristic_strength_at(3e-3) / c.characteristic_strength_at(1e-3), std::pow(3.0, -0.5),
                1e-14);
    EXPECT_DOUBLE_EQ(c.characteristic_strength_at(1e-3), 300e6);
    // The force is the strength times d^2 (F / d^2 = sigma, McDowell & Bolton).
    const double u_char = 1.0 - std::exp(-1.0);
    EXPECT_NEAR(c.crushing_force(2e-3, u_char), c.characteristic_strength_at(2e-3) * 4e-6, 1e-9);
    EXPECT_DOUBLE_EQ(c.passing_fraction(3e-3, 2e-3), 1.0);
    EXPECT_NEAR(c.passing_fraction(0.5e-3, 2e-3), std::pow(0.25, 0.8), 1e-15);
}

TEST(ParticleCrushingDraws, ForcesFollowTheWeibullSurvivalOfEachSizeAndTheSeed) {
    Material ore{.name = "ore",
                 .density = 2700,
                 .youngs_modulus = 2e10,
                 .poisson_ratio = 0.25,
                 .restitution = 0.5,
                 .friction = 0.5};
    ore.crushing = gold_grains();
    Material inert = ore;
    inert.name = "inert";
    inert.crushing.reset();
    const MaterialTable mt({ore, inert}, {}, NormalDamping::no_tension);
    ParticleStore p;
    const int n = 3000;
    for (int k = 0; k < n; ++k) {
        const double r = k % 2 == 0 ? 0.5e-3 : 1.5e-3;
        p.add({.position = Vec3(k * 4e-3, 0, 0), .radius = r, .density = 2700, .material = 0});
    }
    p.add({.position = Vec3(-1, 0, 0), .radius = 1e-3, .density = 2700, .material = 1});
    const CrushingDraw d = draw_crushing(p, mt, 42);
    ASSERT_EQ(d.force.size(), p.size());
    EXPECT_EQ(d.force.back(), std::numeric_limits<double>::infinity());
    EXPECT_EQ(d.remnant_ratio.back(), 1.0);
    for (double diameter : {1e-3, 3e-3}) {
        std::vector<double> f;
        for (std::size_t k = 0; k + 1 < p.size(); ++k)
            if (std::abs(2.0 * p.radius[k] - diameter) < 1e-9) f.push_back(d.force[k]);
        const double ks =
            ks_statistic(f, [&](double x) { return 1.0 - gold_grains().survival(diameter, x); });
        EXPECT_LT(ks, 1.63 / std::sqrt(static_cast<double>(f.size()))) << diameter;
    }
    EXPECT_EQ(draw_crushing(p, mt, 42).force, d.force);
    EXPECT_NE(draw_crushing(p, mt, 43).force, d.force);
    ParticleStore inert_only;
    inert_only.add({.radius = 1e-3, .density = 2700, .material = 1});
    EXPECT_TRUE(draw_crushing(inert_only, mt, 42).force.empty());
}

TEST(ParticleCrushingFines, SieveTheSchuhmannCurveOfTheGrain) {
    const ParticleCrushing c = gold_grains();
    const std::vector<double> sieves = dwt_sieve_series();
    const double d = 3e-3, mass = 2e-5;
    std::vector<SizedMass> items;
    add_crushed_fines(items, d, mass, c, sieves);
    double total = 0.0;
    for (const SizedMass& s : items) total += s.mass;
    EXPECT_NEAR(total, mass, 1e-15);
    const Psd psd = sieve_fragments(items, sieves);
    for (std::size_t m = 0; m < sieves.size(); ++m) {
        const double expected = sieves[m] >= d ? 100.0 : 100.0 * std::pow(sieves[m] / d, 0.8);
        EXPECT_NEAR(psd.passing_pct[m], expected, 1e-9) << sieves[m];
    }
}

// The platen case: a 2 mm sphere on a rigid floor, a rigid platen coming down at 0.5 m/s, no gravity, no
// damping or friction; a 0.8 mm sphere beside it, bonded to it, lower than the remnant's top (the platen
// never reaches it).
struct Platen {
    static constexpr double r = 1e-3, v = 0.5, f_crush = 200.0;
    Simulation sim;
    static Simulation make() {
        Material ore{.name = "ore",
                     .density = 2700,
                     .youngs_modulus = 2e10,
                     .poisson_ratio = 0.25,
                     .restitution = 1.0,
                     .friction = 0.0};
        Material steel{.name = "steel", .rigid = true};
        ParticleStore p;
        p.add({.position = Vec3(0, 0, r), .radius = r, .density = 2700, .material = 0});
        p.add({.position = Vec3(1.4 * r, 0, r), .radius = 0.4 * r, .density = 2700, .material = 0});
        SimulationSettings s;
        const double mass = 2700 * 4.0 / 3.0 * M_PI * r * r * r;
        s.dt = std::min(0.2 * rayleigh_time_step(r, 2700, ore.shear_modulus(), 0.25),
                        hertz_contact_duration(mass, r, 2e10 / (1 - 0.0625), v) / 200.0);
        Simulation sim(std::move(p), MaterialTable({ore, steel}, {}, NormalDamping::no_tension), s);
        sim.add_wall(PlaneWall{.name = "floor", .normal = Vec3::UnitZ(), .material = 1});
        sim.add_wall(PlaneWall{.name = "platen",
                               .point = Vec3(0, 0, 2 * r),
                               .normal = -Vec3::UnitZ(),
                               .velocity = Vec3(0, 0, -v),
                               .material = 1});
        BondStore b;
        b.add(0, 1,
              BondParameters{.radius = 0.5 * r,
                             .normal_stiffness = 1e13,
                             .shear_stiffness = 5e12,
                             .tensile_strength = 1e12,
                             .shear_strength = 1e12});
        sim.set_bonds(std::move(b));
        // Sphere 0 crushes at 200 N, then its 1 mm remnant at 50 N; a remnant below 0.8 mm is dust.
        sim.set_crushing({f_crush, std::numeric_limits<double>::infinity()}, {0.5, 1.0}, 0.8e-3);
        return sim;
    }
    Platen() : sim(make()) {}
};

TEST(ParticleCrushingEngine, SqueezedSphereCrushesToARemnantThenToDust) {
    Platen c;
    Simulation& sim = c.sim;
    sim.refresh_forces();
    const double mass = sim.particles().mass[0];
    const double b0 = sim.energy().balance();
    EnergyLedger before;
    while (sim.crushes().empty() && sim.time() < 1e-3) {
        before = sim.energy();
        sim.step();
    }
    ASSERT_EQ(sim.crushes().size(), 1u);
    const CrushEvent first = sim.crushes()[0];
    EXPECT_EQ(first.id, 0u);
    EXPECT_DOUBLE_EQ(first.diameter, 2 * Platen::r);
    // The contact force passed 200 N within the last step: its rise over one step bounds the overshoot.
    EXPECT_GE(first.force, Platen::f_crush);
    EXPECT_LE(first.force, 1.01 * Platen::f_crush);
    // The remnant: half the radius, the same mass, a quarter of the crushing force; the bond broke.
    EXPECT_DOUBLE_EQ(sim.particles().radius[0], 0.5 * Platen::r);
    EXPECT_EQ(sim.particles().mass[0], mass);
    EXPECT_NEAR(sim.particles().inertia[0], 0.4 * mass * 0.25 * Platen::r * Platen::r, 1e-25);
    EXPECT_EQ(sim.bonds().intact[0], 0);
    EXPECT_EQ(sim.bonds().failure[0], BondFailure::crushed);
    ASSERT_EQ(sim.bonds().breaks.size(), 1u);
    EXPECT_EQ(sim.bonds().breaks[0].mode, BondFailure::crushed);
    // Both wall contacts opened (the remnant is 0.5 mm smaller than the gap): their energy was booked, and
    // the balance over the crushing step moved by a small part of it.
    const EnergyLedger after = sim.energy();
    EXPECT_EQ(after.contact_elastic, 0.0);
    EXPECT_GT(after.crushed_energy, 0.0);
    EXPECT_NEAR(after.crushed_energy, before.contact_elastic, 2e-2 * before.contact_elastic);
    EXPECT_NEAR(after.balance(), before.balance(), 1e-3 * after.crushed_energy);

    // The platen reaches the remnant and crushes it again at 50 N: now dust, held where it is, which the
    // platen passes through.
    while (sim.crushes().size() < 2 && sim.time() < 6e-3) {
        before = sim.energy();
        sim.step();
    }
    ASSERT_EQ(sim.crushes().size(), 2u);
    EXPECT_NEAR(sim.energy().balance(), before.balance(),
                1e-3 * (sim.energy().crushed_energy - before.crushed_energy));
    EXPECT_GE(sim.crushes()[1].force, 0.25 * Platen::f_crush);
    EXPECT_LE(sim.crushes()[1].force, 1.01 * 0.25 * Platen::f_crush);
    EXPECT_DOUBLE_EQ(sim.crushes()[1].diameter, Platen::r);
    EXPECT_DOUBLE_EQ(sim.particles().radius[0], 0.5 * Platen::r);  // dust keeps its last radius
    const Vec3 at = sim.particles().position[0];
    for (int k = 0; k < 2000; ++k) sim.step();
    EXPECT_EQ(sim.particles().position[0], at);
    EXPECT_EQ(sim.particles().velocity[0], Vec3::Zero());
    EXPECT_EQ(sim.wall_contact(1, 0).normal_force, 0.0);
    EXPECT_EQ(sim.wall_contact(0, 0).normal_force, 0.0);
    for (std::size_t k = 0; k < sim.neighbors().size(); ++k) {
        EXPECT_NE(sim.neighbors().pair_i[k], 0u);
        EXPECT_NE(sim.neighbors().pair_j[k], 0u);
    }
    EXPECT_EQ(sim.crushes().size(), 2u);
    // The ledger over the whole run: the platen's work went into the contacts and the crushes. What is
    // left is the engine's booking of a moving wall's work (first order in the step: 4e-4 of it here
    // before any crush).
    const EnergyLedger end = sim.energy();
    EXPECT_GT(end.boundary_work, 0.0);
    EXPECT_GT(end.crushed_energy, 0.9 * before.crushed_energy);
    EXPECT_NEAR(end.balance(), b0, 1e-3 * end.boundary_work);
}

TEST(ParticleCrushingEngine, RejectsInconsistentSettings) {
    Platen c;
    EXPECT_THROW(c.sim.set_crushing({1.0}, {0.5}, 1e-3), std::invalid_argument);
    EXPECT_THROW(c.sim.set_crushing({1.0, 0.0}, {0.5, 0.5}, 1e-3), std::invalid_argument);
    EXPECT_THROW(c.sim.set_crushing({1.0, 1.0}, {0.5, 1.5}, 1e-3), std::invalid_argument);
    EXPECT_THROW(c.sim.set_crushing({1.0, 1.0}, {0.5, 0.5}, 0.0), std::invalid_argument);
}

}  // namespace
