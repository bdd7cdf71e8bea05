// Specimen build time and memory (issue: the paper's 6,000-particle specimen in under 30 s on 2 cores;
// 50,000 and 200,000 particles reported). The paper's mix and fill fraction, the envelope scaled with N.
// Run one size per process so the peak memory is that size's:  bench_specimen --benchmark_filter=/6000/
#include "analysis/specimen_stats.hpp"
#include "scenario/specimen.hpp"

#include "bench_support.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>
#include <string>

using namespace ob;

namespace {

void BM_BuildSpecimen(benchmark::State& state) {
    const double n = static_cast<double>(state.range(0));
    const int threads = static_cast<int>(state.range(1));
    const double scale = n / 6000.0;
    SpecimenSpec s;
    s.envelope = Envelope{Envelope::Shape::prism, Vec3(0.040, 0.040, 0.039) * std::cbrt(scale)};
    s.counts = {static_cast<std::size_t>(2500 * scale), static_cast<std::size_t>(1500 * scale),
                static_cast<std::size_t>(2000 * scale)};
    std::vector<BasicType> types{{"d1", 1e-3, 0}, {"d2", 2e-3, 0}, {"d3", 3e-3, 0}};
    Material ore{.name = "ore",
                 .density = 2700,
                 .youngs_modulus = 1e9,
                 .poisson_ratio = 0.25,
                 .restitution = 0.5,
                 .friction = 0.5};
    MaterialTable mt({ore}, {}, NormalDamping::no_tension);
    BondFormationRules rules;
    rules.contact_radius_offset = 1e-4;
    for (std::uint16_t a = 0; a < 3; ++a)
        for (std::uint16_t b = a; b < 3; ++b)
            rules.pairs.push_back(BondPairRule{.type_a = a,
                                               .type_b = b,
                                               .normal_stiffness = 5e7,
                                               .shear_stiffness = 2e7,
                                               .tensile_strength = 3e4,
                                               .shear_strength = 3e4});
    Specimen sp;
    for (auto _ : state) sp = build_specimen(s, types, mt, rules, threads);
    const SpecimenStats st = specimen_stats(sp.particles, sp.bonds);
    state.counters["fill_fraction"] = st.solid_volume / s.envelope.volume();
    state.counters["sweeps"] = static_cast<double>(sp.packing.sweeps);
    state.counters["max_overlap_ratio"] = st.max_overlap_ratio;
    state.counters["peak_rss_bytes_per_particle"] = bench::peak_rss_bytes() / n;
}
BENCHMARK(BM_BuildSpecimen)
    ->Args({6000, 1})
    ->Args({6000, 2})
    ->Args({50000, 2})
    ->Args({200000, 2})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
