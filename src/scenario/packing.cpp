#include "scenario/packing.hpp"

#include "core/rng.hpp"
#include "neighbor/verlet_list.hpp"
#include "state/particle_store.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

namespace ob {

namespace {

/// Random sequential insertion with a hashed cell grid for the overlap checks.
std::vector<Vec3> insert(const Envelope& env, const std::vector<double>& r, Rng& rng) {
    const std::size_t n = r.size();
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return r[a] > r[b]; });
    const double r_max = n ? r[order[0]] : 0.0;
    const double cell = 2.0 * r_max;
    auto key = [&](const Vec3& x) {
        const auto cx = static_cast<std::int64_t>(std::floor(x.x() / cell)) + (1 << 20);
        const auto cy = static_cast<std::int64_t>(std::floor(x.y() / cell)) + (1 << 20);
        const auto cz = static_cast<std::int64_t>(std::floor(x.z() / cell)) + (1 << 20);
        return (cx << 42) | (cy << 21) | cz;
    };
    std::unordered_map<std::int64_t, std::vector<std::size_t>> grid;
    std::vector<Vec3> x(n, Vec3::Zero());
    for (std::size_t k : order) {
        Vec3 best = Vec3::Zero();
        double best_overlap = std::numeric_limits<double>::infinity();
        for (int attempt = 0; attempt < 400 && best_overlap > 0.0; ++attempt) {
            // One draw per declarator: the evaluation order of constructor arguments is unspecified
            // (GCC goes right to left, clang left to right) and the packing must not depend on the
            // compiler. z, y, x is the order GCC used, so specimens built before are unchanged.
            const double uz = rng.uniform(), uy = rng.uniform(), ux = rng.uniform();
            const Vec3 u(ux, uy, uz);
            const Vec3 c = env.sample(u, r[k]);
            double worst = 0.0;
            const std::int64_t base = key(c);
            for (std::int64_t dx = -1; dx <= 1; ++dx)
                for (std::int64_t dy = -1; dy <= 1; ++dy)
                    for (std::int64_t dz = -1; dz <= 1; ++dz) {
                        auto it = grid.find(base + (dx << 42) + (dy << 21) + dz);
                        if (it == grid.end()) continue;
                        for (std::size_t q : it->second)
                            worst = std::max(worst, r[k] + r[q] - (x[q] - c).norm());
                    }
            if (worst < best_overlap) {
                best_overlap = worst;
                best = c;
            }
        }
        x[k] = best;  // the least-overlapping try if none was free; relaxation removes the rest
        grid[key(best)].push_back(k);
    }
    return x;
}

}  // namespace

PackingResult pack_spheres(const Envelope& env, const std::vector<double>& target, std::uint64_t seed,
                           const PackingSettings& s) {
    const std::size_t n = target.size();
    PackingResult res;
    if (n == 0) {
        res.converged = true;
        return res;
    }
    for (double r : target)
        if (!(r > 0.0) || 2.0 * r > env.smallest_dimension())
            throw std::invalid_argument("pack_spheres: a sphere does not fit in the envelope");
    double solid = 0.0;
    for (double r : target) solid += 4.0 / 3.0 * pi * r * r * r;
    const double full_fill = solid / env.volume();
    double scale = std::min(1.0, std::cbrt(s.initial_fill / full_fill));

    Rng rng(seed);
    std::vector<double> r(n);
    for (std::size_t k = 0; k < n; ++k) r[k] = scale * target[k];
    ParticleStore p;
    p.reserve(n);
    {
        const std::vector<Vec3> x0 = insert(env, r, rng);
        for (std::size_t k = 0; k < n; ++k) p.add({.position = x0[k], .radius = r[k], .density = 1.0});
    }
    const double r_min = *std::min_element(target.begin(), target.end());
    VerletList nl(NeighborSettings{0.3 * r_min, s.threads});
    std::vector<Vec3> shift(n, Vec3::Zero());
    // Small packings run serially: a sweep is too short to pay for waking threads (same result either way).
    const bool parallel = s.threads > 1 && n >= s.parallel_threshold;
    std::vector<double> overlap_ratio;
    std::vector<double> cube(n);  // r^3 of each sphere, the weight of its share of a push

    auto sweep = [&]() {
        if (nl.needs_rebuild(p)) nl.build(p);
        const std::size_t np = nl.size();
        overlap_ratio.resize(np);
        std::vector<Vec3>& pos = p.position;
        // Pair pushes, then a fixed-order gather per sphere.
        std::vector<Vec3>& push = shift;
#pragma omp parallel for schedule(static) num_threads(s.threads) if (parallel)
        for (std::size_t k = 0; k < np; ++k) {
            const std::uint32_t i = nl.pair_i[k], j = nl.pair_j[k];
            const Vec3 d = pos[i] - pos[j];
            const double dist = d.norm();
            const double ov = p.radius[i] + p.radius[j] - dist;
            overlap_ratio[k] = ov > 0.0 ? ov / std::min(p.radius[i], p.radius[j]) : 0.0;
        }
        double worst = 0.0;
        for (double v : overlap_ratio) worst = std::max(worst, v);
        double protrude = -std::numeric_limits<double>::infinity();
        for (std::size_t a = 0; a < n; ++a) cube[a] = std::pow(p.radius[a], 3);
#pragma omp parallel for schedule(static) num_threads(s.threads) reduction(max : protrude) if (parallel)
        for (std::size_t a = 0; a < n; ++a) {
            Vec3 sum = Vec3::Zero();
            const double ma = cube[a];
            auto contribution = [&](std::uint32_t k, std::uint32_t other, double sign) {
                if (overlap_ratio[k] <= 0.0) return;
                const Vec3 d = pos[a] - pos[other];
                const double dist = d.norm();
                const double ov = p.radius[a] + p.radius[other] - dist;
                const double mo = cube[other];
                const Vec3 dir = dist > 0.0 ? Vec3(d / dist) : Vec3(Vec3::UnitX() * sign);
                sum += (s.relaxation * ov * mo / (ma + mo)) * dir;
            };
            for (std::uint32_t q = nl.j_begin[a]; q < nl.j_begin[a + 1]; ++q)
                contribution(nl.j_pairs[q], nl.pair_i[nl.j_pairs[q]], -1.0);
            for (std::uint32_t k = nl.i_begin[a]; k < nl.i_begin[a + 1]; ++k)
                contribution(k, nl.pair_j[k], 1.0);
            const Vec3 inside = env.push_inside(pos[a] + sum, p.radius[a]);
            push[a] = sum + inside;
            protrude = std::max(protrude, env.protrusion(pos[a], p.radius[a]) / p.radius[a]);
        }
#pragma omp parallel for schedule(static) num_threads(s.threads) if (parallel)
        for (std::size_t a = 0; a < n; ++a) pos[a] += push[a];
        ++res.sweeps;
        return std::max(worst, protrude);
    };

    // Growth stages.
    while (res.sweeps < s.max_sweeps) {
        double worst = sweep();
        while (worst > s.stage_tolerance && res.sweeps < s.max_sweeps) worst = sweep();
        if (scale >= 1.0) break;
        scale = std::min(1.0, scale * (1.0 + s.growth_step));
        for (std::size_t k = 0; k < n; ++k) p.radius[k] = scale * target[k];
        nl.invalidate();
        ++res.stages;
    }
    // Final relaxation at full size.
    double worst = sweep();
    while (worst > s.final_max_overlap && res.sweeps < s.max_sweeps) worst = sweep();
    res.converged = scale >= 1.0 && worst <= s.final_max_overlap;

    // Exactly inside the envelope (a last projection; it can only create overlaps far below tolerance).
    res.positions = p.position;
    res.max_protrusion = -std::numeric_limits<double>::infinity();
    for (std::size_t a = 0; a < n; ++a) {
        res.positions[a] += env.push_inside(res.positions[a], target[a]);
        if (env.protrusion(res.positions[a], target[a]) > 0.0)
            res.positions[a] += env.push_inside(res.positions[a], target[a] * (1.0 + 1e-12));
        res.max_protrusion = std::max(res.max_protrusion, env.protrusion(res.positions[a], target[a]));
    }
    res.max_overlap_ratio = 0.0;
    for (std::size_t k = 0; k < nl.size(); ++k)
        res.max_overlap_ratio = std::max(res.max_overlap_ratio, overlap_ratio[k]);
    return res;
}

}  // namespace ob
