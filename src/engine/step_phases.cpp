// The step's phases around the force pass: the separate second half kick, what follows the forces (bond
// breaks in bond order, external loads, local damping, the hammer's acceleration) and the bond damping's
// share of the ledger.
#include "engine/force_blocks.hpp"
#include "engine/simulation.hpp"

#include "core/reduce.hpp"

#include <omp.h>

#include <cmath>

namespace ob {

using engine_blocks::step_block;

void Simulation::kick_particles() {
    const double h = 0.5 * m_settings.dt;
    ParticleStore& p = m_state.particles;
    const std::size_t n = p.size();
#pragma omp parallel for schedule(static) num_threads(m_settings.threads)
    for (std::size_t k = 0; k < n; ++k) {
        if (!(p.dof_lock[k] & dof_lock_translation)) p.velocity[k] += (h * p.inv_mass[k]) * p.force[k];
        if (!(p.dof_lock[k] & dof_lock_rotation))
            p.angular_velocity[k] += (h * p.inv_inertia[k]) * p.torque[k];
    }
}

void Simulation::finish_forces(double history_dt) {
    if (m_bond_failures > 0) process_bond_breaks(history_dt);

    ParticleStore& p = m_state.particles;
    for (const ExternalLoad& l : m_loads) {
        const std::size_t k = p.index_of(l.particle);
        p.force[k] += l.force;
        p.torque[k] += l.torque;
    }
    if (m_settings.local_damping > 0.0) apply_local_damping();

    if (m_state.hammer) {
        const Vec3 g = m_settings.gravity;
        m_state.hammer_axial_force = deterministic_sum(
            p.size(), m_settings.threads, 0.0, [&](std::size_t k) { return m_state.hammer_axial[k]; },
            m_reduce_scratch);
        m_state.hammer_acceleration =
            m_state.hammer_axial_force / m_state.hammer->mass + g.dot(m_state.hammer->axis);
    }
}

double Simulation::bond_damping_power() {
    // The damping force F_d of a step acts in its second half kick and the next step's first, so its work
    // is F_d . (v_{n+1/2} + v_{n+3/2}) / 2 dt = F_d . v_{n+1} dt, v_{n+1} the velocity after this step's
    // second kick (the same for the moment). Booked here, after that kick, with this step's levers (the
    // positions are those of the force pass). -F_d . v_d at the damping velocity v_d itself would book
    // more than the damping removes when w dt is not small (several times more near the stable step).
    const ParticleStore& p = m_state.particles;
    const BondStore& bs = m_state.bonds;
    return deterministic_sum(
        bs.size(), m_settings.threads, 0.0,
        [&](std::size_t k) {
            if (!bs.intact[k] || !(bs.params[k].damping_ratio > 0.0)) return 0.0;
            const std::uint32_t i = bs.index_a[k];
            const std::uint32_t j = bs.index_b[k];
            const BondMotion<double> m =
                bond_motion(lanes_of<double>(p.position[i]), lanes_of<double>(p.position[j]), p.radius[i],
                            p.radius[j], lanes_of<double>(p.velocity[i]), lanes_of<double>(p.velocity[j]),
                            lanes_of<double>(p.angular_velocity[i]), lanes_of<double>(p.angular_velocity[j]));
            return -(m_bond_damping_force[k].dot(vec3_of(m.relative_velocity)) +
                     m_bond_damping_moment[k].dot(vec3_of(m.relative_angular_velocity)));
        },
        m_reduce_scratch);
}

void Simulation::process_bond_breaks(double dt) {
    // Breaks, in bond order (deterministic): mark, log, and book the released strain energy.
    const BondStore& bs = m_state.bonds;
    const ParticleStore& p = m_state.particles;
    const std::size_t nb = bs.size();
    // The bond law's strain energy: visited once, outside the loop.
    std::visit(
        [&](const auto& bond) {
            for (std::size_t k = 0; k < nb; ++k) {
                if (k % step_block == 0 &&
                    m_bond_block_failures[k / step_block] == 0) {  // none in this block
                    k += step_block - 1;
                    continue;
                }
                if (m_bond_failed[k] == BondFailure::none) continue;
                // The state still holds the forces at the break: that strain energy leaves with the bond.
                const std::uint32_t i = bs.index_a[k];
                const std::uint32_t j = bs.index_b[k];
                const Vec3 nrm = (p.position[i] - p.position[j]).normalized();
                const double gap = (p.position[i] - p.position[j]).norm() - p.radius[i] - p.radius[j];
                break_bond(static_cast<std::uint32_t>(k), m_bond_failed[k],
                           bond.strain_energy(bs.params[k], bs.state(k)), m_state.time + dt,
                           m_state.steps + 1, p.position[j] + (p.radius[j] + 0.5 * gap) * nrm);
            }
        },
        m_settings.bond);
    m_bond_failures = 0;
}

void Simulation::break_bond(std::uint32_t k, BondFailure mode, double released, double time,
                            std::uint64_t step, const Vec3& position) {
    BondStore& bs = m_state.bonds;
    bs.intact[k] = 0;
    bs.failure[k] = mode;
    bs.broken_time[k] = time;
    m_state.bond_released += released;
    BondBreakEvent e;
    e.time = time;
    e.step = step;
    e.bond = k;
    e.id_a = bs.id_a[k];
    e.id_b = bs.id_b[k];
    e.mode = mode;
    e.tensile_stress = m_state.bond_sigma[k];
    e.shear_stress = m_state.bond_tau[k];
    e.energy_released = released;
    e.position = position;
    bs.breaks.push_back(e);
}

void Simulation::apply_local_damping() {
    // Cundall's local damping: each force and torque component is reduced by alpha |F| opposite to the
    // velocity component. Dissipated power: alpha sum |F_c| |v_c|.
    ParticleStore& p = m_state.particles;
    const double alpha = m_settings.local_damping;
    const std::size_t n = p.size();
#pragma omp parallel for schedule(static) num_threads(m_settings.threads)
    for (std::size_t k = 0; k < n; ++k) {
        double power = 0.0;
        for (int c = 0; c < 3; ++c) {
            const double v = m_state.velocity_end[k][c];
            const double w = m_state.angular_velocity_end[k][c];
            const double fd = alpha * std::abs(p.force[k][c]);
            const double td = alpha * std::abs(p.torque[k][c]);
            if (v != 0.0) {
                p.force[k][c] -= std::copysign(fd, v);
                power += fd * std::abs(v);
            }
            if (w != 0.0) {
                p.torque[k][c] -= std::copysign(td, w);
                power += td * std::abs(w);
            }
        }
        m_local_power[k] = power;
    }
}

}  // namespace ob
