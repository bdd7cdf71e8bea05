#pragma once
// The engine's one-at-a-time kernels (engine-internal, included by the force passes only): a touching pair,
// a particle's walls and hammer, a bond. Each builds its law's kinematics from the stores and calls the law
// (physics/); the batched backend (engine/batched/) evaluates the same laws four at a time with the same
// bits, and the reference pass (engine/reference_pass.cpp) calls these kernels alone.
#include "engine/checks.hpp"
#include "engine/simulation.hpp"

#include <cmath>

namespace ob {

inline void Simulation::clear_pair(std::size_t k) {
    // Apart since its last evaluation: zeroed once, then it costs no stores.
    m_neighbors.history[k] = ContactHistory{};
    if (m_pair_bond[k] == no_bond) {  // a bonded pair's records hold its bond's force
        m_records[m_pair_i_slot[k]] = Contribution{};
        m_records[m_pair_j_slot[k]] = Contribution{};
    }
    m_state.pair_overlap[k] = 0.0;
    m_state.pair_normal_force[k] = 0.0;
    m_state.pair_energy[k] = 0.0;
}

template <class Law>
[[gnu::flatten]] inline void Simulation::pair_kernel(const Law& law, std::size_t k, double dt,
                                                     double& dissipation, std::size_t& worst_pair) {
    const ParticleStore& p = m_state.particles;
    VerletList& nl = m_neighbors;
    const std::uint32_t i = nl.pair_i[k];
    const std::uint32_t j = nl.pair_j[k];
    const double ri = p.radius[i];
    const double rj = p.radius[j];
    const HertzMotion<double> m = sphere_contact_motion<double>(
        lanes_of<double>(p.position[i]), lanes_of<double>(p.position[j]), ri, rj, p.mass[i], p.mass[j],
        lanes_of<double>(p.velocity[i]), lanes_of<double>(p.velocity[j]),
        lanes_of<double>(p.angular_velocity[i]), lanes_of<double>(p.angular_velocity[j]),
        lanes_of<double>(m_state.velocity_end[i]), lanes_of<double>(m_state.velocity_end[j]),
        lanes_of<double>(m_state.angular_velocity_end[i]), lanes_of<double>(m_state.angular_velocity_end[j]));
    ContactKinematics kin;
    kin.overlap = m.overlap;
    kin.normal = vec3_of(m.normal);
    kin.lever_i = vec3_of(m.lever_i);
    kin.lever_j = vec3_of(m.lever_j);
    kin.relative_velocity = vec3_of(m.relative_velocity);
    kin.damping_velocity = vec3_of(m.damping_velocity);
    kin.angular_velocity_i = p.angular_velocity[i];
    kin.angular_velocity_j = p.angular_velocity[j];
    kin.damping_angular_velocity_i = m_state.angular_velocity_end[i];
    kin.damping_angular_velocity_j = m_state.angular_velocity_end[j];
    kin.effective_radius = m.effective_radius;
    kin.effective_mass = m.effective_mass;
    if (law.uses_rolling_inertia()) {
        const double ii = p.inertia[i] + p.mass[i] * ri * ri;
        const double ij = p.inertia[j] + p.mass[j] * rj * rj;
        kin.rolling_inertia = ii * ij / (ii + ij);
    }
    const ContactResponse r =
        law.respond(kin, m_materials.pair(p.material[i], p.material[j]), nl.history[k], dt);
    if (m_pair_bond[k] == no_bond)
        store_pair(k, r.force, r.torque_i, r.torque_j);
    else
        add_pair(k, r.force, r.torque_i, r.torque_j);
    m_state.pair_overlap[k] = kin.overlap;
    m_state.pair_normal_force[k] = r.normal_force;
    m_state.pair_energy[k] = r.elastic_energy;
    dissipation += r.dissipation_power;
    if (kin.overlap > m_settings.max_overlap_ratio * std::min(ri, rj)) worst_pair = std::min(worst_pair, k);
}

inline bool Simulation::clear_of_walls(std::size_t a) const {
    const Vec3& x = m_state.particles.position[a];
    const double r = m_state.particles.radius[a];
    bool clear = true;
    for (const PlaneWall& wall : m_state.walls) clear = clear && (x - wall.point).dot(wall.normal) - r >= 0.0;
    return clear;
}

template <class Law>
[[gnu::always_inline]] inline bool Simulation::wall_contacts(const Law& law, std::size_t a, double dt,
                                                             bool touched_before, BoundarySums& sums) {
    const ParticleStore& p = m_state.particles;
    const MaterialTable& mt = m_materials;
    const std::size_t nw = m_state.walls.size();
    const double r = p.radius[a];
    bool touching_now = false;
    for (std::size_t w = 0; w < nw; ++w) {
        const PlaneWall& wall = m_state.walls[w];
        const double gap = (p.position[a] - wall.point).dot(wall.normal) - r;
        BoundaryContactState& st = m_state.wall_state[w][a];
        if (gap >= 0.0) {
            if (touched_before) {
                m_state.wall_history[w][a] = ContactHistory{};
                st = BoundaryContactState{};
            }
            continue;
        }
        touching_now = true;
        ContactKinematics kin;
        kin.overlap = -gap;
        kin.normal = wall.normal;
        kin.lever_i = -(r - kin.overlap) * wall.normal;
        kin.angular_velocity_i = p.angular_velocity[a];
        kin.relative_velocity = p.velocity[a] + kin.angular_velocity_i.cross(kin.lever_i) - wall.velocity;
        kin.damping_angular_velocity_i = m_state.angular_velocity_end[a];
        kin.damping_velocity =
            m_state.velocity_end[a] + kin.damping_angular_velocity_i.cross(kin.lever_i) - wall.velocity;
        kin.effective_radius = r;
        kin.effective_mass = p.mass[a];
        kin.rolling_inertia = p.inertia[a] + p.mass[a] * r * r;
        const ContactResponse res =
            law.respond(kin, mt.pair(p.material[a], wall.material), m_state.wall_history[w][a], dt);
        sums.force += res.force;
        sums.torque += res.torque_i;
        sums.energy += res.elastic_energy;
        sums.dissipation += res.dissipation_power;
        sums.power += res.force.dot(wall.velocity);
        st.overlap = kin.overlap;
        st.normal_force = res.normal_force;
        st.force = res.force;
    }
    return touching_now;
}

template <class Law>
[[gnu::always_inline]] inline bool Simulation::hammer_contact(const Law& law, std::size_t a, double dt,
                                                              bool touched_before, BoundarySums& sums) {
    const ParticleStore& p = m_state.particles;
    const double r = p.radius[a];
    const GuidedCylinder& hm = *m_state.hammer;
    BoundaryContactState& st = m_state.hammer_state[a];
    bool touching = false;
    // A sphere more than its radius below the face cannot touch the hammer (most of the lump, and
    // every fragment on the anvil): the closest-point search is skipped, with the same outcome.
    if ((p.position[a] - hm.base_centre).dot(hm.axis) >= -r) {
        const auto cp = closest_point_on_cylinder(hm, p.position[a]);
        if (!cp) {
            // Centre inside the hammer: flagged by check_state() as a blow-up.
            m_flags[a] |= flag_of(ParticleCheck::inside_hammer);
        } else {
            const Vec3 d = p.position[a] - *cp;
            const double dist2 = d.squaredNorm();
            if (dist2 < r * r && dist2 > 0.0) {
                touching = true;
                const double dist = std::sqrt(dist2);
                ContactKinematics kin;
                kin.overlap = r - dist;
                kin.normal = d / dist;
                kin.lever_i = -dist * kin.normal;
                kin.angular_velocity_i = p.angular_velocity[a];
                const Vec3 v_hammer = hm.velocity * hm.axis;
                kin.relative_velocity = p.velocity[a] + kin.angular_velocity_i.cross(kin.lever_i) - v_hammer;
                kin.damping_angular_velocity_i = m_state.angular_velocity_end[a];
                const Vec3 v_hammer_end = (hm.velocity + 0.5 * dt * m_state.hammer_acceleration) * hm.axis;
                kin.damping_velocity = m_state.velocity_end[a] +
                                       kin.damping_angular_velocity_i.cross(kin.lever_i) - v_hammer_end;
                kin.effective_radius = r;
                kin.effective_mass = p.mass[a] * hm.mass / (p.mass[a] + hm.mass);
                kin.rolling_inertia = p.inertia[a] + p.mass[a] * r * r;
                const ContactResponse res = law.respond(kin, m_materials.pair(p.material[a], hm.material),
                                                        m_state.hammer_history[a], dt);
                sums.force += res.force;
                sums.torque += res.torque_i;
                sums.energy += res.elastic_energy;
                sums.dissipation += res.dissipation_power;
                m_state.hammer_axial[a] = -res.force.dot(hm.axis);
                st.overlap = kin.overlap;
                st.normal_force = res.normal_force;
                st.force = res.force;
            }
        }
    }
    if (!touching && touched_before) {
        m_state.hammer_history[a] = ContactHistory{};
        st = BoundaryContactState{};
    }
    return touching;
}

template <class Law>
inline void Simulation::boundary_kernel(const Law& law, std::size_t a, double dt, Vec3& f, Vec3& t,
                                        double& dissipation, double& power_sum) {
    // A particle that touched no boundary at the last evaluation has all-zero entries already;
    // not re-storing them saves ~90 B of memory traffic per wall and particle each step.
    if (!m_state.dust.empty() && m_state.dust[a]) return;  // its entries were zeroed as it turned to dust
    const bool touched_before = m_state.boundary_touching[a] != 0;
    BoundarySums sums{f, t};
    bool touching_now = wall_contacts(law, a, dt, touched_before, sums);
    m_state.hammer_axial[a] = 0.0;
    if (m_state.hammer) touching_now = hammer_contact(law, a, dt, touched_before, sums) || touching_now;
    m_state.boundary_touching[a] = touching_now ? 1 : 0;
    m_state.boundary_energy[a] = sums.energy;
    dissipation += sums.dissipation;
    power_sum += sums.power;
}

template <class Bond>
[[gnu::flatten]] inline bool Simulation::bond_kernel(const Bond& bond, std::size_t k, double dt) {
    BondStore& bs = m_state.bonds;
    const ParticleStore& p = m_state.particles;
    m_bond_failed[k] = BondFailure::none;
    if (!bs.intact[k]) {
        // Zero again, as a batch stores its broken lanes: the bond's pair may have added a contact.
        store_bond(k, Vec3::Zero(), Vec3::Zero(), Vec3::Zero());
        return false;
    }
    const std::uint32_t i = bs.index_a[k];
    const std::uint32_t j = bs.index_b[k];
    const BondParameters& params = bs.params[k];
    const BondMotion<double> m =
        bond_motion(lanes_of<double>(p.position[i]), lanes_of<double>(p.position[j]), p.radius[i],
                    p.radius[j], lanes_of<double>(p.velocity[i]), lanes_of<double>(p.velocity[j]),
                    lanes_of<double>(p.angular_velocity[i]), lanes_of<double>(p.angular_velocity[j]));
    BondKinematics kin;
    kin.normal = vec3_of(m.normal);
    kin.lever_i = vec3_of(m.lever_i);
    kin.lever_j = vec3_of(m.lever_j);
    kin.relative_velocity = vec3_of(m.relative_velocity);
    kin.relative_angular_velocity = vec3_of(m.relative_angular_velocity);
    kin.mean_angular_velocity = vec3_of(m.mean_angular_velocity);
    // The damping inputs are read only by damped bonds. An evaluation at dt = 0 (initialise,
    // refresh_forces) applies no damping (zero damping velocities): each damping force is then applied in
    // two half kicks, which bond_damping_power books in full.
    if (params.damping_ratio > 0.0 && dt > 0.0) {
        // The mid-step velocities, as the increments: the end-of-step estimate v + F_old/m dt/2 that the
        // contacts use halves the damped bond's stable step (its stable ratio is that of 2 zeta).
        kin.damping_velocity = kin.relative_velocity;
        kin.damping_angular_velocity = kin.relative_angular_velocity;
        kin.effective_mass = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
        kin.effective_inertia = p.inertia[i] * p.inertia[j] / (p.inertia[i] + p.inertia[j]);
    }
    BondState state = bs.state(k);
    const BondResponse r = bond.respond(kin, params, state, dt);
    bs.set_state(k, state);
    m_state.bond_sigma[k] = r.tensile_stress;
    m_state.bond_tau[k] = r.shear_stress;
    m_bond_failed[k] = r.failure;
    store_bond(k, r.force, r.torque_i, r.torque_j);  // zero if it fails now
    if (params.damping_ratio > 0.0) {
        m_bond_damping_force[k] = r.damping_force;  // zero if it fails now
        m_bond_damping_moment[k] = r.damping_moment;
    }
    return r.failure != BondFailure::none;
}

}  // namespace ob
