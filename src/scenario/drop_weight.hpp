#pragma once
// Scenario `drop_weight`: the JKTech drop weight test on a bonded specimen (seed paper §3, §5).
//
// The specimen rests on a rigid anvil (the plane z = 0); a guided flat-ended cylinder (the hammer) starts
// `start_gap` above its highest point with the free-fall speed sqrt(2 g h) (the fall itself is not
// simulated). The drop height is given, or set from a specific energy Ecs: h = Ecs m / (M g), m the
// specimen mass, M the hammer mass (1 kWh/t = 3600 J/kg). The run ends when no bond has broken for
// `quiet_time` and the hammer is at rest or rebounding, or at `max_time`. Fragments (clusters of intact
// bonds) are sized and sieved; replicates (new seeds) are pooled by mass, as the test pools its 10 lumps.
#include "analysis/fragment_size.hpp"
#include "analysis/fragments.hpp"
#include "analysis/psd.hpp"
#include "engine/simulation.hpp"
#include "integrate/time_step.hpp"
#include "scenario/specimen.hpp"

#include <functional>
#include <map>
#include <optional>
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
    double start_gap = 1e-4;      ///< m between the hammer face and the specimen's top
    double max_time = 0.03;       ///< s
    double quiet_time = 0.002;    ///< s without a break that ends the run (once the hammer has stopped)
    SizeMeasure size_measure = SizeMeasure::sieve;
    std::vector<double> sieves;   ///< m, descending (default: the test's series)
    double original_size = 0.0;   ///< m, for t10 (default: geometric mean of the envelope's dimensions)
    double frame_interval = 0.0;  ///< s between ParaView frames (0: only the final state)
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
    HertzMindlin contact;
    TimeStepSettings time;
    std::optional<double> requested_dt;
    bool force_dt = false;
    double max_overlap_ratio = 0.25;
    double neighbor_skin = 0.0;  ///< m; 0 = the engine's choice
    int threads = 1;
};

struct EnergyAccount {
    double input = 0.0;          ///< J, M g h (the nominal drop energy)
    double delivered = 0.0;      ///< J, the hammer's loss of kinetic + potential energy
    double bond_released = 0.0;  ///< J, strain energy of the bonds when they broke
    double contact_dissipated = 0.0;  ///< J, damping, friction and rolling resistance
    double bond_dissipated = 0.0;     ///< J, bond damping
    double kinetic_left = 0.0;   ///< J, particles at the end
    double elastic_left = 0.0;   ///< J, contacts and bonds at the end
    double closure = 0.0;        ///< (change of total - dissipation) / input: 0 when the ledger closes
};

struct DropWeightRun {
    double specimen_mass = 0.0;   ///< kg
    double drop_height = 0.0;     ///< m
    double impact_speed = 0.0;    ///< m/s
    double specific_energy = 0.0; ///< J/kg, input energy / specimen mass
    double dt = 0.0;
    std::uint64_t steps = 0;
    double simulated_time = 0.0;
    double wall_seconds = 0.0;
    std::string end_reason;
    EnergyAccount energy;
    std::size_t bonds_formed = 0, bonds_broken = 0, broken_tension = 0, broken_shear = 0;
    std::map<std::pair<std::uint16_t, std::uint16_t>, std::pair<std::size_t, std::size_t>> broken_by_pair;
    ParticleStore particles;  ///< final state
    BondStore bonds;
    FragmentSet fragments;
    std::vector<double> fragment_sizes;  ///< m, per fragment, the chosen measure
    std::vector<std::pair<double, std::string>> frames;  ///< (time, file) written through `frame`
};

struct DropWeightResult {
    DropWeightTest test;
    std::vector<DropWeightRun> runs;  ///< one per replicate
    Psd pooled;                       ///< all replicates' fragments
    std::vector<Psd> per_replicate;
    TFamily t;                        ///< of the pooled PSD
};

/// Called for each ParaView frame: (test index, replicate, time, simulation) -> file name written.
using FrameWriter = std::function<std::string(std::size_t, int, double, const Simulation&)>;
/// Called now and then with (simulated time, steps, bonds broken) for a progress display.
using Progress = std::function<void(double, std::uint64_t, std::size_t)>;

/// The step loop's own variables within one impact: with the Simulation's state, all that is needed to
/// continue the impact bit for bit (checkpoints).
struct DropWeightLoopState {
    double last_break = 0.0;  ///< s, time of the last bond break (0 before any)
    std::size_t breaks = 0;   ///< breaks seen so far
    bool touched = false;     ///< the particles have pushed on the hammer
    double next_frame = 0.0;  ///< s, when the next ParaView frame is due
    EnergyLedger e0;          ///< at t = 0, for the ledger's closure
    double hammer_e0 = 0.0;   ///< J, hammer kinetic + potential energy at t = 0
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

/// What the step hook sees: after every step of an impact (simulation, run, loop set) and once before
/// each replicate is set up (they are null). The hook may write a checkpoint from it and may stop the
/// test by throwing (Interrupted): nothing in run_drop_weight needs more than unwinding.
struct DropWeightPoint {
    std::size_t test = 0;
    int replicate = 0;
    const std::vector<DropWeightRun>* finished = nullptr;  ///< this test's finished replicates
    const Simulation* simulation = nullptr;
    const DropWeightRun* run = nullptr;  ///< as in DropWeightImpactState::run (wall_seconds: before this session)
    const GuidedCylinder* hammer_start = nullptr;
    const DropWeightLoopState* loop = nullptr;
    double wall_seconds = 0.0;  ///< the impact's wall time so far, this session included
};
using StepHook = std::function<void(const DropWeightPoint&)>;

/// The stable step of one test (criteria incl. the impact speed and the bonds).
TimeStepReport drop_weight_time_step(const DropWeightSetup& setup, const Specimen& specimen, const MaterialTable& mt,
                                     const GuidedCylinder& hammer, double impact_speed);

/// Runs test `test_index`: every replicate, or from `resume` on (its finished replicates are taken as
/// they are, its current impact continues from its state). `hook` is called after every step (see
/// DropWeightPoint).
DropWeightResult run_drop_weight(const DropWeightSetup& setup, const DropWeightSpec& spec, std::size_t test_index,
                                 const MaterialTable& materials, const FrameWriter& frame = {},
                                 const Progress& progress = {}, const StepHook& hook = {},
                                 DropWeightResume resume = {});

/// The analysis of a finished run from its final particles and bonds: break counts, fragments and their
/// sizes (pure functions of the state: a run read back from a checkpoint gets the same values).
void analyse_drop_weight_run(DropWeightRun& run, const DropWeightSpec& spec);

}  // namespace ob
