#include "state/bond_store.hpp"

#include <algorithm>
#include <stdexcept>

namespace ob {

std::uint32_t BondStore::add(ParticleId a, ParticleId b, const BondParameters& p) {
    if (a == b) throw std::invalid_argument("BondStore::add: a bond needs two particles");
    id_a.push_back(std::min(a, b));
    id_b.push_back(std::max(a, b));
    params.push_back(p);
    if (id_a.size() > lane_count * state_groups.size()) state_groups.push_back(BondLanes<F64x4>{});
    intact.push_back(1);
    failure.push_back(BondFailure::none);
    broken_time.push_back(0.0);
    return static_cast<std::uint32_t>(id_a.size() - 1);
}

BondState BondStore::state(std::size_t k) const {
    const BondLanes<F64x4>& g = state_groups[k / lane_count];
    const int l = static_cast<int>(k % lane_count);
    return {g.normal_force[l], vec3_of(g.shear_force, l), g.twisting_moment[l], vec3_of(g.bending_moment, l),
            vec3_of(g.normal, l)};
}

void BondStore::set_state(std::size_t k, const BondState& s) {
    BondLanes<F64x4>& g = state_groups[k / lane_count];
    const int l = static_cast<int>(k % lane_count);
    auto put = [l](V3<F64x4>& to, const Vec3& v) {
        to.x[l] = v.x();
        to.y[l] = v.y();
        to.z[l] = v.z();
    };
    g.normal_force[l] = s.normal_force;
    put(g.shear_force, s.shear_force);
    g.twisting_moment[l] = s.twisting_moment;
    put(g.bending_moment, s.bending_moment);
    put(g.normal, s.normal);
}

std::size_t BondStore::intact_count() const {
    return static_cast<std::size_t>(std::count(intact.begin(), intact.end(), std::uint8_t{1}));
}

void BondStore::index(const ParticleStore& p) {
    const std::size_t nb = size();
    const std::size_t n = p.size();
    index_a.resize(nb);
    index_b.resize(nb);
    for (std::size_t k = 0; k < nb; ++k) {
        if (id_a[k] >= n || id_b[k] >= n)
            throw std::out_of_range("BondStore::index: bond to a missing particle");
        index_a[k] = static_cast<std::uint32_t>(p.index_of(id_a[k]));
        index_b[k] = static_cast<std::uint32_t>(p.index_of(id_b[k]));
    }
    auto csr = [&](const std::vector<std::uint32_t>& end, std::vector<std::uint32_t>& begin,
                   std::vector<std::uint32_t>& list) {
        begin.assign(n + 1, 0);
        for (std::size_t k = 0; k < nb; ++k) ++begin[end[k] + 1];
        for (std::size_t q = 0; q < n; ++q) begin[q + 1] += begin[q];
        list.resize(nb);
        std::vector<std::uint32_t> fill(begin.begin(), begin.end() - 1);
        for (std::size_t k = 0; k < nb; ++k) list[fill[end[k]]++] = static_cast<std::uint32_t>(k);
    };
    csr(index_a, a_begin, a_bonds);
    csr(index_b, b_begin, b_bonds);
}

std::int64_t BondStore::find_intact(std::uint32_t p, std::uint32_t q) const {
    for (std::uint32_t s = a_begin[p]; s < a_begin[p + 1]; ++s) {
        const std::uint32_t k = a_bonds[s];
        if (index_b[k] == q && intact[k]) return k;
    }
    for (std::uint32_t s = b_begin[p]; s < b_begin[p + 1]; ++s) {
        const std::uint32_t k = b_bonds[s];
        if (index_a[k] == q && intact[k]) return k;
    }
    return -1;
}

}  // namespace ob
