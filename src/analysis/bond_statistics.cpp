#include "analysis/bond_statistics.hpp"

#include <algorithm>

namespace ob {

BreakCounts count_breaks(const BondStore& b, const ParticleStore& p) {
    BreakCounts c;
    for (std::size_t k = 0; k < b.size(); ++k) {
        const std::uint16_t ta = p.type[p.index_of(b.id_a[k])];
        const std::uint16_t tb = p.type[p.index_of(b.id_b[k])];
        const auto key = std::make_pair(std::min(ta, tb), std::max(ta, tb));
        ++c.formed_by_pair[key];
        if (b.intact[k]) continue;
        ++c.total;
        auto& slot = c.by_pair[key];
        if (b.failure[k] == BondFailure::tension) {
            ++c.tension;
            ++slot.first;
        } else {
            ++c.shear;
            ++slot.second;
        }
    }
    return c;
}

}  // namespace ob
