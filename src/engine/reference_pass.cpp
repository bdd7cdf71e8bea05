// The reference force pass: the oracle the batched backend (engine/batched/) is tested against. One thread,
// one bond and one pair at a time through the scalar kernels (engine/scalar_kernels.hpp), every particle's
// walls and hammer evaluated, then the same fixed-order sum per particle. It fills everything the batched
// pass fills (records, per-pair results, ledger block sums, failures, checks), so a step on either
// continues the same run; a test holds the two to the same bits. Plain on purpose: no lanes, no thread
// split, no prefetching.
#include "engine/checks.hpp"
#include "engine/force_blocks.hpp"
#include "engine/scalar_kernels.hpp"
#include "engine/simulation.hpp"

#include <algorithm>

namespace ob {

using namespace engine_blocks;

bool Simulation::reference_drift_and_forces(double dt, bool kick, bool listed) {
    prepare_force_pass();
    const VerletList& nl = m_neighbors;
    const Vec3* x_build = listed ? nl.position_at_build().data() : nullptr;
    bool moved = false;
    for (std::size_t part = 0; part + 1 < m_particle_split.size(); ++part)
        moved = drift_part(part, dt, x_build, nl.rebuild_limit2(), nl.rebuild_limits2()) || moved;
    if (!listed || moved) return false;
    reference_force_pass(dt, kick);
    return true;
}

void Simulation::reference_force_pass(double dt, bool kick) {
    std::visit([&](const auto& law) { reference_pass(law, dt, kick); }, m_settings.contact);
}

template <class Law>
void Simulation::reference_pass(const Law& law, double dt, bool kick) {
    prepare_force_pass();
    ParticleStore& p = m_state.particles;
    const VerletList& nl = m_neighbors;
    const std::size_t n = p.size();
    const std::size_t np = nl.size();
    const std::size_t nb = m_state.bonds.size();
    PassTotals totals{np, 0, 0};

    // Bonds, in bond order (a failing bond's records are zeroed; its break is processed after the pass).
    std::visit(
        [&](const auto& bond) {
            for (std::size_t b = 0; b < blocks_of(nb); ++b) {
                std::uint32_t failures = 0;
                for (std::size_t k = b * step_block; k < std::min(nb, (b + 1) * step_block); ++k)
                    failures += bond_kernel(bond, k, dt) ? 1 : 0;
                m_bond_block_failures[b] = failures;
                totals.failures += static_cast<int>(failures);
            }
        },
        m_settings.bond);

    // Pairs, in list order: a touching pair is evaluated (a bonded one adds its contact to its bond's
    // records), one that came apart is zeroed once.
    const bool bond_only = m_settings.bonded_contact == BondedContact::bond_only && nb > 0;
    for (std::size_t b = 0; b < blocks_of(np); ++b) {
        double dissipation = 0.0;
        std::uint32_t touching = 0;
        for (std::size_t k = b * step_block; k < std::min(np, (b + 1) * step_block); ++k) {
            const std::uint32_t i = nl.pair_i[k];
            const std::uint32_t j = nl.pair_j[k];
            const double rsum = p.radius[i] + p.radius[j];
            const bool overlapping =
                !((p.position[i] - p.position[j]).squaredNorm() >= rsum * rsum);  // NaN: yes
            const bool touch = overlapping && !(bond_only && m_state.bonds.find_intact(i, j) >= 0);
            if (touch) {
                pair_kernel(law, k, dt, dissipation, totals.worst_pair);
                ++touching;
            } else if (m_pair_active[k]) {
                clear_pair(k);
            }
            m_pair_active[k] = touch ? 1 : 0;
        }
        m_pair_block_touching[b] = touching;
        m_pair_dissipation_blocks[b] = dissipation;
    }

    // Per particle: walls and hammer, the sum of its records in their order, boundaries, gravity; then the
    // second half kick and the checks.
    const double h = 0.5 * m_settings.dt;
    for (std::size_t b = 0; b < particle_blocks_of(n); ++b) {
        double dissipation = 0.0;
        double power = 0.0;
        for (std::size_t a = b * particle_block; a < std::min(n, (b + 1) * particle_block); ++a) {
            Vec3 fb = Vec3::Zero();
            Vec3 tb = Vec3::Zero();
            boundary_kernel(law, a, dt, fb, tb, dissipation, power);
            Vec3 f = Vec3::Zero();
            Vec3 t = Vec3::Zero();
            for (std::uint32_t r = m_record_begin[a]; r < m_record_begin[a + 1]; ++r) {
                f += m_records[r].force;
                t += m_records[r].torque;
            }
            f += fb;
            t += tb;
            f += p.mass[a] * m_settings.gravity;
            p.force[a] = f;
            p.torque[a] = t;
            if (!kick) continue;
            if (!(p.dof_lock[a] & dof_lock_translation)) p.velocity[a] += (h * p.inv_mass[a]) * f;
            if (!(p.dof_lock[a] & dof_lock_rotation)) p.angular_velocity[a] += (h * p.inv_inertia[a]) * t;
            m_flags[a] = check_particle(m_flags[a], p.position[a], p.velocity[a], p.angular_velocity[a],
                                        m_settings.domain_lo, m_settings.domain_hi);
            totals.flags |= m_flags[a];
        }
        m_boundary_dissipation_blocks[b] = dissipation;
        m_boundary_power_blocks[b] = power;
    }
    store_pass_totals(totals);
}

}  // namespace ob
