#include "neighbor/verlet_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ob {

namespace {

std::uint64_t pair_key(ParticleId a, ParticleId b) {
    const ParticleId lo = std::min(a, b);
    const ParticleId hi = std::max(a, b);
    return (static_cast<std::uint64_t>(lo) << 32) | hi;
}

bool is_nonzero(const ContactHistory& h) {
    return h.tangential.squaredNorm() > 0.0 || h.rolling.squaredNorm() > 0.0;
}

}  // namespace

bool VerletList::needs_rebuild(const ParticleStore& p) const {
    if (!m_built || m_position_at_build.size() != p.size()) return true;
    const double limit2 = 0.25 * m_skin * m_skin;
    const std::size_t n = p.size();
    int flag = 0;
#pragma omp parallel for schedule(static) num_threads(m_settings.threads) reduction(| : flag)
    for (std::size_t k = 0; k < n; ++k) {
        if ((p.position[k] - m_position_at_build[k]).squaredNorm() > limit2) flag |= 1;
    }
    return flag != 0;
}

void VerletList::build(const ParticleStore& p) {
    const std::size_t n = p.size();
    if (n > std::numeric_limits<std::uint32_t>::max() / 2)
        throw std::length_error("VerletList: too many particles");

    // Save the non-zero histories keyed by id pair before the list is rewritten.
    std::vector<SavedHistory>& saved = m_saved;
    saved.clear();
    for (std::size_t k = 0; k < history.size(); ++k) {
        if (!is_nonzero(history[k])) continue;
        const ParticleId a = m_id_i_at_build[k];
        const ParticleId b = m_id_j_at_build[k];
        ContactHistory h = history[k];
        if (a > b) {
            h.tangential = -h.tangential;
            h.rolling = -h.rolling;
        }
        saved.push_back({pair_key(a, b), h});
    }
    std::sort(saved.begin(), saved.end(),
              [](const SavedHistory& x, const SavedHistory& y) { return x.key < y.key; });

    double r_max = 0.0;
    double r_min = std::numeric_limits<double>::infinity();
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
    Vec3 hi = -lo;
    for (std::size_t k = 0; k < n; ++k) {
        r_max = std::max(r_max, p.radius[k]);
        r_min = std::min(r_min, p.radius[k]);
        lo = lo.cwiseMin(p.position[k]);
        hi = hi.cwiseMax(p.position[k]);
    }
    m_skin = m_settings.skin > 0.0 ? m_settings.skin : (n > 0 ? 0.4 * r_min : 0.0);

    pair_i.clear();
    pair_j.clear();
    history.clear();
    i_begin.assign(n + 1, 0);
    j_begin.assign(n + 1, 0);
    j_pairs.clear();
    m_position_at_build = p.position;
    m_built = true;
    ++m_builds;
    if (n == 0) return;

    // Cell grid. The cell edge is at least the largest interaction distance, and the grid is capped
    // at about 2 cells per particle so that a far-flung particle cannot blow up memory.
    const Vec3 extent = (hi - lo).cwiseMax(Vec3::Constant(1e-12));
    double cell = 2.0 * r_max + m_skin;
    const double max_cells = std::max<double>(64.0, 2.0 * static_cast<double>(n));
    auto cell_count = [&](double c) {
        return std::floor(extent.x() / c + 1) * std::floor(extent.y() / c + 1) * std::floor(extent.z() / c + 1);
    };
    while (cell_count(cell) > max_cells) cell *= 1.26;
    const auto nx = static_cast<std::uint32_t>(extent.x() / cell) + 1;
    const auto ny = static_cast<std::uint32_t>(extent.y() / cell) + 1;
    const auto nz = static_cast<std::uint32_t>(extent.z() / cell) + 1;
    const std::size_t ncell = static_cast<std::size_t>(nx) * ny * nz;

    m_cell_of.resize(n);
    m_cell_start.assign(ncell + 1, 0);
    const double inv_cell = 1.0 / cell;
    auto coord = [&](double x, double origin, std::uint32_t nmax) {
        auto c = static_cast<std::int64_t>((x - origin) * inv_cell);
        return static_cast<std::uint32_t>(std::clamp<std::int64_t>(c, 0, nmax - 1));
    };
    for (std::size_t k = 0; k < n; ++k) {
        const Vec3& x = p.position[k];
        const std::uint32_t c = (coord(x.z(), lo.z(), nz) * ny + coord(x.y(), lo.y(), ny)) * nx +
                                coord(x.x(), lo.x(), nx);
        m_cell_of[k] = c;
        ++m_cell_start[c + 1];
    }
    for (std::size_t c = 0; c < ncell; ++c) m_cell_start[c + 1] += m_cell_start[c];
    m_cell_particles.resize(n);
    m_fill.assign(m_cell_start.begin(), m_cell_start.end() - 1);
    for (std::size_t k = 0; k < n; ++k)
        m_cell_particles[m_fill[m_cell_of[k]]++] = static_cast<std::uint32_t>(k);

    // Two passes over the same deterministic search: count, then fill, each particle writing its own
    // range. The result does not depend on the thread count.
    m_count.assign(n, 0);
    const double skin = m_skin;
    auto visit = [&](std::size_t a, auto&& emit) {
        const std::uint32_t c = m_cell_of[a];
        const std::uint32_t cx = c % nx;
        const std::uint32_t cy = (c / nx) % ny;
        const std::uint32_t cz = c / (nx * ny);
        const Vec3& xa = p.position[a];
        const double ra = p.radius[a];
        for (std::uint32_t z = cz == 0 ? 0 : cz - 1; z <= std::min(cz + 1, nz - 1); ++z)
            for (std::uint32_t y = cy == 0 ? 0 : cy - 1; y <= std::min(cy + 1, ny - 1); ++y)
                for (std::uint32_t x = cx == 0 ? 0 : cx - 1; x <= std::min(cx + 1, nx - 1); ++x) {
                    const std::size_t cc = (static_cast<std::size_t>(z) * ny + y) * nx + x;
                    for (std::uint32_t s = m_cell_start[cc]; s < m_cell_start[cc + 1]; ++s) {
                        const std::uint32_t b = m_cell_particles[s];
                        if (b <= a) continue;
                        const double reach = ra + p.radius[b] + skin;
                        if ((p.position[b] - xa).squaredNorm() < reach * reach) emit(b);
                    }
                }
    };
    const int threads = m_settings.threads;
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads)
    for (std::size_t a = 0; a < n; ++a) {
        std::uint32_t cnt = 0;
        visit(a, [&](std::uint32_t) { ++cnt; });
        m_count[a] = cnt;
    }
    for (std::size_t a = 0; a < n; ++a) i_begin[a + 1] = i_begin[a] + m_count[a];
    const std::size_t npairs = i_begin[n];
    pair_i.resize(npairs);
    pair_j.resize(npairs);
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads)
    for (std::size_t a = 0; a < n; ++a) {
        std::uint32_t w = i_begin[a];
        const std::uint32_t first = w;
        visit(a, [&](std::uint32_t b) {
            pair_i[w] = static_cast<std::uint32_t>(a);
            pair_j[w] = b;
            ++w;
        });
        std::sort(pair_j.begin() + first, pair_j.begin() + w);
    }

    // j-side CSR, ascending pair index within each particle.
    for (std::size_t k = 0; k < npairs; ++k) ++j_begin[pair_j[k] + 1];
    for (std::size_t a = 0; a < n; ++a) j_begin[a + 1] += j_begin[a];
    j_pairs.resize(npairs);
    m_fill.assign(j_begin.begin(), j_begin.end() - 1);
    for (std::size_t k = 0; k < npairs; ++k) j_pairs[m_fill[pair_j[k]]++] = static_cast<std::uint32_t>(k);

    // Restore history by id pair.
    history.assign(npairs, ContactHistory{});
    m_id_i_at_build.resize(npairs);
    m_id_j_at_build.resize(npairs);
    for (std::size_t k = 0; k < npairs; ++k) {
        m_id_i_at_build[k] = p.id[pair_i[k]];
        m_id_j_at_build[k] = p.id[pair_j[k]];
    }
    if (!saved.empty()) {
#pragma omp parallel for schedule(static) num_threads(threads)
        for (std::size_t k = 0; k < npairs; ++k) {
            const ParticleId a = m_id_i_at_build[k];
            const ParticleId b = m_id_j_at_build[k];
            const std::uint64_t key = pair_key(a, b);
            auto it = std::lower_bound(saved.begin(), saved.end(), key,
                                       [](const SavedHistory& e, std::uint64_t v) { return e.key < v; });
            if (it == saved.end() || it->key != key) continue;
            history[k] = it->history;
            if (a > b) {
                history[k].tangential = -history[k].tangential;
                history[k].rolling = -history[k].rolling;
            }
        }
    }
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> brute_force_pairs(const ParticleStore& p, double skin) {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
    for (std::uint32_t a = 0; a < p.size(); ++a)
        for (std::uint32_t b = a + 1; b < p.size(); ++b) {
            const double reach = p.radius[a] + p.radius[b] + skin;
            if ((p.position[b] - p.position[a]).squaredNorm() < reach * reach) out.emplace_back(a, b);
        }
    return out;
}

}  // namespace ob

