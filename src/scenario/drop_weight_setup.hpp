#pragma once
// A drop-weight impact's set-up (scenario/drop_weight.cpp runs it): lump r built from seed + r (or the
// prebuilt specimen), its strength factor and shape recorded, turned by its pose and laid on the anvil;
// the hammer aimed over it from the height that gives the test's energy; the step chosen; the
// Simulation made.
#include "engine/simulation.hpp"
#include "scenario/drop_weight.hpp"

namespace ob {

/// Standard gravity (m/s^2): the test's drop heights and energies, and the run's gravity.
inline constexpr double g_earth = 9.81;

/// Moves the specimen so it rests on the anvil (lowest surface at z = 0), centred on the z axis.
void place_on_anvil(ParticleStore& p);
/// The highest particle surface (m).
double top_of(const ParticleStore& p);

/// One replicate set up: its specimen on the anvil, the hammer at t = 0 and the run's set-up values.
struct ImpactSetup {
    Specimen specimen;
    GuidedCylinder hammer;
    DropWeightRun run;
    CrushingDraw crushing;  ///< per particle (draw_crushing); empty: none crush
};

/// Lump `rep` of `test` set up: laid on the anvil, the hammer over it, the step chosen (all to `run`).
ImpactSetup set_up_impact(const DropWeightSetup& setup, const DropWeightSpec& spec,
                          const DropWeightTest& test, int rep, const MaterialTable& mt);

/// The impact's Simulation: the specimen's particles and bonds, the anvil and the hammer at t = 0.
/// `skin` is the neighbour list's (m, DropWeightRun::neighbor_skin).
Simulation make_impact_simulation(const DropWeightSetup& setup, const DropWeightSpec& spec,
                                  const MaterialTable& mt, double dt, double skin,
                                  const GuidedCylinder& hammer, ParticleStore particles, BondStore bonds,
                                  int threads);

}  // namespace ob
