#pragma once
// Fragments of a bonded specimen: the connected components of the graph whose vertices are the particles
// and whose edges are the INTACT bonds (union-find). A particle with no intact bond is a fragment of its
// own. This is the definition of MUSEN's AgglomeratesAnalyzer, PFC's `fragment` and LAMMPS
// `compute fragment/atom` with single particles kept (reference/models.md §3, "Defining a DEM fragment");
// docs/models/fragments_and_sieving.md.
//
// Determinism: fragments are numbered 0, 1, ... in increasing order of their smallest particle id, each
// fragment lists its particle ids in increasing order, and its mass and centroid are summed in that order,
// so the result does not depend on the storage order of the particles or of the bonds.
#include "core/types.hpp"
#include "state/bond_store.hpp"
#include "state/particle_store.hpp"

#include <cstdint>
#include <vector>

namespace ob {

struct Fragment {
    std::vector<ParticleId> particles;  ///< particle ids, ascending (particles.front() names the fragment)
    std::size_t particle_count = 0;     ///< particles.size()
    double mass = 0.0;                  ///< kg, sum of the particle masses
    Vec3 centroid = Vec3::Zero();       ///< m, mass-weighted mean of the particle centres
};

struct FragmentSet {
    /// Fragment index of each particle, indexed by particle id (ids are dense, 0 .. size-1).
    std::vector<std::uint32_t> fragment_of;
    /// The fragments, numbered by their smallest particle id.
    std::vector<Fragment> fragments;
};

/// Connected components of `particles` under the intact bonds of `bonds`. Throws std::invalid_argument if
/// a bond names a particle id that is not in the store.
FragmentSet find_fragments(const ParticleStore& particles, const BondStore& bonds);

/// The same on a bare graph: `count` vertices 0 .. count-1 and the edges (a[k], b[k]) for which
/// intact[k] is non-zero. Returns the component index of each vertex, components numbered by their
/// smallest vertex.
std::vector<std::uint32_t> connected_components(std::size_t count, const std::vector<ParticleId>& a,
                                                const std::vector<ParticleId>& b,
                                                const std::vector<std::uint8_t>& intact);

}  // namespace ob
