#include "scenario/packing_cache.hpp"

namespace ob {

bool PackingCache::Key::operator==(const Key& o) const {
    const PackingSettings& a = settings;
    const PackingSettings& b = o.settings;
    const RockPolyhedronSpec& p = polyhedron;
    const RockPolyhedronSpec& q = o.polyhedron;
    return shape == o.shape && size == o.size && seed == o.seed && radii == o.radii &&
           a.initial_fill == b.initial_fill && a.growth_step == b.growth_step &&
           a.relaxation == b.relaxation && a.stage_tolerance == b.stage_tolerance &&
           a.final_max_overlap == b.final_max_overlap && a.max_sweeps == b.max_sweeps &&
           p.faces_min == q.faces_min && p.faces_max == q.faces_max && p.elongation_min == q.elongation_min &&
           p.elongation_max == q.elongation_max && p.flatness_min == q.flatness_min &&
           p.flatness_max == q.flatness_max && p.sieve_min == q.sieve_min && p.sieve_max == q.sieve_max &&
           p.max_vertex_reach == q.max_vertex_reach;
}

std::shared_ptr<const PackingResult> PackingCache::find(const Key& key) const {
    for (const Entry& e : m_entries)
        if (e.key == key) return e.result;
    return nullptr;
}

PackingResult PackingCache::pack(const Envelope& envelope, const std::vector<double>& radii,
                                 std::uint64_t seed, const PackingSettings& settings) {
    Key key;
    key.shape = envelope.shape;
    key.size = envelope.size;
    key.polyhedron = envelope.polyhedron_spec;
    key.radii = radii;
    key.seed = seed;
    key.settings = settings;
    key.settings.threads = 0;
    key.settings.parallel_threshold = 0;
    {
        const std::lock_guard<std::mutex> g(m_lock);
        if (auto r = find(key)) {
            ++m_hits;
            return *r;
        }
        ++m_misses;
    }
    // Packed outside the lock: two lumps asking for the same packing at once both pack it (the same bits).
    auto result = std::make_shared<const PackingResult>(pack_spheres(envelope, radii, seed, settings));
    const std::lock_guard<std::mutex> g(m_lock);
    if (!find(key)) {
        m_entries.push_back({std::move(key), result});
        if (m_entries.size() > m_capacity) m_entries.pop_front();
    }
    return *result;
}

std::size_t PackingCache::hits() const {
    const std::lock_guard<std::mutex> g(m_lock);
    return m_hits;
}

std::size_t PackingCache::misses() const {
    const std::lock_guard<std::mutex> g(m_lock);
    return m_misses;
}

}  // namespace ob
