#pragma once
// Scenario `drop_weight`: the JKTech drop weight test on a bonded specimen (seed paper §3, §5).
//
// The specimen rests on a rigid anvil (the plane z = 0), each lump (replicate) a new packing seed in a
// random pose (a random face down, a random turn about the vertical); a guided flat-ended cylinder (the
// hammer) starts `start_gap` above its highest point with the free-fall speed sqrt(2 g h) (the fall itself
// is not simulated). The drop height is given, or set from a specific energy Ecs: h = Ecs m / (M g), m the
// specimen mass, M the hammer mass (1 kWh/t = 3600 J/kg). The impact runs its full stroke: it ends when the
// hammer is at rest (for quiet_time) or rebounding (its bounce over), and breakage has stopped (at most
// `quiet_break_fraction` of the bonds broke within the last `quiet_time`); `max_time` is a safety limit whose
// end is reported as a failed end criterion. The step is re-checked during the run against the contacts' and
// bonds' stiffness as they are (engine/stable_step.hpp). Fragments (clusters of intact bonds) are sized and
// sieved; the lumps are pooled by mass, as the test pools its 10, and run side by side on the threads given.
#include "analysis/fragment_size.hpp"
#include "analysis/fragments.hpp"
#include "analysis/psd.hpp"
#include "engine/simulation.hpp"
#include "integrate/time_step.hpp"
#include "scenario/lump_draws.hpp"
#include "scenario/specimen.hpp"

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace ob {

struct DropWeightTest {
    std::optional<double> specific_energy;  ///< Ecs (J/kg); sets the drop height from the specimen mass
    std::optional<double> drop_height;      ///< m, used when no specific energy is given
    double hammer_mass = 0.0;               ///< kg
    std::string label;                      ///< e.g. "0.10" (kWh/t)
};

struct DropWeightSpec {
    std::vector<DropWeightTest> tests;
    MaterialIndex hammer_material = 0;
    MaterialIndex anvil_material = 0;
    double hammer_diameter = 0.1;  ///< m
    int replicates = 1;
    double start_gap = 1e-4;    ///< m between the hammer face and the specimen's top
    double max_time = 0.1;      ///< s; a safety limit: an impact that reaches it failed its end criterion
    double quiet_time = 0.001;  ///< s: the window in which breakage must have stopped
    /// Breakage has stopped when at most this fraction of the bonds formed broke within quiet_time (a
    /// stressed bond network keeps shedding the odd bond long after the fragments have formed).
    double quiet_break_fraction = 1e-3;
    /// The hammer is at rest once its speed has stayed below this fraction of the impact speed for
    /// quiet_time (0.1: it keeps less than 1 % of its impact kinetic energy).
    double rest_speed_fraction = 0.1;
    LumpPose pose = LumpPose::random_face;
    /// Lump-to-lump scatter: each lump's bond strengths times one lognormal factor of mean 1 and this
    /// coefficient of variation, drawn from its seed (0: off). The test's lumps differ far more than the
    /// bonds within one lump.
    double lump_strength_cov = 0.0;
    /// Lumps run at once (each with threads / lumps_at_once threads); 0: as many as the threads allow.
    int lumps_at_once = 0;
    /// A lump that fails numerically (an overlap past limits.max_overlap_ratio, a particle leaving the
    /// domain): false stops the run (exit code 3); true ends that lump there, reports it as failed and pools
    /// its fragments as they are.
    bool keep_failed_lumps = false;
    int frame_replicates = 1;       ///< ParaView frames are written for lumps 0 .. frame_replicates-1
    double series_interval = 1e-5;  ///< s between rows of the hammer's time series
    SizeMeasure size_measure = SizeMeasure::sieve;
    std::vector<double> sieves;   ///< m, descending (default: the test's series)
    double original_size = 0.0;   ///< m, for t10 (default: geometric mean of the envelope's dimensions)
    double frame_interval = 0.0;  ///< s between ParaView frames (0: only the final state)
    /// The scored tests' band and floor (analysis/score_band.hpp): pools resampled (0: none) and lumps per
    /// pool (the measured test's lumps). The band is analysis of the lumps: it changes no result of theirs.
    int bootstrap_samples = 2000;
    int lumps_per_test = 10;
};

/// Settings shared with the rest of the case.
struct DropWeightSetup {
    SpecimenSpec specimen;
    /// A specimen read from a directory (orebreak specimen's output) instead of building one per
    /// replicate; replicate r > 0 then uses it under a random rotation seeded by r.
    std::optional<Specimen> prebuilt;
    std::vector<BasicType> types;
    BondFormationRules bond_rules;
    BondedContact bonded_contact = BondedContact::additive;
    ContactLaw contact = HertzMindlin{};
    BondLaw bond_law = ParallelBond{};
    TimeStepSettings time;
    std::optional<double> requested_dt;
    bool force_dt = false;
    double max_overlap_ratio = 0.25;
    /// Steps between re-checks of the stable step against the contacts and bonds as they are
    /// (engine/stable_step.hpp); 0: the set-up step throughout.
    int recheck_every_steps = 10;
    double neighbor_skin = 0.0;  ///< m; 0 = the engine's choice
    int threads = 1;
    /// Where the lumps' packings are kept for the run's other tests (or a calibration's other points); null:
    /// each lump is packed anew. Either way the same bits (scenario/packing_cache.hpp).
    std::shared_ptr<PackingCache> packings;
};

struct EnergyAccount {
    double input = 0.0;               ///< J, M g h (the nominal drop energy)
    double delivered = 0.0;           ///< J, the hammer's loss of kinetic + potential energy
    double bond_released = 0.0;       ///< J, strain energy of the bonds when they broke
    double contact_dissipated = 0.0;  ///< J, damping, friction and rolling resistance
    double bond_dissipated = 0.0;     ///< J, bond damping
    double kinetic_left = 0.0;        ///< J, particles at the end
    double elastic_left = 0.0;        ///< J, contacts and bonds at the end
    double crushed = 0.0;             ///< J, kinetic and contact energy of the particles as they crushed
    double closure = 0.0;             ///< (change of total - dissipation) / input: 0 when the ledger closes
};

/// One row of the hammer's time series.
struct HammerSample {
    double time = 0.0;      ///< s
    double height = 0.0;    ///< m, the hammer face above the anvil
    double velocity = 0.0;  ///< m/s along +z
    double force = 0.0;     ///< N, the particles' push on the hammer along +z
    std::uint64_t bonds_broken = 0;
    double dt = 0.0;  ///< s, the step in use
};

/// How an impact ended.
enum class ImpactEnd {
    running,            ///< not ended yet
    hammer_at_rest,     ///< at rest on the fragments, breakage stopped
    hammer_rebounding,  ///< rebounding, breakage stopped
    max_time,           ///< the safety limit: the end criterion was not met
    numerical_failure,  ///< stopped by a numerical failure (kept only with failed_lumps = keep)
};

/// The lump's drawn envelope when it is a polyhedron (all zero otherwise).
struct LumpShape {
    bool polyhedron = false;
    int faces = 0;
    int stable_facets = 0;    ///< facets it can rest on (the centroid projects inside them)
    double elongation = 0.0;  ///< b/a of its ellipsoid
    double flatness = 0.0;    ///< c/b
    double semi_axis_a = 0.0, semi_axis_b = 0.0, semi_axis_c = 0.0;  ///< m
    double sieve_size = 0.0;  ///< m, the envelope's (the packed lump's is lump_size)
    double volume = 0.0;      ///< m^3, the envelope's
};

struct DropWeightRun {
    double specimen_mass = 0.0;    ///< kg
    double lump_size = 0.0;        ///< m, the intact lump's size by the case's measure (sieve by default)
    double drop_height = 0.0;      ///< m
    double impact_speed = 0.0;     ///< m/s
    double specific_energy = 0.0;  ///< J/kg, input energy / specimen mass
    double strength_factor = 1.0;  ///< the lump's bond strength factor (lump-to-lump scatter)
    /// the envelope face on the anvil: 0 -z (as built), 1 +z, 2 -x, 3 +x, 4 -y, 5 +y; -1 random_3d; a
    /// polyhedron: its facet's index
    int pose_face = 0;
    LumpShape shape;
    double pose_turn = 0.0;            ///< rad, the turn about the vertical after the face was laid down
    double hammer_start_height = 0.0;  ///< m, the hammer face above the anvil at t = 0
    double dt = 0.0;                   ///< s, the set-up step (the largest the run takes)
    double min_dt = 0.0;               ///< s, the smallest step the re-checks chose
    /// time.bond_step = "spectral": the set-up bonded network's omega_max^2 (rad^2/s^2, damping folded in),
    /// a bound for the run (bonds only break); 0 with Gershgorin's criteria
    double bond_omega_squared = 0.0;
    double neighbor_skin = 0.0;       ///< m, the neighbour list's skin (the case's, or set up from the lump)
    double max_particle_speed = 0.0;  ///< m/s, the fastest particle seen (sampled at the re-checks)
    double max_particle_speed_time = 0.0;  ///< s, when it was seen
    double max_particle_energy = 0.0;  ///< J, the largest kinetic energy of translation of one particle seen
    double deepest_overlap_ratio = 0.0;  ///< largest overlap / smaller radius seen at the re-checks
    std::uint64_t steps = 0;
    std::uint64_t neighbor_list_builds = 0;  ///< rebuilds of the neighbour list during the impact
    double simulated_time = 0.0;
    double wall_seconds = 0.0;
    ImpactEnd end = ImpactEnd::running;
    std::string failure;  ///< the numerical failure's message (ImpactEnd::numerical_failure)
    EnergyAccount energy;
    std::vector<HammerSample> series;  ///< the hammer every series_interval, and at the end
    std::size_t bonds_formed = 0, bonds_broken = 0, broken_tension = 0, broken_shear = 0;
    std::size_t flaw_planes = 0, flaw_bonds = 0;  ///< the lump's flaw planes and the bonds they weakened
    bool prebuilt = false;  ///< the lump is drop_weight.specimen_dir's specimen (its flaws are not known)
    std::map<std::pair<std::uint16_t, std::uint16_t>, std::pair<std::size_t, std::size_t>> broken_by_pair;
    ParticleStore particles;  ///< final state
    BondStore bonds;
    bool crushable = false;  ///< some particle could crush
    /// The particles that crushed, in order; each is sieved as its fines, not as a fragment
    /// (lump_sieve_items)
    std::vector<CrushEvent> crushes;
    FragmentSet fragments;
    std::vector<double> fragment_sizes;                  ///< m, per fragment, the chosen measure
    std::vector<std::pair<double, std::string>> frames;  ///< (time, file) written through `frame`

    bool end_criterion_met() const {
        return end == ImpactEnd::hammer_at_rest || end == ImpactEnd::hammer_rebounding;
    }
    /// The hammer face's height above the anvil at the end (m).
    double hammer_final_height() const { return series.empty() ? hammer_start_height : series.back().height; }
    /// Net specific energy as the JK test defines it, M g (h_i - h_f) / m (J/kg), with h_i the height the
    /// hammer face fell from above the anvil (drop height + its start height) and h_f its final height.
    double net_specific_energy(double hammer_mass) const;
};

/// What lump `run` puts on the sieves: its fragments (size by the case's measure, mass), and for each
/// crushed particle its fines instead of its one-particle fragment (add_crushed_fines, with its material's
/// crushing product).
std::vector<SizedMass> lump_sieve_items(const DropWeightRun& run, const MaterialTable& mt,
                                        std::span<const double> sieves);

/// The words of an end, for the summary ("hammer at rest, breakage stopped", ...).
const char* impact_end_name(ImpactEnd end);

struct DropWeightResult {
    DropWeightTest test;
    std::vector<DropWeightRun> runs;  ///< one per replicate
    Psd pooled;                       ///< all replicates' fragments
    std::vector<Psd> per_replicate;
    TFamily t;  ///< of the pooled PSD
};

/// Called for each ParaView frame: (test index, replicate, frame number within the replicate, time,
/// simulation) -> file name written. Lumps run side by side call it from their threads (one lump's frames
/// at a time each).
using FrameWriter = std::function<std::string(std::size_t, int, std::size_t, double, const Simulation&)>;
/// A lump's progress, for a display.
struct LumpProgress {
    int replicate = 0;
    double time = 0.0;  ///< s simulated
    std::uint64_t steps = 0;
    std::size_t bonds_broken = 0;
    double wall_seconds = 0.0;  ///< spent on this lump so far
    bool finished = false;
};
/// Called now and then for each running lump and once when it finishes (never by two threads at once).
using Progress = std::function<void(const LumpProgress&)>;

/// The step loop's own variables within one impact: with the Simulation's state, all that is needed to
/// continue the impact bit for bit (checkpoints).
struct DropWeightLoopState {
    bool touched = false;      ///< the particles have pushed on the hammer
    double next_frame = 0.0;   ///< s, when the next ParaView frame is due
    double next_sample = 0.0;  ///< s, when the hammer's next series row is due
    double dt = 0.0;           ///< s, the step in use
    double moving_at = 0.0;    ///< s, the last time the hammer moved faster than its rest speed
    EnergyLedger e0;           ///< at t = 0, for the ledger's closure
    double hammer_e0 = 0.0;    ///< J, hammer kinetic + potential energy at t = 0
};

/// An impact in progress, as a checkpoint holds it.
struct DropWeightImpactState {
    /// The set-up values (specimen mass, drop height, speed, energy input, dt, bonds formed), the frames
    /// written so far and wall_seconds spent so far; no final state or analysis yet.
    DropWeightRun run;
    GuidedCylinder hammer_start;  ///< the hammer at t = 0 (the domain follows from it)
    DropWeightLoopState loop;
    SimulationState simulation;
};

/// Where a test stands when it is resumed: its finished replicates (in order; their final state, energy
/// account and frames, analysed again by analyse_drop_weight_run) and the impact in progress, if any.
struct DropWeightResume {
    std::vector<DropWeightRun> finished;
    std::optional<DropWeightImpactState> current;
};

/// What the step hook sees. One lump at a time: after every step of an impact (simulation, run, loop
/// set) and once before each replicate is set up (they are null). Lumps side by side: every few hundred
/// steps of each and after each lump (never by two threads at once), with no impact state (null): a
/// checkpoint then holds the finished lumps only, and a resumed run starts the unfinished ones again
/// (each lump is a function of its seed alone, so the result is the same). The hook may write a checkpoint
/// and may stop the test by throwing (Interrupted): nothing in run_drop_weight needs more than unwinding.
struct DropWeightPoint {
    std::size_t test = 0;
    int replicate = 0;            ///< the impact in progress; side by side: the first lump not finished
    std::uint64_t new_steps = 0;  ///< steps taken since the previous call (all lumps of the test)
    const std::vector<DropWeightRun>* finished = nullptr;  ///< this test's finished replicates, in order
    const Simulation* simulation = nullptr;
    const DropWeightRun* run =
        nullptr;  ///< as in DropWeightImpactState::run (wall_seconds: before this process)
    const GuidedCylinder* hammer_start = nullptr;
    const DropWeightLoopState* loop = nullptr;
    double wall_seconds = 0.0;  ///< the impact's wall time so far, this process's included
};
using StepHook = std::function<void(const DropWeightPoint&)>;

/// The stable step of one test (criteria incl. the impact speed and the bonds).
TimeStepReport drop_weight_time_step(const DropWeightSetup& setup, const Specimen& specimen,
                                     const MaterialTable& mt, const GuidedCylinder& hammer,
                                     double impact_speed);

/// The set-up step criteria of each test for lump 0 (built once): what `orebreak check` prints.
std::vector<TimeStepReport> drop_weight_step_reports(const DropWeightSetup& setup, const DropWeightSpec& spec,
                                                     const MaterialTable& materials);

/// Runs test `test_index`: every replicate, or from `resume` on (its finished replicates are taken as
/// they are, its current impact continues from its state). `hook` is called after every step (see
/// DropWeightPoint).
DropWeightResult run_drop_weight(const DropWeightSetup& setup, const DropWeightSpec& spec,
                                 std::size_t test_index, const MaterialTable& materials,
                                 const FrameWriter& frame = {}, const Progress& progress = {},
                                 const StepHook& hook = {}, DropWeightResume resume = {});

/// How many lumps run side by side with `threads` threads when `lumps_left` remain.
int lumps_at_once(const DropWeightSpec& spec, int threads, std::size_t lumps_left);

/// The analysis of a finished run from its final particles and bonds: break counts, fragments and their
/// sizes (pure functions of the state: a run read back from a checkpoint gets the same values), on
/// `threads` threads (0: OpenMP's default).
void analyse_drop_weight_run(DropWeightRun& run, const DropWeightSpec& spec, int threads = 0);

}  // namespace ob
