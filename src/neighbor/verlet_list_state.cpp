// VerletList's checkpoint API (kept apart from the build so that the hot code stays in verlet_list.cpp).
#include "neighbor/verlet_list.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ob {

VerletListState VerletList::export_state() const {
    VerletListState s;
    s.pair_i.assign(pair_i.begin(), pair_i.end());
    s.pair_j.assign(pair_j.begin(), pair_j.end());
    s.history.assign(history.begin(), history.end());
    s.i_begin.assign(i_begin.begin(), i_begin.end());
    s.j_begin.assign(j_begin.begin(), j_begin.end());
    s.j_pairs.assign(j_pairs.begin(), j_pairs.end());
    s.position_at_build = m_position_at_build;
    s.id_i_at_build = m_id_i_at_build;
    s.id_j_at_build = m_id_j_at_build;
    s.skin = m_skin;
    if (!m_uniform) s.margin = m_margin;
    s.built = m_built;
    s.builds = m_builds;
    return s;
}

void VerletList::import_state(VerletListState s) {
    const std::size_t np = s.pair_i.size();
    const std::size_t n = s.position_at_build.size();
    const bool sizes = s.pair_j.size() == np && s.history.size() == np && s.j_pairs.size() == np &&
                       s.id_i_at_build.size() == np && s.id_j_at_build.size() == np &&
                       (s.i_begin.empty() ? n == 0 : s.i_begin.size() == n + 1) &&
                       s.j_begin.size() == s.i_begin.size();
    if (!sizes || !(s.margin.empty() || s.margin.size() == n))
        throw std::invalid_argument("neighbour list: inconsistent array sizes");
    for (double m : s.margin)
        if (!(m >= 0.5 * s.skin) || !std::isfinite(m))
            throw std::invalid_argument("neighbour list: a margin is below skin/2 or not finite");
    for (std::size_t k = 0; k < np; ++k)
        if (s.pair_i[k] >= n || s.pair_j[k] >= n || s.j_pairs[k] >= np)
            throw std::invalid_argument("neighbour list: a pair index is out of range");
    for (std::size_t a = 0; a + 1 < s.i_begin.size(); ++a)
        if (s.i_begin[a] > s.i_begin[a + 1] || s.j_begin[a] > s.j_begin[a + 1] || s.i_begin[a + 1] > np ||
            s.j_begin[a + 1] > np)
            throw std::invalid_argument("neighbour list: a pair range is out of order");
    // Each i-side range holds that particle's pairs with ascending j > i (the next build merges by it).
    for (std::size_t a = 0; a + 1 < s.i_begin.size(); ++a)
        for (std::uint32_t k = s.i_begin[a]; k < s.i_begin[a + 1]; ++k)
            if (s.pair_i[k] != a || s.pair_j[k] <= a || (k > s.i_begin[a] && s.pair_j[k - 1] >= s.pair_j[k]))
                throw std::invalid_argument("neighbour list: pairs are not sorted by particle");
    // ... and the i-side ranges hold every pair (the force pass finds a pair's i-end record from them).
    if (!s.i_begin.empty() && (s.i_begin.front() != 0 || s.i_begin.back() != np))
        throw std::invalid_argument("neighbour list: the i-side ranges do not hold every pair");
    // Each j-side range holds, ascending, exactly the pairs whose j-end is that particle (the force pass
    // stores each pair's result for its j-end where that range says).
    std::vector<std::uint8_t> seen(np, 0);
    for (std::size_t a = 0; a + 1 < s.j_begin.size(); ++a)
        for (std::uint32_t q = s.j_begin[a]; q < s.j_begin[a + 1]; ++q) {
            const std::uint32_t k = s.j_pairs[q];
            if (s.pair_j[k] != a || seen[k] || (q > s.j_begin[a] && s.j_pairs[q - 1] >= k))
                throw std::invalid_argument("neighbour list: the j-side lists do not match the pairs");
            seen[k] = 1;
        }
    if (std::find(seen.begin(), seen.end(), 0) != seen.end())
        throw std::invalid_argument("neighbour list: the j-side lists do not match the pairs");
    pair_i.assign(s.pair_i.begin(), s.pair_i.end());
    pair_j.assign(s.pair_j.begin(), s.pair_j.end());
    history.assign(s.history.begin(), s.history.end());
    i_begin.assign(s.i_begin.begin(), s.i_begin.end());
    j_begin.assign(s.j_begin.begin(), s.j_begin.end());
    j_pairs.assign(s.j_pairs.begin(), s.j_pairs.end());
    m_position_at_build = std::move(s.position_at_build);
    m_id_i_at_build = std::move(s.id_i_at_build);
    m_id_j_at_build = std::move(s.id_j_at_build);
    m_skin = s.skin;
    m_uniform = s.margin.empty();
    m_margin = std::move(s.margin);
    m_margin2.resize(m_margin.size());
    for (std::size_t k = 0; k < m_margin.size(); ++k) m_margin2[k] = m_margin[k] * m_margin[k];
    m_built = s.built;
    m_builds = s.builds;
}

}  // namespace ob
