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

/// The relaxation sweeps: each pushes every overlapping pair apart (shares weighted by r^3) and every sphere
/// back inside the envelope, in a fixed order per sphere.
class Relaxation {
public:
    Relaxation(const Envelope& env, const PackingSettings& s, ParticleStore& p, double r_min)
        : m_env(env), m_s(s), m_p(p), m_nl(NeighborSettings{0.3 * r_min, s.threads}),
          m_push(p.size(), Vec3::Zero()), m_cube(p.size()),
          // Small packings run serially: a sweep is too short to pay for waking threads (same result).
          m_parallel(s.threads > 1 && p.size() >= s.parallel_threshold) {}

    /// One sweep; returns the worst overlap / smaller radius or protrusion / radius before it.
    double sweep() {
        if (m_nl.needs_rebuild(m_p)) m_nl.build(m_p);
        const double worst = pair_overlaps();
        const double protrude = pushes();
        std::vector<Vec3>& pos = m_p.position;
        const std::size_t n = m_p.size();
#pragma omp parallel for schedule(static) num_threads(m_s.threads) if (m_parallel)
        for (std::size_t a = 0; a < n; ++a) pos[a] += m_push[a];
        return std::max(worst, protrude);
    }
    void invalidate() { m_nl.invalidate(); }
    /// The largest overlap / smaller radius of the last sweep's pairs.
    double last_max_overlap_ratio() const {
        double worst = 0.0;
        for (double v : m_overlap_ratio) worst = std::max(worst, v);
        return worst;
    }

private:
    double pair_overlaps() {
        const std::size_t np = m_nl.size();
        m_overlap_ratio.resize(np);
        const std::vector<Vec3>& pos = m_p.position;
#pragma omp parallel for schedule(static) num_threads(m_s.threads) if (m_parallel)
        for (std::size_t k = 0; k < np; ++k) {
            const std::uint32_t i = m_nl.pair_i[k], j = m_nl.pair_j[k];
            const Vec3 d = pos[i] - pos[j];
            const double dist = d.norm();
            const double ov = m_p.radius[i] + m_p.radius[j] - dist;
            m_overlap_ratio[k] = ov > 0.0 ? ov / std::min(m_p.radius[i], m_p.radius[j]) : 0.0;
        }
        return last_max_overlap_ratio();
    }
    /// Each sphere's push (pairs, then back inside); returns the worst protrusion / radius.
    double pushes() {
        const std::size_t n = m_p.size();
        const std::vector<Vec3>& pos = m_p.position;
        double protrude = -std::numeric_limits<double>::infinity();
        for (std::size_t a = 0; a < n; ++a) m_cube[a] = std::pow(m_p.radius[a], 3);
#pragma omp parallel for schedule(static) num_threads(m_s.threads) reduction(max : protrude) if (m_parallel)
        for (std::size_t a = 0; a < n; ++a) {
            Vec3 sum = Vec3::Zero();
            const double ma = m_cube[a];
            auto contribution = [&](std::uint32_t k, std::uint32_t other, double sign) {
                if (m_overlap_ratio[k] <= 0.0) return;
                const Vec3 d = pos[a] - pos[other];
                const double dist = d.norm();
                const double ov = m_p.radius[a] + m_p.radius[other] - dist;
                const double mo = m_cube[other];
                const Vec3 dir = dist > 0.0 ? Vec3(d / dist) : Vec3(Vec3::UnitX() * sign);
                sum += (m_s.relaxation * ov * mo / (ma + mo)) * dir;
            };
            for (std::uint32_t q = m_nl.j_begin[a]; q < m_nl.j_begin[a + 1]; ++q)
                contribution(m_nl.j_pairs[q], m_nl.pair_i[m_nl.j_pairs[q]], -1.0);
            for (std::uint32_t k = m_nl.i_begin[a]; k < m_nl.i_begin[a + 1]; ++k)
                contribution(k, m_nl.pair_j[k], 1.0);
            const Vec3 inside = m_env.push_inside(pos[a] + sum, m_p.radius[a]);
            m_push[a] = sum + inside;
            protrude = std::max(protrude, m_env.protrusion(pos[a], m_p.radius[a]) / m_p.radius[a]);
        }
        return protrude;
    }

    const Envelope& m_env;
    const PackingSettings& m_s;
    ParticleStore& m_p;
    VerletList m_nl;
    std::vector<Vec3> m_push;
    std::vector<double> m_overlap_ratio;
    std::vector<double> m_cube;  // r^3 of each sphere, the weight of its share of a push
    bool m_parallel;
};

void check_fits(const Envelope& env, const std::vector<double>& target) {
    for (double r : target)
        if (!(r > 0.0) || 2.0 * r > env.smallest_dimension())
            throw std::invalid_argument("pack_spheres: a sphere does not fit in the envelope");
}

/// Exactly inside the envelope (a last projection; it can only create overlaps far below tolerance).
void project_inside(const Envelope& env, const std::vector<double>& target, PackingResult& res) {
    res.max_protrusion = -std::numeric_limits<double>::infinity();
    for (std::size_t a = 0; a < target.size(); ++a) {
        res.positions[a] += env.push_inside(res.positions[a], target[a]);
        if (env.protrusion(res.positions[a], target[a]) > 0.0)
            res.positions[a] += env.push_inside(res.positions[a], target[a] * (1.0 + 1e-12));
        res.max_protrusion = std::max(res.max_protrusion, env.protrusion(res.positions[a], target[a]));
    }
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
    check_fits(env, target);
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
    Relaxation relax(env, s, p, *std::min_element(target.begin(), target.end()));
    auto sweep = [&] {
        ++res.sweeps;
        return relax.sweep();
    };

    // Growth stages.
    while (res.sweeps < s.max_sweeps) {
        double worst = sweep();
        while (worst > s.stage_tolerance && res.sweeps < s.max_sweeps) worst = sweep();
        if (scale >= 1.0) break;
        scale = std::min(1.0, scale * (1.0 + s.growth_step));
        for (std::size_t k = 0; k < n; ++k) p.radius[k] = scale * target[k];
        relax.invalidate();
        ++res.stages;
    }
    // Final relaxation at full size.
    double worst = sweep();
    while (worst > s.final_max_overlap && res.sweeps < s.max_sweeps) worst = sweep();
    res.converged = scale >= 1.0 && worst <= s.final_max_overlap;

    res.positions = p.position;
    project_inside(env, target, res);
    res.max_overlap_ratio = relax.last_max_overlap_ratio();
    return res;
}

}  // namespace ob
