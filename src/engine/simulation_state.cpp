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
    static_cast<DynamicState&>(s) = m_state;
    s.neighbors = m_neighbors.export_state();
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
    return s;
}

void Simulation::import_state(SimulationState s) {
    const std::size_t n = s.particles.size();
    const std::size_t nb = s.bonds.size();
    const std::size_t np = s.neighbors.pair_i.size();
    auto require = [](bool ok, const char* what) {
        if (!ok) throw std::invalid_argument(std::string("simulation state: ") + what);
    };
    require(s.walls.size() == m_state.walls.size(), "another number of walls than the case has");
    require(s.hammer.has_value() == m_state.hammer.has_value(),
            "a hammer where the case has none, or none where it has one");
    require(s.wall_history.size() == m_state.walls.size() && s.wall_state.size() == m_state.walls.size(),
            "wall arrays");
    for (std::size_t w = 0; w < m_state.walls.size(); ++w)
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
    m_state.particles = s.particles;
    m_state.walls = s.walls;
    m_state.hammer = s.hammer;
    m_state.bonds = s.bonds;
    initialise();

    // Then the whole state, the neighbour list and the records.
    m_neighbors.import_state(std::move(s.neighbors));
    m_state = std::move(static_cast<DynamicState&>(s));  // s keeps its per-pair and per-bond results
    m_state.bonds.index(m_state.particles);
    m_split_key = {};  // new bonds: recompute the splits
    layout_bond_slots();
    layout_records();
    for (std::size_t k = 0; k < np; ++k)
        store_pair(k, s.pair_force[k], s.pair_torque_i[k], s.pair_torque_j[k]);
    // Every pair is evaluated (and a separated one re-zeroed) at the next step, as after a list build: the
    // same bits as the uninterrupted run, whose inactive pairs hold zeros and zero histories.
    m_pair_active.assign(np, 1);
    m_pair_list_build = m_neighbors.builds();
    for (std::size_t k = 0; k < nb; ++k)
        store_bond(k, s.bond_force[k], s.bond_torque_i[k], s.bond_torque_j[k]);
    m_bond_failed.assign(nb, BondFailure::none);
    m_bond_failures = 0;
    m_flags.assign(n, 0);
}

}  // namespace ob
