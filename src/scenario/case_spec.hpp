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
#include <variant>
#include <vector>

namespace ob {

/// The case's scenario by name (the `scenario` key; its names are in io/config_names.hpp). The config layer
/// reads it to pick the alternative of CaseSpec::scenario; past io/ it is derived from that alternative
/// (scenario_of), never stored.
enum class Scenario { impact, drop_weight, wall_press, uniaxial_compression, brazilian };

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

/// The specimen a case builds from a recipe (scenarios drop_weight, uniaxial_compression, brazilian): the
/// basic types, the bond formation rules and the [specimen] table.
struct SpecimenRecipe {
    std::vector<BasicType> types;
    BondFormationRules bond_rules;
    SpecimenSpec specimen;
    std::string bond_table_csv;  ///< resolved path of the bond table, for the record
    int bond_group = 0;
};

/// Scenario impact: two spheres, or a sphere and a wall.
struct ImpactCase {
    ImpactSpec impact;
};

/// Scenario drop_weight: the specimen recipe (or a prebuilt specimen), the tests and their references.
struct DropWeightCase {
    SpecimenRecipe recipe;  ///< with specimen_dir: only the types (the envelope holds defaults)
    DropWeightSpec drop_weight;
    std::string measured_psd_csv;  ///< resolved path; empty if none
    std::string paper_psd_csv;     ///< resolved path of the paper's simulated PSD (its scores); empty if none
    std::string specimen_dir;      ///< resolved path of a prebuilt specimen; empty: build from [specimen]
    CheckpointSpec checkpoint;
};

/// Scenario wall_press: the imported specimen and the moving top plane.
struct WallPressCase {
    ImportSpec import;
    WallPressSpec wall_press;
};

/// Scenarios uniaxial_compression and brazilian: one alternative for both, as they share the recipe, the
/// platens' settings, the reader, the writer and the run; the test is `platen_test.test`, which the
/// scenario code already branches on, so the kind is held in one place only.
struct PlatenCase {
    SpecimenRecipe recipe;
    PlatenTestSpec platen_test;
};

/// The scenario-specific part of a case; the alternative held is the case's scenario.
using ScenarioSpec = std::variant<ImpactCase, DropWeightCase, WallPressCase, PlatenCase>;

struct CaseSpec {
    std::string file;
    std::vector<Material> materials;
    std::vector<MaterialPairOverride> material_pairs;
    TimeSpec time;
    ContactLaw contact = HertzMindlin{};  ///< `contact.law` and its parameters
    BondLaw bond_law = ParallelBond{};    ///< `bonds.law` (bonded scenarios)
    BondedContact bonded_contact = BondedContact::additive;
    NormalDamping normal_damping = NormalDamping::no_tension;
    LimitsSpec limits;
    NeighborSpec neighbor;
    Vec3 gravity = Vec3::Zero();
    ScenarioSpec scenario = ImpactCase{};
};

/// The case's scenario, read off the variant (and, for the platen tests, the test it holds).
inline Scenario scenario_of(const CaseSpec& spec) {
    struct Of {
        Scenario operator()(const ImpactCase&) const { return Scenario::impact; }
        Scenario operator()(const DropWeightCase&) const { return Scenario::drop_weight; }
        Scenario operator()(const WallPressCase&) const { return Scenario::wall_press; }
        Scenario operator()(const PlatenCase& c) const {
            return c.platen_test.test == PlatenTest::brazilian ? Scenario::brazilian
                                                               : Scenario::uniaxial_compression;
        }
    };
    return std::visit(Of{}, spec.scenario);
}

/// The specimen recipe of a drop_weight or platen case; nullptr for the other scenarios.
inline const SpecimenRecipe* specimen_recipe(const CaseSpec& spec) {
    if (const auto* d = std::get_if<DropWeightCase>(&spec.scenario)) return &d->recipe;
    if (const auto* p = std::get_if<PlatenCase>(&spec.scenario)) return &p->recipe;
    return nullptr;
}

/// The drop weight test's settings taken from the case (a drop_weight case).
inline DropWeightSetup drop_weight_setup(const CaseSpec& spec, int threads) {
    const SpecimenRecipe& recipe = std::get<DropWeightCase>(spec.scenario).recipe;
    DropWeightSetup setup;
    setup.specimen = recipe.specimen;
    setup.types = recipe.types;
    setup.bond_rules = recipe.bond_rules;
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

/// The wall-press settings taken from the case (a wall_press case), with the step `dt` chosen for it.
inline WallPressSetup wall_press_setup(const CaseSpec& spec, double dt, int threads) {
    WallPressSetup setup;
    setup.press = std::get<WallPressCase>(spec.scenario).wall_press;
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

/// The platen test's settings taken from the case (a platen case), with the step `dt` chosen for it.
inline PlatenTestSetup platen_test_setup(const CaseSpec& spec, double dt, int threads) {
    PlatenTestSetup setup;
    setup.test = std::get<PlatenCase>(spec.scenario).platen_test;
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
