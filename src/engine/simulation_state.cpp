// Simulation's checkpoint API: export and import of the dynamic state (kept apart from the step code).
//
// import_state() first runs initialise() on the imported particles, bonds and boundaries, so that every
// buffer is sized exactly as a fresh run sizes it (whatever buffers the step code gains later), then
// overwrites everything a later step reads with the exported values: the evaluation initialise() made is
// discarded (its forces on the particles, bond states, any bond "break" it would have found with a zero
// step).
#include "engine/simulation.hpp"

#include <stdexcept>
#include <string>

namespace ob {

SimulationState Simulation::export_state() const {
    SimulationState s;
    s.particles = m_particles;
    s.walls = m_walls;
    s.hammer = m_hammer;
    s.bonds = m_bonds;
    s.neighbors = m_neighbors.export_state();
    s.time = m_time;
    s.steps = m_steps;
    s.wall_history = m_wall_history;
    s.wall_state = m_wall_state;
    s.hammer_history = m_hammer_history;
    s.hammer_state = m_hammer_state;
    s.boundary_touching = m_boundary_touching;
    s.boundary_energy = m_boundary_energy;
    s.hammer_axial = m_hammer_axial;
    s.hammer_axial_force = m_hammer_axial_force;
    s.hammer_acceleration = m_hammer_acceleration;
    s.velocity_end = m_velocity_end;
    s.angular_velocity_end = m_angular_velocity_end;
    // The state keeps one force (on the first particle) and two torques per pair and per bond.
    auto split = [](const std::vector<Contribution>& records, std::size_t count, auto first, auto second,
                    std::vector<Vec3>& force, std::vector<Vec3>& torque_i, std::vector<Vec3>& torque_j) {
        force.resize(count);
        torque_i.resize(count);
        torque_j.resize(count);
        for (std::size_t k = 0; k < count; ++k) {
            force[k] = records[first(k)].force;
            torque_i[k] = records[first(k)].torque;
            torque_j[k] = records[second(k)].torque;
        }
    };
    // A pair joined by a bond shares the bond's records (contact + bond): both read the same.
    const auto pair_i = [&](std::size_t k) { return m_pair_i_slot[k]; };
    const auto pair_j = [&](std::size_t k) { return m_pair_j_slot[k]; };
    const auto bond_a = [&](std::size_t k) { return m_bond_a_slot[k]; };
    const auto bond_b = [&](std::size_t k) { return m_bond_b_slot[k]; };
    split(m_records, m_pair_j_slot.size(), pair_i, pair_j, s.pair_force, s.pair_torque_i, s.pair_torque_j);
    split(m_records, m_bond_a_slot.size(), bond_a, bond_b, s.bond_force, s.bond_torque_i, s.bond_torque_j);
    s.pair_overlap = m_pair_overlap;
    s.pair_normal_force = m_pair_normal_force;
    s.pair_energy = m_pair_energy;
    s.bond_sigma = m_bond_sigma;
    s.bond_tau = m_bond_tau;
    s.dissipated_contact = m_dissipated;
    s.dissipated_bond = m_dissipated_bond;
    s.dissipated_local = m_dissipated_local;
    s.bond_released = m_bond_released;
    s.boundary_work = m_boundary_work;
    return s;
}

void Simulation::import_state(SimulationState s) {
    const std::size_t n = s.particles.size();
    const std::size_t nb = s.bonds.size();
    const std::size_t np = s.neighbors.pair_i.size();
    auto require = [](bool ok, const char* what) {
        if (!ok) throw std::invalid_argument(std::string("simulation state: ") + what);
    };
    require(s.walls.size() == m_walls.size(), "another number of walls than the case has");
    require(s.hammer.has_value() == m_hammer.has_value(),
            "a hammer where the case has none, or none where it has one");
    require(s.wall_history.size() == m_walls.size() && s.wall_state.size() == m_walls.size(), "wall arrays");
    for (std::size_t w = 0; w < m_walls.size(); ++w)
        require(s.wall_history[w].size() == n && s.wall_state[w].size() == n, "wall contact arrays");
    const std::size_t nh = s.hammer ? n : 0;
    require(s.hammer_history.size() == nh && s.hammer_state.size() == nh, "hammer contact arrays");
    require(s.boundary_touching.size() == n && s.boundary_energy.size() == n && s.hammer_axial.size() == n &&
                s.velocity_end.size() == n && s.angular_velocity_end.size() == n,
            "per-particle arrays");
    require(s.pair_force.size() == np && s.pair_torque_i.size() == np && s.pair_torque_j.size() == np &&
                s.pair_overlap.size() == np && s.pair_normal_force.size() == np && s.pair_energy.size() == np,
            "per-pair arrays");
    require(s.bond_force.size() == nb && s.bond_torque_i.size() == nb && s.bond_torque_j.size() == nb &&
                s.bond_sigma.size() == nb && s.bond_tau.size() == nb,
            "per-bond arrays");
    require(s.neighbors.position_at_build.size() == n || !s.neighbors.built,
            "neighbour list of another store");
    for (const ExternalLoad& l : m_loads) require(l.particle < n, "an external load on a missing particle");

    // Copies go in: initialise() evaluates forces (and bond states) at a zero step, which must not stay.
    m_particles = s.particles;
    m_walls = std::move(s.walls);
    m_hammer = std::move(s.hammer);
    m_bonds = s.bonds;
    initialise();

    m_particles = std::move(s.particles);
    m_bonds = std::move(s.bonds);
    m_bonds.index(m_particles);
    m_split_key = {};  // new bonds: recompute the splits
    m_neighbors.import_state(std::move(s.neighbors));
    m_time = s.time;
    m_steps = s.steps;
    m_wall_history = std::move(s.wall_history);
    m_wall_state = std::move(s.wall_state);
    m_hammer_history = std::move(s.hammer_history);
    m_hammer_state = std::move(s.hammer_state);
    m_boundary_touching = std::move(s.boundary_touching);
    m_boundary_energy = std::move(s.boundary_energy);
    m_hammer_axial = std::move(s.hammer_axial);
    m_hammer_axial_force = s.hammer_axial_force;
    m_hammer_acceleration = s.hammer_acceleration;
    m_velocity_end = std::move(s.velocity_end);
    m_angular_velocity_end = std::move(s.angular_velocity_end);
    layout_bond_slots();
    layout_records();
    for (std::size_t k = 0; k < np; ++k)
        store_pair(k, s.pair_force[k], s.pair_torque_i[k], s.pair_torque_j[k]);
    // Every pair is evaluated (and a separated one re-zeroed) at the next step, as after a list build: the
    // same bits as the uninterrupted run, whose inactive pairs hold zeros and zero histories.
    m_pair_active.assign(np, 1);
    m_pair_list_build = m_neighbors.builds();
    m_pair_overlap = std::move(s.pair_overlap);
    m_pair_normal_force = std::move(s.pair_normal_force);
    m_pair_energy = std::move(s.pair_energy);
    for (std::size_t k = 0; k < nb; ++k)
        store_bond(k, s.bond_force[k], s.bond_torque_i[k], s.bond_torque_j[k]);
    m_bond_sigma = std::move(s.bond_sigma);
    m_bond_tau = std::move(s.bond_tau);
    m_bond_failed.assign(nb, BondFailure::none);
    m_bond_failures = 0;
    m_dissipated = s.dissipated_contact;
    m_dissipated_bond = s.dissipated_bond;
    m_dissipated_local = s.dissipated_local;
    m_bond_released = s.bond_released;
    m_boundary_work = s.boundary_work;
    m_flags.assign(n, 0);
}

}  // namespace ob
