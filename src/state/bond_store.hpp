#pragma once
// BondStore: the parallel bonds of a specimen, one array per field (the histories in groups of four), plus
// the per-particle index used to reduce bond forces in a fixed order, and the log of every break.
#include "core/types.hpp"
#include "physics/bond/parallel_bond.hpp"
#include "state/particle_store.hpp"

#include <cstdint>
#include <vector>

namespace ob {

struct BondBreakEvent {
    double time = 0.0;  ///< s
    std::uint64_t step = 0;
    std::uint32_t bond = 0;
    ParticleId id_a = 0;
    ParticleId id_b = 0;
    BondFailure mode = BondFailure::none;
    double tensile_stress = 0.0;   ///< Pa at the break
    double shear_stress = 0.0;     ///< Pa
    double energy_released = 0.0;  ///< strain energy stored at the break (J)
    Vec3 position = Vec3::Zero();  ///< contact point (m)
};

class BondStore {
public:
    /// Adds an intact bond between two particle ids (stored with id_a < id_b).
    std::uint32_t add(ParticleId a, ParticleId b, const BondParameters& params);
    std::size_t size() const { return id_a.size(); }
    std::size_t intact_count() const;

    /// (Re)builds the storage-index cache and the per-particle CSR index for `p`'s current order.
    void index(const ParticleStore& p);

    std::vector<ParticleId> id_a;
    std::vector<ParticleId> id_b;
    std::vector<BondParameters> params;
    /// History of bond k (F_n, F_t, M_n, M_t, last normal).
    BondState state(std::size_t k) const;
    void set_state(std::size_t k, const BondState& s);
    /// The histories four bonds to a group, one lane per bond: group g holds bonds 4g .. 4g+3 (lanes past the
    /// last bond stay zero), so the force pass loads and stores a batch's fields whole.
    std::vector<BondLanes<F64x4>> state_groups;
    std::vector<std::uint8_t> intact;
    std::vector<BondFailure> failure;    ///< how it broke (none while intact)
    std::vector<double> broken_time;     ///< s, when it broke
    std::vector<BondBreakEvent> breaks;  ///< log, in order of time then bond index

    // Derived (index()): storage indices of the ends, and each particle's bonds as the a-end and b-end.
    std::vector<std::uint32_t> index_a;
    std::vector<std::uint32_t> index_b;
    std::vector<std::uint32_t> a_begin, a_bonds;  ///< CSR: bonds whose a-end is particle p, ascending
    std::vector<std::uint32_t> b_begin, b_bonds;

    /// Index of the intact bond between particles p and q (storage indices), or -1.
    std::int64_t find_intact(std::uint32_t p, std::uint32_t q) const;
};

}  // namespace ob
