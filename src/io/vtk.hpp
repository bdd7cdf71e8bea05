#pragma once
// ParaView output: VTK XML unstructured grids (.vtu) of particles (points with radius, id, type,
// material, velocity and any extra point arrays) and bonds (line cells with their state), plus the
// .pvd collection that indexes a time series so ParaView opens it in one step.
#include "state/bond_store.hpp"
#include "state/particle_store.hpp"
#include "state/rigid_bodies.hpp"

#include <string>
#include <utility>
#include <vector>

namespace ob {

struct VtkPointArray {
    std::string name;
    std::vector<double> values;  ///< one per particle (storage order)
};

/// Particles as points (render with Glyph -> Sphere, scale by "radius"); bonds, if given, as lines with
/// "intact", "tensile_stress" and "shear_stress" cell data (zero stresses when none are given).
std::string particles_vtu(const ParticleStore& p, const BondStore* bonds = nullptr,
                          const std::vector<VtkPointArray>& extra = {},
                          const std::vector<double>* bond_sigma = nullptr,
                          const std::vector<double>* bond_tau = nullptr);

/// A guided cylinder (the hammer) as a closed surface: two caps (polygons) and `segments` side quads,
/// with its axial velocity as cell data.
std::string cylinder_vtu(const GuidedCylinder& c, int segments = 48);

struct PvdEntry {
    double time = 0.0;
    int part = 0;  ///< datasets of one time step with different parts are shown together
    std::string file;
};

/// A .pvd collection of (time, file) entries (all part 0).
std::string pvd_collection(const std::vector<std::pair<double, std::string>>& entries);
/// A .pvd collection with parts (e.g. particles = 0, hammer = 1).
std::string pvd_collection(const std::vector<PvdEntry>& entries);

}  // namespace ob
