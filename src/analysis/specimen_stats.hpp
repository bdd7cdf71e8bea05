#pragma once
// Descriptive statistics of a specimen (pure functions of the stores).
#include "state/bond_store.hpp"
#include "state/particle_store.hpp"

#include <array>
#include <map>
#include <string>
#include <vector>

namespace ob {

struct SpecimenStats {
    std::size_t particles = 0;
    double solid_volume = 0.0;                        ///< m^3
    double mass = 0.0;                                ///< kg
    std::map<double, std::size_t> count_by_diameter;  ///< diameter (m) -> count
    std::size_t bonds = 0;
    double coordination_number = 0.0;  ///< 2 bonds / particles
    std::map<std::pair<std::uint16_t, std::uint16_t>, std::size_t> bonds_by_type_pair;
    std::size_t contacts = 0;                           ///< overlapping pairs
    double max_overlap_ratio = 0.0;                     ///< over overlapping pairs: overlap / smaller radius
    double mean_overlap_ratio = 0.0;                    ///< mean over overlapping pairs (0 if none)
    std::array<double, 3> fabric_eigenvalues{0, 0, 0};  ///< of (1/N_b) sum n n over bonds, descending
};

SpecimenStats specimen_stats(const ParticleStore& p, const BondStore& b, int threads = 1);

}  // namespace ob
