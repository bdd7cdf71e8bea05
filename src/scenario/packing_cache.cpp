#include "scenario/packing_cache.hpp"

namespace ob {

const PackingCache::Entry* PackingCache::find(const Key& key) const {
    for (const Entry& e : m_entries)
        if (e.key == key) return &e;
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
    std::promise<std::shared_ptr<const PackingResult>> mine;
    Shared result;
    bool packer = false;
    std::uint64_t id = 0;
    {
        const std::lock_guard<std::mutex> g(m_lock);
        if (const Entry* e = find(key)) {
            ++m_hits;
            result = e->result;
        } else {
            ++m_misses;
            result = mine.get_future().share();
            id = ++m_next_id;
            m_entries.push_back({key, result, id});
            if (m_entries.size() > m_capacity) m_entries.pop_front();
            packer = true;
        }
    }
    if (packer) {
        try {
            mine.set_value(
                std::make_shared<const PackingResult>(pack_spheres(envelope, radii, seed, settings)));
        } catch (...) {
            // Not kept: whoever asks next packs (and fails) again; those waiting get the same exception.
            {
                const std::lock_guard<std::mutex> g(m_lock);
                for (auto it = m_entries.begin(); it != m_entries.end(); ++it)
                    if (it->id == id) {
                        m_entries.erase(it);
                        break;
                    }
            }
            mine.set_exception(std::current_exception());
        }
    }
    return *result.get();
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
