// Settling-bed benchmark (the performance issue): N polydisperse spheres, diameters uniform in 1-3 mm,
// settle under gravity in a closed box of six rigid walls. The bed starts as a dense random packing
// without overlaps (solid fraction 0.58, see random_packing for why not a lattice); an untimed warm-up
// of 3 ms simulated time lets gravity load the contacts and start the compaction; then
// Simulation::step() is timed on 1 and 2 threads, each run restarting from the same warmed-up bed.
//
// Reported per run: particle-steps/s (items_per_second), ms per step (the iteration time), contacts per
// particle, neighbour pairs per particle, Verlet rebuilds during the timed steps, and the peak resident
// set size of the process (VmHWM) per particle. See docs/performance.md for the numbers and the command.
//
// Usage (standard Google Benchmark flags work, e.g. --benchmark_filter, --benchmark_format=json):
//   bench_settling [--ob_n=20000[,N2...]] [--ob_steps=500] [--ob_warmup_time=0.003] [--ob_threads=1,2]
//                  [--ob_seed=S] [--ob_shuffle=1] [--ob_state=PATH] [--ob_warmup_threads=T]
//   --ob_shuffle=1  stores the particles in random order (no spatial locality) instead of cell order;
//   --ob_state=PATH reads the warmed-up bed from PATH.<N> if it matches the options, else writes it
//                   there (for repeated profiling; the state depends on the engine version).
//
// Timing is never a pass/fail test; this program only measures.
#include "engine/simulation.hpp"
#include "integrate/time_step.hpp"
#include "physics/material.hpp"
#include "state/particle_store.hpp"
#include "state/rigid_bodies.hpp"

#include "bench_support.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <new>
#include <random>
#include <sstream>
#include <string>
#include <vector>

// ---- allocation counter: "no allocation in the step loop" is checked, not assumed --------------

namespace {
std::atomic<std::uint64_t> g_allocations{0};
}  // namespace

// Out of line so GCC does not pair the inlined std::free with the builtin operator new and warn
// (-Wmismatched-new-delete); the replacement operator new does use std::malloc.
[[gnu::noinline]] void* operator new(std::size_t size) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
    throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

using ob::Vec3;

// ---- parameters ---------------------------------------------------------------------------------

struct BenchOptions {
    std::vector<std::size_t> sizes{20000};
    std::vector<int> threads{1, 2};
    std::uint64_t steps = 500;   ///< timed steps per run
    double warmup_time = 0.003;  ///< simulated warm-up time (s), untimed
    std::uint64_t seed = 20240611;
    bool shuffle = false;    ///< store the particles in random order instead of cell order
    std::string state_path;  ///< if set, the warmed-up state is read from / written to PATH.<N>
    int warmup_threads = 0;  ///< threads for the warm-up; 0 = the largest of `threads`
};

BenchOptions g_options;

constexpr double d_min = 1.0e-3;           ///< smallest diameter (m)
constexpr double d_max = 3.0e-3;           ///< largest diameter (m)
constexpr double packing_fraction = 0.58;  ///< solid fraction of the initial random packing

/// Ore-like material. Density is that of a typical ore (2700 kg/m^3); Young's modulus is lowered from
/// the ~50 GPa of rock to 0.5 GPa, which is common practice in DEM and acceptable for a speed
/// benchmark: the cost of one step hardly depends on E (only through the number of contacts), the
/// stable time step does (dt ~ E^-0.4 under the Hertz criterion that governs here), and a softer
/// material lets the untimed warm-up load the bed in fewer steps.
ob::Material ore_material() {
    ob::Material m;
    m.name = "ore";
    m.density = 2700.0;
    m.youngs_modulus = 5.0e8;
    m.poisson_ratio = 0.25;
    m.restitution = 0.5;
    m.friction = 0.5;
    return m;
}

/// The box: rigid, takes restitution and friction from the ore (MaterialTable mixing rule).
ob::Material wall_material() {
    ob::Material m;
    m.name = "wall";
    m.rigid = true;
    return m;
}

// ---- portable random numbers (std::uniform_real_distribution is implementation-defined) ---------

struct Rng {
    std::mt19937_64 engine;
    explicit Rng(std::uint64_t seed) : engine(seed) {}
    /// Uniform in [0, 1).
    double uniform() { return static_cast<double>(engine() >> 11) * 0x1.0p-53; }
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
};

// ---- scene --------------------------------------------------------------------------------------

struct Bed {
    ob::ParticleStore particles;
    ob::MaterialTable materials;
    ob::SimulationSettings settings;
    std::vector<ob::PlaneWall> walls;
    ob::TimeStepReport time_step;
    double height = 0.0;  ///< initial bed height (m)
};

/// Stable time step from the Rayleigh and Hertz criteria (src/integrate/time_step.hpp). The smallest
/// sphere governs both; the rigid wall is the stiffest partner for Hertz; the impact speed is, very
/// conservatively, that of a free fall over the whole bed height.
ob::TimeStepReport settling_time_step(const ob::MaterialTable& mt, double fall_height) {
    const ob::TimeStepSettings ts{};
    ob::TimeStepReport r;
    r.safety_factor = ts.safety_factor;
    const ob::Material& ore = mt.material(0);
    const double r_min = 0.5 * d_min;
    const double t_r = ob::rayleigh_time_step(r_min, ore.density, ore.shear_modulus(), ore.poisson_ratio);
    r.criteria.push_back({"rayleigh", ts.rayleigh_fraction * t_r, ""});

    const double m_min = ore.density * 4.0 / 3.0 * ob::pi * r_min * r_min * r_min;
    const double v = std::sqrt(2.0 * 9.81 * fall_height);
    const double t_pp =
        ob::hertz_contact_duration(0.5 * m_min, 0.5 * r_min, mt.pair(0, 0).effective_youngs, v);
    const double t_pw = ob::hertz_contact_duration(m_min, r_min, mt.pair(0, 1).effective_youngs, v);
    r.criteria.push_back({"hertz_contact", std::min(t_pp, t_pw) / ts.steps_per_contact, ""});
    ob::finalise(r);
    return r;
}

/// Random non-overlapping packing of the given radii at solid fraction `phi` in a box [0, w]^2 x [0, h]:
/// uniform random centres, then Jacobi overlap removal (each overlapping pair is pushed apart along
/// its normal by half the overlap per sweep, centres clamped into the box) on a cell grid.
///
/// Why not a loose lattice: a lattice at the largest diameter has a solid fraction of ~0.15, and with
/// dt ~ 0.3 us its collapse under gravity takes ~10^5-10^6 steps; a dense random packing settles into
/// contact in a few thousand.
std::vector<Vec3> random_packing(const std::vector<double>& radius, double w, double h, Rng& rng) {
    const std::size_t n = radius.size();
    const double r_max = 0.5 * d_max;
    std::vector<Vec3> x(n);
    for (std::size_t k = 0; k < n; ++k) {
        const double r = radius[k];
        x[k] = Vec3(rng.uniform(r, w - r), rng.uniform(r, w - r), rng.uniform(r, h - r));
    }
    const double cell = 2.0 * r_max;
    const auto nx = static_cast<std::size_t>(w / cell) + 1;
    const auto nz = static_cast<std::size_t>(h / cell) + 1;
    std::vector<std::size_t> start(nx * nx * nz + 1);
    std::vector<std::size_t> members(n);
    std::vector<std::size_t> cell_of(n);
    std::vector<Vec3> shift(n);
    const double tolerance = 1e-4 * d_min;
    for (int sweep = 0; sweep < 20000; ++sweep) {
        std::fill(start.begin(), start.end(), 0);
        for (std::size_t k = 0; k < n; ++k) {
            const auto cx = std::min(nx - 1, static_cast<std::size_t>(std::max(0.0, x[k].x() / cell)));
            const auto cy = std::min(nx - 1, static_cast<std::size_t>(std::max(0.0, x[k].y() / cell)));
            const auto cz = std::min(nz - 1, static_cast<std::size_t>(std::max(0.0, x[k].z() / cell)));
            cell_of[k] = (cz * nx + cy) * nx + cx;
            ++start[cell_of[k] + 1];
        }
        for (std::size_t c = 0; c + 1 < start.size(); ++c) start[c + 1] += start[c];
        {
            std::vector<std::size_t> fill(start.begin(), start.end() - 1);
            for (std::size_t k = 0; k < n; ++k) members[fill[cell_of[k]]++] = k;
        }
        double worst = 0.0;
        for (std::size_t a = 0; a < n; ++a) {
            shift[a].setZero();
            const std::size_t c = cell_of[a];
            const std::size_t cx = c % nx;
            const std::size_t cy = (c / nx) % nx;
            const std::size_t cz = c / (nx * nx);
            for (std::size_t z = cz == 0 ? 0 : cz - 1; z <= std::min(cz + 1, nz - 1); ++z)
                for (std::size_t y = cy == 0 ? 0 : cy - 1; y <= std::min(cy + 1, nx - 1); ++y)
                    for (std::size_t xx = cx == 0 ? 0 : cx - 1; xx <= std::min(cx + 1, nx - 1); ++xx) {
                        const std::size_t cc = (z * nx + y) * nx + xx;
                        for (std::size_t s = start[cc]; s < start[cc + 1]; ++s) {
                            const std::size_t b = members[s];
                            if (b == a) continue;
                            const Vec3 d = x[a] - x[b];
                            const double reach = radius[a] + radius[b];
                            const double dist2 = d.squaredNorm();
                            if (dist2 >= reach * reach) continue;
                            const double dist = std::sqrt(dist2);
                            const double overlap = reach - dist;
                            worst = std::max(worst, overlap);
                            // Slightly more than half, so touching pairs end with a small gap.
                            const Vec3 dir = dist > 0.0 ? Vec3(d / dist) : Vec3::UnitZ();
                            shift[a] += (0.5 * overlap + 0.25 * tolerance) * dir;
                        }
                    }
        }
        if (worst < tolerance || sweep % 200 == 0)
            std::fprintf(stderr, "[packing] sweep %d: worst overlap %.3g m\n", sweep, worst);
        if (worst < tolerance) break;
        for (std::size_t k = 0; k < n; ++k) {
            const double r = radius[k];
            x[k] += shift[k];
            x[k] = x[k].cwiseMax(Vec3::Constant(r)).cwiseMin(Vec3(w - r, w - r, h - r));
        }
    }
    return x;
}

/// The bed before warm-up. With pack = false only the box, materials and settings are made (the
/// particles then come from a state file, see load_state).
Bed make_bed(std::size_t n, std::uint64_t seed, bool pack) {
    Bed bed;
    bed.materials = ob::MaterialTable({ore_material(), wall_material()}, {}, ob::NormalDamping::no_tension);
    Rng rng(seed);

    std::vector<double> radius(n);
    double solid = 0.0;
    for (double& r : radius) {
        r = 0.5 * rng.uniform(d_min, d_max);
        solid += 4.0 / 3.0 * ob::pi * r * r * r;
    }
    // A roughly cubic bed at the starting solid fraction.
    const double side = std::cbrt(solid / packing_fraction);
    bed.height = side;
    const Vec3 lo = Vec3::Zero();
    const Vec3 hi(side, side, 2.0 * side);
    bed.walls = ob::box_walls("box", lo, hi, 1);
    bed.time_step = settling_time_step(bed.materials, side);
    bed.settings.dt = bed.time_step.stable;
    bed.settings.gravity = Vec3(0.0, 0.0, -9.81);
    bed.settings.domain_lo = lo - Vec3::Constant(d_max);
    bed.settings.domain_hi = hi + Vec3::Constant(d_max);
    if (!pack) return bed;

    const std::vector<Vec3> x = random_packing(radius, side, side, rng);

    // Store in cell order (z, y, x at the largest diameter), as a lattice builder would: the storage
    // order is then spatially coherent from the start.
    const double cell = d_max;
    const auto ncx = static_cast<std::size_t>(side / cell) + 1;
    std::vector<std::size_t> order(n);
    std::vector<std::size_t> key(n);
    for (std::size_t k = 0; k < n; ++k) {
        const auto cx = static_cast<std::size_t>(x[k].x() / cell);
        const auto cy = static_cast<std::size_t>(x[k].y() / cell);
        const auto cz = static_cast<std::size_t>(x[k].z() / cell);
        key[k] = (cz * ncx + cy) * ncx + cx;
        order[k] = k;
    }
    if (!g_options.shuffle)
        std::stable_sort(order.begin(), order.end(),
                         [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
    else
        std::shuffle(order.begin(), order.end(), rng.engine);

    bed.particles.reserve(n);
    for (std::size_t k : order) {
        ob::ParticleInit init;
        init.radius = radius[k];
        init.density = bed.materials.material(0).density;
        init.material = 0;
        init.position = x[k];
        bed.particles.add(init);
    }
    return bed;
}

// ---- optional state file (--ob_state=PATH): skips packing and warm-up when profiling repeatedly ---

struct StateHeader {
    char magic[8] = {'o', 'b', 's', 'e', 't', 't', 'l', '1'};
    std::uint64_t n = 0;
    std::uint64_t seed = 0;
    double warmup_time = 0.0;
    std::uint64_t shuffle = 0;
};

StateHeader state_header(std::size_t n) {
    StateHeader h;
    h.n = n;
    h.seed = g_options.seed;
    h.warmup_time = g_options.warmup_time;
    h.shuffle = g_options.shuffle ? 1 : 0;
    return h;
}

void save_state(const std::string& path, const ob::ParticleStore& p) {
    std::ofstream out(path, std::ios::binary);
    const StateHeader h = state_header(p.size());
    out.write(reinterpret_cast<const char*>(&h), sizeof h);
    for (std::size_t k = 0; k < p.size(); ++k) {
        const Vec3& x = p.position[k];
        const Vec3& v = p.velocity[k];
        const Vec3& w = p.angular_velocity[k];
        const ob::Quat& q = p.orientation[k];
        const double rec[14] = {p.radius[k], x.x(), x.y(), x.z(), v.x(), v.y(), v.z(),
                                w.x(),       w.y(), w.z(), q.w(), q.x(), q.y(), q.z()};
        out.write(reinterpret_cast<const char*>(rec), sizeof rec);
    }
}

/// True if `path` holds the warmed-up state for these options; fills bed.particles.
bool load_state(const std::string& path, std::size_t n, Bed& bed) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    StateHeader h;
    in.read(reinterpret_cast<char*>(&h), sizeof h);
    const StateHeader want = state_header(n);
    if (!in || std::memcmp(h.magic, want.magic, sizeof h.magic) != 0 || h.n != want.n ||
        h.seed != want.seed || h.warmup_time != want.warmup_time || h.shuffle != want.shuffle)
        return false;
    ob::ParticleStore p;
    p.reserve(n);
    for (std::size_t k = 0; k < n; ++k) {
        double rec[14];
        in.read(reinterpret_cast<char*>(rec), sizeof rec);
        if (!in) return false;
        ob::ParticleInit init;
        init.radius = rec[0];
        init.density = bed.materials.material(0).density;
        init.position = Vec3(rec[1], rec[2], rec[3]);
        init.velocity = Vec3(rec[4], rec[5], rec[6]);
        init.angular_velocity = Vec3(rec[7], rec[8], rec[9]);
        p.add(init);
        p.orientation[k] = ob::Quat(rec[10], rec[11], rec[12], rec[13]);
    }
    bed.particles = std::move(p);
    return true;
}

ob::Simulation make_simulation(const Bed& bed, int threads) {
    ob::SimulationSettings s = bed.settings;
    s.threads = threads;
    ob::Simulation sim(bed.particles, bed.materials, s);
    for (const auto& w : bed.walls) sim.add_wall(w);
    return sim;
}

// ---- measurements -------------------------------------------------------------------------------

struct ContactCount {
    std::size_t pair_contacts = 0;
    std::size_t wall_contacts = 0;
};

ContactCount count_contacts(const ob::Simulation& sim) {
    ContactCount c;
    for (double d : sim.pair_overlap()) c.pair_contacts += d > 0.0 ? 1 : 0;
    for (std::size_t w = 0; w < sim.walls().size(); ++w)
        for (std::size_t k = 0; k < sim.particles().size(); ++k)
            c.wall_contacts += sim.wall_contact(w, k).overlap > 0.0;
    return c;
}

/// FNV-1a over the bytes of the positions and velocities: equal for 1 and 2 threads when the engine is
/// deterministic (printed, not asserted; the determinism test lives in tests/).
std::uint64_t state_hash(const ob::ParticleStore& p) {
    std::uint64_t h = 1469598103934665603ull;
    auto mix = [&](const std::vector<Vec3>& v) {
        const auto* bytes = reinterpret_cast<const unsigned char*>(v.data());
        for (std::size_t k = 0; k < v.size() * sizeof(Vec3); ++k) h = (h ^ bytes[k]) * 1099511628211ull;
    };
    mix(p.position);
    mix(p.velocity);
    mix(p.angular_velocity);
    return h;
}

double max_speed(const ob::Simulation& sim) {
    double v2 = 0.0;
    for (const Vec3& v : sim.particles().velocity) v2 = std::max(v2, v.squaredNorm());
    return std::sqrt(v2);
}

// ---- warm-up (shared by the runs of one size) ----------------------------------------------------

/// The settled bed for one size, computed once per process (with the largest thread count unless
/// --ob_warmup_threads says otherwise; the result does not depend on it) and restarted from for every
/// run, so 1- and 2-thread runs time the same motion.
const Bed& settled_bed(std::size_t n) {
    static std::map<std::size_t, Bed> cache;
    auto it = cache.find(n);
    if (it != cache.end()) return it->second;

    const std::string state_path =
        g_options.state_path.empty() ? "" : g_options.state_path + "." + std::to_string(n);
    {
        Bed bed = make_bed(n, g_options.seed, false);
        if (!state_path.empty() && load_state(state_path, n, bed)) {
            std::fprintf(stderr, "[warm-up] N = %zu: state read from %s\n", n, state_path.c_str());
            return cache.emplace(n, std::move(bed)).first->second;
        }
    }

    Bed bed = make_bed(n, g_options.seed, true);
    const int threads = g_options.warmup_threads > 0
                            ? g_options.warmup_threads
                            : *std::max_element(g_options.threads.begin(), g_options.threads.end());
    {
        ob::Simulation sim = make_simulation(bed, threads);
        const double t_end = g_options.warmup_time;
        const auto steps = static_cast<std::uint64_t>(std::ceil(t_end / sim.dt()));
        std::fprintf(stderr, "[warm-up] N = %zu, dt = %.4g s (%s), %llu steps to t = %.4g s ...\n", n,
                     sim.dt(), bed.time_step.governing.c_str(), static_cast<unsigned long long>(steps),
                     t_end);
        for (std::uint64_t k = 0; k < steps; ++k) {
            sim.step();
            if ((k + 1) % 2000 == 0) {
                const ContactCount c = count_contacts(sim);
                std::fprintf(stderr, "[warm-up]   t = %.4f s: contacts/particle %.2f, max speed %.3g m/s\n",
                             sim.time(), (2.0 * c.pair_contacts + c.wall_contacts) / static_cast<double>(n),
                             max_speed(sim));
            }
        }
        bed.particles = sim.particles();
    }
    if (!state_path.empty()) save_state(state_path, bed.particles);
    return cache.emplace(n, std::move(bed)).first->second;
}

// ---- the benchmark ------------------------------------------------------------------------------

/// The timed loop, kept out of line so a profiler can select it by name
/// (valgrind --tool=callgrind --toggle-collect='*timed_steps*').
[[gnu::noinline]] void timed_steps(benchmark::State& state, ob::Simulation& sim) {
    for (auto _ : state) sim.step();
}

void bm_settling(benchmark::State& state, std::size_t n, int threads) {
    const Bed& bed = settled_bed(n);
    ob::Simulation sim = make_simulation(bed, threads);
    // Untimed: the first force evaluation and a few steps to rebuild contact history after the restart.
    sim.run_steps(200);
    const std::size_t builds0 = sim.neighbors().builds();
    const std::uint64_t allocations0 = g_allocations.load();

    timed_steps(state, sim);

    const std::uint64_t allocations = g_allocations.load() - allocations0;
    const auto steps = static_cast<double>(state.iterations());
    const double np = static_cast<double>(n);
    const ContactCount c = count_contacts(sim);
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
    state.counters["threads"] = threads;
    state.counters["steps"] = steps;
    state.counters["dt_s"] = sim.dt();
    state.counters["contacts_per_particle"] = (2.0 * c.pair_contacts + c.wall_contacts) / np;
    state.counters["pairs_per_particle"] = static_cast<double>(sim.neighbors().size()) / np;
    state.counters["rebuilds"] = static_cast<double>(sim.neighbors().builds() - builds0);
    state.counters["allocs_per_step"] = static_cast<double>(allocations) / steps;
    state.counters["peak_rss_B_per_particle"] = ob::bench::peak_rss_bytes() / np;
    std::fprintf(stderr, "[state] N = %zu, threads = %d, step %llu: hash %016llx\n", n, threads,
                 static_cast<unsigned long long>(sim.step_count()),
                 static_cast<unsigned long long>(state_hash(sim.particles())));
}

/// Parses "--name=value" options of this program and removes them from argv.
bool take_option(int& argc, char** argv, int& i, const std::string& name, std::string& value) {
    const std::string prefix = "--" + name + "=";
    const std::string arg = argv[i];
    if (arg.rfind(prefix, 0) != 0) return false;
    value = arg.substr(prefix.size());
    for (int k = i; k + 1 < argc; ++k) argv[k] = argv[k + 1];
    --argc;
    --i;
    return true;
}

template <class T>
std::vector<T> parse_list(const std::string& s) {
    std::vector<T> out;
    std::istringstream in(s);
    std::string item;
    while (std::getline(in, item, ',')) out.push_back(static_cast<T>(std::stod(item)));
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
        std::string v;
        if (take_option(argc, argv, i, "ob_n", v))
            g_options.sizes = parse_list<std::size_t>(v);
        else if (take_option(argc, argv, i, "ob_threads", v))
            g_options.threads = parse_list<int>(v);
        else if (take_option(argc, argv, i, "ob_steps", v))
            g_options.steps = std::stoull(v);
        else if (take_option(argc, argv, i, "ob_warmup_time", v))
            g_options.warmup_time = std::stod(v);
        else if (take_option(argc, argv, i, "ob_seed", v))
            g_options.seed = std::stoull(v);
        else if (take_option(argc, argv, i, "ob_shuffle", v))
            g_options.shuffle = v == "1" || v == "true";
        else if (take_option(argc, argv, i, "ob_state", v))
            g_options.state_path = v;
        else if (take_option(argc, argv, i, "ob_warmup_threads", v))
            g_options.warmup_threads = std::stoi(v);
    }
    for (std::size_t n : g_options.sizes)
        for (int t : g_options.threads)
            benchmark::RegisterBenchmark(
                ("settling/N:" + std::to_string(n) + "/threads:" + std::to_string(t)).c_str(), bm_settling, n,
                t)
                ->Iterations(static_cast<benchmark::IterationCount>(g_options.steps))
                ->Unit(benchmark::kMillisecond)
                ->UseRealTime();
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
