#pragma once
// Simulation: owns the particle store, the boundaries and the neighbour list, and advances them with
// velocity Verlet. step() reads as the algorithm (see ARCHITECTURE.md):
//
//   boundaries      the hammer's half kick; walls and hammer drift
//   particles       half kick, drift, end-of-step velocity estimate, neighbour displacement test
//   neighbours      rebuild the Verlet list if some particle moved more than its margin
//   forces          bonds, then particle pairs (a bonded pair adds its contact to its bond's records), then
//                   per particle walls and hammer, the fixed-order sum, gravity, the second half kick and
//                   the per-particle checks (engine/checks.hpp); bond breaks in bond order
//   ledger          dissipation and boundary work from fixed-block sums; flagged checks -> NumericalError
//
// The force pass is the batched backend (engine/batched/) or the scalar reference pass it is tested against
// (engine/reference_pass.cpp); both call the one-at-a-time kernels of engine/scalar_kernels.hpp or the same
// laws over lanes.
// No global state: thread count, laws and tolerances are settings of this object.
#include "core/lanes.hpp"
#include "core/types.hpp"
#include "engine/work_partition.hpp"
#include "neighbor/verlet_list.hpp"
#include "physics/contact/hertz_mindlin.hpp"
#include "physics/contact/linear_spring.hpp"
#include "physics/bond/parallel_bond.hpp"
#include "physics/material.hpp"
#include "state/bond_store.hpp"
#include "state/particle_store.hpp"
#include "state/rigid_bodies.hpp"

#include <cstdint>
#include <optional>
#include <variant>
#include <vector>

namespace ob {

/// Runtime choice of the contact law; visited once per loop, never per pair.
using ContactLaw = std::variant<HertzMindlin, LinearSpring>;
/// The contact laws by name, in ContactLaw's order (`contact.law`, io/config_names.hpp).
enum class ContactLawKind { hertz_mindlin, linear_spring };
static_assert(std::variant_size_v<ContactLaw> == 2, "a ContactLaw alternative needs its ContactLawKind");
inline ContactLawKind kind_of(const ContactLaw& law) { return static_cast<ContactLawKind>(law.index()); }

/// Runtime choice of the bond law; visited once per bond loop, never per bond.
using BondLaw = std::variant<ParallelBond>;
/// The bond laws by name, in BondLaw's order (`bonds.law`, io/config_names.hpp).
enum class BondLawKind { parallel_bond };
static_assert(std::variant_size_v<BondLaw> == 1, "a BondLaw alternative needs its BondLawKind");
inline BondLawKind kind_of(const BondLaw& law) { return static_cast<BondLawKind>(law.index()); }

/// What a bonded pair does when its spheres also overlap.
enum class BondedContact {
    additive,   ///< the contact law acts in addition to the bond (EDEM "Hertz-Mindlin with bonding")
    bond_only,  ///< the contact law is suppressed while the bond is intact (LAMMPS BPM special bonds)
};

/// The force pass's implementation (the results are the same bits; a test compares them).
enum class ForceBackend {
    batched,    ///< threads, blocks, four-lane batches, record layout and prefetching (the default)
    reference,  ///< serial, one bond and one pair at a time through the scalar kernels: the oracle
};

struct SimulationSettings {
    double dt = 0.0;              ///< time step (s)
    Vec3 gravity = Vec3::Zero();  ///< m/s^2
    ContactLaw contact = HertzMindlin{};
    BondLaw bond = ParallelBond{};
    NeighborSettings neighbor{};
    int threads = 1;
    Vec3 domain_lo = Vec3::Constant(-1e30);  ///< particles must stay inside [domain_lo, domain_hi] (m)
    Vec3 domain_hi = Vec3::Constant(1e30);
    double max_overlap_ratio = 0.25;  ///< overlap / smaller radius that counts as a blow-up
    BondedContact bonded_contact = BondedContact::additive;
    /// Cundall's non-viscous local damping alpha in [0, 1): F_i -= alpha |F_i| sign(v_i) per component
    /// (quasi-static relaxation only; 0 for dynamics).
    double local_damping = 0.0;
    /// Which force pass runs the steps: the batched backend (engine/batched/), or the plain scalar reference
    /// pass it is tested against (engine/reference_pass.cpp: one thread, one item at a time, the same bits).
    ForceBackend force_backend = ForceBackend::batched;
};

/// A constant external force and torque on one particle (N, N m).
struct ExternalLoad {
    ParticleId particle = 0;
    Vec3 force = Vec3::Zero();
    Vec3 torque = Vec3::Zero();
};

/// Energies at one instant and dissipation accumulated since the start (J).
struct EnergyLedger {
    double kinetic_translational = 0.0;
    double kinetic_rotational = 0.0;
    double gravitational = 0.0;  ///< -m g . x summed over particles and hammer (zero at the origin)
    double contact_elastic = 0.0;
    double hammer_kinetic = 0.0;
    double bond_elastic = 0.0;          ///< strain energy of the intact bonds
    double dissipated_contact = 0.0;    ///< damping, friction and rolling resistance, accumulated
    double dissipated_bond = 0.0;       ///< bond damping, accumulated
    double dissipated_local = 0.0;      ///< local (Cundall) damping, accumulated
    double bond_energy_released = 0.0;  ///< strain energy the bonds held when they broke, accumulated
    double boundary_work = 0.0;         ///< work done on the particles by moving walls and loads, accumulated
    /// The contact and kinetic energy the crushes released, accumulated (the crushed grains' bonds' strain
    /// energy is in bond_energy_released).
    double crushed_energy = 0.0;

    /// Total mechanical energy plus what has left it; constant for a closed system.
    double balance() const {
        return kinetic_translational + kinetic_rotational + gravitational + contact_elastic + bond_elastic +
               hammer_kinetic + dissipated_contact + dissipated_bond + dissipated_local +
               bond_energy_released + crushed_energy - boundary_work;
    }
};

/// Where the time of the steps went (s, accumulated over step() calls since the start or reset_timing()).
/// Part t of each pass runs on thread t when the runtime gives the team all the threads asked for.
struct StepTiming {
    struct Part {
        double first_pass = 0.0;   ///< half kick, drift, orientation, list displacement test
        double pairs_bonds = 0.0;  ///< the pair and bond blocks
        double gather = 0.0;       ///< boundary contacts, the per-particle sums and the second half kick
    };
    std::uint64_t steps = 0;
    double wall = 0.0;            ///< inside step()
    double teams = 0.0;           ///< inside the passes' OpenMP teams (wall time)
    double neighbor_build = 0.0;  ///< list rebuilds
    std::uint64_t neighbor_builds = 0;
    std::vector<Part> parts;
    /// A part's time in the teams outside its passes: barriers, the teams' start and end.
    double waiting(std::size_t part) const {
        const Part& p = parts[part];
        return teams - p.first_pass - p.pairs_bonds - p.gather;
    }
    /// The steps' time outside the teams and the rebuilds: serial step code, and the extra passes of
    /// external loads and local damping.
    double other() const { return wall - teams - neighbor_build; }
};

/// Last evaluated state of one contact with a boundary body (for output and tests).
struct BoundaryContactState {
    double overlap = 0.0;       ///< m, > 0 when in contact
    double normal_force = 0.0;  ///< N
    Vec3 force = Vec3::Zero();  ///< on the particle (N)
};

/// One crushed particle (engine/crushing.cpp).
struct CrushEvent {
    double time = 0.0;  ///< s
    std::uint64_t step = 0;
    ParticleId id = 0;
    double force = 0.0;     ///< N, the contact force that crushed it
    double diameter = 0.0;  ///< m, the grain's diameter before it crushed
};

/// The dynamic state a Simulation carries from one step to the next: held as one member
/// (Simulation::m_state) that the step code reads and writes, and exported whole (SimulationState). With the
/// same settings, materials and external loads (the case's), import_state() of an export_state() continues
/// the run bit for bit (checkpoints, docs/checkpoints.md). The per-pair and per-bond results of the last
/// evaluation are included because output and energy() read them between steps; scratch that every step
/// rewrites before reading is not.
struct DynamicState {
    ParticleStore particles;  ///< storage order as it is (the neighbour list's indices refer to it)
    std::vector<PlaneWall> walls;
    std::optional<GuidedCylinder> hammer;
    BondStore bonds;  ///< with states, intact flags, failures and the break log
    double time = 0.0;
    std::uint64_t steps = 0;
    // Boundary contacts: history and last state per wall and particle, and per particle with the hammer.
    std::vector<std::vector<ContactHistory>> wall_history;  ///< [wall][particle]
    std::vector<std::vector<BoundaryContactState>> wall_state;
    std::vector<ContactHistory> hammer_history;
    std::vector<BoundaryContactState> hammer_state;
    /// Per particle: 1 if the last evaluation found a wall or hammer contact. When 0, all the particle's
    /// wall and hammer history/state entries above are zero (only the boundary kernels write them).
    std::vector<std::uint8_t> boundary_touching;
    std::vector<double> boundary_energy;  ///< per particle, elastic energy of its boundary contacts (J)
    std::vector<double> hammer_axial;  ///< per particle, its contact force on the hammer along the axis (N)
    double hammer_axial_force = 0.0;   ///< their sum at the last evaluation (N)
    double hammer_acceleration = 0.0;  ///< the hammer's half kick at the next step uses it
    /// End-of-step velocity estimates v + F/m dt/2 for the viscous terms (see ContactKinematics).
    std::vector<Vec3> velocity_end, angular_velocity_end;
    // The last evaluation's per-pair (neighbour-list order) and per-bond results.
    std::vector<double> pair_overlap, pair_normal_force, pair_energy;
    std::vector<double> bond_sigma, bond_tau;
    // The energy ledger's accumulators (J).
    double dissipated_contact = 0.0;
    double dissipated_bond = 0.0;
    double dissipated_local = 0.0;
    double bond_released = 0.0;
    double boundary_work = 0.0;
    // Crushable particles (Simulation::set_crushing): per particle the contact force that crushes it (N,
    // +inf for one that cannot; empty when none can) and the radius ratio of its remnant, the dust, the
    // crushes in order, and the energy the crushes released (J, accumulated).
    std::vector<double> crushing_force;
    std::vector<double> remnant_ratio;
    std::vector<std::uint8_t> dust;  ///< per particle, 1 once crushed below the dust diameter
    double dust_diameter = 0.0;      ///< m: a remnant smaller than this is dust
    std::vector<CrushEvent> crushes;
    double crushed_energy = 0.0;
};

/// DynamicState with the exported form of what the Simulation keeps in its own layouts: the neighbour list,
/// and the last evaluation's forces and torques per pair and per bond (a bonded pair and its bond share one
/// result, bond + contact, see Simulation::m_records: both entries hold it).
struct SimulationState : DynamicState {
    VerletListState neighbors;
    std::vector<Vec3> pair_force, pair_torque_i, pair_torque_j;
    std::vector<Vec3> bond_force, bond_torque_i, bond_torque_j;
};

class Simulation {
public:
    Simulation(ParticleStore particles, MaterialTable materials, SimulationSettings settings);

    void add_wall(const PlaneWall& wall);
    void set_hammer(const GuidedCylinder& hammer);
    /// Installs the bonds (their ends are particle ids of this simulation).
    void set_bonds(BondStore bonds);
    void add_external_load(const ExternalLoad& load);
    /// Makes the particles crushable. Per storage index: `force`, the largest contact normal force the
    /// particle survives (N; +inf: it never crushes), and `remnant_ratio` in (0, 1], the radius of what is
    /// left of it over its radius. A particle whose largest contact normal force reaches its crushing force
    /// at the end of a step crushes: its bonds break (BondFailure::crushed) and it goes on as its remnant,
    /// a sphere of the same mass and the smaller radius that keeps carrying load, as strong as the grain
    /// was (its crushing force scales with the square of its diameter). A remnant crushes again in the
    /// same way; one that would be smaller than `dust_diameter` (m) is dust instead: held where it is,
    /// out of the neighbour list and every boundary contact. The forces are evaluated again at once, and
    /// the contact and kinetic energy the crushes released go to EnergyLedger::crushed_energy
    /// (engine/crushing.cpp). Throws std::invalid_argument unless the arrays have one valid value per
    /// particle.
    void set_crushing(std::vector<double> force, std::vector<double> remnant_ratio, double dust_diameter);
    /// Whether some particle can crush (set_crushing was called), and the crushes so far, in order.
    bool crushable() const { return !m_state.crushing_force.empty(); }
    const std::vector<CrushEvent>& crushes() const { return m_state.crushes; }

    /// Advances one time step (initialises forces on the first call).
    void step();
    void run_steps(std::uint64_t n);

    double time() const { return m_state.time; }
    std::uint64_t step_count() const { return m_state.steps; }
    double dt() const { return m_settings.dt; }
    /// Changes the time step from the next step on (velocity Verlet takes a new step at any step boundary;
    /// the drop weight loop lowers it where a pinched bed needs it, see engine/stable_step.hpp).
    void set_dt(double dt);
    const SimulationSettings& settings() const { return m_settings; }
    const ParticleStore& particles() const { return m_state.particles; }
    const MaterialTable& materials() const { return m_materials; }
    const std::vector<PlaneWall>& walls() const { return m_state.walls; }
    const std::optional<GuidedCylinder>& hammer() const { return m_state.hammer; }
    const VerletList& neighbors() const { return m_neighbors; }
    const BondStore& bonds() const { return m_state.bonds; }
    /// Elastic force of bond k on its first particle at the last evaluation, F_n n + F_t from its state
    /// (zero for a broken bond; a damped bond's viscous term is not included).
    Vec3 bond_force(std::size_t k) const;
    const std::vector<double>& bond_tensile_stress() const { return m_state.bond_sigma; }
    const std::vector<double>& bond_shear_stress() const { return m_state.bond_tau; }
    /// Mutable particle access for set-up code (changing radii or positions): call refresh_forces() after.
    ParticleStore& particles_for_setup() {
        m_initialised = false;
        return m_state.particles;
    }

    /// Contact force of the particles on the hammer along its axis at the last step (N).
    double hammer_axial_force() const { return m_state.hammer_axial_force; }

    /// Per-pair results of the last force evaluation, indexed like neighbors().
    const std::vector<double>& pair_overlap() const { return m_state.pair_overlap; }
    const std::vector<double>& pair_normal_force() const { return m_state.pair_normal_force; }
    /// Force on particle pair_i[k] from pair k (N); for a pair joined by a bond, the bond's force is included
    /// (its contact and bond share one record, see m_records).
    Vec3 pair_force(std::size_t k) const { return m_records[m_pair_i_slot[k]].force; }
    /// Contact state of particle (storage index) k with wall w, and with the hammer.
    const BoundaryContactState& wall_contact(std::size_t w, std::size_t k) const {
        return m_state.wall_state[w][k];
    }
    const BoundaryContactState& hammer_contact(std::size_t k) const { return m_state.hammer_state[k]; }

    /// Where the steps' time went since the start or the last reset_timing().
    const StepTiming& timing() const { return m_timing; }
    void reset_timing() { m_timing = StepTiming{}; }

    /// Energies now; the dissipation terms are accumulated over all steps taken.
    EnergyLedger energy() const;

    /// Recomputes forces at the current state without advancing (e.g. after editing particles).
    void refresh_forces();

    /// The dynamic state (see SimulationState), and its restoration into a Simulation made with the same
    /// settings, materials and external loads. import_state throws std::invalid_argument if the state does
    /// not fit this simulation (another particle count, walls, hammer or an inconsistent array).
    SimulationState export_state() const;
    void import_state(SimulationState state);

private:
    /// A force pass's totals over its team: the first pair over the overlap limit (as a serial scan finds
    /// it; the pair count when none), the bonds failing in it, the per-particle check flags.
    struct PassTotals {
        std::size_t worst_pair = 0;
        int failures = 0;
        int flags = 0;
    };
    void initialise();
    /// The hammer's first half kick, then walls and hammer drift over dt.
    void move_boundaries(double dt);
    void rebuild_neighbors();
    /// Adds the step's dissipation and boundary work to the ledger (fixed-order block sums).
    void book_ledger(double dt);
    /// Records the step's time per part, and feeds the work shares.
    void book_timing(double step_start);
    /// The particles' first pass and, if the list still holds, the force pass (the backend's); true if the
    /// forces were computed.
    bool drift_and_forces(double dt, bool kick, bool listed);
    /// The force pass of the settings' backend and contact law.
    void force_pass(double dt, bool kick);
    /// The two backends' entry points (engine/batched/pass.cpp, engine/reference_pass.cpp).
    bool batched_drift_and_forces(double dt, bool kick, bool listed);
    void batched_force_pass(double dt, bool kick);
    bool reference_drift_and_forces(double dt, bool kick, bool listed);
    void reference_force_pass(double dt, bool kick);
    /// The reference pass: serial, one bond and one pair at a time through the scalar kernels.
    template <class Law>
    void reference_pass(const Law& law, double dt, bool kick);
    /// Zeroes pair k's results and history once it is apart (its records too unless a bond shares them).
    void clear_pair(std::size_t k);
    /// Evaluates all forces; contact histories advance by history_dt (0 when re-evaluating in place).
    /// With `kick`, the same pass applies the second half kick and flags the per-particle checks.
    void compute_forces(double history_dt, bool kick);
    /// What follows the force pass: bond breaks, external loads, local damping, the hammer's force.
    void finish_forces(double history_dt);
    template <class Law, class Bond>
    void force_pass_with(const Law& law, const Bond& bond, double dt, bool kick);
    /// The force pass's array sizes and thread ranges, before its team starts.
    void prepare_force_pass();
    /// Keeps a finished force pass's totals for finish_forces() and the step's checks.
    void store_pass_totals(const PassTotals& totals);
    /// The force pass as run by each thread of a team (an OpenMP parallel region already started): bonds, a
    /// barrier, pairs, a barrier, then the per-particle sums; the team's totals are combined into `totals`.
    template <class Law, class Bond>
    void force_pass_team(const Law& law, const Bond& bond, double dt, bool kick, PassTotals& totals);
    /// The three phases of force_pass_team for one thread (t of nt): its bond blocks, its pair blocks, its
    /// particle blocks (boundaries, sum, second half kick, checks).
    template <class Bond>
    void bond_phase(const Bond& bond, std::size_t t, std::size_t nt, double dt, int& failures);
    template <class Law>
    void pair_phase(const Law& law, std::size_t t, std::size_t nt, double dt, std::size_t& worst_pair);
    template <class Law>
    void gather_phase(const Law& law, std::size_t t, std::size_t nt, double dt, bool kick, int& flags);
    /// One thread's share of the step's first pass (half kick, drift, end-of-step velocity estimate,
    /// orientation, displacement test) on the particle blocks of `part`; true if a particle moved past the
    /// list's limit.
    bool drift_part(std::size_t part, double dt, const Vec3* x_build, double limit2, const double* limits2);
    /// The step's first pass and, when the list needs no rebuild (`listed` and no particle moved past its
    /// limit), the force pass in the same team: one fork and join per step instead of two. Returns true if
    /// the force pass ran.
    template <class Law, class Bond>
    bool drift_and_force_pass(const Law& law, const Bond& bond, double dt, bool kick, bool listed);
    /// Evaluates the pairs begin .. end-1 of one block of the force pass; returns how many touch.
    template <class Law>
    std::size_t pair_block(const Law& law, std::size_t begin, std::size_t end, double dt, double& dissipation,
                           std::size_t& worst_pair);
    /// Writes the pairs of begin .. end-1 whose spheres touch (and whose contact no intact bond suppresses)
    /// to `touching`, in index order, and returns their number; the others' results and history are zeroed
    /// (once).
    std::size_t touching_pairs(std::size_t begin, std::size_t end, std::uint32_t* touching);
    /// Evaluates touching pair k.
    template <class Law>
    void pair_kernel(const Law& law, std::size_t k, double dt, double& dissipation, std::size_t& worst_pair);
    /// Evaluates touching pairs pairs[0 .. count-1] (count <= lane_count) at once (the same bits as
    /// pair_kernel; no rolling resistance).
    template <class Law>
    void pair_batch(const Law& law, const std::uint32_t* pairs, std::size_t count, double dt,
                    double& dissipation, std::size_t& worst_pair);
    /// True if particle a is clear of every wall: each gap, computed as boundary_kernel does, is >= 0.
    bool clear_of_walls(std::size_t a) const;
    template <class Law>
    void boundary_kernel(const Law& law, std::size_t a, double dt, Vec3& force, Vec3& torque,
                         double& dissipation, double& power);
    /// What boundary_kernel sums over a particle's boundary contacts (in wall order, then the hammer).
    struct BoundarySums {
        Vec3& force;
        Vec3& torque;
        double energy = 0.0;
        double dissipation = 0.0;
        double power = 0.0;  ///< delivered by moving walls
    };
    /// Particle a's contacts with the walls, and with the hammer; true if it touches one.
    template <class Law>
    bool wall_contacts(const Law& law, std::size_t a, double dt, bool touched_before, BoundarySums& sums);
    template <class Law>
    bool hammer_contact(const Law& law, std::size_t a, double dt, bool touched_before, BoundarySums& sums);
    /// Evaluates bond k; true if it fails in this step.
    template <class Bond>
    bool bond_kernel(const Bond& bond, std::size_t k, double dt);
    /// Power of the damped bonds' damping forces and moments at the velocities after the step's second kick
    /// (W, > 0 when dissipating); see the definition.
    double bond_damping_power();
    /// Whether bonds k .. k+lane_count-1 can be evaluated as one batch (undamped, some intact).
    bool bond_batch_applies(std::size_t k) const;
    /// Evaluates bonds k .. k+lane_count-1 at once (the same bits as bond_kernel); returns the failures.
    template <class Bond>
    int bond_batch(const Bond& bond, std::size_t k, double dt);
    void process_bond_breaks(double dt);
    /// Breaks intact bond k in `mode`: marks it, books the strain energy it `released` and logs the break
    /// at `time`, `step` and `position`.
    void break_bond(std::uint32_t k, BondFailure mode, double released, double time, std::uint64_t step,
                    const Vec3& position);
    /// After a step: crushes the particles whose largest contact force reached their crushing force, and
    /// evaluates the forces again if some did.
    void crush_particles();
    /// Crushes particle a under `force`: breaks its bonds and leaves its remnant, or dust; true for dust.
    bool crush_particle(std::size_t a, double force);
    /// Particle a turns to dust: held, out of every boundary contact (crush_particles then drops its pairs
    /// from the list).
    void turn_to_dust(std::size_t a);
    /// The contact energy (pairs and boundaries) and the particles' kinetic energy now (J).
    double crush_sensitive_energy() const;
    /// energy()'s kinetic (translational, rotational) and contact elastic terms, into `e`.
    void contact_and_kinetic_energy(EnergyLedger& e) const;
    std::vector<double> m_crush_load;  // per particle, the largest contact normal force (crush_particles)
    void apply_local_damping();
    /// Orientations of particles k .. k+count-1 (count <= 4) by their angular velocity over dt, in lanes.
    void rotate_four(std::size_t k, std::size_t count, double dt);
    void kick_particles();
    void check_state() const;
    /// The per-thread ranges of pair, bond and particle blocks, recomputed when the shares or the block
    /// counts changed (see WorkShares).
    void prepare_splits();

    DynamicState m_state;  // what a later step reads (export_state() copies it whole)
    MaterialTable m_materials;
    SimulationSettings m_settings;
    VerletList m_neighbors;

    bool m_initialised = false;

    // Results of pairs and bonds, kept where the per-particle sum reads them. A pair or bond writes one
    // record for each of its two particles: the force on that particle (the j- and b-ends' negated) and the
    // torque on it. A pair joined by a bond has no records of its own: the bonds are evaluated first, and
    // such a pair, while its spheres touch, adds its contact to its bond's records (bond + contact, in that
    // order). Whether a bonded pair is in the neighbour list does not change a sum: apart, it adds nothing,
    // whatever the skin. A particle's records lie together, [m_record_begin[a], m_record_begin[a+1]), in
    // the order its sum adds them: its unbonded j-side pairs ascending, its unbonded i-side pairs, its
    // a-side bonds, its b-side bonds. So the sum streams through one range of memory instead of following
    // indices.
    struct Contribution {
        Vec3 force = Vec3::Zero();   ///< on the particle (N)
        Vec3 torque = Vec3::Zero();  ///< on the particle (N m)
    };
    std::vector<Contribution> m_records;        // two per unbonded pair and two per bond (layout_records)
    std::vector<std::uint32_t> m_record_begin;  // per particle, and the total at the end
    std::vector<std::uint32_t> m_pair_i_slot, m_pair_j_slot;  // per pair: where its two records are
    std::vector<std::uint32_t> m_bond_a_slot, m_bond_b_slot;  // per bond: where its two records are
    static constexpr std::uint32_t no_bond = UINT32_MAX;
    std::vector<std::uint32_t> m_pair_bond;  // per pair: the bond whose records it shares, or no_bond
    bool m_records_stale = true;             // the bonds changed since layout_records()
    struct BondParameterLanes {  // what a batch reads of bonds 4g .. 4g+3's parameters, one lane per bond
        F64x4 radius, normal_stiffness, shear_stiffness, tensile_strength, shear_strength;
    };
    std::vector<BondParameterLanes> m_bond_parameter_groups;  // bonds 4g .. 4g+3 (layout_bond_slots)
    std::vector<std::uint8_t> m_bond_group_damped;            // 1 if a bond of group g is damped
    /// Lays out the records for the current neighbour list and bonds (after BondStore::index()), all zero:
    /// the next force pass writes every pair's (each is active after a build) and every intact bond's.
    void layout_records();
    /// Fills the batches' parameter groups (after BondStore::index()); the records follow at the next pass.
    void layout_bond_slots();
    /// Pair k or bond k acts with force f on its first particle, -f on its second.
    void store_pair(std::size_t k, const Vec3& f, const Vec3& torque_i, const Vec3& torque_j) {
        m_records[m_pair_i_slot[k]] = {f, torque_i};
        m_records[m_pair_j_slot[k]] = {-f, torque_j};
    }
    void store_bond(std::size_t k, const Vec3& f, const Vec3& torque_i, const Vec3& torque_j) {
        m_records[m_bond_a_slot[k]] = {f, torque_i};
        m_records[m_bond_b_slot[k]] = {-f, torque_j};
    }
    /// Lane l of (f, t) to recs[slot[l]], for the four lanes of a batch.
    static void store_records(Contribution* recs, const std::uint32_t* slot, const V3<F64x4>& f,
                              const V3<F64x4>& t);
    /// Bonded pair k adds its contact to its bond's records (which the bond pass wrote in this pass).
    void add_pair(std::size_t k, const Vec3& f, const Vec3& torque_i, const Vec3& torque_j) {
        Contribution& ri = m_records[m_pair_i_slot[k]];
        Contribution& rj = m_records[m_pair_j_slot[k]];
        ri = {ri.force + f, ri.torque + torque_i};
        rj = {rj.force + (-f), rj.torque + torque_j};
    }
    /// Lanes 0 .. count-1 of a pair batch to recs[slot[l]]: stored (store_records' bits), or added to the
    /// record (add_pair's bits) where `bonded`.
    static void add_pair_records(Contribution* recs, const std::uint32_t* slot, const Mask4& bonded,
                                 std::size_t count, const V3<F64x4>& f, const V3<F64x4>& t);
    // 1 while pair k's results or history may be non-zero; a separated pair whose entry is 0 is skipped
    // (its zeros are already stored). Set for every pair after a neighbour-list build.
    std::vector<std::uint8_t> m_pair_active;
    std::size_t m_pair_list_build = 0;              // VerletList::builds() the pair arrays were sized for
    std::vector<double> m_pair_dissipation_blocks;  // per block of the force pass (fixed-order ledger sums)
    // Load balance of the passes: which thread computes which blocks (never changes a result).
    WorkShares m_force_shares, m_particle_shares;  // pairs and bonds; particles (first pass and gather)
    std::vector<std::size_t> m_pair_split, m_bond_split, m_particle_split;  // per thread: first block
    std::vector<std::uint32_t> m_pair_block_touching;  // touching pairs per pair block at the last pass
    std::vector<std::uint32_t> m_bond_block_intact;    // intact bonds per bond block when split
    struct SplitKey {                                  // what the splits were computed for
        std::size_t parts = 0, particles = 0, pairs = 0, bonds = 0, list_builds = 0;
        std::uint64_t force_version = 0, particle_version = 0;
        bool operator==(const SplitKey&) const = default;
    };
    SplitKey m_split_key;
    struct alignas(64) PartClock {  // one cache line per thread: each writes only its own
        double force = 0.0;         // busy seconds in this step's pair and bond pass
        double first_pass = 0.0;    // in its first pass
        double gather = 0.0;        // and in its gather
    };
    StepTiming m_timing;
    double m_step_team_seconds = 0.0;  // this step's parallel regions of the passes, wall time
    std::vector<PartClock> m_part_busy;
    std::vector<double> m_part_seconds;
    std::vector<double> m_boundary_dissipation_blocks;
    std::vector<double> m_boundary_power_blocks;  // power delivered by moving walls, per block of particles

    std::vector<ExternalLoad> m_loads;
    // Per bond (sized when some bond is damped): the damping force and moment on its a-end from the last
    // force pass, zero for a bond that broke in it.
    std::vector<Vec3> m_bond_damping_force;
    std::vector<Vec3> m_bond_damping_moment;
    std::vector<BondFailure> m_bond_failed;            // this step's failures, processed in bond order
    std::vector<std::uint32_t> m_bond_block_failures;  // how many per bond block, in the last force pass
    std::size_t m_bond_failures = 0;                   // how many, in the last force pass
    bool m_bond_damped = false;                        // some bond has viscous damping
    bool m_plastic_contacts = false;    // some material pair has an elastic-plastic normal contact
    std::vector<double> m_local_power;  // per particle, local damping

    std::vector<double>
        m_reduce_scratch;  // block sums of the fixed-order reductions (no allocation per step)
    mutable std::vector<std::uint8_t> m_flags;  // per-particle check results (CheckFlags, engine/checks.hpp)
    // Checks flagged by the last force pass (OR of the per-particle flags, first pair over the overlap
    // limit).
    int m_pass_flags = 0;
    std::size_t m_pass_worst_pair = 0;
};

}  // namespace ob
