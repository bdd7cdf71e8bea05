#pragma once
// Counts of broken bonds by failure mode and by basic-particle type pair (pure function of the stores).
#include "state/bond_store.hpp"
#include "state/particle_store.hpp"

#include <cstdint>
#include <map>
#include <utility>

namespace ob {

struct BreakCounts {
    std::size_t total = 0;
    std::size_t tension = 0;
    std::size_t shear = 0;
    /// (smaller type, larger type) -> {tension, shear}
    std::map<std::pair<std::uint16_t, std::uint16_t>, std::pair<std::size_t, std::size_t>> by_pair;
    /// (smaller type, larger type) -> bonds formed
    std::map<std::pair<std::uint16_t, std::uint16_t>, std::size_t> formed_by_pair;
};

BreakCounts count_breaks(const BondStore& bonds, const ParticleStore& particles);

}  // namespace ob
