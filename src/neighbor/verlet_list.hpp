#pragma once
// Cell grid + Verlet list with a skin.
//
// Pairs (i, j) with i < j (storage indices) whose surfaces are closer than `skin` are listed, sorted by
// i then j, so each particle's "i-side" pairs are one contiguous range. A CSR index of each particle's
// "j-side" pairs is kept as well, which lets forces be reduced per particle in a fixed order without
// atomics (bit-identical results for any thread count).
//
// Each particle has a margin m_a, and a pair is listed when its surface gap is below m_a + m_b. The list
// stays valid while no particle has moved more than its margin since the build (then no pair can have
// closed its gap). The margin is skin/2 unless some particle is more than twice as fast as the one ranked
// n/64 from the fastest at the build (fragments flying off a breaking lump). Then every particle faster
// than that reference gets a margin in proportion to its speed, so that the few fast ones do not force
// rebuilds at their own pace, up to skin/2 + max(r_max - r_a, 3 skin/2). The cell edge is the largest
// listed reach, the sum of the two largest r + margin (2 r_max + skin at rest). Which pairs touch, and so
// every result, does not depend on the margins: they only decide how often the list is rebuilt and how
// many non-touching pairs it holds. Contact history lives next to each pair, oriented from pair_i to pair_j,
// and is carried across rebuilds: by storage index while the store's order is unchanged since the last
// build (a merge of each particle's old and new i-side ranges), else by the particle-id pair.
#include "core/types.hpp"
#include "physics/contact/hertz_mindlin.hpp"
#include "state/particle_store.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace ob {

struct NeighborSettings {
    double skin = 0.0;  ///< extra search distance beyond touching (m); 0 = choose from the radii
    int threads = 1;
};

/// Everything of a VerletList that a later step reads (checkpoints): the pairs, their history and the
/// build it was made at. The cell grid and build scratch are rebuilt from it as needed.
struct VerletListState {
    std::vector<std::uint32_t> pair_i, pair_j;
    std::vector<ContactHistory> history;
    std::vector<std::uint32_t> i_begin, j_begin, j_pairs;
    std::vector<Vec3> position_at_build;
    std::vector<ParticleId> id_i_at_build, id_j_at_build;
    double skin = 0.0;
    std::vector<double> margin;  ///< per particle (m); empty: skin/2 for all
    bool built = false;
    std::size_t builds = 0;
};

class VerletList {
public:
    explicit VerletList(NeighborSettings settings = {}) : m_settings(settings) {}

    /// Rebuilds from scratch, carrying the contact history of pairs present before. Keeps the previous
    /// list's arrays as scratch (no allocation once both are grown).
    /// `absent` (empty, or one entry per particle): particles with a non-zero entry get no pairs (crushed
    /// grains turned to dust, engine/crushing.cpp).
    void build(const ParticleStore& p, std::span<const std::uint8_t> absent = {});
    /// True when some particle has moved more than its margin since the last build (or never built).
    bool needs_rebuild(const ParticleStore& p) const;

    /// True when the list was built for a store of n particles (whether it is still valid is then the
    /// displacement test: no particle farther than sqrt(rebuild_limit2()) from position_at_build()).
    bool built_for(std::size_t n) const { return m_built && m_position_at_build.size() == n; }
    const std::vector<Vec3>& position_at_build() const { return m_position_at_build; }
    /// (skin/2)^2 (m^2), the squared margin of every particle when rebuild_limits2() is null.
    double rebuild_limit2() const { return 0.25 * m_skin * m_skin; }
    /// The squared margin of each particle (m^2), or null when all are skin/2 (the usual case).
    const double* rebuild_limits2() const { return m_uniform ? nullptr : m_margin2.data(); }
    /// The margin of particle a (m).
    double margin(std::size_t a) const { return m_uniform ? 0.5 * m_skin : m_margin[a]; }

    std::size_t size() const { return pair_i.size(); }
    double skin() const { return m_skin; }
    std::size_t builds() const { return m_builds; }

    // Pair arrays (index k): particles i < j and their contact history.
    std::vector<std::uint32_t> pair_i;
    std::vector<std::uint32_t> pair_j;
    std::vector<ContactHistory> history;

    /// i-side range of particle p: pairs [i_begin[p], i_begin[p+1]).
    std::vector<std::uint32_t> i_begin;
    /// j-side pairs of particle p: j_pairs[j_begin[p] .. j_begin[p+1]), ascending pair index.
    std::vector<std::uint32_t> j_begin;
    std::vector<std::uint32_t> j_pairs;

    /// Called when the particle store has been permuted: forces a rebuild and keeps history by id.
    void invalidate() { m_built = false; }
    /// Removes the pairs of the particles with a non-zero `absent` entry (one per particle), keeping the
    /// others' order and history and the build's positions: what build(p, absent) would list, without the
    /// search. Counts as a build (builds() advances).
    void drop_pairs_of(std::span<const std::uint8_t> absent);

    /// The list as a later step needs it, and its restoration (the settings are this object's own).
    /// import_state throws std::invalid_argument if the arrays are inconsistent.
    VerletListState export_state() const;
    void import_state(VerletListState state);

private:
    NeighborSettings m_settings;
    double m_skin = 0.0;
    bool m_uniform = true;          // every margin is skin/2 (m_margin may then be empty)
    std::vector<double> m_margin;   // per particle (m)
    std::vector<double> m_margin2;  // squared (m^2)
    std::vector<double> m_speed2;   // build scratch: squared speeds, and sorted
    std::vector<double> m_speed_sorted;
    bool m_built = false;
    std::size_t m_builds = 0;
    std::vector<Vec3> m_position_at_build;
    std::vector<ParticleId> m_id_i_at_build;  // ids of the pair members when the history was written
    std::vector<ParticleId> m_id_j_at_build;
    // The cell grid of a build: each particle's cell, each cell's start in m_cell_particles (the particles
    // by cell). Dense: every cell of the box. Sparse: the occupied cells, with their keys and their 9 rows
    // of neighbour cells as ranges of m_cell_particles.
    std::vector<std::uint32_t> m_cell_of;
    std::vector<std::uint32_t> m_cell_start;
    std::vector<std::uint32_t> m_cell_particles;
    struct KeyedParticle {
        std::uint64_t key;
        std::uint32_t index;
    };
    std::vector<KeyedParticle> m_keyed;
    std::vector<std::uint64_t> m_cell_keys;
    std::vector<std::array<std::uint32_t, 2>> m_rows;
    std::vector<std::uint32_t> m_count;
    // Scratch of build(), kept so that a rebuild inside the step loop does not allocate.
    struct SavedHistory {
        std::uint64_t key;       // (min id << 32) | max id
        ContactHistory history;  // oriented from the smaller id to the larger
    };
    std::vector<SavedHistory> m_saved;
    std::vector<std::uint32_t> m_fill;
    // The previous list during a build (swapped in, so that neither list allocates once both are grown).
    std::vector<std::uint32_t> m_old_pair_i, m_old_pair_j, m_old_i_begin;
    std::vector<ContactHistory> m_old_history;
    std::vector<ParticleId> m_old_id_i, m_old_id_j;
    // Per part of the one-pass search: the j's found for its particles, in particle order.
    std::vector<std::vector<std::uint32_t>> m_part_pairs;
    std::vector<std::size_t> m_part_begin;

    /// The cell grid of one build (verlet_list.cpp): origin, cell edge, cells per axis, dense or sparse.
    struct CellGrid;
    /// The list being replaced becomes the old one, whose histories the new one carries.
    void swap_in_old_list();
    /// The grid for the particles' box and the largest listed reach.
    CellGrid choose_grid(const ParticleStore& p, double r_max, const Vec3& lo, const Vec3& hi) const;
    /// m_cell_of, m_cell_start and m_cell_particles (and the sparse grid's keys and rows).
    void bin_particles(const ParticleStore& p, const CellGrid& grid);
    /// The search: each part's j's in m_part_pairs, each particle's count in m_count.
    void search_pairs(const ParticleStore& p, const CellGrid& grid, std::span<const std::uint8_t> absent);
    /// j_begin and j_pairs from pair_j, for n particles.
    void build_j_side(std::size_t n);
    /// pair_i, pair_j, i_begin and the ids at build from the parts' buffers, then the j-side CSR.
    void assemble_pairs(const ParticleStore& p);
    bool same_storage_order(const ParticleStore& p) const;
    void carry_history_by_index();
    void carry_history_by_id();
    void choose_margins(const ParticleStore& p, double r_max);
    /// The sparse grid from m_keyed (each particle's cell key): m_cell_keys, m_cell_start, m_cell_particles,
    /// m_cell_of and m_rows.
    void build_sparse_cells(std::uint32_t nx, std::uint32_t ny, std::uint32_t nz);
};

/// All pairs i < j whose surface gap is below `skin`, by brute force (test oracle), sorted.
std::vector<std::pair<std::uint32_t, std::uint32_t>> brute_force_pairs(const ParticleStore& p, double skin);
/// The same with per-particle margins: gap below margin[i] + margin[j].
std::vector<std::pair<std::uint32_t, std::uint32_t>> brute_force_pairs(const ParticleStore& p,
                                                                       const std::vector<double>& margin);

}  // namespace ob
