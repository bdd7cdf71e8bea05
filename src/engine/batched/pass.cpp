// The batched backend: the step's first pass and the force pass as the engine runs them. Fixed blocks split
// between threads by measured shares (engine/work_partition.hpp), bonds and touching pairs evaluated four at
// a time in vector lanes (the laws of physics/ over a lane type: the same bits as one at a time), a force
// record per pair or bond end laid out so that each particle's sum streams through one range, and the
// prefetches that keep those streams ahead. The only place of the engine that knows lanes, layouts and
// prefetching; the reference pass (engine/reference_pass.cpp) is its oracle.
#include "engine/batched/lanes.hpp"
#include "engine/checks.hpp"
#include "engine/force_blocks.hpp"
#include "engine/scalar_kernels.hpp"
#include "engine/simulation.hpp"

#include "integrate/rotation.hpp"

#include <omp.h>

#include <atomic>
#include <cstring>
#include <type_traits>

namespace ob {

using namespace engine_blocks;
using batched::gather_lanes;
using batched::record_lanes;
using batched::RecordLanes;

namespace {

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

}  // namespace

bool Simulation::drift_part(std::size_t part, double dt, const Vec3* x_build, double limit2,
                            const double* limits2) {
    ParticleStore& p = m_state.particles;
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
                __builtin_prefetch(&m_state.velocity_end[f], 1);
                __builtin_prefetch(&m_state.angular_velocity_end[f], 1);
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
            m_state.velocity_end[k] = (lock & dof_lock_translation) ? v : Vec3(v + dv);
            m_state.angular_velocity_end[k] = (lock & dof_lock_rotation) ? w : Vec3(w + dw);
            if (x_build && (p.position[k] - x_build[k]).squaredNorm() > (limits2 ? limits2[k] : limit2))
                moved = true;
        }
        // The orientations by the new spin, four at a time (its series is one long dependency chain per
        // particle); each lane is computed alone, so a particle's bits do not depend on its batch.
        for (std::size_t k = k0; k < k1; k += lane_count)
            rotate_four(k, std::min<std::size_t>(lane_count, k1 - k), dt);
    }
    m_part_busy[part].first_pass = omp_get_wtime() - start;
    return moved;
}

template <class Law, class Bond>
bool Simulation::drift_and_force_pass(const Law& law, const Bond& bond, double dt, bool kick, bool listed) {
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
        for (std::size_t part = t0; part < parts; part += nt)
            my_moved = drift_part(part, dt, x_build, limit2, limits2) || my_moved;
        if (my_moved) moved.fetch_or(1, std::memory_order_relaxed);
        if (listed) {
            // Every thread sees the same flag after the barrier, so the whole team takes the same branch.
#pragma omp barrier
            if (moved.load(std::memory_order_relaxed) == 0) force_pass_team(law, bond, dt, kick, totals);
        }
    }
    m_step_team_seconds += omp_get_wtime() - team_start;
    if (!listed || moved.load(std::memory_order_relaxed) != 0) return false;
    store_pass_totals(totals);
    return true;
}

void Simulation::rotate_four(std::size_t k, std::size_t count, double dt) {
    ParticleStore& p = m_state.particles;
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

bool Simulation::batched_drift_and_forces(double dt, bool kick, bool listed) {
    bool done = false;
    // The contact and bond laws, visited once per pass: the loops are instantiated per pair of laws.
    std::visit(
        [&](const auto& law, const auto& bond) { done = drift_and_force_pass(law, bond, dt, kick, listed); },
        m_settings.contact, m_settings.bond);
    return done;
}

void Simulation::batched_force_pass(double dt, bool kick) {
    std::visit([&](const auto& law, const auto& bond) { force_pass_with(law, bond, dt, kick); },
               m_settings.contact, m_settings.bond);
}

template <class Law, class Bond>
void Simulation::force_pass_with(const Law& law, const Bond& bond, double dt, bool kick) {
    prepare_force_pass();
    PassTotals totals{m_neighbors.size(), 0, 0};
    const double team_start = omp_get_wtime();
#pragma omp parallel num_threads(m_settings.threads)
    force_pass_team(law, bond, dt, kick, totals);
    m_step_team_seconds += omp_get_wtime() - team_start;
    store_pass_totals(totals);
}

// The three phases are forced inline into the team's body: as one function the compiler keeps the team's
// values in registers across them (the bonded peer case on 2 threads is slower with calls).
template <class Law, class Bond>
void Simulation::force_pass_team(const Law& law, const Bond& bond, double dt, bool kick, PassTotals& totals) {
    // Thread t takes the parts t, t + T, ... (T = the threads the runtime gave: part t when it gave all).
    const auto t0 = static_cast<std::size_t>(omp_get_thread_num());
    const auto nt = static_cast<std::size_t>(omp_get_num_threads());
    std::size_t my_worst =
        m_neighbors.size();  // the first pair over the overlap limit, as a serial scan finds
    int my_failures = 0;
    int my_flags = 0;
    bond_phase(bond, t0, nt, dt, my_failures);
    // A bonded pair adds its contact to the force its bond wrote (see m_records): all bonds first.
#pragma omp barrier
    pair_phase(law, t0, nt, dt, my_worst);
#pragma omp barrier
    gather_phase(law, t0, nt, dt, kick, my_flags);
#pragma omp critical(ob_force_pass_reduce)
    {
        totals.worst_pair = std::min(totals.worst_pair, my_worst);
        totals.failures += my_failures;
        totals.flags |= my_flags;
    }
}

template <class Bond>
[[gnu::always_inline]] inline void Simulation::bond_phase(const Bond& bond, std::size_t t0, std::size_t nt,
                                                          double dt, int& my_failures) {
    const ParticleStore& p = m_state.particles;
    const BondStore& bs = m_state.bonds;
    const std::size_t nb = bs.size();
    const std::size_t parts = m_particle_split.size() - 1;
    for (std::size_t part = t0; part < parts; part += nt) {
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
                if (k % batch_lanes == 0 && k + batch_lanes <= end && bond_batch_applies(k)) {
                    my_failures += bond_batch(bond, k, dt);
                    k += batch_lanes;
                } else {
                    my_failures += bond_kernel(bond, k, dt) ? 1 : 0;
                    ++k;
                }
            }
            m_bond_block_failures[b] = static_cast<std::uint32_t>(my_failures - failures_before);
        }
        m_part_busy[part].force = omp_get_wtime() - start;
    }
}

template <class Law>
[[gnu::always_inline]] inline void Simulation::pair_phase(const Law& law, std::size_t t0, std::size_t nt,
                                                          double dt, std::size_t& my_worst) {
    const std::size_t np = m_neighbors.size();
    const std::size_t parts = m_particle_split.size() - 1;
    for (std::size_t part = t0; part < parts; part += nt) {
        const double start = omp_get_wtime();
        for (std::size_t b = m_pair_split[part]; b < m_pair_split[part + 1]; ++b) {
            double diss = 0.0;
            const std::size_t end = std::min(np, (b + 1) * step_block);
            m_pair_block_touching[b] =
                static_cast<std::uint32_t>(pair_block(law, b * step_block, end, dt, diss, my_worst));
            m_pair_dissipation_blocks[b] = diss;
        }
        m_part_busy[part].force += omp_get_wtime() - start;
    }
}

template <class Law>
[[gnu::always_inline]] inline void Simulation::gather_phase(const Law& law, std::size_t t0, std::size_t nt,
                                                            double dt, bool kick, int& my_flags) {
    ParticleStore& p = m_state.particles;
    const std::size_t n = p.size();
    const double h = 0.5 * m_settings.dt;
    const Vec3 g = m_settings.gravity;
    const Vec3 lo = m_settings.domain_lo;
    const Vec3 hi = m_settings.domain_hi;
    const std::size_t parts = m_particle_split.size() - 1;
    const std::vector<std::size_t>& part_blocks = m_particle_split;
    const Contribution* records = m_records.data();
    // Per particle: boundary contacts, then the fixed-order sum of everything acting on it (j-side unbonded
    // pairs ascending, i-side unbonded pairs, a-side bonds, b-side bonds (each with its pair's contact),
    // boundaries, gravity), then the half kick.
    for (std::size_t part = t0; part < parts; part += nt) {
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
                if (m_state.boundary_touching[a] || m_state.hammer || !clear_of_walls(a))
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
                const CheckFlags fl =
                    check_particle(m_flags[a], p.position[a], p.velocity[a], p.angular_velocity[a], lo, hi);
                m_flags[a] = fl;
                my_flags |= fl;
            }
            m_boundary_dissipation_blocks[b] = diss;
            m_boundary_power_blocks[b] = power;
        }
        m_part_busy[part].gather = omp_get_wtime() - start;
    }
}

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
    if constexpr (LaneContactLaw<Law>) {
        // Four at a time, a short last batch padded (pair_batch). Dissipation is added lane by lane in index
        // order, as the one-at-a-time loop (rolling resistance, or batches turned off) adds it.
        if (law.batches())
            for (; q < n; q += batch_lanes) {
                // The records the next batch adds to: a bonded pair's were written by the bond pass, long
                // enough ago to have left the near caches.
                const std::size_t ahead_end = std::min(n, q + record_ahead_pairs + batch_lanes);
                for (std::size_t l = q + record_ahead_pairs; l < ahead_end; ++l) {
                    const char* ri =
                        reinterpret_cast<const char*>(m_records.data() + m_pair_i_slot[touching[l]]);
                    const char* rj =
                        reinterpret_cast<const char*>(m_records.data() + m_pair_j_slot[touching[l]]);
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
    const ParticleStore& p = m_state.particles;
    VerletList& nl = m_neighbors;
    const std::uint32_t* pair_i = nl.pair_i.data();
    const std::uint32_t* pair_j = nl.pair_j.data();
    const Vec3* x = p.position.data();
    const double* r = p.radius.data();
    std::uint8_t* active = m_pair_active.data();
    std::size_t n = 0;
    if (m_settings.bonded_contact == BondedContact::bond_only && m_state.bonds.size() > 0) {
        // Suppressed by an intact bond (bond_only policy): no contact, history cleared.
        for (std::size_t k = begin; k < end; ++k) {
            const Vec3 d = x[pair_i[k]] - x[pair_j[k]];
            const double rsum = r[pair_i[k]] + r[pair_j[k]];
            const bool touch =
                !(d.squaredNorm() >= rsum * rsum) && m_state.bonds.find_intact(pair_i[k], pair_j[k]) < 0;
            if (touch)
                touching[n++] = static_cast<std::uint32_t>(k);
            else if (active[k])
                clear_pair(k);
            active[k] = touch ? 1 : 0;
        }
        return n;
    }
    for (std::size_t k = begin; k < end; ++k) {
        const std::uint32_t i = pair_i[k];
        const std::uint32_t j = pair_j[k];
        const Vec3 d = x[i] - x[j];
        const double rsum = r[i] + r[j];
        const std::uint8_t touch =
            d.squaredNorm() >= rsum * rsum ? 0 : 1;  // NaN touches: the law then flags it
        touching[n] = static_cast<std::uint32_t>(k);
        n += touch;
        if (__builtin_expect(active[k] > touch, 0))
            clear_pair(k);  // rare: most apart pairs were apart before
        active[k] = touch;
    }
    return n;
}

// Touching pairs pairs[0 .. count-1] (count <= batch_lanes) at once: the same kinematics and law as
// pair_kernel (without rolling resistance), one pair per lane, so every result has the bits the scalar
// kernel gives it.
template <class Law>
[[gnu::flatten]] void Simulation::pair_batch(const Law& law, const std::uint32_t* pairs, std::size_t count,
                                             double dt, double& dissipation, std::size_t& worst_pair) {
    using T = Lanes;
    const ParticleStore& p = m_state.particles;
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
        gather_lanes(m_state.velocity_end, ia), gather_lanes(m_state.velocity_end, ib),
        gather_lanes(m_state.angular_velocity_end, ia), gather_lanes(m_state.angular_velocity_end, ib));
    HertzCoefficients<T> c;
    V3<T> tangential;
    T max_overlap{};
    for (int l = 0; l < batch_lanes; ++l) {
        const HertzCoefficients<double> pc =
            law.lane_coefficients(m_materials.pair(p.material[ia[l]], p.material[ib[l]]));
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
    const auto r = law.evaluate(m, c, tangential, max_overlap, dt, m_plastic_contacts);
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
        m_state.pair_overlap[k] = m.overlap[l];
        m_state.pair_normal_force[k] = r.normal_force[l];
        m_state.pair_energy[k] = r.elastic_energy[l];
        dissipation += r.dissipation_power[l];
        if (m.overlap[l] > m_settings.max_overlap_ratio * std::min(ri[l], rj[l]))
            worst_pair = std::min(worst_pair, k);
    }
}

bool Simulation::bond_batch_applies(std::size_t k) const {
    // Damped bonds take the scalar path.
    if (m_bond_group_damped[k / batch_lanes]) return false;
    std::uint32_t intact;
    static_assert(sizeof intact == batch_lanes * sizeof m_state.bonds.intact[0]);
    std::memcpy(&intact, &m_state.bonds.intact[k], sizeof intact);
    return intact != 0;
}

// Bonds k .. k+batch_lanes-1 at once (k a multiple of batch_lanes: one group of BondStore::state_groups): the
// same generic update as bond_kernel (physics/bond/parallel_bond.hpp), one bond per lane, so every result has
// the bits the scalar kernel gives it. Lanes of broken bonds are computed and discarded.
template <class Bond>
[[gnu::flatten]] int Simulation::bond_batch(const Bond& bond, std::size_t k, double dt) {
    using T = Lanes;
    BondStore& bs = m_state.bonds;
    const ParticleStore& p = m_state.particles;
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
    bond.advance(m, prm.radius, prm.normal_stiffness, prm.shear_stiffness, dt, s, sigma, tau);
    const V3<T> f = s.normal_force * m.normal + s.shear_force;
    const V3<T> mt = s.twisting_moment * m.normal + s.bending_moment;
    V3<T> ti, tj;
    bond_torques(m, f, mt, ti, tj);
    // A broken bond's lane keeps its history; its results were zeroed when it broke.
    Mask4 intact;
    for (int l = 0; l < batch_lanes; ++l) intact[l] = bs.intact[k + l] ? -1 : 0;
    group = {sel(intact, s.normal_force, group.normal_force), sel(intact, s.shear_force, group.shear_force),
             sel(intact, s.twisting_moment, group.twisting_moment),
             sel(intact, s.bending_moment, group.bending_moment), sel(intact, s.normal, group.normal)};
    // Failure: the law's test (failure_mode's), lane by lane.
    const Mask4 fails = intact & bond.reaches_strength(sigma, tau, prm.tensile_strength, prm.shear_strength);
    const Mask4 transmits = intact & ~fails;  // its records get the results, the others zeros
    int failures = 0;
    for (int l = 0; l < batch_lanes; ++l) {
        const std::size_t q = k + l;
        m_bond_failed[q] = BondFailure::none;
        if (!intact[l]) continue;
        m_state.bond_sigma[q] = sigma[l];
        m_state.bond_tau[q] = tau[l];
        if (!fails[l]) continue;
        m_bond_failed[q] = bond.failure_mode(bs.params[q], sigma[l], tau[l]);
        ++failures;
    }
    const V3<T> zero{T{}, T{}, T{}};  // +0, as Contribution{}
    store_records(m_records.data(), m_bond_a_slot.data() + k, sel(transmits, f, zero),
                  sel(transmits, ti, zero));
    store_records(m_records.data(), m_bond_b_slot.data() + k, sel(transmits, -f, zero),
                  sel(transmits, tj, zero));
    return failures;
}

}  // namespace ob
