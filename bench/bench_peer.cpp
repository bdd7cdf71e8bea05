// The peer benchmark's block (bench/peer_case, shared bench/peers) scaled up: the 6,000-sphere packing and
// its bond list replicated T x T times in x and y (6k, 54k, 216k, 1.01M spheres), pressed by the moving top
// plane exactly as bench/peer_case/{bonded,hertz}.toml. Reports particle-steps per second (flat in N if
// the step is O(N)), ns per particle-step, and the memory the simulation holds per particle.
// Timing only; correctness lives in tests/. One size per process gives a clean peak RSS:
//   bench_peer --benchmark_filter='PeerBlock/bonded/6/'
// Arguments: tiles per side, threads. Each run: set-up, 10 untimed steps, then the timed steps.
#include "io/case_config.hpp"
#include "scenario/wall_press.hpp"

#include "bench_support.hpp"

#include <benchmark/benchmark.h>

#include <memory>
#include <string>

using namespace ob;

namespace {

CaseSpec peer_case(const std::string& physics) {
    return load_case(std::string(OREBREAK_SOURCE_DIR) + "/bench/peer_case/" + physics + ".toml", {});
}

/// The case's specimen replicated tiles x tiles times in x and y (pitch: footprint + 0.1 mm).
ImportedSpecimen tiled(const ImportedSpecimen& one, int tiles) {
    Vec3 lo = Vec3::Constant(1e30), hi = -lo;
    for (const ImportedSphere& s : one.spheres) {
        lo = lo.cwiseMin(s.position - Vec3::Constant(s.radius));
        hi = hi.cwiseMax(s.position + Vec3::Constant(s.radius));
    }
    const double pitch_x = hi.x() - lo.x() + 1e-4;
    const double pitch_y = hi.y() - lo.y() + 1e-4;
    ImportedSpecimen out;
    out.types = one.types;
    out.rules = one.rules;
    for (int tx = 0; tx < tiles; ++tx)
        for (int ty = 0; ty < tiles; ++ty) {
            const auto base = static_cast<std::uint32_t>(out.spheres.size());
            for (ImportedSphere s : one.spheres) {
                s.position += Vec3(tx * pitch_x, ty * pitch_y, 0.0);
                out.spheres.push_back(s);
            }
            for (const auto& [i, j] : one.bonds) out.bonds.emplace_back(base + i, base + j);
        }
    return out;
}

/// The peer case's wall press on the tiled block, after 10 untimed steps; `skin` receives its neighbour skin.
std::unique_ptr<Simulation> peer_block(const std::string& physics, int tiles, int threads, double* skin = nullptr) {
    const CaseSpec spec = peer_case(physics);
    BuiltSpecimen sp = build_imported_specimen(tiled(spec.import.specimen, tiles), spec.materials);
    const WallPressSetup setup = wall_press_setup(spec, *spec.time.dt, threads);
    if (skin) *skin = setup.neighbor_skin;
    std::unique_ptr<Simulation> sim =
        make_wall_press(std::move(sp), MaterialTable(spec.materials, spec.material_pairs, spec.normal_damping), setup);
    sim->run_steps(10);
    return sim;
}

void BM_PeerBlock(benchmark::State& state, const std::string& physics) {
    const int tiles = static_cast<int>(state.range(0));
    const int threads = static_cast<int>(state.range(1));
    const double rss0 = bench::proc_status_bytes("VmRSS");
    std::unique_ptr<Simulation> sim = peer_block(physics, tiles, threads);
    const std::size_t builds0 = sim->neighbors().builds();
    for (auto _ : state) sim->step();
    const double n = static_cast<double>(sim->particles().size());
    const double steps = static_cast<double>(state.iterations());
    state.SetItemsProcessed(static_cast<std::int64_t>(n * steps));
    state.counters["particles"] = n;
    state.counters["bonds"] = static_cast<double>(sim->bonds().size());
    state.counters["pairs_per_particle"] = static_cast<double>(sim->neighbors().size()) / n;
    state.counters["rebuilds"] = static_cast<double>(sim->neighbors().builds() - builds0);
    state.counters["ns_per_particle_step"] =
        benchmark::Counter(n * steps * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["sim_rss_B_per_particle"] = (bench::proc_status_bytes("VmRSS") - rss0) / n;
    state.counters["peak_rss_B_per_particle"] = bench::peak_rss_bytes() / n;
}

void sizes(benchmark::internal::Benchmark* b) {
    for (int tiles : {1, 3, 6, 13})
        for (int threads : {1, 2}) b->Args({tiles, threads});
    b->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
}

BENCHMARK_CAPTURE(BM_PeerBlock, bonded, std::string("bonded"))->Apply(sizes);
BENCHMARK_CAPTURE(BM_PeerBlock, hertz, std::string("hertz"))->Apply(sizes);

/// One neighbour-list build (cell binning, search, CSR, history carry-over) over the block after 10 steps,
/// with the case's skin: a list build's cost, which a step pays once per rebuild.
void BM_PeerListBuild(benchmark::State& state) {
    const int tiles = static_cast<int>(state.range(0));
    const int threads = static_cast<int>(state.range(1));
    double skin = 0.0;
    const std::unique_ptr<Simulation> sim = peer_block("bonded", tiles, threads, &skin);
    VerletList list(NeighborSettings{skin, threads});
    list.build(sim->particles());
    for (auto _ : state) list.build(sim->particles());
    const double n = static_cast<double>(sim->particles().size());
    state.counters["particles"] = n;
    state.counters["pairs_per_particle"] = static_cast<double>(list.size()) / n;
    state.counters["ns_per_particle"] =
        benchmark::Counter(n * static_cast<double>(state.iterations()) * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

BENCHMARK(BM_PeerListBuild)->ArgsProduct({{1, 6}, {1, 2}})->Unit(benchmark::kMicrosecond)->MinTime(1.0)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
