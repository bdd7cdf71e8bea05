// The batched backend's layout: the per-thread ranges of blocks, the force records' slots of every pair and
// bond, the bond batches' parameter groups. Rebuilt when the neighbour list, the bonds or the work shares
// change; no step allocates otherwise.
#include "engine/force_blocks.hpp"
#include "engine/simulation.hpp"

#include <algorithm>
#include <stdexcept>

namespace ob {

using namespace engine_blocks;

void Simulation::prepare_splits() {
    const ParticleStore& p = m_state.particles;
    const VerletList& nl = m_neighbors;
    const BondStore& bs = m_state.bonds;
    const std::size_t n = p.size();
    const std::size_t np = nl.size();
    const std::size_t nb = bs.size();
    const std::size_t parts = static_cast<std::size_t>(std::max(1, m_settings.threads));
    m_force_shares.ensure(parts);
    m_particle_shares.ensure(parts);
    m_part_busy.resize(parts);
    SplitKey key{parts, n, np, nb, nl.builds(), m_force_shares.version(), m_particle_shares.version()};
    if (key == m_split_key && m_particle_split.size() == parts + 1) return;
    m_split_key = key;
    // Cost estimates: a touching pair about five listed ones (its block's touching count at the last pass),
    // an intact bond about five, a particle's passes about its pairs and bonds.
    const std::size_t pair_blocks = blocks_of(np);
    const std::size_t bond_blocks = blocks_of(nb);
    m_pair_block_touching.resize(pair_blocks, 0);
    balanced_split(
        pair_blocks, m_force_shares.shares(),
        [&](std::size_t b) {
            return static_cast<double>(std::min(np, (b + 1) * step_block) - b * step_block) +
                   4.0 * m_pair_block_touching[b];
        },
        m_pair_split);
    m_bond_block_intact.assign(bond_blocks, 0);
    for (std::size_t k = 0; k < nb; ++k) m_bond_block_intact[k / step_block] += bs.intact[k] ? 1 : 0;
    balanced_split(
        bond_blocks, m_force_shares.shares(),
        [&](std::size_t b) {
            return static_cast<double>(std::min(nb, (b + 1) * step_block) - b * step_block) +
                   4.0 * m_bond_block_intact[b];
        },
        m_bond_split);
    const bool listed = nl.i_begin.size() == n + 1 && nl.j_begin.size() == n + 1;
    const bool bonded = nb > 0 && bs.a_begin.size() == n + 1 && bs.b_begin.size() == n + 1;
    balanced_split(
        particle_blocks_of(n), m_particle_shares.shares(),
        [&](std::size_t b) {
            const std::size_t a0 = b * particle_block, a1 = std::min(n, (b + 1) * particle_block);
            double c = 4.0 * static_cast<double>(a1 - a0);
            if (listed) c += (nl.i_begin[a1] - nl.i_begin[a0]) + (nl.j_begin[a1] - nl.j_begin[a0]);
            if (bonded) c += (bs.a_begin[a1] - bs.a_begin[a0]) + (bs.b_begin[a1] - bs.b_begin[a0]);
            return c;
        },
        m_particle_split);
}

void Simulation::store_pass_totals(const PassTotals& totals) {
    m_pass_worst_pair = totals.worst_pair;
    m_bond_failures = static_cast<std::size_t>(totals.failures);
    m_pass_flags = totals.flags;
}

void Simulation::prepare_force_pass() {
    const std::size_t n = m_state.particles.size();
    const std::size_t np = m_neighbors.size();
    const std::size_t nb = m_state.bonds.size();
    if (m_pair_list_build != m_neighbors.builds() || m_pair_j_slot.size() != np || m_records_stale) {
        // A new list (or new bonds): entries belong to other pairs now. The records are laid out again, all
        // zero; every pair is evaluated once (active), which writes all its results (a pair apart is zeroed),
        // so the other per-pair arrays need no zeroing here.
        layout_records();
        m_state.pair_overlap.resize(np);
        m_state.pair_normal_force.resize(np);
        m_state.pair_energy.resize(np);
        m_pair_active.assign(np, 1);
        m_pair_list_build = m_neighbors.builds();
    }
    m_pair_dissipation_blocks.resize(blocks_of(np));
    if (m_bond_damped) {
        m_bond_damping_force.resize(nb);
        m_bond_damping_moment.resize(nb);
    }
    m_bond_block_failures.resize(blocks_of(nb));
    m_boundary_dissipation_blocks.resize(particle_blocks_of(n));
    m_boundary_power_blocks.resize(particle_blocks_of(n));
    // Each thread takes one contiguous range of pair, bond and particle blocks (see WorkShares), refreshed
    // when the list or the shares changed.
    prepare_splits();
}

void Simulation::layout_records() {
    const VerletList& nl = m_neighbors;
    const BondStore& bs = m_state.bonds;
    const std::size_t n = m_state.particles.size();
    const std::size_t np = nl.size();
    const std::size_t nb = bs.size();
    const bool listed = nl.i_begin.size() == n + 1 && nl.j_begin.size() == n + 1;
    const bool bonded = nb > 0 && bs.a_begin.size() == n + 1 && bs.b_begin.size() == n + 1;
    // The slots are 32-bit (as the pairs' and bonds' indices are).
    if (2 * (np + nb) > std::size_t{UINT32_MAX})
        throw std::runtime_error(
            "Simulation: more than 4.29e9 force records (two per listed pair and per bond)");
    constexpr std::uint32_t none = no_bond;  // shorter in the loops below
    // The bond of each listed pair: the pairs of particle i are i_begin[i] .. i_begin[i+1]-1. A second bond
    // between the same two particles has records of its own.
    m_pair_bond.assign(np, none);
    if (listed && bonded) {
        auto find = [&](std::uint32_t i, std::uint32_t j) {
            for (std::uint32_t q = nl.i_begin[i]; q < nl.i_begin[i + 1]; ++q)
                if (nl.pair_j[q] == j) return q;
            return none;
        };
        for (std::size_t k = 0; k < nb; ++k) {
            std::uint32_t q = find(bs.index_a[k], bs.index_b[k]);
            if (q == none) q = find(bs.index_b[k], bs.index_a[k]);
            if (q != none && m_pair_bond[q] == none) m_pair_bond[q] = static_cast<std::uint32_t>(k);
        }
    }
    m_record_begin.resize(n + 1);
    m_pair_i_slot.resize(np);
    m_pair_j_slot.resize(np);
    m_bond_a_slot.resize(nb);
    m_bond_b_slot.resize(nb);
    std::uint32_t at = 0;
    for (std::size_t a = 0; a < n; ++a) {
        m_record_begin[a] = at;
        if (listed) {
            for (std::uint32_t s = nl.j_begin[a]; s < nl.j_begin[a + 1]; ++s)
                if (m_pair_bond[nl.j_pairs[s]] == none) m_pair_j_slot[nl.j_pairs[s]] = at++;
            for (std::uint32_t q = nl.i_begin[a]; q < nl.i_begin[a + 1]; ++q)
                if (m_pair_bond[q] == none) m_pair_i_slot[q] = at++;
        }
        if (bonded) {
            for (std::uint32_t s = bs.a_begin[a]; s < bs.a_begin[a + 1]; ++s)
                m_bond_a_slot[bs.a_bonds[s]] = at++;
            for (std::uint32_t s = bs.b_begin[a]; s < bs.b_begin[a + 1]; ++s)
                m_bond_b_slot[bs.b_bonds[s]] = at++;
        }
    }
    m_record_begin[n] = at;
    // A bonded pair's contact goes to its bond's records, end to end.
    for (std::size_t q = 0; q < np; ++q) {
        const std::uint32_t k = m_pair_bond[q];
        if (k == none) continue;
        const bool same = nl.pair_i[q] == bs.index_a[k];
        m_pair_i_slot[q] = same ? m_bond_a_slot[k] : m_bond_b_slot[k];
        m_pair_j_slot[q] = same ? m_bond_b_slot[k] : m_bond_a_slot[k];
    }
    m_records.assign(at, Contribution{});  // the next pass writes every bond's and every touching pair's
    m_records_stale = false;
}

void Simulation::layout_bond_slots() {
    const BondStore& bs = m_state.bonds;
    const std::size_t nb = bs.size();
    m_records_stale = true;
    // The batches' parameters, four bonds to a group like BondStore::state_groups.
    const std::size_t groups = (nb + batch_lanes - 1) / batch_lanes;
    m_bond_parameter_groups.assign(groups, BondParameterLanes{});
    m_bond_group_damped.assign(groups, 0);
    for (std::size_t k = 0; k < nb; ++k) {
        const BondParameters& q = bs.params[k];
        BondParameterLanes& g = m_bond_parameter_groups[k / batch_lanes];
        const int l = static_cast<int>(k % batch_lanes);
        g.radius[l] = q.radius;
        g.normal_stiffness[l] = q.normal_stiffness;
        g.shear_stiffness[l] = q.shear_stiffness;
        g.tensile_strength[l] = q.tensile_strength;
        g.shear_strength[l] = q.shear_strength;
        if (q.damping_ratio > 0.0) m_bond_group_damped[k / batch_lanes] = 1;
    }
}

}  // namespace ob
