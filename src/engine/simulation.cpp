#include "engine/simulation.hpp"

#include "core/reduce.hpp"

#include <omp.h>

#include <cmath>
#include <stdexcept>

namespace ob {

Simulation::Simulation(ParticleStore particles, MaterialTable materials, SimulationSettings settings)
    : m_materials(std::move(materials)), m_settings(settings),
      m_neighbors(NeighborSettings{settings.neighbor.skin, settings.threads}) {
    m_state.particles = std::move(particles);
    if (!(m_settings.dt > 0.0)) throw std::invalid_argument("Simulation: time step must be positive");
}

void Simulation::add_wall(const PlaneWall& wall) {
    PlaneWall w = wall;
    w.normal.normalize();
    m_state.walls.push_back(w);
    m_initialised = false;
}

void Simulation::set_bonds(BondStore bonds) {
    m_state.bonds = std::move(bonds);
    m_initialised = false;
}

void Simulation::add_external_load(const ExternalLoad& load) {
    m_loads.push_back(load);
    m_initialised = false;
}

void Simulation::set_hammer(const GuidedCylinder& hammer) {
    GuidedCylinder h = hammer;
    h.axis.normalize();
    m_state.hammer = h;
    m_initialised = false;
}

void Simulation::initialise() {
    const std::size_t n = m_state.particles.size();
    // The lanes gather particle fields with signed 32-bit indices (3 per Vec3: gather_lanes).
    if (n > std::size_t{INT32_MAX} / 3)
        throw std::invalid_argument("Simulation: more than 715 million particles (the engine's index limit)");
    m_state.wall_history.assign(m_state.walls.size(), std::vector<ContactHistory>(n));
    m_state.wall_state.assign(m_state.walls.size(), std::vector<BoundaryContactState>(n));
    m_state.hammer_history.assign(m_state.hammer ? n : 0, ContactHistory{});
    m_state.hammer_state.assign(m_state.hammer ? n : 0, BoundaryContactState{});
    m_state.boundary_touching.assign(n, 0);
    m_state.velocity_end = m_state.particles.velocity;
    m_state.angular_velocity_end = m_state.particles.angular_velocity;
    m_state.boundary_energy.assign(n, 0.0);
    m_state.hammer_axial.assign(n, 0.0);
    m_flags.assign(n, 0);
    m_local_power.assign(n, 0.0);
    m_state.bonds.index(m_state.particles);
    const std::size_t nb = m_state.bonds.size();
    layout_bond_slots();
    m_state.bond_sigma.assign(nb, 0.0);
    m_state.bond_tau.assign(nb, 0.0);
    m_bond_failed.assign(nb, BondFailure::none);
    m_bond_failures = 0;
    m_bond_damped = false;
    for (const BondParameters& q : m_state.bonds.params)
        m_bond_damped = m_bond_damped || q.damping_ratio > 0.0;
    m_plastic_contacts = false;
    for (std::size_t a = 0; a < m_materials.size(); ++a)
        for (std::size_t b = 0; b < m_materials.size(); ++b)
            m_plastic_contacts =
                m_plastic_contacts ||
                m_materials.pair(static_cast<MaterialIndex>(a), static_cast<MaterialIndex>(b))
                        .yield_pressure > 0.0;
    for (const ExternalLoad& l : m_loads)
        if (l.particle >= n) throw std::invalid_argument("Simulation: external load on a missing particle");
    if (!m_state.crushing_force.empty() && m_state.crushing_force.size() != n)
        throw std::invalid_argument("Simulation: the crushing forces do not fit the particles");
    m_neighbors.build(m_state.particles, m_state.dust);
    m_initialised = true;
    compute_forces(0.0, false);  // evaluate at t = 0 without advancing any contact history
    check_state();
}

void Simulation::refresh_forces() {
    if (!m_initialised) {
        initialise();
        return;
    }
    if (m_neighbors.needs_rebuild(m_state.particles)) m_neighbors.build(m_state.particles, m_state.dust);
    m_state.velocity_end = m_state.particles.velocity;
    m_state.angular_velocity_end = m_state.particles.angular_velocity;
    compute_forces(0.0, false);
}

void Simulation::run_steps(std::uint64_t n) {
    for (std::uint64_t k = 0; k < n; ++k) step();
}

namespace {

double sum_in_order(const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return s;
}

}  // namespace

void Simulation::set_dt(double dt) {
    if (!(dt > 0.0)) throw std::invalid_argument("Simulation: time step must be positive");
    m_settings.dt = dt;
}

void Simulation::step() {
    if (!m_initialised) initialise();
    const double step_start = omp_get_wtime();
    m_step_team_seconds = 0.0;
    const double dt = m_settings.dt;
    // The second half kick, the per-particle checks too, run inside the force pass unless external loads or
    // local damping edit the forces after it.
    const bool fused = m_loads.empty() && !(m_settings.local_damping > 0.0);

    // Boundaries: the hammer's first half kick; walls and hammer drift (the first pass does not read them).
    move_boundaries(dt);
    // Particles' half kick and drift, then forces in the same team when the list still holds.
    const bool listed = m_neighbors.built_for(m_state.particles.size());
    if (drift_and_forces(dt, fused, listed)) {
        finish_forces(dt);
    } else {
        rebuild_neighbors();
        compute_forces(dt, fused);
    }
    if (!fused) kick_particles();
    if (m_state.hammer)
        m_state.hammer->kick(0.5 * dt, m_state.hammer_acceleration);  // the hammer's second half kick
    m_state.time += dt;
    ++m_state.steps;

    book_ledger(dt);
    book_timing(step_start);
    // The pass flagged NaN/Inf, domain exits and runaway overlaps; check_state() finds and reports them.
    if (!fused || m_pass_flags != 0 || m_pass_worst_pair < m_neighbors.size() ||
        (m_state.hammer && !std::isfinite(m_state.hammer->velocity)))
        check_state();
    if (!m_state.crushing_force.empty()) crush_particles();
}

void Simulation::move_boundaries(double dt) {
    if (m_state.hammer) m_state.hammer->kick(0.5 * dt, m_state.hammer_acceleration);
    for (PlaneWall& w : m_state.walls) w.drift(dt);
    if (m_state.hammer) m_state.hammer->drift(dt);
}

void Simulation::rebuild_neighbors() {
    const double build_start = omp_get_wtime();
    m_neighbors.build(m_state.particles, m_state.dust);
    m_timing.neighbor_build += omp_get_wtime() - build_start;
    ++m_timing.neighbor_builds;
}

void Simulation::book_ledger(double dt) {
    // Dissipation and boundary work over the step (fixed-order sums of the pass's block sums).
    m_state.dissipated_contact +=
        (sum_in_order(m_pair_dissipation_blocks) + sum_in_order(m_boundary_dissipation_blocks)) * dt;
    m_state.boundary_work += sum_in_order(m_boundary_power_blocks) * dt;
    if (m_bond_damped) m_state.dissipated_bond += dt * bond_damping_power();
    if (m_settings.local_damping > 0.0)
        m_state.dissipated_local +=
            dt * deterministic_sum(
                     m_local_power.size(), m_settings.threads, 0.0,
                     [&](std::size_t k) { return m_local_power[k]; }, m_reduce_scratch);
    // Work of the external loads over the step (force times the step's mean velocity).
    for (const ExternalLoad& l : m_loads) {
        const std::size_t k = m_state.particles.index_of(l.particle);
        m_state.boundary_work += dt * (l.force.dot(m_state.particles.velocity[k]) +
                                       l.torque.dot(m_state.particles.angular_velocity[k]));
    }
}

void Simulation::book_timing(double step_start) {
    // The work shares follow the parts' measured times; the step's time: per part its passes, and the teams'.
    const std::size_t parts = m_particle_split.size() - 1;
    if (parts > 1) {
        m_part_seconds.resize(parts);
        for (std::size_t t = 0; t < parts; ++t) m_part_seconds[t] = m_part_busy[t].force;
        m_force_shares.record(m_part_seconds);
        for (std::size_t t = 0; t < parts; ++t)
            m_part_seconds[t] = m_part_busy[t].first_pass + m_part_busy[t].gather;
        m_particle_shares.record(m_part_seconds);
    }
    m_timing.parts.resize(parts);
    for (std::size_t t = 0; t < parts; ++t) {
        StepTiming::Part& tp = m_timing.parts[t];
        tp.first_pass += m_part_busy[t].first_pass;
        tp.pairs_bonds += m_part_busy[t].force;
        tp.gather += m_part_busy[t].gather;
    }
    m_timing.teams += m_step_team_seconds;
    ++m_timing.steps;
    m_timing.wall += omp_get_wtime() - step_start;
}

bool Simulation::drift_and_forces(double dt, bool kick, bool listed) {
    return m_settings.force_backend == ForceBackend::reference ? reference_drift_and_forces(dt, kick, listed)
                                                               : batched_drift_and_forces(dt, kick, listed);
}

void Simulation::force_pass(double dt, bool kick) {
    if (m_settings.force_backend == ForceBackend::reference)
        reference_force_pass(dt, kick);
    else
        batched_force_pass(dt, kick);
}

void Simulation::compute_forces(double history_dt, bool kick) {
    force_pass(history_dt, kick);
    finish_forces(history_dt);
}

Vec3 Simulation::bond_force(std::size_t k) const {
    // The kernels' F_n n + F_t (the state's normal is the one they used).
    if (!m_state.bonds.intact[k]) return Vec3::Zero();
    const BondState s = m_state.bonds.state(k);
    return s.normal_force * s.normal + s.shear_force;
}

void Simulation::contact_and_kinetic_energy(EnergyLedger& e) const {
    const ParticleStore& p = m_state.particles;
    const int th = m_settings.threads;
    e.kinetic_translational = deterministic_sum(
        p.size(), th, 0.0, [&](std::size_t k) { return 0.5 * p.mass[k] * p.velocity[k].squaredNorm(); });
    e.kinetic_rotational = deterministic_sum(p.size(), th, 0.0, [&](std::size_t k) {
        return 0.5 * p.inertia[k] * p.angular_velocity[k].squaredNorm();
    });
    e.contact_elastic = deterministic_sum(m_state.pair_energy.size(), th, 0.0,
                                          [&](std::size_t k) { return m_state.pair_energy[k]; }) +
                        deterministic_sum(m_state.boundary_energy.size(), th, 0.0,
                                          [&](std::size_t k) { return m_state.boundary_energy[k]; });
}

EnergyLedger Simulation::energy() const {
    const ParticleStore& p = m_state.particles;
    const int th = m_settings.threads;
    const Vec3 g = m_settings.gravity;
    EnergyLedger e;
    contact_and_kinetic_energy(e);
    e.gravitational = deterministic_sum(p.size(), th, 0.0,
                                        [&](std::size_t k) { return -p.mass[k] * g.dot(p.position[k]); });
    if (m_state.hammer) {
        e.hammer_kinetic = 0.5 * m_state.hammer->mass * m_state.hammer->velocity * m_state.hammer->velocity;
        e.gravitational += -m_state.hammer->mass * g.dot(m_state.hammer->base_centre);
    }
    // Strain energy of the intact bonds, from their state (the same value respond() reports).
    const BondStore& bs = m_state.bonds;
    if (m_initialised)
        std::visit(
            [&](const auto& bond) {
                e.bond_elastic = deterministic_sum(bs.size(), th, 0.0, [&](std::size_t k) {
                    return bs.intact[k] ? bond.strain_energy(bs.params[k], bs.state(k)) : 0.0;
                });
            },
            m_settings.bond);
    e.dissipated_contact = m_state.dissipated_contact;
    e.dissipated_bond = m_state.dissipated_bond;
    e.dissipated_local = m_state.dissipated_local;
    e.bond_energy_released = m_state.bond_released;
    e.boundary_work = m_state.boundary_work;
    e.crushed_energy = m_state.crushed_energy;
    return e;
}

}  // namespace ob
