#include "neighbor/verlet_list.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <omp.h>

namespace ob {

namespace {

std::uint64_t pair_key(ParticleId a, ParticleId b) {
    const ParticleId lo = std::min(a, b);
    const ParticleId hi = std::max(a, b);
    return (static_cast<std::uint64_t>(lo) << 32) | hi;
}

bool is_nonzero(const ContactHistory& h) {
    return h.tangential.squaredNorm() > 0.0 || h.rolling.squaredNorm() > 0.0 || h.max_overlap > 0.0;
}

}  // namespace

bool VerletList::needs_rebuild(const ParticleStore& p) const {
    if (!m_built || m_position_at_build.size() != p.size()) return true;
    const double limit2 = 0.25 * m_skin * m_skin;
    const double* limits2 = rebuild_limits2();
    const std::size_t n = p.size();
    int flag = 0;
#pragma omp parallel for schedule(static) num_threads(m_settings.threads) reduction(| : flag)
    for (std::size_t k = 0; k < n; ++k) {
        if ((p.position[k] - m_position_at_build[k]).squaredNorm() > (limits2 ? limits2[k] : limit2))
            flag |= 1;
    }
    return flag != 0;
}

struct VerletList::CellGrid {
    Vec3 lo;              ///< origin: the particles' lowest corner (m)
    double inv_cell = 0;  ///< 1 / cell edge (1/m)
    std::uint32_t nx = 1, ny = 1, nz = 1;
    bool dense = true;  ///< a start offset per cell of the box, else the occupied cells only

    /// The cell coordinate of x on one axis, clamped in floating point: a blown-up position can lie beyond
    /// any integer's range.
    static std::uint32_t coord(double x, double origin, double inv_cell, std::uint32_t nmax) {
        const double c = (x - origin) * inv_cell;
        if (!(c > 0.0)) return std::uint32_t{0};
        return static_cast<std::uint32_t>(std::min(c, static_cast<double>(nmax - 1)));
    }
    std::uint64_t key(const Vec3& x) const {
        return (static_cast<std::uint64_t>(coord(x.z(), lo.z(), inv_cell, nz)) * ny +
                coord(x.y(), lo.y(), inv_cell, ny)) *
                   nx +
               coord(x.x(), lo.x(), inv_cell, nx);
    }
};

void VerletList::build(const ParticleStore& p, std::span<const std::uint8_t> absent) {
    const std::size_t n = p.size();
    if (n > std::numeric_limits<std::uint32_t>::max() / 2)
        throw std::length_error("VerletList: too many particles");
    swap_in_old_list();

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
    choose_margins(p, r_max);

    i_begin.assign(n + 1, 0);
    j_begin.assign(n + 1, 0);
    m_position_at_build = p.position;
    m_built = true;
    ++m_builds;
    if (n == 0) {
        pair_i.clear();
        pair_j.clear();
        history.clear();
        j_pairs.clear();
        m_id_i_at_build.clear();
        m_id_j_at_build.clear();
        return;
    }
    const CellGrid grid = choose_grid(p, r_max, lo, hi);
    bin_particles(p, grid);
    search_pairs(p, grid, absent);
    assemble_pairs(p);
    // Histories: by storage index when the particles are where they were at the last build (the usual
    // case: a merge of each particle's old and new i-side ranges), else by id pair.
    if (same_storage_order(p))
        carry_history_by_index();
    else
        carry_history_by_id();
}

void VerletList::drop_pairs_of(std::span<const std::uint8_t> absent) {
    const std::size_t n = i_begin.size() - 1;
    std::uint32_t w = 0;
    std::uint32_t from = i_begin[0];
    for (std::size_t a = 0; a < n; ++a) {
        const std::uint32_t to = i_begin[a + 1];
        i_begin[a] = w;
        for (std::uint32_t k = from; k < to; ++k) {
            if (absent[pair_i[k]] || absent[pair_j[k]]) continue;
            pair_i[w] = pair_i[k];
            pair_j[w] = pair_j[k];
            history[w] = history[k];
            m_id_i_at_build[w] = m_id_i_at_build[k];
            m_id_j_at_build[w] = m_id_j_at_build[k];
            ++w;
        }
        from = to;
    }
    i_begin[n] = w;
    pair_i.resize(w);
    pair_j.resize(w);
    history.resize(w);
    m_id_i_at_build.resize(w);
    m_id_j_at_build.resize(w);
    build_j_side(n);
    ++m_builds;
}

void VerletList::build_j_side(std::size_t n) {
    // j-side CSR, ascending pair index within each particle.
    const std::size_t npairs = pair_i.size();
    j_begin.assign(n + 1, 0);
    for (std::size_t k = 0; k < npairs; ++k) ++j_begin[pair_j[k] + 1];
    for (std::size_t a = 0; a < n; ++a) j_begin[a + 1] += j_begin[a];
    j_pairs.resize(npairs);
    m_fill.assign(j_begin.begin(), j_begin.end() - 1);
    for (std::size_t k = 0; k < npairs; ++k) j_pairs[m_fill[pair_j[k]]++] = static_cast<std::uint32_t>(k);
}

void VerletList::swap_in_old_list() {
    pair_i.swap(m_old_pair_i);
    pair_j.swap(m_old_pair_j);
    i_begin.swap(m_old_i_begin);
    history.swap(m_old_history);
    m_id_i_at_build.swap(m_old_id_i);
    m_id_j_at_build.swap(m_old_id_j);
}

VerletList::CellGrid VerletList::choose_grid(const ParticleStore& p, double r_max, const Vec3& lo,
                                             const Vec3& hi) const {
    // Cells of edge the largest listed reach: a pair's particles lie in the same or adjacent cells. The grid
    // is dense (a start offset per cell of the bounding box) while the box holds at most about 2 cells per
    // particle, else sparse (the occupied cells only, sorted by key): the fragments that fly off a broken
    // lump spread the box over hundreds of millimetres, and a coarser dense grid would put hundreds of the
    // lump's particles in each cell.
    const std::size_t n = p.size();
    const Vec3 extent = (hi - lo).cwiseMax(Vec3::Constant(1e-12));
    // The largest listed reach: the two largest r + margin (2 r_max + skin with uniform margins).
    double reach1 = r_max + 0.5 * m_skin, reach2 = reach1;
    if (!m_uniform) {
        reach1 = reach2 = 0.0;
        for (std::size_t k = 0; k < n; ++k) {
            const double q = p.radius[k] + m_margin[k];
            if (q > reach1) {
                reach2 = reach1;
                reach1 = q;
            } else if (q > reach2) {
                reach2 = q;
            }
        }
    }
    CellGrid g;
    g.lo = lo;
    g.inv_cell = 1.0 / (reach1 + reach2);
    const double max_cells = std::max<double>(64.0, 2.0 * static_cast<double>(n));
    // Cells per axis, capped at 2^21 (keys fit 63 bits): a particle beyond is clamped into the last cell,
    // which keeps every pair within reach in the same or adjacent cells (clamping only shortens distances).
    constexpr double max_axis = 2097152.0;
    auto axis_cells = [&](double e) {
        const double c = std::floor(e * g.inv_cell) + 1.0;
        return c < max_axis ? c : max_axis;  // also for a non-finite extent (a blow-up being caught)
    };
    const double fx = axis_cells(extent.x()), fy = axis_cells(extent.y()), fz = axis_cells(extent.z());
    g.nx = static_cast<std::uint32_t>(fx);
    g.ny = static_cast<std::uint32_t>(fy);
    g.nz = static_cast<std::uint32_t>(fz);
    g.dense = fx * fy * fz <= max_cells;
    return g;
}

void VerletList::bin_particles(const ParticleStore& p, const CellGrid& grid) {
    const std::size_t n = p.size();
    m_cell_of.resize(n);
    m_cell_particles.resize(n);
    if (grid.dense) {
        const std::size_t ncell = static_cast<std::size_t>(grid.nx) * grid.ny * grid.nz;
        m_cell_start.assign(ncell + 1, 0);
        for (std::size_t k = 0; k < n; ++k) {
            const auto c = static_cast<std::uint32_t>(grid.key(p.position[k]));
            m_cell_of[k] = c;
            ++m_cell_start[c + 1];
        }
        for (std::size_t c = 0; c < ncell; ++c) m_cell_start[c + 1] += m_cell_start[c];
        m_fill.assign(m_cell_start.begin(), m_cell_start.end() - 1);
        for (std::size_t k = 0; k < n; ++k)
            m_cell_particles[m_fill[m_cell_of[k]]++] = static_cast<std::uint32_t>(k);
    } else {
        m_keyed.resize(n);
        for (std::size_t k = 0; k < n; ++k)
            m_keyed[k] = {grid.key(p.position[k]), static_cast<std::uint32_t>(k)};
        build_sparse_cells(grid.nx, grid.ny, grid.nz);
    }
}

void VerletList::search_pairs(const ParticleStore& p, const CellGrid& grid,
                              std::span<const std::uint8_t> absent) {
    // One pass of the search: the particles are split into contiguous parts, each part writes the j's of
    // its particles, in particle order, to its own buffer (every candidate is written and the write
    // position advances only for a neighbour: no branch on the outcome). Then the parts are concatenated
    // in order (assemble_pairs). Neither the pairs nor their order depend on the thread count or the grid.
    const std::size_t n = p.size();
    const int threads = m_settings.threads;
    const std::size_t parts = static_cast<std::size_t>(std::max(1, threads));
    m_part_pairs.resize(parts);
    m_part_begin.resize(parts + 1);
    for (std::size_t t = 0; t <= parts; ++t) m_part_begin[t] = n * t / parts;
    m_count.resize(n);
    const double skin = m_skin;
    const double* margin = m_uniform ? nullptr : m_margin.data();
    const Vec3* x = p.position.data();
    const double* r = p.radius.data();
    const std::uint32_t* cell_start = m_cell_start.data();
    const std::uint32_t* cell_particles = m_cell_particles.data();
    const std::array<std::uint32_t, 2>* rows = m_rows.data();
    const bool dense = grid.dense;
    const std::uint32_t nx = grid.nx, ny = grid.ny, nz = grid.nz;
#pragma omp parallel num_threads(threads)
    {
        const auto t0 = static_cast<std::size_t>(omp_get_thread_num());
        const auto nt = static_cast<std::size_t>(omp_get_num_threads());
        for (std::size_t part = t0; part < parts; part += nt) {
            std::vector<std::uint32_t>& buf = m_part_pairs[part];
            std::size_t w = 0;
            for (std::size_t a = m_part_begin[part]; a < m_part_begin[part + 1]; ++a) {
                const std::size_t first = w;
                const Vec3 xa = x[a];
                const double ra = r[a];
                const auto self = static_cast<std::uint32_t>(a);
                // The candidates of one row of cells x-1 .. x+1: one range [s0, s1) of cell_particles.
                auto scan = [&](std::uint32_t s0, std::uint32_t s1) {
                    if (buf.size() < w + (s1 - s0)) buf.resize(2 * (w + (s1 - s0)));
                    std::uint32_t* out = buf.data();
                    if (margin) {
                        const double ma = margin[a];
                        for (std::uint32_t s = s0; s < s1; ++s) {
                            const std::uint32_t b = cell_particles[s];
                            const double reach = ra + r[b] + (ma + margin[b]);
                            const Vec3 d = x[b] - xa;
                            out[w] = b;
                            w += (b > self) & (d.squaredNorm() < reach * reach);
                        }
                    } else {
                        for (std::uint32_t s = s0; s < s1; ++s) {
                            const std::uint32_t b = cell_particles[s];
                            const double reach = ra + r[b] + skin;
                            const Vec3 d = x[b] - xa;
                            out[w] = b;
                            w += (b > self) & (d.squaredNorm() < reach * reach);
                        }
                    }
                };
                const std::uint32_t c = m_cell_of[a];
                if (dense) {
                    const std::uint32_t cx = c % nx;
                    const std::uint32_t cy = (c / nx) % ny;
                    const std::uint32_t cz = c / (nx * ny);
                    for (std::uint32_t z = cz == 0 ? 0 : cz - 1; z <= std::min(cz + 1, nz - 1); ++z)
                        for (std::uint32_t y = cy == 0 ? 0 : cy - 1; y <= std::min(cy + 1, ny - 1); ++y) {
                            // The cells x-1 .. x+1 of a row are consecutive.
                            const std::size_t row = (static_cast<std::size_t>(z) * ny + y) * nx;
                            scan(cell_start[row + (cx == 0 ? 0 : cx - 1)],
                                 cell_start[row + std::min(cx + 1, nx - 1) + 1]);
                        }
                } else {
                    for (std::size_t o = 0; o < 9; ++o) {
                        const std::array<std::uint32_t, 2>& row = rows[9 * static_cast<std::size_t>(c) + o];
                        scan(row[0], row[1]);
                    }
                }
                // Ascending j: a row's particles come cell by cell, so the j's need sorting.
                std::sort(buf.begin() + static_cast<std::ptrdiff_t>(first),
                          buf.begin() + static_cast<std::ptrdiff_t>(w));
                if (!absent.empty()) {  // an absent particle has no pairs
                    if (absent[a]) w = first;
                    const auto kept = std::remove_if(buf.begin() + static_cast<std::ptrdiff_t>(first),
                                                     buf.begin() + static_cast<std::ptrdiff_t>(w),
                                                     [&](std::uint32_t b) { return absent[b] != 0; });
                    w = static_cast<std::size_t>(kept - buf.begin());
                }
                m_count[a] = static_cast<std::uint32_t>(w - first);
            }
        }
    }
}

void VerletList::assemble_pairs(const ParticleStore& p) {
    const std::size_t n = p.size();
    const int threads = m_settings.threads;
    const std::size_t parts = m_part_pairs.size();
    for (std::size_t a = 0; a < n; ++a) i_begin[a + 1] = i_begin[a] + m_count[a];
    const std::size_t npairs = i_begin[n];
    pair_i.resize(npairs);
    pair_j.resize(npairs);
    history.resize(npairs);
    m_id_i_at_build.resize(npairs);
    m_id_j_at_build.resize(npairs);
#pragma omp parallel num_threads(threads)
    {
        const auto t0 = static_cast<std::size_t>(omp_get_thread_num());
        const auto nt = static_cast<std::size_t>(omp_get_num_threads());
        for (std::size_t part = t0; part < parts; part += nt) {
            const std::uint32_t* from = m_part_pairs[part].data();
            for (std::size_t a = m_part_begin[part]; a < m_part_begin[part + 1]; ++a)
                for (std::uint32_t k = i_begin[a]; k < i_begin[a + 1]; ++k) {
                    const std::uint32_t b = *from++;
                    pair_i[k] = static_cast<std::uint32_t>(a);
                    pair_j[k] = b;
                    m_id_i_at_build[k] = p.id[a];
                    m_id_j_at_build[k] = p.id[b];
                }
        }
    }
    build_j_side(n);
}

void VerletList::build_sparse_cells(std::uint32_t nx, std::uint32_t ny, std::uint32_t nz) {
    const std::size_t n = m_keyed.size();
    // The particles sorted by cell key (then by index): the occupied cells, ascending, each one range.
    std::sort(m_keyed.begin(), m_keyed.end(), [](const KeyedParticle& a, const KeyedParticle& b) {
        return a.key != b.key ? a.key < b.key : a.index < b.index;
    });
    m_cell_keys.clear();
    m_cell_start.clear();
    for (std::size_t s = 0; s < n; ++s) {
        if (s == 0 || m_keyed[s].key != m_keyed[s - 1].key) {
            m_cell_keys.push_back(m_keyed[s].key);
            m_cell_start.push_back(static_cast<std::uint32_t>(s));
        }
        m_cell_particles[s] = m_keyed[s].index;
        m_cell_of[m_keyed[s].index] = static_cast<std::uint32_t>(m_cell_keys.size() - 1);
    }
    m_cell_start.push_back(static_cast<std::uint32_t>(n));

    // Each occupied cell's 9 rows of neighbour cells (dz, dy in -1..1; x-1 .. x+1 are consecutive keys) as
    // ranges of cell_particles. For one (dz, dy) the rows' first and last keys never decrease from one
    // occupied cell to the next, so one forward cursor each finds them all in a single sweep.
    const std::size_t cells = m_cell_keys.size();
    m_rows.assign(9 * cells, {0u, 0u});
    const auto sx = static_cast<std::int64_t>(nx), sy = static_cast<std::int64_t>(ny);
    const auto sz = static_cast<std::int64_t>(nz);
    std::array<std::size_t, 9> lo_cursor{}, hi_cursor{};
    for (std::size_t c = 0; c < cells; ++c) {
        const auto key = static_cast<std::int64_t>(m_cell_keys[c]);
        const std::int64_t cx = key % sx, cy = (key / sx) % sy, cz = key / (sx * sy);
        for (std::int64_t dz = -1, o = 0; dz <= 1; ++dz)
            for (std::int64_t dy = -1; dy <= 1; ++dy, ++o) {
                const std::int64_t y = cy + dy, z = cz + dz;
                if (y < 0 || y >= sy || z < 0 || z >= sz) continue;
                const std::int64_t row = (z * sy + y) * sx;
                const auto first = static_cast<std::uint64_t>(row + std::max<std::int64_t>(cx - 1, 0));
                const auto last = static_cast<std::uint64_t>(row + std::min<std::int64_t>(cx + 1, sx - 1));
                std::size_t& a = lo_cursor[static_cast<std::size_t>(o)];
                std::size_t& b = hi_cursor[static_cast<std::size_t>(o)];
                while (a < cells && m_cell_keys[a] < first) ++a;
                if (b < a) b = a;
                while (b < cells && m_cell_keys[b] <= last) ++b;
                m_rows[9 * c + static_cast<std::size_t>(o)] = {m_cell_start[a], m_cell_start[b]};
            }
    }
}

bool VerletList::same_storage_order(const ParticleStore& p) const {
    const std::size_t n = p.size();
    const std::size_t old = m_old_pair_i.size();
    if (m_old_i_begin.size() != n + 1 || m_old_pair_j.size() != old || m_old_history.size() != old ||
        m_old_id_i.size() != old || m_old_id_j.size() != old || m_old_i_begin[n] != old)
        return false;
    int differs = 0;
#pragma omp parallel for schedule(static) num_threads(m_settings.threads) reduction(| : differs)
    for (std::size_t k = 0; k < old; ++k) {
        const std::uint32_t i = m_old_pair_i[k];
        const std::uint32_t j = m_old_pair_j[k];
        if (i >= n || j >= n || p.id[i] != m_old_id_i[k] || p.id[j] != m_old_id_j[k]) differs |= 1;
    }
    return differs == 0;
}

void VerletList::choose_margins(const ParticleStore& p, double r_max) {
    // The reference speed: that of the particle ranked n/64 from the fastest. When some particle is more
    // than twice as fast, every particle faster than the reference gets the margin that lasts it as long as
    // skin/2 lasts a particle at the reference speed, capped.
    const std::size_t n = p.size();
    const double base = 0.5 * m_skin;
    m_uniform = true;
    if (n < 64 || !(base > 0.0)) return;
    m_speed2.resize(n);
    for (std::size_t k = 0; k < n; ++k) m_speed2[k] = p.velocity[k].squaredNorm();
    std::vector<double>& sorted = m_speed_sorted;
    sorted = m_speed2;
    const std::size_t rank = n - n / 64;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(rank), sorted.end());
    const double v_ref = std::sqrt(sorted[rank]);
    if (!(v_ref > 0.0) || !std::isfinite(v_ref)) return;
    const double horizon = base / v_ref;  // s
    const double fast2 = 4.0 * sorted[rank];
    bool any = false;
    for (std::size_t k = 0; k < n; ++k) any = any || m_speed2[k] > fast2;
    if (!any) return;
    m_uniform = false;
    m_margin.resize(n);
    m_margin2.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        double m = base;
        if (m_speed2[k] > sorted[rank]) {
            // Up to skin/2 + (r_max - r), within the reach of the largest particles at rest, and at least up
            // to 4 skin/2: one fast sphere of the largest size would otherwise set the rebuild pace alone
            // (the cell edge is then a little wider, build()).
            const double cap = base + std::max(3.0 * base, r_max - p.radius[k]);
            m = std::clamp(std::sqrt(m_speed2[k]) * horizon, base, cap);
        }
        m_margin[k] = m;
        m_margin2[k] = m * m;
    }
}

void VerletList::carry_history_by_index() {
    const std::size_t n = i_begin.size() - 1;
    // A history is carried when it is non-zero (as the id path carries only those), else zeroed.
#pragma omp parallel for schedule(static) num_threads(m_settings.threads)
    for (std::size_t a = 0; a < n; ++a) {
        std::uint32_t o = m_old_i_begin[a];
        const std::uint32_t o_end = m_old_i_begin[a + 1];
        for (std::uint32_t k = i_begin[a]; k < i_begin[a + 1]; ++k) {
            const std::uint32_t j = pair_j[k];
            while (o < o_end && m_old_pair_j[o] < j) ++o;
            if (o < o_end && m_old_pair_j[o] == j && is_nonzero(m_old_history[o]))
                history[k] = m_old_history[o];
            else
                history[k] = ContactHistory{};
        }
    }
}

void VerletList::carry_history_by_id() {
    // The non-zero histories of the old list keyed by id pair, oriented from the smaller id to the larger.
    std::vector<SavedHistory>& saved = m_saved;
    saved.clear();
    const std::size_t old = std::min({m_old_history.size(), m_old_id_i.size(), m_old_id_j.size()});
    for (std::size_t k = 0; k < old; ++k) {
        if (!is_nonzero(m_old_history[k])) continue;
        const ParticleId a = m_old_id_i[k];
        const ParticleId b = m_old_id_j[k];
        ContactHistory h = m_old_history[k];
        if (a > b) {
            h.tangential = -h.tangential;
            h.rolling = -h.rolling;
        }
        saved.push_back({pair_key(a, b), h});
    }
    std::sort(saved.begin(), saved.end(),
              [](const SavedHistory& x, const SavedHistory& y) { return x.key < y.key; });
    const std::size_t npairs = pair_i.size();
#pragma omp parallel for schedule(static) num_threads(m_settings.threads)
    for (std::size_t k = 0; k < npairs; ++k) {
        history[k] = ContactHistory{};
        if (saved.empty()) continue;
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

std::vector<std::pair<std::uint32_t, std::uint32_t>> brute_force_pairs(const ParticleStore& p,
                                                                       const std::vector<double>& margin) {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
    for (std::size_t a = 0; a < p.size(); ++a)
        for (std::size_t b = a + 1; b < p.size(); ++b) {
            const double reach = p.radius[a] + p.radius[b] + (margin[a] + margin[b]);
            if ((p.position[b] - p.position[a]).squaredNorm() < reach * reach)
                out.emplace_back(static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b));
        }
    return out;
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
