#pragma once
// Scenario `wall_press`: an imported specimen (spheres and, optionally, the list of bonded pairs, as other
// DEM codes write them) between a fixed rigid plane below and a rigid plane above that moves at a
// prescribed constant velocity. It is the case of the peer benchmark (bench/peer_case, shared
// bench/peers): plane at z = 0, top plane starting at max(z + r) and moving down at 4.4 m/s, gravity.
//
// Composed from the engine's pieces: a ParticleStore and BondStore built from the imported records
// (ids = line order of the file, storage sorted along a Morton curve for locality), two PlaneWalls (the
// top one with a velocity: Simulation::drift moves it), and the usual Simulation. Nothing here does I/O.
#include "engine/simulation.hpp"
#include "integrate/time_step.hpp"
#include "physics/material.hpp"
#include "scenario/bonding.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

namespace ob {

/// One imported sphere; `type` indexes the case's basic types (which give its material).
struct ImportedSphere {
    Vec3 position = Vec3::Zero();  ///< m
    double radius = 0.0;           ///< m
    std::uint16_t type = 0;
};

/// A specimen given as records: spheres, bonded pairs (indices into `spheres`), the basic types and the
/// bond rules that give each listed pair its parallel-bond parameters (by the pair's types).
struct ImportedSpecimen {
    std::vector<ImportedSphere> spheres;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> bonds;
    std::vector<BasicType> types;
    BondFormationRules rules;
};

struct BuiltSpecimen {
    ParticleStore particles;  ///< particle id k = sphere k; storage in Morton order
    BondStore bonds;          ///< in order of the storage indices of their ends (locality)
};

/// Builds the stores. Mass from the type's material density. Throws MissingBondRule if a listed pair's
/// types have no rule, std::invalid_argument for a bond to a missing sphere.
BuiltSpecimen build_imported_specimen(const ImportedSpecimen& spec, const std::vector<Material>& materials);

/// Sorts a store along a Morton (Z-order) curve of cells of edge `cell` (m): neighbours in space become
/// neighbours in memory. Ids are unchanged; returns the permutation applied (new k <- old order[k]).
std::vector<std::size_t> morton_order(const ParticleStore& p, double cell);

struct WallPressSpec {
    MaterialIndex wall_material = 0;
    double bottom_z = 0.0;        ///< height of the fixed plane (m)
    std::optional<double> top_z;  ///< starting height of the moving plane (m); default max(z + r)
    double top_speed = 0.0;       ///< downward speed of the top plane (m/s)
    std::uint64_t steps = 0;      ///< timed steps (after one untimed first step)
};

struct WallPressSetup {
    WallPressSpec press;
    ContactLaw contact = HertzMindlin{};
    BondLaw bond_law = ParallelBond{};
    BondedContact bonded_contact = BondedContact::additive;
    double dt = 0.0;
    Vec3 gravity = Vec3::Zero();
    double max_overlap_ratio = 0.25;
    double neighbor_skin = 0.0;  ///< m; 0 = the engine's choice
    int threads = 1;
};

/// Height of the top plane at the start.
double wall_press_top(const WallPressSpec& press, const ParticleStore& p);

/// The Simulation of the case: walls "bottom" (index 0) and "top" (index 1, moving), bonds installed.
std::unique_ptr<Simulation> make_wall_press(BuiltSpecimen specimen, MaterialTable materials,
                                            const WallPressSetup& setup);

/// Rayleigh (smallest sphere), the contact law's duration at the top plane's speed (sphere on the plane
/// and on its twin; engine/stable_step.hpp) and the bond criteria.
TimeStepReport wall_press_time_step(const BuiltSpecimen& specimen, const MaterialTable& materials,
                                    MaterialIndex wall_material, double speed,
                                    const TimeStepSettings& criteria, const ContactLaw& law = HertzMindlin{});

struct WallPressSummary {
    std::size_t particles = 0;
    std::size_t bonds = 0;
    std::size_t bonds_intact = 0;
    std::size_t bonds_broken_tension = 0;
    std::size_t bonds_broken_shear = 0;
    std::size_t contacts = 0;     ///< particle pairs in contact at the end
    double top_travel = 0.0;      ///< m the top plane has moved
    double top_force = 0.0;       ///< N, force of the particles on the top plane along -z (> 0 pushing up)
    double bottom_force = 0.0;    ///< N, on the bottom plane along -z (> 0 pressing down)
    double kinetic_energy = 0.0;  ///< J, translational
    EnergyLedger energy;
    /// FNV-1a hash of the bits of every position, velocity and angular velocity in id order: equal hashes
    /// mean bit-identical states (compare thread counts or builds).
    std::uint64_t state_hash = 0;
};

WallPressSummary summarise_wall_press(const Simulation& sim, double top_start);

}  // namespace ob
