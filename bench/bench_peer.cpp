// The peer benchmark's block (bench/peer_case, shared bench/peers) scaled up: the 6,000-sphere packing and
// its bond list replicated T x T times in x and y (6k, 54k, 216k, 1.01M spheres), pressed by the moving top
// plane exactly as bench/peer_case/{bonded,hertz}.toml. Reports particle-steps per second (flat in N if
// the step is O(N)), ns per particle-step, and the memory the simulation holds per particle.
// Timing only; correctness lives in tests/. One size per process gives a clean peak RSS:
//   bench_peer --benchmark_filter='PeerBlock/bonded/6/'
// Arguments: tiles per side, threads. Each run: set-up, 10 untimed steps, then the timed steps.
// PeerSpeedup (tiles per side) measures the 2-thread speed-up beside the machine's capacity, in one process:
//   bench_peer --benchmark_filter='PeerSpeedup/hertz/1/'
#include "io/case_config.hpp"
#include "scenario/wall_press.hpp"

#include "bench_support.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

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
std::unique_ptr<Simulation> peer_block(const std::string& physics, int tiles, int threads,
                                       double* skin = nullptr) {
    const CaseSpec spec = peer_case(physics);
    BuiltSpecimen sp = build_imported_specimen(
        tiled(std::get<WallPressCase>(spec.scenario).import.specimen, tiles), spec.materials);
    const WallPressSetup setup = wall_press_setup(spec, *spec.time.dt, threads);
    if (skin) *skin = setup.neighbor_skin;
    std::unique_ptr<Simulation> sim = make_wall_press(
        std::move(sp), MaterialTable(spec.materials, spec.material_pairs, spec.normal_damping), setup);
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

/// The 2-thread speed-up measured so that the machine's phases cancel, next to what the machine's two cores
/// can do at that moment. The same block in four simulations: one on 1 thread, one on 2, and two more on 1
/// thread each that run at the same time on two std::threads (two independent jobs: the machine's capacity).
/// Each round advances the 1-thread, the 2-thread and the concurrent pair by one chunk of about 0.2 s each,
/// in a rotating order; per round
///   speedup    = 1-thread chunk time / 2-thread chunk time
///   capacity   = the two concurrent runs' summed rate / the 1-thread rate
///   efficiency = speedup / capacity
/// and the counters are the medians over rounds. On the 2-core VM this was built on, both cores' speed moves
/// within minutes by more than most effects measured, and at times the second core runs two independent
/// jobs at well under 2 x one: runs minutes apart (as BM_PeerBlock's) compare different machines. All four
/// simulations advance the same steps, so they end bit-identical (counter `identical`). One iteration is one
/// round.
void BM_PeerSpeedup(benchmark::State& state, const std::string& physics) {
    const int tiles = static_cast<int>(state.range(0));
    std::unique_ptr<Simulation> one = peer_block(physics, tiles, 1);
    std::unique_ptr<Simulation> two = peer_block(physics, tiles, 2);
    std::unique_ptr<Simulation> pair_a = peer_block(physics, tiles, 1);
    std::unique_ptr<Simulation> pair_b = peer_block(physics, tiles, 1);
    const double n = static_cast<double>(one->particles().size());
    auto timed = [](Simulation& sim, std::size_t steps) {
        const auto t0 = std::chrono::steady_clock::now();
        sim.run_steps(steps);
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    // Chunk length from one warm step on 1 thread, at least one step; every simulation takes that step.
    const double t_step = std::max(timed(*one, 1), 1e-9);
    timed(*two, 1);
    timed(*pair_a, 1);
    timed(*pair_b, 1);
    const std::size_t chunk = std::max<std::size_t>(1, static_cast<std::size_t>(0.2 / t_step));
    auto concurrent = [&](double& ta, double& tb) {
        std::thread other([&] { tb = timed(*pair_b, chunk); });
        ta = timed(*pair_a, chunk);
        other.join();
    };
    std::vector<double> speedup, capacity, efficiency;
    double sum_one = 0.0, sum_two = 0.0;
    for (auto _ : state) {
        double t1 = 0.0, t2 = 0.0, ta = 0.0, tb = 0.0;
        switch (speedup.size() % 3) {
            case 0:
                t1 = timed(*one, chunk);
                t2 = timed(*two, chunk);
                concurrent(ta, tb);
                break;
            case 1:
                t2 = timed(*two, chunk);
                concurrent(ta, tb);
                t1 = timed(*one, chunk);
                break;
            default:
                concurrent(ta, tb);
                t1 = timed(*one, chunk);
                t2 = timed(*two, chunk);
                break;
        }
        state.SetIterationTime(t1 + t2 + std::max(ta, tb));
        speedup.push_back(t1 / t2);
        capacity.push_back(t1 / ta + t1 / tb);
        efficiency.push_back(speedup.back() / capacity.back());
        sum_one += t1;
        sum_two += t2;
    }
    auto median = [](std::vector<double> v) {
        if (v.empty()) return 0.0;
        std::sort(v.begin(), v.end());
        const std::size_t m = v.size();
        return m % 2 ? v[m / 2] : 0.5 * (v[m / 2 - 1] + v[m / 2]);
    };
    const double steps = static_cast<double>(speedup.size() * chunk);
    state.counters["particles"] = n;
    state.counters["steps_per_chunk"] = static_cast<double>(chunk);
    state.counters["speedup"] = median(speedup);
    state.counters["speedup_min"] = speedup.empty() ? 0.0 : *std::min_element(speedup.begin(), speedup.end());
    state.counters["speedup_max"] = speedup.empty() ? 0.0 : *std::max_element(speedup.begin(), speedup.end());
    state.counters["capacity"] = median(capacity);
    state.counters["efficiency"] = median(efficiency);
    state.counters["ns_1thread"] = sum_one / (n * steps) * 1e9;
    state.counters["ns_2threads"] = sum_two / (n * steps) * 1e9;
    const std::uint64_t h = summarise_wall_press(*one, 0.0).state_hash;
    state.counters["identical"] = summarise_wall_press(*two, 0.0).state_hash == h &&
                                          summarise_wall_press(*pair_a, 0.0).state_hash == h &&
                                          summarise_wall_press(*pair_b, 0.0).state_hash == h
                                      ? 1.0
                                      : 0.0;
}
void rounds(benchmark::internal::Benchmark* b) {
    for (int tiles : {1, 3, 6, 13}) b->Args({tiles});
    b->Unit(benchmark::kMillisecond)->Iterations(12)->UseManualTime();
}
BENCHMARK_CAPTURE(BM_PeerSpeedup, bonded, std::string("bonded"))->Apply(rounds);
BENCHMARK_CAPTURE(BM_PeerSpeedup, hertz, std::string("hertz"))->Apply(rounds);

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
        benchmark::Counter(n * static_cast<double>(state.iterations()) * 1e-9,
                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

BENCHMARK(BM_PeerListBuild)
    ->ArgsProduct({{1, 6}, {1, 2}})
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(1.0)
    ->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
