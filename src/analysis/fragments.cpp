#include "analysis/fragments.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace ob {

namespace {

/// Union-find whose representative is always the smallest element of its set, so a component is named
/// by its smallest vertex without a second pass. Path halving keeps the trees shallow.
class MinRootUnionFind {
public:
    explicit MinRootUnionFind(std::size_t n) : m_parent(n) {
        for (std::size_t i = 0; i < n; ++i) m_parent[i] = static_cast<std::uint32_t>(i);
    }
    std::uint32_t find(std::uint32_t x) {
        while (m_parent[x] != x) {
            m_parent[x] = m_parent[m_parent[x]];
            x = m_parent[x];
        }
        return x;
    }
    void unite(std::uint32_t a, std::uint32_t b) {
        a = find(a);
        b = find(b);
        if (a == b) return;
        if (a < b)
            m_parent[b] = a;
        else
            m_parent[a] = b;
    }

private:
    std::vector<std::uint32_t> m_parent;
};

}  // namespace

std::vector<std::uint32_t> connected_components(std::size_t count, const std::vector<ParticleId>& a,
                                                const std::vector<ParticleId>& b,
                                                const std::vector<std::uint8_t>& intact) {
    if (a.size() != b.size() || a.size() != intact.size())
        throw std::invalid_argument("connected_components: edge arrays differ in length");
    MinRootUnionFind uf(count);
    for (std::size_t k = 0; k < a.size(); ++k) {
        if (!intact[k]) continue;
        if (a[k] >= count || b[k] >= count)
            throw std::invalid_argument("connected_components: bond " + std::to_string(k) +
                                        " names a particle id outside 0.." + std::to_string(count));
        uf.unite(a[k], b[k]);
    }
    // Roots are the smallest vertex of each set, so visiting vertices in increasing order meets the
    // components in increasing order of their smallest vertex.
    constexpr std::uint32_t unset = 0xffffffffu;
    std::vector<std::uint32_t> number(count, unset);
    std::vector<std::uint32_t> component(count);
    std::uint32_t next = 0;
    for (std::size_t v = 0; v < count; ++v) {
        const std::uint32_t r = uf.find(static_cast<std::uint32_t>(v));
        if (number[r] == unset) number[r] = next++;
        component[v] = number[r];
    }
    return component;
}

FragmentSet find_fragments(const ParticleStore& p, const BondStore& bonds) {
    const std::size_t n = p.size();
    FragmentSet out;
    out.fragment_of = connected_components(n, bonds.id_a, bonds.id_b, bonds.intact);
    std::uint32_t count = 0;
    for (const std::uint32_t f : out.fragment_of) count = std::max(count, f + 1);
    out.fragments.resize(count);
    // Visit ids in increasing order: each fragment's list comes out sorted and its sums have a fixed order.
    for (std::size_t id = 0; id < n; ++id)
        out.fragments[out.fragment_of[id]].particles.push_back(static_cast<ParticleId>(id));
    for (Fragment& f : out.fragments) {
        f.particle_count = f.particles.size();
        Vec3 moment = Vec3::Zero();
        Vec3 sum = Vec3::Zero();
        for (const ParticleId id : f.particles) {
            const std::size_t i = p.index_of(id);
            f.mass += p.mass[i];
            moment += p.mass[i] * p.position[i];
            sum += p.position[i];
        }
        // Massless particles (density 0, test fixtures only) fall back to the plain mean of the centres.
        f.centroid = f.mass > 0.0 ? Vec3(moment / f.mass) : Vec3(sum / static_cast<double>(f.particle_count));
    }
    return out;
}

}  // namespace ob
