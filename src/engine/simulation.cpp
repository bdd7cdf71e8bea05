#include "engine/simulation.hpp"

#include "core/error.hpp"
#include "core/lanes.hpp"
#include "core/reduce.hpp"
#include "integrate/rotation.hpp"

#include <omp.h>

#include <atomic>
#include <cmath>
#include <sstream>
#include <type_traits>

namespace ob {

Simulation::Simulation(ParticleStore particles, MaterialTable materials, SimulationSettings settings)
    : m_particles(std::move(particles)), m_materials(std::move(materials)), m_settings(settings),
      m_neighbors(NeighborSettings{settings.neighbor.skin, settings.threads}) {
    if (!(m_settings.dt > 0.0)) throw std::invalid_argument("Simulation: time step must be positive");
}

void Simulation::add_wall(const PlaneWall& wall) {
    PlaneWall w = wall;
    w.normal.normalize();
    m_walls.push_back(w);
    m_initialised = false;
}

void Simulation::set_bonds(BondStore bonds) {
    m_bonds = std::move(bonds);
    m_initialised = false;
}

void Simulation::add_external_load(const ExternalLoad& load) {
    m_loads.push_back(load);
    m_initialised = false;
}

void Simulation::set_hammer(const GuidedCylinder& hammer) {
    GuidedCylinder h = hammer;
    h.axis.normalize();
    m_hammer = h;
    m_initialised = false;
}

void Simulation::initialise() {
    const std::size_t n = m_particles.size();
    // The lanes gather particle fields with signed 32-bit indices (3 per Vec3: gather_lanes).
    if (n > std::size_t{INT32_MAX} / 3)
        throw std::invalid_argument("Simulation: more than 715 million particles (the engine's index limit)");
    m_wall_history.assign(m_walls.size(), std::vector<ContactHistory>(n));
    m_wall_state.assign(m_walls.size(), std::vector<BoundaryContactState>(n));
    m_hammer_history.assign(m_hammer ? n : 0, ContactHistory{});
    m_hammer_state.assign(m_hammer ? n : 0, BoundaryContactState{});
    m_boundary_touching.assign(n, 0);
    m_velocity_end = m_particles.velocity;
    m_angular_velocity_end = m_particles.angular_velocity;
    m_boundary_energy.assign(n, 0.0);
    m_hammer_axial.assign(n, 0.0);
    m_flags.assign(n, 0);
    m_local_power.assign(n, 0.0);
    m_bonds.index(m_particles);
    const std::size_t nb = m_bonds.size();
    layout_bond_slots();
    m_bond_sigma.assign(nb, 0.0);
    m_bond_tau.assign(nb, 0.0);
    m_bond_failed.assign(nb, BondFailure::none);
    m_bond_failures = 0;
    m_bond_damped = false;
    for (const BondParameters& q : m_bonds.params) m_bond_damped = m_bond_damped || q.damping_ratio > 0.0;
    m_plastic_contacts = false;
    for (std::size_t a = 0; a < m_materials.size(); ++a)
        for (std::size_t b = 0; b < m_materials.size(); ++b)
            m_plastic_contacts = m_plastic_contacts ||
                                 m_materials.pair(static_cast<MaterialIndex>(a), static_cast<MaterialIndex>(b)).yield_pressure > 0.0;
    for (const ExternalLoad& l : m_loads)
        if (l.particle >= n) throw std::invalid_argument("Simulation: external load on a missing particle");
    m_neighbors.build(m_particles);
    m_initialised = true;
    compute_forces(0.0, false);  // evaluate at t = 0 without advancing any contact history
    check_state();
}

void Simulation::refresh_forces() {
    if (!m_initialised) {
        initialise();
        return;
    }
    if (m_neighbors.needs_rebuild(m_particles)) m_neighbors.build(m_particles);
    m_velocity_end = m_particles.velocity;
    m_angular_velocity_end = m_particles.angular_velocity;
    compute_forces(0.0, false);
}

void Simulation::run_steps(std::uint64_t n) {
    for (std::uint64_t k = 0; k < n; ++k) step();
}

namespace {

// The force pass works in fixed blocks of this many items (pairs, bonds, particles). Each block's share of
// a ledger sum is formed in index order by the thread that owns the block, and the blocks are then added
// in block order, so the sums do not depend on the thread count.
constexpr std::size_t step_block = 256;
// The pair and bond batches evaluate this many items at once, one per lane (core/lanes.hpp). Four lanes,
// not eight: on the AVX-512 Xeon the project measures on, eight lanes made every kernel slower by about the
// same, as when the core lowers its clock for 512-bit work (docs/performance.md).
using Lanes = F64x4;
constexpr int batch_lanes = lane_count;
// Particle blocks are smaller: the first pass and the gather are split between threads at their boundaries,
// and at a few thousand particles 256 would move a thread's share in steps of several per cent.
constexpr std::size_t particle_block = 64;

std::size_t blocks_of(std::size_t n) { return (n + step_block - 1) / step_block; }
std::size_t particle_blocks_of(std::size_t n) { return (n + particle_block - 1) / particle_block; }
// The first pass and the gather request the lines they will write this many particles ahead, for writing:
// at a thread's range boundary the other core has just read them (a cache line took about 250 ns to move
// between the cores of the VM measured), and a plain store would wait for it. Measured faster on 2 threads
// and no slower on 1 (docs/performance.md).
constexpr std::size_t prefetch_ahead = 8;

// The bond loop requests the particle lines of the bonds this many ahead (two groups of four): a bond is
// stored by its lower end, so its other end is near in space but not next in memory. Measured faster on
// the bonded case; 16 ahead was no better (docs/performance.md).
constexpr std::size_t bond_prefetch_ahead = 8;
// The sum requests the records this far ahead of the one it adds: the hardware prefetchers stop at every
// 4 KiB page of the stream. Nearer (1.9 KiB) or farther (4.7 KiB) measured no better (docs/performance.md).
constexpr std::uintptr_t record_prefetch_bytes = 3072;

// The pair batches request the records of the next batch's pairs (this many ahead): a bonded pair's were
// just written by the bond pass. Measured faster on the bonded case; two batches ahead gained nothing
// (docs/performance.md).
constexpr std::size_t record_ahead_pairs = 4;

double sum_in_order(const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return s;
}

}  // namespace

void Simulation::prepare_splits() {
    const ParticleStore& p = m_particles;
    const VerletList& nl = m_neighbors;
    const BondStore& bs = m_bonds;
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
    balanced_split(pair_blocks, m_force_shares.shares(), [&](std::size_t b) {
        return static_cast<double>(std::min(np, (b + 1) * step_block) - b * step_block) + 4.0 * m_pair_block_touching[b];
    }, m_pair_split);
    m_bond_block_intact.assign(bond_blocks, 0);
    for (std::size_t k = 0; k < nb; ++k) m_bond_block_intact[k / step_block] += bs.intact[k] ? 1 : 0;
    balanced_split(bond_blocks, m_force_shares.shares(), [&](std::size_t b) {
        return static_cast<double>(std::min(nb, (b + 1) * step_block) - b * step_block) + 4.0 * m_bond_block_intact[b];
    }, m_bond_split);
    const bool listed = nl.i_begin.size() == n + 1 && nl.j_begin.size() == n + 1;
    const bool bonded = nb > 0 && bs.a_begin.size() == n + 1 && bs.b_begin.size() == n + 1;
    balanced_split(particle_blocks_of(n), m_particle_shares.shares(), [&](std::size_t b) {
        const std::size_t a0 = b * particle_block, a1 = std::min(n, (b + 1) * particle_block);
        double c = 4.0 * static_cast<double>(a1 - a0);
        if (listed) c += (nl.i_begin[a1] - nl.i_begin[a0]) + (nl.j_begin[a1] - nl.j_begin[a0]);
        if (bonded) c += (bs.a_begin[a1] - bs.a_begin[a0]) + (bs.b_begin[a1] - bs.b_begin[a0]);
        return c;
    }, m_particle_split);
}

void Simulation::set_dt(double dt) {
    if (!(dt > 0.0)) throw std::invalid_argument("Simulation: time step must be positive");
    m_settings.dt = dt;
}

void Simulation::step() {
    if (!m_initialised) initialise();
    const double step_start = omp_get_wtime();
    m_step_team_seconds = 0.0;
    const double dt = m_settings.dt;
    const double h = 0.5 * dt;
    ParticleStore& p = m_particles;
    const std::size_t n = p.size();
    VerletList& nl = m_neighbors;

    // 1-3. Half kick, drift, the end-of-step velocity estimate v + F_old/m dt/2 for the viscous terms, and
    // the neighbour list's displacement test, in one pass over the particles; the walls and the hammer move
    // first (nothing in that pass reads them).
    if (m_hammer) m_hammer->velocity += h * m_hammer_acceleration;
    for (auto& w : m_walls) w.point += dt * w.velocity;
    if (m_hammer) m_hammer->base_centre += (dt * m_hammer->velocity) * m_hammer->axis;

    // 4-6. Forces, and in the same pass (when no external load or local damping edits the forces
    // afterwards) the second half kick and the per-particle checks. When the list needs no rebuild the
    // force pass runs in the first pass's team.
    const bool fused = m_loads.empty() && !(m_settings.local_damping > 0.0);
    const bool listed = nl.built_for(n);
    bool forces_done = false;
    std::visit([&](const auto& law) { forces_done = drift_and_force_pass(law, dt, fused, listed); }, m_settings.contact);
    if (forces_done) {
        finish_forces(dt);
    } else {
        const double build_start = omp_get_wtime();
        nl.build(p);
        m_timing.neighbor_build += omp_get_wtime() - build_start;
        ++m_timing.neighbor_builds;
        compute_forces(dt, fused);
    }
    if (!fused) kick_particles();
    if (m_hammer) m_hammer->velocity += h * m_hammer_acceleration;
    m_time += dt;
    ++m_steps;

    // 7. Dissipation and boundary work over the step (fixed-order sums of the pass's block sums).
    m_dissipated += (sum_in_order(m_pair_dissipation_blocks) + sum_in_order(m_boundary_dissipation_blocks)) * dt;
    m_boundary_work += sum_in_order(m_boundary_power_blocks) * dt;
    if (m_bond_damped) m_dissipated_bond += dt * bond_damping_power();
    if (m_settings.local_damping > 0.0)
        m_dissipated_local +=
            dt * deterministic_sum(m_local_power.size(), m_settings.threads, 0.0, [&](std::size_t k) { return m_local_power[k]; }, m_reduce_scratch);
    // Work of the external loads over the step (force times the step's mean velocity).
    for (const ExternalLoad& l : m_loads) {
        const std::size_t k = m_particles.index_of(l.particle);
        m_boundary_work += dt * (l.force.dot(m_particles.velocity[k]) + l.torque.dot(m_particles.angular_velocity[k]));
    }
    const std::size_t parts = m_particle_split.size() - 1;
    if (parts > 1) {
        m_part_seconds.resize(parts);
        for (std::size_t t = 0; t < parts; ++t) m_part_seconds[t] = m_part_busy[t].force;
        m_force_shares.record(m_part_seconds);
        for (std::size_t t = 0; t < parts; ++t)
            m_part_seconds[t] = m_part_busy[t].first_pass + m_part_busy[t].gather;
        m_particle_shares.record(m_part_seconds);
    }
    // The step's time: per part its passes, and the teams' time.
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
    // The pass flagged NaN/Inf, domain exits and runaway overlaps; check_state() finds and reports them.
    if (!fused || m_pass_flags != 0 || m_pass_worst_pair < nl.size() || (m_hammer && !std::isfinite(m_hammer->velocity)))
        check_state();
}

bool Simulation::drift_part(std::size_t part, double dt, const Vec3* x_build, double limit2, const double* limits2) {
    ParticleStore& p = m_particles;
    const std::size_t n = p.size();
    const double h = 0.5 * dt;
    const std::vector<std::size_t>& part_blocks = m_particle_split;
    const double start = omp_get_wtime();
    bool moved = false;
    for (std::size_t b = part_blocks[part]; b < part_blocks[part + 1]; ++b) {
        const std::size_t k0 = b * particle_block;
        const std::size_t k1 = std::min(n, k0 + particle_block);
        for (std::size_t k = k0; k < k1; ++k) {
            if (k + prefetch_ahead < n) {
                const std::size_t f = k + prefetch_ahead;
                __builtin_prefetch(&p.position[f], 1);
                __builtin_prefetch(&p.velocity[f], 1);
                __builtin_prefetch(&p.angular_velocity[f], 1);
                __builtin_prefetch(&m_velocity_end[f], 1);
                __builtin_prefetch(&m_angular_velocity_end[f], 1);
                __builtin_prefetch(&p.orientation[f], 1);
            }
            const std::uint8_t lock = p.dof_lock[k];
            const Vec3 dv = (h * p.inv_mass[k]) * p.force[k];
            const Vec3 dw = (h * p.inv_inertia[k]) * p.torque[k];
            Vec3 v = p.velocity[k];
            Vec3 w = p.angular_velocity[k];
            if (!(lock & dof_lock_translation)) v += dv;
            if (!(lock & dof_lock_rotation)) w += dw;
            p.velocity[k] = v;
            p.angular_velocity[k] = w;
            p.position[k] += dt * v;  // locked particles move at their prescribed velocity
            m_velocity_end[k] = (lock & dof_lock_translation) ? v : Vec3(v + dv);
            m_angular_velocity_end[k] = (lock & dof_lock_rotation) ? w : Vec3(w + dw);
            if (x_build && (p.position[k] - x_build[k]).squaredNorm() > (limits2 ? limits2[k] : limit2)) moved = true;
        }
        // The orientations by the new spin, four at a time (its series is one long dependency chain per
        // particle); each lane is computed alone, so a particle's bits do not depend on its batch.
        for (std::size_t k = k0; k < k1; k += lane_count) rotate_four(k, std::min<std::size_t>(lane_count, k1 - k), dt);
    }
    m_part_busy[part].first_pass = omp_get_wtime() - start;
    return moved;
}

template <class Law>
bool Simulation::drift_and_force_pass(const Law& law, double dt, bool kick, bool listed) {
    VerletList& nl = m_neighbors;
    const Vec3* x_build = listed ? nl.position_at_build().data() : nullptr;
    const double limit2 = nl.rebuild_limit2();
    const double* limits2 = nl.rebuild_limits2();
    // The force pass's arrays and ranges for the current list: if the list is rebuilt below, the pass runs
    // again on its own and prepares again. The first pass runs on the gather's split (WorkShares), so each
    // thread moves the particles it kicked, still in its cache.
    prepare_force_pass();
    const std::size_t parts = m_particle_split.size() - 1;
    std::atomic<int> moved{0};
    PassTotals totals{m_neighbors.size(), 0, 0};
    const double team_start = omp_get_wtime();
#pragma omp parallel num_threads(m_settings.threads)
    {
        const auto t0 = static_cast<std::size_t>(omp_get_thread_num());
        const auto nt = static_cast<std::size_t>(omp_get_num_threads());
        bool my_moved = false;
        for (std::size_t part = t0; part < parts; part += nt) my_moved = drift_part(part, dt, x_build, limit2, limits2) || my_moved;
        if (my_moved) moved.fetch_or(1, std::memory_order_relaxed);
        if (listed) {
            // Every thread sees the same flag after the barrier, so the whole team takes the same branch.
#pragma omp barrier
            if (moved.load(std::memory_order_relaxed) == 0) force_pass_team(law, dt, kick, totals);
        }
    }
    m_step_team_seconds += omp_get_wtime() - team_start;
    if (!listed || moved.load(std::memory_order_relaxed) != 0) return false;
    store_pass_totals(totals);
    return true;
}

void Simulation::rotate_four(std::size_t k, std::size_t count, double dt) {
    ParticleStore& p = m_particles;
    // Lanes past `count` repeat the last particle and are not stored.
    std::size_t at[lane_count];
    for (std::size_t l = 0; l < lane_count; ++l) at[l] = k + std::min(l, count - 1);
    const Quat* q = p.orientation.data();
    const Vec3* w = p.angular_velocity.data();
    const QuatLanes<F64x4> q4{F64x4{q[at[0]].w(), q[at[1]].w(), q[at[2]].w(), q[at[3]].w()},
                              F64x4{q[at[0]].x(), q[at[1]].x(), q[at[2]].x(), q[at[3]].x()},
                              F64x4{q[at[0]].y(), q[at[1]].y(), q[at[2]].y(), q[at[3]].y()},
                              F64x4{q[at[0]].z(), q[at[1]].z(), q[at[2]].z(), q[at[3]].z()}};
    const V3<F64x4> w4{F64x4{w[at[0]].x(), w[at[1]].x(), w[at[2]].x(), w[at[3]].x()},
                       F64x4{w[at[0]].y(), w[at[1]].y(), w[at[2]].y(), w[at[3]].y()},
                       F64x4{w[at[0]].z(), w[at[1]].z(), w[at[2]].z(), w[at[3]].z()}};
    const QuatLanes<F64x4> r = rotate_orientation(q4, w4, dt);
    for (std::size_t l = 0; l < count; ++l) p.orientation[k + l] = Quat(r.w[l], r.x[l], r.y[l], r.z[l]);
}

void Simulation::kick_particles() {
    const double h = 0.5 * m_settings.dt;
    ParticleStore& p = m_particles;
    const std::size_t n = p.size();
#pragma omp parallel for schedule(static) num_threads(m_settings.threads)
    for (std::size_t k = 0; k < n; ++k) {
        if (!(p.dof_lock[k] & dof_lock_translation)) p.velocity[k] += (h * p.inv_mass[k]) * p.force[k];
        if (!(p.dof_lock[k] & dof_lock_rotation)) p.angular_velocity[k] += (h * p.inv_inertia[k]) * p.torque[k];
    }
}

void Simulation::compute_forces(double history_dt, bool kick) {
    std::visit([&](const auto& law) { force_pass(law, history_dt, kick); }, m_settings.contact);
    finish_forces(history_dt);
}

void Simulation::finish_forces(double history_dt) {
    if (m_bond_failures > 0) process_bond_breaks(history_dt);

    ParticleStore& p = m_particles;
    for (const ExternalLoad& l : m_loads) {
        const std::size_t k = p.index_of(l.particle);
        p.force[k] += l.force;
        p.torque[k] += l.torque;
    }
    if (m_settings.local_damping > 0.0) apply_local_damping();

    if (m_hammer) {
        const Vec3 g = m_settings.gravity;
        m_hammer_axial_force = deterministic_sum(p.size(), m_settings.threads, 0.0,
                                                 [&](std::size_t k) { return m_hammer_axial[k]; }, m_reduce_scratch);
        m_hammer_acceleration = m_hammer_axial_force / m_hammer->mass + g.dot(m_hammer->axis);
    }
}

template <class Law>
void Simulation::force_pass(const Law& law, double dt, bool kick) {
    prepare_force_pass();
    PassTotals totals{m_neighbors.size(), 0, 0};
    const double team_start = omp_get_wtime();
#pragma omp parallel num_threads(m_settings.threads)
    force_pass_team(law, dt, kick, totals);
    m_step_team_seconds += omp_get_wtime() - team_start;
    store_pass_totals(totals);
}

void Simulation::store_pass_totals(const PassTotals& totals) {
    m_pass_worst_pair = totals.worst_pair;
    m_bond_failures = static_cast<std::size_t>(totals.failures);
    m_pass_flags = totals.flags;
}

void Simulation::prepare_force_pass() {
    const std::size_t n = m_particles.size();
    const std::size_t np = m_neighbors.size();
    const std::size_t nb = m_bonds.size();
    if (m_pair_list_build != m_neighbors.builds() || m_pair_j_slot.size() != np || m_records_stale) {
        // A new list (or new bonds): entries belong to other pairs now. The records are laid out again, all
        // zero; every pair is evaluated once (active), which writes all its results (a pair apart is zeroed),
        // so the other per-pair arrays need no zeroing here.
        layout_records();
        m_pair_overlap.resize(np);
        m_pair_normal_force.resize(np);
        m_pair_energy.resize(np);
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
    const BondStore& bs = m_bonds;
    const std::size_t n = m_particles.size();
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
    const BondStore& bs = m_bonds;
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

template <class Law>
void Simulation::force_pass_team(const Law& law, double dt, bool kick, PassTotals& totals) {
    ParticleStore& p = m_particles;
    const VerletList& nl = m_neighbors;
    const BondStore& bs = m_bonds;
    const std::size_t n = p.size();
    const std::size_t np = nl.size();
    const std::size_t nb = bs.size();
    const double h = 0.5 * m_settings.dt;
    const Vec3 g = m_settings.gravity;
    const Vec3 lo = m_settings.domain_lo;
    const Vec3 hi = m_settings.domain_hi;
    const bool batch_bonds = m_settings.batch_bonds;
    const std::size_t parts = m_particle_split.size() - 1;
    const std::vector<std::size_t>& part_blocks = m_particle_split;
    // Thread t takes the parts t, t + T, ... (T = the threads the runtime gave: part t when it gave all).
    const int t0 = omp_get_thread_num();
    const int nt = omp_get_num_threads();
    std::size_t my_worst = np;  // the first pair over the overlap limit, as a serial scan would find
    int my_failures = 0;
    int my_flags = 0;
    for (std::size_t part = static_cast<std::size_t>(t0); part < parts; part += static_cast<std::size_t>(nt)) {
        const double start = omp_get_wtime();
        for (std::size_t b = m_bond_split[part]; b < m_bond_split[part + 1]; ++b) {
            const std::size_t end = std::min(nb, (b + 1) * step_block);
            const int failures_before = my_failures;
            for (std::size_t k = b * step_block; k < end;) {
                if (k % batch_lanes == 0 && k + bond_prefetch_ahead + batch_lanes <= nb) {
                    // The b-ends' lines of a group ahead: the b-end of a bond stored by its lower end lies
                    // anywhere near in space, not next in memory as the a-ends do.
                    for (std::size_t l = 0; l < batch_lanes; ++l) {
                        const std::uint32_t j = bs.index_b[k + bond_prefetch_ahead + l];
                        __builtin_prefetch(&p.position[j]);
                        __builtin_prefetch(&p.velocity[j]);
                        __builtin_prefetch(&p.angular_velocity[j]);
                    }
                }
                if (batch_bonds && k % batch_lanes == 0 && k + batch_lanes <= end && bond_batch_applies(k)) {
                    my_failures += bond_batch(k, dt);
                    k += batch_lanes;
                } else {
                    my_failures += bond_kernel(k, dt) ? 1 : 0;
                    ++k;
                }
            }
            m_bond_block_failures[b] = static_cast<std::uint32_t>(my_failures - failures_before);
        }
        m_part_busy[part].force = omp_get_wtime() - start;
    }
    // A bonded pair adds its contact to the force its bond wrote (see m_records): all bonds first.
#pragma omp barrier
    for (std::size_t part = static_cast<std::size_t>(t0); part < parts; part += static_cast<std::size_t>(nt)) {
        const double start = omp_get_wtime();
        for (std::size_t b = m_pair_split[part]; b < m_pair_split[part + 1]; ++b) {
            double diss = 0.0;
            const std::size_t end = std::min(np, (b + 1) * step_block);
            m_pair_block_touching[b] = static_cast<std::uint32_t>(pair_block(law, b * step_block, end, dt, diss, my_worst));
            m_pair_dissipation_blocks[b] = diss;
        }
        m_part_busy[part].force += omp_get_wtime() - start;
    }
#pragma omp barrier
    const Contribution* records = m_records.data();
    // Per particle: boundary contacts, then the fixed-order sum of everything acting on it (j-side unbonded
    // pairs ascending, i-side unbonded pairs, a-side bonds, b-side bonds (each with its pair's contact),
    // boundaries, gravity), then the half kick.
    for (std::size_t part = static_cast<std::size_t>(t0); part < parts; part += static_cast<std::size_t>(nt)) {
        const double start = omp_get_wtime();
        for (std::size_t b = part_blocks[part]; b < part_blocks[part + 1]; ++b) {
            double diss = 0.0;
            double power = 0.0;
            const std::size_t end = std::min(n, (b + 1) * particle_block);
            for (std::size_t a = b * particle_block; a < end; ++a) {
                if (a + prefetch_ahead < n) {
                    const std::size_t f = a + prefetch_ahead;
                    __builtin_prefetch(&p.force[f], 1);
                    __builtin_prefetch(&p.torque[f], 1);
                    __builtin_prefetch(&p.velocity[f], 1);
                    __builtin_prefetch(&p.angular_velocity[f], 1);
                }
                Vec3 fb = Vec3::Zero();
                Vec3 tb = Vec3::Zero();
                // Most particles touch no wall now and touched none before: the kernel would add nothing and
                // store the zeros already there (without a hammer: its test is not this cheap).
                if (m_boundary_touching[a] || m_hammer || !clear_of_walls(a))
                    boundary_kernel(law, a, dt, fb, tb, diss, power);
                Vec3 f = Vec3::Zero();
                Vec3 t = Vec3::Zero();
                // The particle's records, in the order of the sum (see m_records).
                const Contribution* rec_end = records + m_record_begin[a + 1];
                for (const Contribution* rec = records + m_record_begin[a]; rec < rec_end; ++rec) {
                    // An integer address: it may lie past the end (a prefetch never faults).
                    __builtin_prefetch(reinterpret_cast<const void*>(reinterpret_cast<std::uintptr_t>(rec) +
                                                                     record_prefetch_bytes));
                    f += rec->force;
                    t += rec->torque;
                }
                f += fb;
                t += tb;
                f += p.mass[a] * g;
                p.force[a] = f;
                p.torque[a] = t;
                if (!kick) continue;
                const std::uint8_t lock = p.dof_lock[a];
                if (!(lock & dof_lock_translation)) p.velocity[a] += (h * p.inv_mass[a]) * f;
                if (!(lock & dof_lock_rotation)) p.angular_velocity[a] += (h * p.inv_inertia[a]) * t;
                std::uint8_t fl = m_flags[a] & 8;
                if (!p.position[a].allFinite() || !p.velocity[a].allFinite() || !p.angular_velocity[a].allFinite()) fl |= 1;
                else if ((p.position[a].array() < lo.array()).any() || (p.position[a].array() > hi.array()).any()) fl |= 2;
                m_flags[a] = fl;
                my_flags |= fl;
            }
            m_boundary_dissipation_blocks[b] = diss;
            m_boundary_power_blocks[b] = power;
        }
        m_part_busy[part].gather = omp_get_wtime() - start;
    }
#pragma omp critical(ob_force_pass_reduce)
    {
        totals.worst_pair = std::min(totals.worst_pair, my_worst);
        totals.failures += my_failures;
        totals.flags |= my_flags;
    }
}

namespace {

/// Kinematics of a contact between spheres i and j (any lane type): n from j to i, contact point in the
/// middle of the overlap, contact-point velocities of i minus j at the step's half-kicked velocities and at
/// its end (for the viscous terms).
template <class T>
HertzMotion<T> sphere_contact_motion(const V3<T>& xi, const V3<T>& xj, T ri, T rj, T mi, T mj, const V3<T>& vi,
                                     const V3<T>& vj, const V3<T>& wi, const V3<T>& wj, const V3<T>& vi_end,
                                     const V3<T>& vj_end, const V3<T>& wi_end, const V3<T>& wj_end) {
    HertzMotion<T> m;
    const V3<T> d = xi - xj;
    const T rsum = ri + rj;
    const T dist = lane_sqrt(dot(d, d));
    m.overlap = rsum - dist;
    m.normal = d * (1.0 / dist);
    m.lever_i = -(ri - 0.5 * m.overlap) * m.normal;
    m.lever_j = (rj - 0.5 * m.overlap) * m.normal;
    m.relative_velocity = (vi + cross(wi, m.lever_i)) - (vj + cross(wj, m.lever_j));
    m.damping_velocity = (vi_end + cross(wi_end, m.lever_i)) - (vj_end + cross(wj_end, m.lever_j));
    m.effective_radius = ri * rj / rsum;
    m.effective_mass = mi * mj / (mi + mj);
    return m;
}

/// Lane l of the result is get(l): a field of the batch's items, gathered lane by lane.
template <class Get>
Lanes lanes_from(Get get) {
    Lanes r;
    for (int l = 0; l < batch_lanes; ++l) r[l] = get(l);
    return r;
}
template <class Get>
V3<Lanes> lanes3_from(Get get) {
    V3<Lanes> r;
    for (int l = 0; l < batch_lanes; ++l) {
        const Vec3& v = get(l);
        r.x[l] = v.x();
        r.y[l] = v.y();
        r.z[l] = v.z();
    }
    return r;
}
/// Lane l of the result is a[at[l]] (a particle field gathered through the batch's indices; AVX2 gathers
/// where the build has them, 4 loads per field instead of 4 loads and 3 lane inserts; their indices are
/// signed 32-bit, 3 x the particle index for a Vec3 field: fine below 715 million particles).
#if defined(__AVX2__)
// The masked form with every lane on: GCC 12's plain _mm256_i32gather_pd warns of its own undefined source.
inline Lanes gather4(const double* base, __m128i index) {
    const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
    return _mm256_mask_i32gather_pd(_mm256_setzero_pd(), base, index, all, 8);
}
#endif
V3<Lanes> gather_lanes(const std::vector<Vec3>& a, const std::uint32_t* at) {
#if defined(__AVX2__)
    static_assert(sizeof(Vec3) == 3 * sizeof(double) && batch_lanes == 4);
    const __m128i i = _mm_loadu_si128(reinterpret_cast<const __m128i*>(at));
    const __m128i i3 = _mm_add_epi32(_mm_add_epi32(i, i), i);  // index of x in the doubles
    const double* x = a.data()->data();
    return {gather4(x, i3), gather4(x + 1, i3), gather4(x + 2, i3)};
#else
    return lanes3_from([&](int l) -> const Vec3& { return a[at[l]]; });
#endif
}
Lanes gather_lanes(const std::vector<double>& a, const std::uint32_t* at) {
#if defined(__AVX2__)
    return gather4(a.data(), _mm_loadu_si128(reinterpret_cast<const __m128i*>(at)));
#else
    return lanes_from([&](int l) { return a[at[l]]; });
#endif
}

}  // namespace

namespace {

// Lane l's force and torque as one Contribution: a 4 x 4 transpose of (f_x, f_y, f_z, t_x) to head[l] and
// a 2 x 4 one of (t_y, t_z) to tail[l] (the values are only moved).
struct RecordLanes {
    Lanes head[batch_lanes];
    F64x2 tail[batch_lanes];
};
inline RecordLanes record_lanes(const V3<Lanes>& f, const V3<Lanes>& t) {
    const Lanes a0 = __builtin_shufflevector(f.x, f.y, 0, 4, 2, 6);  // fx0 fy0 fx2 fy2
    const Lanes a1 = __builtin_shufflevector(f.x, f.y, 1, 5, 3, 7);
    const Lanes a2 = __builtin_shufflevector(f.z, t.x, 0, 4, 2, 6);  // fz0 tx0 fz2 tx2
    const Lanes a3 = __builtin_shufflevector(f.z, t.x, 1, 5, 3, 7);
    const Lanes b0 = __builtin_shufflevector(t.y, t.z, 0, 4, 2, 6);  // ty0 tz0 ty2 tz2
    const Lanes b1 = __builtin_shufflevector(t.y, t.z, 1, 5, 3, 7);
    return {{__builtin_shufflevector(a0, a2, 0, 1, 4, 5), __builtin_shufflevector(a1, a3, 0, 1, 4, 5),
             __builtin_shufflevector(a0, a2, 2, 3, 6, 7), __builtin_shufflevector(a1, a3, 2, 3, 6, 7)},
            {__builtin_shufflevector(b0, b0, 0, 1), __builtin_shufflevector(b1, b1, 0, 1),
             __builtin_shufflevector(b0, b0, 2, 3), __builtin_shufflevector(b1, b1, 2, 3)}};
}

}  // namespace

// Lane l's force and torque to recs[slot[l]] as whole-record stores.
void Simulation::store_records(Contribution* recs, const std::uint32_t* slot, const V3<Lanes>& f,
                               const V3<Lanes>& t) {
    static_assert(sizeof(Contribution) == 6 * sizeof(double) && batch_lanes == 4);
    const RecordLanes r = record_lanes(f, t);
    for (int l = 0; l < batch_lanes; ++l) {
        char* rec = reinterpret_cast<char*>(recs + slot[l]);
        std::memcpy(rec, &r.head[l], sizeof(Lanes));
        std::memcpy(rec + sizeof(Lanes), &r.tail[l], sizeof(F64x2));
    }
}

// add_pair for the lanes of a batch: per lane the old record, the sum and the choice between them as
// whole-record selects (no branch per lane).
void Simulation::add_pair_records(Contribution* recs, const std::uint32_t* slot, const Mask4& bonded,
                                  std::size_t count, const V3<Lanes>& f, const V3<Lanes>& t) {
    using Mask2 = std::int64_t __attribute__((vector_size(16)));
    const RecordLanes r = record_lanes(f, t);
    for (std::size_t l = 0; l < count; ++l) {
        char* rec = reinterpret_cast<char*>(recs + slot[l]);
        Lanes old_head;
        F64x2 old_tail;
        std::memcpy(&old_head, rec, sizeof(Lanes));
        std::memcpy(&old_tail, rec + sizeof(Lanes), sizeof(F64x2));
        const Mask4 b4 = Mask4{} + bonded[l];
        const Mask2 b2 = Mask2{} + bonded[l];
        const Lanes new_head = b4 ? old_head + r.head[l] : r.head[l];
        const F64x2 new_tail = b2 ? old_tail + r.tail[l] : r.tail[l];
        std::memcpy(rec, &new_head, sizeof(Lanes));
        std::memcpy(rec + sizeof(Lanes), &new_tail, sizeof(F64x2));
    }
}

template <class Law>
inline std::size_t Simulation::pair_block(const Law& law, std::size_t begin, std::size_t end, double dt,
                                          double& dissipation, std::size_t& worst_pair) {
    // First the touching pairs of the block, in index order, without a branch per pair (about half the
    // listed pairs touch, in no predictable pattern); then their evaluation.
    std::uint32_t touching[step_block];
    const std::size_t n = touching_pairs(begin, end, touching);
    std::size_t q = 0;
    if constexpr (std::is_same_v<Law, HertzMindlin>) {
        // Four at a time, a short last batch padded (pair_batch). Dissipation is added lane by lane in index
        // order, as the one-at-a-time loop (rolling resistance, or batches turned off) adds it.
        if (m_settings.batch_pairs && law.rolling == RollingModel::none)
            for (; q < n; q += batch_lanes) {
                // The records the next batch adds to: a bonded pair's were written by the bond pass, long
                // enough ago to have left the near caches.
                const std::size_t ahead_end = std::min(n, q + record_ahead_pairs + batch_lanes);
                for (std::size_t l = q + record_ahead_pairs; l < ahead_end; ++l) {
                    const char* ri = reinterpret_cast<const char*>(m_records.data() + m_pair_i_slot[touching[l]]);
                    const char* rj = reinterpret_cast<const char*>(m_records.data() + m_pair_j_slot[touching[l]]);
                    __builtin_prefetch(ri, 1);
                    __builtin_prefetch(ri + sizeof(Contribution) - 1, 1);
                    __builtin_prefetch(rj, 1);
                    __builtin_prefetch(rj + sizeof(Contribution) - 1, 1);
                }
                pair_batch(law, touching + q, std::min<std::size_t>(batch_lanes, n - q), dt, dissipation,
                           worst_pair);
            }
    }
    for (; q < n; ++q) pair_kernel(law, touching[q], dt, dissipation, worst_pair);
    return n;
}

inline std::size_t Simulation::touching_pairs(std::size_t begin, std::size_t end, std::uint32_t* touching) {
    const ParticleStore& p = m_particles;
    VerletList& nl = m_neighbors;
    const std::uint32_t* pair_i = nl.pair_i.data();
    const std::uint32_t* pair_j = nl.pair_j.data();
    const Vec3* x = p.position.data();
    const double* r = p.radius.data();
    std::uint8_t* active = m_pair_active.data();
    auto clear = [&](std::size_t k) {  // apart since its last evaluation: zero once, then it costs no stores
        nl.history[k] = ContactHistory{};
        if (m_pair_bond[k] == no_bond) {  // a bonded pair's records hold its bond's force
            m_records[m_pair_i_slot[k]] = Contribution{};
            m_records[m_pair_j_slot[k]] = Contribution{};
        }
        m_pair_overlap[k] = 0.0;
        m_pair_normal_force[k] = 0.0;
        m_pair_energy[k] = 0.0;
    };
    std::size_t n = 0;
    if (m_settings.bonded_contact == BondedContact::bond_only && m_bonds.size() > 0) {
        // Suppressed by an intact bond (bond_only policy): no contact, history cleared.
        for (std::size_t k = begin; k < end; ++k) {
            const Vec3 d = x[pair_i[k]] - x[pair_j[k]];
            const double rsum = r[pair_i[k]] + r[pair_j[k]];
            const bool touch = !(d.squaredNorm() >= rsum * rsum) && m_bonds.find_intact(pair_i[k], pair_j[k]) < 0;
            if (touch) touching[n++] = static_cast<std::uint32_t>(k);
            else if (active[k]) clear(k);
            active[k] = touch ? 1 : 0;
        }
        return n;
    }
    for (std::size_t k = begin; k < end; ++k) {
        const std::uint32_t i = pair_i[k];
        const std::uint32_t j = pair_j[k];
        const Vec3 d = x[i] - x[j];
        const double rsum = r[i] + r[j];
        const std::uint8_t touch = d.squaredNorm() >= rsum * rsum ? 0 : 1;  // NaN touches: the law then flags it
        touching[n] = static_cast<std::uint32_t>(k);
        n += touch;
        if (__builtin_expect(active[k] > touch, 0)) clear(k);  // rare: most apart pairs were apart before
        active[k] = touch;
    }
    return n;
}

template <class Law>
[[gnu::flatten]] inline void Simulation::pair_kernel(const Law& law, std::size_t k, double dt, double& dissipation,
                                                     std::size_t& worst_pair) {
    const ParticleStore& p = m_particles;
    VerletList& nl = m_neighbors;
    const std::uint32_t i = nl.pair_i[k];
    const std::uint32_t j = nl.pair_j[k];
    const double ri = p.radius[i];
    const double rj = p.radius[j];
    const HertzMotion<double> m = sphere_contact_motion<double>(
        lanes_of<double>(p.position[i]), lanes_of<double>(p.position[j]), ri, rj, p.mass[i], p.mass[j], lanes_of<double>(p.velocity[i]),
        lanes_of<double>(p.velocity[j]), lanes_of<double>(p.angular_velocity[i]), lanes_of<double>(p.angular_velocity[j]),
        lanes_of<double>(m_velocity_end[i]), lanes_of<double>(m_velocity_end[j]), lanes_of<double>(m_angular_velocity_end[i]),
        lanes_of<double>(m_angular_velocity_end[j]));
    ContactKinematics kin;
    kin.overlap = m.overlap;
    kin.normal = vec3_of(m.normal);
    kin.lever_i = vec3_of(m.lever_i);
    kin.lever_j = vec3_of(m.lever_j);
    kin.relative_velocity = vec3_of(m.relative_velocity);
    kin.damping_velocity = vec3_of(m.damping_velocity);
    kin.angular_velocity_i = p.angular_velocity[i];
    kin.angular_velocity_j = p.angular_velocity[j];
    kin.damping_angular_velocity_i = m_angular_velocity_end[i];
    kin.damping_angular_velocity_j = m_angular_velocity_end[j];
    kin.effective_radius = m.effective_radius;
    kin.effective_mass = m.effective_mass;
    if (law.uses_rolling_inertia()) {
        const double ii = p.inertia[i] + p.mass[i] * ri * ri;
        const double ij = p.inertia[j] + p.mass[j] * rj * rj;
        kin.rolling_inertia = ii * ij / (ii + ij);
    }
    const ContactResponse r = law.respond(kin, m_materials.pair(p.material[i], p.material[j]), nl.history[k], dt);
    if (m_pair_bond[k] == no_bond) store_pair(k, r.force, r.torque_i, r.torque_j);
    else add_pair(k, r.force, r.torque_i, r.torque_j);
    m_pair_overlap[k] = kin.overlap;
    m_pair_normal_force[k] = r.normal_force;
    m_pair_energy[k] = r.elastic_energy;
    dissipation += r.dissipation_power;
    if (kin.overlap > m_settings.max_overlap_ratio * std::min(ri, rj)) worst_pair = std::min(worst_pair, k);
}

// Touching pairs pairs[0 .. count-1] (count <= batch_lanes) at once: the same kinematics and law as
// pair_kernel (without rolling resistance), one pair per lane, so every result has the bits the scalar
// kernel gives it.
[[gnu::flatten]] void Simulation::pair_batch(const HertzMindlin& law, const std::uint32_t* pairs,
                                             std::size_t count, double dt, double& dissipation,
                                             std::size_t& worst_pair) {
    using T = Lanes;
    const ParticleStore& p = m_particles;
    VerletList& nl = m_neighbors;
    // A short batch repeats its last pair in the spare lanes: they compute and store the same bits as that
    // lane, and only the first `count` lanes are booked.
    std::uint32_t idx[batch_lanes], ia[batch_lanes], ib[batch_lanes];
    for (int l = 0; l < batch_lanes; ++l) idx[l] = pairs[std::min<std::size_t>(l, count - 1)];
    for (int l = 0; l < batch_lanes; ++l) {
        ia[l] = nl.pair_i[idx[l]];
        ib[l] = nl.pair_j[idx[l]];
    }
    const T ri = gather_lanes(p.radius, ia);
    const T rj = gather_lanes(p.radius, ib);
    const HertzMotion<T> m = sphere_contact_motion<T>(
        gather_lanes(p.position, ia), gather_lanes(p.position, ib), ri, rj, gather_lanes(p.mass, ia),
        gather_lanes(p.mass, ib), gather_lanes(p.velocity, ia), gather_lanes(p.velocity, ib),
        gather_lanes(p.angular_velocity, ia), gather_lanes(p.angular_velocity, ib),
        gather_lanes(m_velocity_end, ia), gather_lanes(m_velocity_end, ib),
        gather_lanes(m_angular_velocity_end, ia), gather_lanes(m_angular_velocity_end, ib));
    HertzCoefficients<T> c;
    V3<T> tangential;
    T max_overlap{};
    for (int l = 0; l < batch_lanes; ++l) {
        const PairCoefficients& pc = m_materials.pair(p.material[ia[l]], p.material[ib[l]]);
        c.effective_youngs[l] = pc.effective_youngs;
        c.effective_shear[l] = pc.effective_shear;
        c.damping_ratio[l] = pc.damping_ratio;
        c.friction[l] = pc.friction;
        c.yield_pressure[l] = pc.yield_pressure;
        const ContactHistory& h = nl.history[idx[l]];
        tangential.x[l] = h.tangential.x();
        tangential.y[l] = h.tangential.y();
        tangential.z[l] = h.tangential.z();
        if (m_plastic_contacts) max_overlap[l] = h.max_overlap;
    }
    const HertzResult<T> r =
        m_plastic_contacts
            ? hertz_mindlin_sliding_plastic(m, c, tangential, max_overlap, dt, law.clip_attractive)
            : hertz_mindlin_sliding(m, c, tangential, dt, law.clip_attractive);
    std::uint32_t i_slot[batch_lanes], j_slot[batch_lanes];
    Mask4 bonded;
    for (int l = 0; l < batch_lanes; ++l) {
        i_slot[l] = m_pair_i_slot[idx[l]];
        j_slot[l] = m_pair_j_slot[idx[l]];
        bonded[l] = m_pair_bond[idx[l]] != no_bond ? -1 : 0;
    }
    if (!(bonded[0] | bonded[1] | bonded[2] | bonded[3])) {  // always so without bonds
        store_records(m_records.data(), i_slot, r.force, r.torque_i);
        store_records(m_records.data(), j_slot, -r.force, r.torque_j);
    } else {
        // Only the first `count` lanes: a spare lane repeats the last pair and would add its contact twice.
        add_pair_records(m_records.data(), i_slot, bonded, count, r.force, r.torque_i);
        add_pair_records(m_records.data(), j_slot, bonded, count, -r.force, r.torque_j);
    }
    for (int l = 0; l < static_cast<int>(count); ++l) {
        const std::size_t k = idx[l];
        nl.history[k].tangential = vec3_of(tangential, l);
        if (m_plastic_contacts) nl.history[k].max_overlap = max_overlap[l];
        m_pair_overlap[k] = m.overlap[l];
        m_pair_normal_force[k] = r.normal_force[l];
        m_pair_energy[k] = r.elastic_energy[l];
        dissipation += r.dissipation_power[l];
        if (m.overlap[l] > m_settings.max_overlap_ratio * std::min(ri[l], rj[l])) worst_pair = std::min(worst_pair, k);
    }
}

inline bool Simulation::clear_of_walls(std::size_t a) const {
    const Vec3& x = m_particles.position[a];
    const double r = m_particles.radius[a];
    bool clear = true;
    for (const PlaneWall& wall : m_walls) clear = clear && (x - wall.point).dot(wall.normal) - r >= 0.0;
    return clear;
}

template <class Law>
inline void Simulation::boundary_kernel(const Law& law, std::size_t a, double dt, Vec3& f, Vec3& t,
                                        double& dissipation, double& power_sum) {
    const ParticleStore& p = m_particles;
    const MaterialTable& mt = m_materials;
    const std::size_t nw = m_walls.size();
    double energy = 0.0;
    double diss = 0.0;
    double power = 0.0;
    const double r = p.radius[a];
    // A particle that touched no boundary at the last evaluation has all-zero entries already;
    // not re-storing them saves ~90 B of memory traffic per wall and particle each step.
    const bool touched_before = m_boundary_touching[a] != 0;
    bool touching_now = false;
    for (std::size_t w = 0; w < nw; ++w) {
        const PlaneWall& wall = m_walls[w];
        const double gap = (p.position[a] - wall.point).dot(wall.normal) - r;
        BoundaryContactState& st = m_wall_state[w][a];
        if (gap >= 0.0) {
            if (touched_before) {
                m_wall_history[w][a] = ContactHistory{};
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
        kin.damping_angular_velocity_i = m_angular_velocity_end[a];
        kin.damping_velocity = m_velocity_end[a] + kin.damping_angular_velocity_i.cross(kin.lever_i) - wall.velocity;
        kin.effective_radius = r;
        kin.effective_mass = p.mass[a];
        kin.rolling_inertia = p.inertia[a] + p.mass[a] * r * r;
        const ContactResponse res = law.respond(kin, mt.pair(p.material[a], wall.material), m_wall_history[w][a], dt);
        f += res.force;
        t += res.torque_i;
        energy += res.elastic_energy;
        diss += res.dissipation_power;
        power += res.force.dot(wall.velocity);
        st.overlap = kin.overlap;
        st.normal_force = res.normal_force;
        st.force = res.force;
    }
    m_hammer_axial[a] = 0.0;
    if (m_hammer) {
        const GuidedCylinder& hm = *m_hammer;
        BoundaryContactState& st = m_hammer_state[a];
        bool touching = false;
        // A sphere more than its radius below the face cannot touch the hammer (most of the lump, and
        // every fragment on the anvil): the closest-point search is skipped, with the same outcome.
        if ((p.position[a] - hm.base_centre).dot(hm.axis) >= -r) {
            const auto cp = closest_point_on_cylinder(hm, p.position[a]);
            if (!cp) {
                // Centre inside the hammer: flagged by check_state() as a blow-up.
                m_flags[a] |= 8;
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
                    kin.damping_angular_velocity_i = m_angular_velocity_end[a];
                    const Vec3 v_hammer_end = (hm.velocity + 0.5 * dt * m_hammer_acceleration) * hm.axis;
                    kin.damping_velocity = m_velocity_end[a] + kin.damping_angular_velocity_i.cross(kin.lever_i) - v_hammer_end;
                    kin.effective_radius = r;
                    kin.effective_mass = p.mass[a] * hm.mass / (p.mass[a] + hm.mass);
                    kin.rolling_inertia = p.inertia[a] + p.mass[a] * r * r;
                    const ContactResponse res = law.respond(kin, mt.pair(p.material[a], hm.material), m_hammer_history[a], dt);
                    f += res.force;
                    t += res.torque_i;
                    energy += res.elastic_energy;
                    diss += res.dissipation_power;
                    m_hammer_axial[a] = -res.force.dot(hm.axis);
                    st.overlap = kin.overlap;
                    st.normal_force = res.normal_force;
                    st.force = res.force;
                }
            }
        }
        if (!touching && touched_before) {
            m_hammer_history[a] = ContactHistory{};
            st = BoundaryContactState{};
        }
        touching_now = touching_now || touching;
    }
    m_boundary_touching[a] = touching_now ? 1 : 0;
    m_boundary_energy[a] = energy;
    dissipation += diss;
    power_sum += power;
}

[[gnu::flatten]] inline bool Simulation::bond_kernel(std::size_t k, double dt) {
    BondStore& bs = m_bonds;
    const ParticleStore& p = m_particles;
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
        bond_motion(lanes_of<double>(p.position[i]), lanes_of<double>(p.position[j]), p.radius[i], p.radius[j],
                    lanes_of<double>(p.velocity[i]), lanes_of<double>(p.velocity[j]),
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
    const BondResponse r = ParallelBond{}.respond(kin, params, state, dt);
    bs.set_state(k, state);
    m_bond_sigma[k] = r.tensile_stress;
    m_bond_tau[k] = r.shear_stress;
    m_bond_failed[k] = r.failure;
    store_bond(k, r.force, r.torque_i, r.torque_j);  // zero if it fails now
    if (params.damping_ratio > 0.0) {
        m_bond_damping_force[k] = r.damping_force;  // zero if it fails now
        m_bond_damping_moment[k] = r.damping_moment;
    }
    return r.failure != BondFailure::none;
}

double Simulation::bond_damping_power() {
    // The damping force F_d of a step acts in its second half kick and the next step's first, so its work
    // is F_d . (v_{n+1/2} + v_{n+3/2}) / 2 dt = F_d . v_{n+1} dt, v_{n+1} the velocity after this step's
    // second kick (the same for the moment). Booked here, after that kick, with this step's levers (the
    // positions are those of the force pass). -F_d . v_d at the damping velocity v_d itself would book
    // more than the damping removes when w dt is not small (several times more near the stable step).
    const ParticleStore& p = m_particles;
    const BondStore& bs = m_bonds;
    return deterministic_sum(bs.size(), m_settings.threads, 0.0, [&](std::size_t k) {
        if (!bs.intact[k] || !(bs.params[k].damping_ratio > 0.0)) return 0.0;
        const std::uint32_t i = bs.index_a[k];
        const std::uint32_t j = bs.index_b[k];
        const BondMotion<double> m =
            bond_motion(lanes_of<double>(p.position[i]), lanes_of<double>(p.position[j]), p.radius[i],
                        p.radius[j], lanes_of<double>(p.velocity[i]), lanes_of<double>(p.velocity[j]),
                        lanes_of<double>(p.angular_velocity[i]), lanes_of<double>(p.angular_velocity[j]));
        return -(m_bond_damping_force[k].dot(vec3_of(m.relative_velocity)) +
                 m_bond_damping_moment[k].dot(vec3_of(m.relative_angular_velocity)));
    }, m_reduce_scratch);
}

Vec3 Simulation::bond_force(std::size_t k) const {
    // The kernels' F_n n + F_t (the state's normal is the one they used).
    if (!m_bonds.intact[k]) return Vec3::Zero();
    const BondState s = m_bonds.state(k);
    return s.normal_force * s.normal + s.shear_force;
}

bool Simulation::bond_batch_applies(std::size_t k) const {
    // Damped bonds take the scalar path.
    if (m_bond_group_damped[k / batch_lanes]) return false;
    std::uint32_t intact;
    static_assert(sizeof intact == batch_lanes * sizeof m_bonds.intact[0]);
    std::memcpy(&intact, &m_bonds.intact[k], sizeof intact);
    return intact != 0;
}

// Bonds k .. k+batch_lanes-1 at once (k a multiple of batch_lanes: one group of BondStore::state_groups): the
// same generic update as bond_kernel (physics/bond/parallel_bond.hpp), one bond per lane, so every result has
// the bits the scalar kernel gives it. Lanes of broken bonds are computed and discarded.
[[gnu::flatten]] int Simulation::bond_batch(std::size_t k, double dt) {
    using T = Lanes;
    BondStore& bs = m_bonds;
    const ParticleStore& p = m_particles;
    std::uint32_t ia[batch_lanes], ib[batch_lanes];
    for (int l = 0; l < batch_lanes; ++l) {
        ia[l] = bs.index_a[k + l];
        ib[l] = bs.index_b[k + l];
    }
    const BondMotion<T> m =
        bond_motion(gather_lanes(p.position, ia), gather_lanes(p.position, ib), gather_lanes(p.radius, ia),
                    gather_lanes(p.radius, ib), gather_lanes(p.velocity, ia), gather_lanes(p.velocity, ib),
                    gather_lanes(p.angular_velocity, ia), gather_lanes(p.angular_velocity, ib));
    BondLanes<T>& group = bs.state_groups[k / batch_lanes];
    const BondParameterLanes& prm = m_bond_parameter_groups[k / batch_lanes];
    BondLanes<T> s = group;
    T sigma, tau;
    advance_bond(m, prm.radius, prm.normal_stiffness, prm.shear_stiffness, dt, s, sigma, tau);
    const V3<T> f = s.normal_force * m.normal + s.shear_force;
    const V3<T> mt = s.twisting_moment * m.normal + s.bending_moment;
    V3<T> ti, tj;
    bond_torques(m, f, mt, ti, tj);
    // A broken bond's lane keeps its history; its results were zeroed when it broke.
    Mask4 intact;
    for (int l = 0; l < batch_lanes; ++l) intact[l] = bs.intact[k + l] ? -1 : 0;
    group = {sel(intact, s.normal_force, group.normal_force),
             sel(intact, s.shear_force, group.shear_force),
             sel(intact, s.twisting_moment, group.twisting_moment),
             sel(intact, s.bending_moment, group.bending_moment),
             sel(intact, s.normal, group.normal)};
    // Failure (ParallelBond::failure_mode's test, lane by lane).
    const Mask4 fails = intact & ((sigma >= prm.tensile_strength) | (tau >= prm.shear_strength));
    const Mask4 transmits = intact & ~fails;  // its records get the results, the others zeros
    int failures = 0;
    for (int l = 0; l < batch_lanes; ++l) {
        const std::size_t q = k + l;
        m_bond_failed[q] = BondFailure::none;
        if (!intact[l]) continue;
        m_bond_sigma[q] = sigma[l];
        m_bond_tau[q] = tau[l];
        if (!fails[l]) continue;
        m_bond_failed[q] = ParallelBond::failure_mode(bs.params[q], sigma[l], tau[l]);
        ++failures;
    }
    const V3<T> zero{T{}, T{}, T{}};  // +0, as Contribution{}
    store_records(m_records.data(), m_bond_a_slot.data() + k, sel(transmits, f, zero),
                  sel(transmits, ti, zero));
    store_records(m_records.data(), m_bond_b_slot.data() + k, sel(transmits, -f, zero),
                  sel(transmits, tj, zero));
    return failures;
}

void Simulation::process_bond_breaks(double dt) {
    // Breaks, in bond order (deterministic): mark, log, and book the released strain energy.
    BondStore& bs = m_bonds;
    const ParticleStore& p = m_particles;
    const std::size_t nb = bs.size();
    for (std::size_t k = 0; k < nb; ++k) {
        if (k % step_block == 0 && m_bond_block_failures[k / step_block] == 0) {  // none in this block
            k += step_block - 1;
            continue;
        }
        if (m_bond_failed[k] == BondFailure::none) continue;
        // The state still holds the forces at the break: that strain energy leaves with the bond.
        const double released = ParallelBond::strain_energy(bs.params[k], bs.state(k));
        bs.intact[k] = 0;
        bs.failure[k] = m_bond_failed[k];
        bs.broken_time[k] = m_time + dt;
        m_bond_released += released;
        const std::uint32_t i = bs.index_a[k];
        const std::uint32_t j = bs.index_b[k];
        const Vec3 nrm = (p.position[i] - p.position[j]).normalized();
        const double gap = (p.position[i] - p.position[j]).norm() - p.radius[i] - p.radius[j];
        BondBreakEvent e;
        e.time = m_time + dt;
        e.step = m_steps + 1;
        e.bond = static_cast<std::uint32_t>(k);
        e.id_a = bs.id_a[k];
        e.id_b = bs.id_b[k];
        e.mode = m_bond_failed[k];
        e.tensile_stress = m_bond_sigma[k];
        e.shear_stress = m_bond_tau[k];
        e.energy_released = released;
        e.position = p.position[j] + (p.radius[j] + 0.5 * gap) * nrm;
        bs.breaks.push_back(e);
    }
    m_bond_failures = 0;
}

void Simulation::apply_local_damping() {
    // Cundall's local damping: each force and torque component is reduced by alpha |F| opposite to the
    // velocity component. Dissipated power: alpha sum |F_c| |v_c|.
    ParticleStore& p = m_particles;
    const double alpha = m_settings.local_damping;
    const std::size_t n = p.size();
#pragma omp parallel for schedule(static) num_threads(m_settings.threads)
    for (std::size_t k = 0; k < n; ++k) {
        double power = 0.0;
        for (int c = 0; c < 3; ++c) {
            const double v = m_velocity_end[k][c];
            const double w = m_angular_velocity_end[k][c];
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

void Simulation::check_state() const {
    const ParticleStore& p = m_particles;
    const std::size_t n = p.size();
    const Vec3 lo = m_settings.domain_lo;
    const Vec3 hi = m_settings.domain_hi;
    int any = 0;
#pragma omp parallel for schedule(static) num_threads(m_settings.threads) reduction(| : any)
    for (std::size_t k = 0; k < n; ++k) {
        std::uint8_t f = m_flags[k] & 8;
        if (!p.position[k].allFinite() || !p.velocity[k].allFinite() || !p.angular_velocity[k].allFinite()) f |= 1;
        else if ((p.position[k].array() < lo.array()).any() || (p.position[k].array() > hi.array()).any()) f |= 2;
        m_flags[k] = f;
        any |= f;
    }
    // Runaway overlap between particles.
    const double limit = m_settings.max_overlap_ratio;
    const auto& nl = m_neighbors;
    const std::size_t np = nl.size();
    std::size_t worst_pair = np;  // the first offending pair, as a serial scan would find
#pragma omp parallel for schedule(static) num_threads(m_settings.threads) reduction(min : worst_pair)
    for (std::size_t k = 0; k < np; ++k) {
        const double rmin = std::min(p.radius[nl.pair_i[k]], p.radius[nl.pair_j[k]]);
        if (m_pair_overlap[k] > limit * rmin) worst_pair = std::min(worst_pair, k);
    }
    if (!any && worst_pair == nl.size() && (!m_hammer || std::isfinite(m_hammer->velocity))) return;

    std::ostringstream msg;
    msg.precision(6);
    msg << "numerical failure at t = " << m_time << " s (step " << m_steps << "): ";
    for (std::size_t k = 0; k < n; ++k) {
        if (m_flags[k] & 1) {
            msg << "particle " << p.id[k] << " has a non-finite position or velocity. Likely cause: the time "
                << "step is too large for the stiffest contact or bond; lower time.dt_s or time.safety_factor.";
            throw NumericalError(msg.str());
        }
    }
    for (std::size_t k = 0; k < n; ++k) {
        if (m_flags[k] & 2) {
            msg << "particle " << p.id[k] << " left the domain at (" << p.position[k].transpose()
                << ") m with speed " << p.velocity[k].norm() << " m/s. Likely cause: a contact or bond "
                << "force that the time step cannot resolve (lower time.dt_s or time.safety_factor), or a "
                << "domain too small for the scenario.";
            throw NumericalError(msg.str());
        }
    }
    for (std::size_t k = 0; k < n; ++k) {
        if (m_flags[k] & 8) {
            msg << "particle " << p.id[k] << " has its centre inside the hammer. Likely cause: the hammer is "
                << "too fast for the time step; lower time.dt_s or time.safety_factor.";
            throw NumericalError(msg.str());
        }
    }
    if (worst_pair < nl.size()) {
        const auto i = nl.pair_i[worst_pair];
        const auto j = nl.pair_j[worst_pair];
        msg << "particles " << p.id[i] << " and " << p.id[j] << " overlap by " << m_pair_overlap[worst_pair]
            << " m, more than " << limit << " of the smaller radius. Likely cause: impact speed too high for "
            << "the stiffness, or a time step too large; lower time.dt_s, or raise limits.max_overlap_ratio "
            << "if this is intended.";
        throw NumericalError(msg.str());
    }
    msg << "the hammer velocity is not finite; lower time.dt_s.";
    throw NumericalError(msg.str());
}

EnergyLedger Simulation::energy() const {
    const ParticleStore& p = m_particles;
    const int th = m_settings.threads;
    const Vec3 g = m_settings.gravity;
    EnergyLedger e;
    e.kinetic_translational = deterministic_sum(p.size(), th, 0.0, [&](std::size_t k) {
        return 0.5 * p.mass[k] * p.velocity[k].squaredNorm();
    });
    e.kinetic_rotational = deterministic_sum(p.size(), th, 0.0, [&](std::size_t k) {
        return 0.5 * p.inertia[k] * p.angular_velocity[k].squaredNorm();
    });
    e.gravitational = deterministic_sum(p.size(), th, 0.0,
                                        [&](std::size_t k) { return -p.mass[k] * g.dot(p.position[k]); });
    e.contact_elastic =
        deterministic_sum(m_pair_energy.size(), th, 0.0, [&](std::size_t k) { return m_pair_energy[k]; }) +
        deterministic_sum(m_boundary_energy.size(), th, 0.0, [&](std::size_t k) { return m_boundary_energy[k]; });
    if (m_hammer) {
        e.hammer_kinetic = 0.5 * m_hammer->mass * m_hammer->velocity * m_hammer->velocity;
        e.gravitational += -m_hammer->mass * g.dot(m_hammer->base_centre);
    }
    // Strain energy of the intact bonds, from their state (the same value respond() reports).
    const BondStore& bs = m_bonds;
    if (m_initialised)
        e.bond_elastic = deterministic_sum(bs.size(), th, 0.0, [&](std::size_t k) {
            return bs.intact[k] ? ParallelBond::strain_energy(bs.params[k], bs.state(k)) : 0.0;
        });
    e.dissipated_contact = m_dissipated;
    e.dissipated_bond = m_dissipated_bond;
    e.dissipated_local = m_dissipated_local;
    e.bond_energy_released = m_bond_released;
    e.boundary_work = m_boundary_work;
    return e;
}

}  // namespace ob
