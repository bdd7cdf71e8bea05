// The batched backend (engine/batched/: threads, blocks, four-lane batches, record layout, prefetching)
// against the reference force pass (engine/reference_pass.cpp: serial, one bond and one pair at a time).
// Shared fixture: a bonded block of two sphere types on a floor, struck by a falling hammer, so that one
// run has bonds (undamped in batches, a damped pair type one at a time), bonded pairs in contact, breaks,
// pair contacts, wall and hammer contacts, under Hertz-Mindlin (elastic and elastic-plastic) and the linear
// spring-dashpot law. Tolerance: none. The two run the same IEEE operations in the
// same order, so every bit of the particle states, the break log, the hammer and the ledger must agree.
#include "engine/simulation.hpp"
#include "integrate/time_step.hpp"
#include "scenario/bonding.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <tuple>

using namespace ob;

namespace {

constexpr double R = 1e-3;
constexpr double RHO = 2650;

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

struct Fixture {
    BondedContact policy = BondedContact::additive;
    double yield_pressure = 0.0;  ///< of the ore: > 0 runs the elastic-plastic contact batches
    bool linear_spring = false;   ///< the linear spring-dashpot law instead of Hertz-Mindlin
};

Simulation struck_block(const Fixture& f, ForceBackend backend, int threads) {
    std::mt19937_64 rng(23);
    std::uniform_real_distribution<double> u(0, 1);
    ParticleStore p;
    constexpr int side = 8;
    for (int x = 0; x < side; ++x)
        for (int y = 0; y < side; ++y)
            for (int z = 0; z < side; ++z)
                p.add({.position = Vec3(x, y, z) * (1.98 * R) + Vec3(u(rng), u(rng), u(rng)) * 0.02 * R +
                                   Vec3::Constant(1.05 * R),
                       .radius = R * (0.96 + 0.04 * u(rng)),
                       .density = RHO,
                       .type = static_cast<std::uint16_t>((x + 2 * y + z) % 2)});
    BondFormationRules rules;
    const double sn = 5e9 / (2 * R);
    for (auto [a, b] : {std::pair{0, 0}, std::pair{1, 1}, std::pair{0, 1}})
        rules.pairs.push_back(BondPairRule{.type_a = static_cast<std::uint16_t>(a),
                                           .type_b = static_cast<std::uint16_t>(b),
                                           .normal_stiffness = sn,
                                           .shear_stiffness = 0.4 * sn,
                                           .tensile_strength = 8e6,
                                           .shear_strength = 1.2e7,
                                           .max_gap = 0.3 * R,
                                           .damping_ratio = a == 1 && b == 1 ? 0.05 : 0.0});
    const BondStore bonds = form_bonds(p, rules, 1);
    Material ore{.name = "ore",
                 .density = RHO,
                 .youngs_modulus = 2e10,
                 .poisson_ratio = 0.25,
                 .restitution = 0.5,
                 .friction = 0.5,
                 .contact_yield_pressure = f.yield_pressure};
    Material steel{.name = "steel",
                   .density = 7800,
                   .youngs_modulus = 2e11,
                   .poisson_ratio = 0.3,
                   .restitution = 0.5,
                   .friction = 0.3};
    Material floor{.name = "floor", .rigid = true};
    SimulationSettings s;
    s.threads = threads;
    s.force_backend = backend;
    s.bonded_contact = f.policy;
    // k_n of the order of Hertz's tangent stiffness at the overlaps of the run (2 E* sqrt(R* d) ~ 1e6 N/m).
    if (f.linear_spring) s.contact = LinearSpring{.normal_stiffness = 2e6, .tangential_stiffness_ratio = 0.4};
    s.gravity = Vec3(0, 0, -9.81);
    const BondStepLimits lim = bond_time_step_limits(p, bonds);
    s.dt = 0.3 * std::min(lim.translational, lim.rotational);
    Simulation sim(p, MaterialTable({ore, steel, floor}, {}, NormalDamping::no_tension), s);
    sim.set_bonds(bonds);
    sim.add_wall(PlaneWall{.name = "floor", .normal = Vec3::UnitZ(), .material = 2});
    const double top = (side - 1) * 1.98 * R + 2.1 * R;  // just above the top layer
    sim.set_hammer(GuidedCylinder{.base_centre = Vec3(side * R, side * R, top),
                                  .radius = 0.02,
                                  .height = 0.01,
                                  .mass = 0.5,
                                  .velocity = -6.0,
                                  .material = 1});
    return sim;
}

class ForceBackends : public ::testing::TestWithParam<std::tuple<BondedContact, double, int, bool>> {};

TEST_P(ForceBackends, BatchedEqualsReferenceBitForBit) {
    const auto [policy, yield, threads, linear] = GetParam();
    const Fixture f{policy, yield, linear};
    Simulation a = struck_block(f, ForceBackend::reference, 1);
    Simulation b = struck_block(f, ForceBackend::batched, threads);
    // The fixture exercises what it should: pair contacts (the most at once over the run), breaks, the
    // hammer.
    std::size_t touching = 0;
    double hammer_force = 0.0;
    for (int chunk = 0; chunk < 30; ++chunk) {
        a.run_steps(100);
        b.run_steps(100);
        std::size_t now = 0;
        for (double d : a.pair_overlap()) now += d > 0.0 ? 1 : 0;
        touching = std::max(touching, now);
        hammer_force = std::max(hammer_force, std::abs(a.hammer_axial_force()));
    }
    ASSERT_GT(touching, 4u);
    ASSERT_GT(a.bonds().breaks.size(), 0u);
    ASSERT_GT(hammer_force, 100.0);  // N

    EXPECT_TRUE(same_bits(a.particles().position, b.particles().position));
    EXPECT_TRUE(same_bits(a.particles().velocity, b.particles().velocity));
    EXPECT_TRUE(same_bits(a.particles().angular_velocity, b.particles().angular_velocity));
    EXPECT_TRUE(same_bits(a.particles().orientation, b.particles().orientation));
    EXPECT_TRUE(same_bits(a.pair_normal_force(), b.pair_normal_force()));
    EXPECT_TRUE(same_bits(a.bond_tensile_stress(), b.bond_tensile_stress()));
    ASSERT_EQ(a.bonds().breaks.size(), b.bonds().breaks.size());
    for (std::size_t k = 0; k < a.bonds().breaks.size(); ++k) {
        EXPECT_EQ(a.bonds().breaks[k].bond, b.bonds().breaks[k].bond);
        EXPECT_EQ(a.bonds().breaks[k].step, b.bonds().breaks[k].step);
    }
    EXPECT_TRUE(same_bits(a.hammer()->velocity, b.hammer()->velocity));
    const EnergyLedger ea = a.energy(), eb = b.energy();
    EXPECT_GT(ea.dissipated_contact, 0.0);
    EXPECT_GT(ea.dissipated_bond, 0.0);
    EXPECT_TRUE(same_bits(ea.balance(), eb.balance()));
    EXPECT_TRUE(same_bits(ea.dissipated_contact, eb.dissipated_contact));
    EXPECT_TRUE(same_bits(ea.dissipated_bond, eb.dissipated_bond));
    EXPECT_TRUE(same_bits(ea.bond_energy_released, eb.bond_energy_released));
}

INSTANTIATE_TEST_SUITE_P(Fixtures, ForceBackends,
                         ::testing::Values(std::tuple{BondedContact::additive, 0.0, 1, false},
                                           std::tuple{BondedContact::additive, 0.0, 2, false},
                                           std::tuple{BondedContact::bond_only, 0.0, 2, false},
                                           std::tuple{BondedContact::additive, 1.5e9, 2, false},
                                           std::tuple{BondedContact::additive, 0.0, 1, true},
                                           std::tuple{BondedContact::additive, 0.0, 2, true}));

}  // namespace
