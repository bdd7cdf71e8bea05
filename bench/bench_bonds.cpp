// Bond benchmarks (issue: parallel bond performance): the bond law alone (bond-steps per second) and a
// full step of the paper's 6,000-particle bonded specimen (particle-steps per second), 1 and 2 threads.
// Timing only; correctness lives in tests/.
#include "core/rng.hpp"
#include "engine/simulation.hpp"
#include "integrate/time_step.hpp"
#include "physics/bond/parallel_bond.hpp"
#include "scenario/specimen.hpp"

#include "bench_support.hpp"

#include <benchmark/benchmark.h>

#include <fstream>
#include <memory>
#include <string>

using namespace ob;

namespace {

// The law on its own: random small relative motions of 100k bonds, updated in place.
void BM_BondLaw(benchmark::State& state) {
    const std::size_t n = 100000;
    Rng rng(3);
    std::vector<BondKinematics> kin(n);
    std::vector<BondState> st(n);
    BondParameters p{.radius = 6e-4,
                     .normal_stiffness = 5e7,
                     .shear_stiffness = 2e7,
                     .tensile_strength = 1e12,
                     .shear_strength = 1e12};
    for (auto& k : kin) {
        k.normal = Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
        k.relative_velocity = 1e-3 * Vec3(rng.normal(), rng.normal(), rng.normal());
        k.relative_angular_velocity = Vec3(rng.normal(), rng.normal(), rng.normal());
        k.mean_angular_velocity = Vec3(rng.normal(), rng.normal(), rng.normal());
        k.lever_i = -5e-4 * k.normal;
        k.lever_j = 5e-4 * k.normal;
    }
    const ParallelBond law;
    for (auto _ : state) {
        for (std::size_t k = 0; k < n; ++k) {
            const BondResponse r = law.respond(kin[k], p, st[k], 1e-7);
            benchmark::DoNotOptimize(r);
        }
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
    state.counters["bond_steps_per_s"] =
        benchmark::Counter(static_cast<double>(state.iterations() * n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BondLaw)->Unit(benchmark::kMillisecond);

// The paper's specimen (2500/1500/2000 spheres of 1/2/3 mm in 40 x 40 x 39 mm, Table 3 group 2 bonds,
// contact radius + 0.1 mm) resting on a floor under gravity: a full step (contacts + bonds + walls).
std::unique_ptr<Simulation> paper_block(int threads) {
    SpecimenSpec s;
    s.envelope = Envelope{Envelope::Shape::prism, Vec3(0.040, 0.040, 0.039)};
    s.counts = {2500, 1500, 2000};
    s.ore_density = 2700;
    std::vector<BasicType> types{{"d1", 1e-3, 0}, {"d2", 2e-3, 0}, {"d3", 3e-3, 0}};
    Material ore{.name = "ore",
                 .density = 2700,
                 .youngs_modulus = 1e9,
                 .poisson_ratio = 0.25,
                 .restitution = 0.5,
                 .friction = 0.5};
    Material wall{.name = "steel", .rigid = true};
    MaterialTable mt({ore, wall}, {}, NormalDamping::no_tension);
    BondFormationRules rules;
    rules.contact_radius_offset = 1e-4;
    const double kn[3][3] = {{8e7, 5.5e7, 4e7}, {5.5e7, 7e7, 4.5e7}, {4e7, 4.5e7, 5e7}};
    const double kt[3][3] = {{5e7, 2.5e7, 1e7}, {2.5e7, 4e7, 1.5e7}, {1e7, 1.5e7, 2e7}};
    for (std::uint16_t a = 0; a < 3; ++a)
        for (std::uint16_t b = a; b < 3; ++b)
            rules.pairs.push_back(BondPairRule{.type_a = a,
                                               .type_b = b,
                                               .normal_stiffness = kn[a][b],
                                               .shear_stiffness = kt[a][b],
                                               .tensile_strength = 3.2e4,
                                               .shear_strength = 3.2e4,
                                               .bond_radius = 0.5e-3 * (std::min(a, b) + 1) + 1e-4});
    Specimen sp = build_specimen(s, types, mt, rules, threads);
    SimulationSettings set;
    set.threads = threads;
    set.gravity = Vec3(0, 0, -9.81);
    TimeStepReport rep;
    rep.safety_factor = 0.8;
    rep.criteria.push_back(
        {"rayleigh", 0.2 * rayleigh_time_step(5e-4, sp.particle_density, ore.shear_modulus(), 0.25), ""});
    add_bond_criteria(rep, sp.particles, sp.bonds);
    set.dt = rep.stable;
    auto sim = std::make_unique<Simulation>(sp.particles, mt, set);
    sim->set_bonds(sp.bonds);
    sim->add_wall(
        PlaneWall{.name = "anvil", .point = Vec3(0, 0, -0.0195), .normal = Vec3::UnitZ(), .material = 1});
    sim->run_steps(200);  // settle the neighbour list and caches
    return sim;
}

void BM_BondedBlockStep(benchmark::State& state) {
    const int threads = static_cast<int>(state.range(0));
    static std::unique_ptr<Simulation> sims[3];
    if (!sims[threads]) sims[threads] = paper_block(threads);
    Simulation& sim = *sims[threads];
    for (auto _ : state) sim.step();
    const double n = static_cast<double>(sim.particles().size());
    state.counters["particle_steps_per_s"] =
        benchmark::Counter(n * state.iterations(), benchmark::Counter::kIsRate);
    state.counters["bond_steps_per_s"] = benchmark::Counter(
        static_cast<double>(sim.bonds().size()) * state.iterations(), benchmark::Counter::kIsRate);
    state.counters["bonds"] = static_cast<double>(sim.bonds().size());
    state.counters["peak_rss_bytes_per_particle"] = bench::peak_rss_bytes() / n;
}
BENCHMARK(BM_BondedBlockStep)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->MinTime(3.0);

}  // namespace

BENCHMARK_MAIN();
