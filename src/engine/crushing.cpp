// Crushable basic particles (physics/particle_crushing.hpp, docs/models/particle_crushing.md): after each
// step, a particle whose largest contact normal force reached its crushing force crushes. Its bonds break
// and it goes on as its remnant: the same mass (the crushed grain's fines stay in the bed and carry the
// hammer) in a sphere of a smaller radius, which crushes again in turn. A remnant that would be smaller
// than the dust diameter is dust: held where it is (its mass keeps its place in the gravitational term),
// out of every contact. The fragment analysis sieves a crushed particle as the crushed grain's fines.
#include "engine/simulation.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace ob {

void Simulation::set_crushing(std::vector<double> force, std::vector<double> remnant_ratio,
                              double dust_diameter) {
    const std::size_t n = m_state.particles.size();
    if (force.size() != n || remnant_ratio.size() != n)
        throw std::invalid_argument(
            "Simulation: one crushing force and remnant ratio per particle are needed");
    for (std::size_t a = 0; a < n; ++a)
        if (!(force[a] > 0.0) || !(remnant_ratio[a] > 0.0 && remnant_ratio[a] <= 1.0))
            throw std::invalid_argument(
                "Simulation: a crushing force must be positive and a remnant ratio in (0, 1]");
    if (!(dust_diameter > 0.0)) throw std::invalid_argument("Simulation: the dust diameter must be positive");
    m_state.crushing_force = std::move(force);
    m_state.remnant_ratio = std::move(remnant_ratio);
    m_state.dust.assign(n, 0);
    m_state.dust_diameter = dust_diameter;
    m_state.crushes.clear();
    m_state.crushed_energy = 0.0;
    m_initialised = false;
}

double Simulation::crush_sensitive_energy() const {
    EnergyLedger e;
    contact_and_kinetic_energy(e);
    return e.contact_elastic + e.kinetic_translational + e.kinetic_rotational;
}

void Simulation::crush_particles() {
    const std::size_t n = m_state.particles.size();
    const VerletList& nl = m_neighbors;
    // The largest compressive normal force of each particle's contacts at the last evaluation (a maximum:
    // the same whatever the order).
    m_crush_load.assign(n, 0.0);
    for (std::size_t k = 0; k < nl.size(); ++k) {
        const double f = m_state.pair_normal_force[k];
        if (!(f > 0.0)) continue;
        double& li = m_crush_load[nl.pair_i[k]];
        double& lj = m_crush_load[nl.pair_j[k]];
        li = std::max(li, f);
        lj = std::max(lj, f);
    }
    for (std::size_t a = 0; a < n; ++a) {
        if (!m_state.boundary_touching[a]) continue;
        double& l = m_crush_load[a];
        for (const std::vector<BoundaryContactState>& wall : m_state.wall_state)
            l = std::max(l, wall[a].normal_force);
        if (m_state.hammer) l = std::max(l, m_state.hammer_state[a].normal_force);
    }
    bool any = false;
    for (std::size_t a = 0; a < n && !any; ++a) any = m_crush_load[a] >= m_state.crushing_force[a];
    if (!any) return;
    const double before = crush_sensitive_energy();
    bool dust = false;
    for (std::size_t a = 0; a < n; ++a)  // in storage order: deterministic
        if (m_crush_load[a] >= m_state.crushing_force[a]) dust = crush_particle(a, m_crush_load[a]) || dust;
    // The forces at the remnants' radii (no history advances), for the next step's first half kick, after
    // the dust left the list.
    if (dust) m_neighbors.drop_pairs_of(m_state.dust);
    m_state.velocity_end = m_state.particles.velocity;
    m_state.angular_velocity_end = m_state.particles.angular_velocity;
    compute_forces(0.0, false);
    m_state.crushed_energy += before - crush_sensitive_energy();
}

bool Simulation::crush_particle(std::size_t a, double force) {
    ParticleStore& p = m_state.particles;
    BondStore& bs = m_state.bonds;
    m_state.crushes.push_back({m_state.time, m_state.steps, p.id[a], force, 2.0 * p.radius[a]});
    // Its bonds break, releasing their strain energy (a-side bonds, then b-side, ascending).
    std::visit(
        [&](const auto& bond) {
            auto release = [&](std::uint32_t k) {
                if (!bs.intact[k]) return;
                if (!m_bond_damping_force.empty()) {
                    m_bond_damping_force[k] = Vec3::Zero();
                    m_bond_damping_moment[k] = Vec3::Zero();
                }
                break_bond(k, BondFailure::crushed, bond.strain_energy(bs.params[k], bs.state(k)),
                           m_state.time, m_state.steps, p.position[a]);
            };
            for (std::uint32_t s = bs.a_begin[a]; s < bs.a_begin[a + 1]; ++s) release(bs.a_bonds[s]);
            for (std::uint32_t s = bs.b_begin[a]; s < bs.b_begin[a + 1]; ++s) release(bs.b_bonds[s]);
        },
        m_settings.bond);
    const double ratio = m_state.remnant_ratio[a];
    if (2.0 * ratio * p.radius[a] < m_state.dust_diameter) {
        turn_to_dust(a);
        return true;
    }
    // The remnant: the same mass and angular velocity in the smaller sphere, as strong in F / d^2 (the
    // neighbour list stays valid: every reach only shrinks).
    p.radius[a] *= ratio;
    p.inertia[a] = 0.4 * p.mass[a] * p.radius[a] * p.radius[a];
    p.inv_inertia[a] = 1.0 / p.inertia[a];
    m_state.crushing_force[a] *= ratio * ratio;
    return false;
}

void Simulation::turn_to_dust(std::size_t a) {
    ParticleStore& p = m_state.particles;
    m_state.dust[a] = 1;
    m_state.crushing_force[a] = std::numeric_limits<double>::infinity();
    p.velocity[a] = Vec3::Zero();
    p.angular_velocity[a] = Vec3::Zero();
    p.dof_lock[a] = dof_lock_translation | dof_lock_rotation;
    for (std::size_t w = 0; w < m_state.walls.size(); ++w) {
        m_state.wall_history[w][a] = ContactHistory{};
        m_state.wall_state[w][a] = BoundaryContactState{};
    }
    if (m_state.hammer) {
        m_state.hammer_history[a] = ContactHistory{};
        m_state.hammer_state[a] = BoundaryContactState{};
        m_state.hammer_axial[a] = 0.0;
    }
    m_state.boundary_touching[a] = 0;
    m_state.boundary_energy[a] = 0.0;
}

}  // namespace ob
