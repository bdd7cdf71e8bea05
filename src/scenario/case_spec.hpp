#pragma once
// Typed description of a case file, produced once by the config layer (io/case_config) and consumed
// by the scenarios. Everything here is SI; names have been resolved to indices.
#include "core/types.hpp"
#include "integrate/time_step.hpp"
#include "physics/contact/hertz_mindlin.hpp"
#include "physics/material.hpp"
#include "scenario/drop_weight.hpp"
#include "scenario/platen_test.hpp"
#include "scenario/wall_press.hpp"

#include <optional>
#include <string>
#include <vector>

namespace ob {

/// The case's scenario (the `scenario` key; its names are in io/config_names.hpp).
enum class Scenario { impact, drop_weight, wall_press, uniaxial_compression, brazilian };

/// The two scenarios of a specimen between platens (scenario/platen_test).
constexpr bool is_platen_test(Scenario s) {
    return s == Scenario::uniaxial_compression || s == Scenario::brazilian;
}

/// Where a value came from, for errors raised after parsing (e.g. a time step found unstable).
struct SourceRef {
    std::string file;
    int line = 0;
    std::string key;
};

struct TimeSpec {
    std::optional<double> dt;  ///< requested step (s); nullopt = "auto" (the stable step)
    SourceRef dt_source;
    TimeStepSettings criteria;
    bool force_dt = false;           ///< accept a requested step above the stable one
    std::optional<double> max_time;  ///< s; scenario default when absent
    /// drop_weight: steps between re-checks of the stable step against the state (0: off)
    int recheck_every_steps = 10;
};

struct LimitsSpec {
    double max_overlap_ratio = 0.25;  ///< overlap / smaller radius that counts as a blow-up
};

/// The neighbour list's search distance beyond touching (m); 0 = the engine's choice (0.4 x the smallest
/// radius). Results do not depend on it (a pair that stops touching drops its history anyway); speed does.
struct NeighborSpec {
    double skin = 0.0;
};

/// One sphere of the impact scenario.
struct ImpactBody {
    MaterialIndex material = 0;
    double radius = 0.0;                   ///< m
    Vec3 velocity = Vec3::Zero();          ///< m/s
    Vec3 angular_velocity = Vec3::Zero();  ///< rad/s
};

/// Two spheres, or a sphere and a plane wall. The contact normal is +z: the wall is the plane z = 0
/// (or the target sphere sits below the origin) and the projectile starts above it, `gap` away.
struct ImpactSpec {
    bool wall_target = true;
    MaterialIndex wall_material = 0;
    ImpactBody projectile;
    ImpactBody target;  ///< used when !wall_target
    double gap = 0.0;   ///< initial surface gap (m), >= 0
    SourceRef gap_source;
    bool time_series = true;
    std::int64_t series_every = 1;  ///< write every n-th step to the time series
};

/// An imported specimen (scenario wall_press): sphere and bond text files, already read.
struct ImportSpec {
    std::string spheres_txt;                ///< resolved path
    std::string bonds_txt;                  ///< resolved path; empty: no bonds
    std::optional<MaterialIndex> material;  ///< every sphere's material (no [[particle_types]])
    bool inline_rule = false;               ///< the bonds take the single [import.bond] rule
    ImportedSpecimen specimen;
};

/// When `run` writes checkpoints (docs/checkpoints.md); a signal always writes one. 0 turns a trigger off.
struct CheckpointSpec {
    std::uint64_t every_steps = 0;  ///< steps (over all impacts) between checkpoints
    double every_wall_s = 600.0;    ///< s of wall-clock time between checkpoints
};

struct CaseSpec {
    std::string file;
    Scenario scenario = Scenario::impact;
    std::vector<Material> materials;
    std::vector<MaterialPairOverride> material_pairs;
    TimeSpec time;
    ContactLaw contact = HertzMindlin{};  ///< `contact.law` and its parameters
    BondLaw bond_law = ParallelBond{};    ///< `bonds.law`
    NormalDamping normal_damping = NormalDamping::no_tension;
    LimitsSpec limits;
    NeighborSpec neighbor;
    Vec3 gravity = Vec3::Zero();
    ImpactSpec impact;

    // Scenario drop_weight: the specimen recipe, bonds and the tests.
    std::vector<BasicType> types;
    BondFormationRules bond_rules;
    BondedContact bonded_contact = BondedContact::additive;
    SpecimenSpec specimen;
    DropWeightSpec drop_weight;
    std::string measured_psd_csv;  ///< resolved path; empty if none
    std::string paper_psd_csv;     ///< resolved path of the paper's simulated PSD (its scores); empty if none
    std::string specimen_dir;      ///< resolved path of a prebuilt specimen; empty: build from [specimen]
    std::string bond_table_csv;    ///< resolved path of the bond table, for the record
    int bond_group = 0;

    CheckpointSpec checkpoint;  ///< scenario drop_weight only

    // Scenario wall_press: the imported specimen and the moving top plane.
    ImportSpec import;
    WallPressSpec wall_press;

    // Scenarios uniaxial_compression and brazilian: the specimen recipe above (types, bond_rules,
    // specimen) and the platens.
    PlatenTestSpec platen_test;
};

/// The drop weight test's settings taken from the case.
inline DropWeightSetup drop_weight_setup(const CaseSpec& spec, int threads) {
    DropWeightSetup setup;
    setup.specimen = spec.specimen;
    setup.types = spec.types;
    setup.bond_rules = spec.bond_rules;
    setup.bonded_contact = spec.bonded_contact;
    setup.contact = spec.contact;
    setup.bond_law = spec.bond_law;
    setup.time = spec.time.criteria;
    setup.requested_dt = spec.time.dt;
    setup.force_dt = spec.time.force_dt;
    setup.max_overlap_ratio = spec.limits.max_overlap_ratio;
    setup.recheck_every_steps = spec.time.recheck_every_steps;
    setup.neighbor_skin = spec.neighbor.skin;
    setup.threads = threads;
    return setup;
}

/// The wall-press settings taken from the case, with the step `dt` chosen for it.
inline WallPressSetup wall_press_setup(const CaseSpec& spec, double dt, int threads) {
    WallPressSetup setup;
    setup.press = spec.wall_press;
    setup.contact = spec.contact;
    setup.bond_law = spec.bond_law;
    setup.bonded_contact = spec.bonded_contact;
    setup.dt = dt;
    setup.gravity = spec.gravity;
    setup.max_overlap_ratio = spec.limits.max_overlap_ratio;
    setup.neighbor_skin = spec.neighbor.skin;
    setup.threads = threads;
    return setup;
}

/// The platen test's settings taken from the case, with the step `dt` chosen for it.
inline PlatenTestSetup platen_test_setup(const CaseSpec& spec, double dt, int threads) {
    PlatenTestSetup setup;
    setup.test = spec.platen_test;
    setup.contact = spec.contact;
    setup.bond_law = spec.bond_law;
    setup.bonded_contact = spec.bonded_contact;
    setup.dt = dt;
    setup.max_overlap_ratio = spec.limits.max_overlap_ratio;
    setup.neighbor_skin = spec.neighbor.skin;
    setup.threads = threads;
    return setup;
}

}  // namespace ob
