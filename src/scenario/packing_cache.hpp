#pragma once
// Packings kept for reuse within one process. pack_spheres is deterministic and its result does not
// depend on the thread count, so a packing asked again with the same envelope, radii, seed and packing
// settings is the one already made, bit for bit. A drop weight run's tests (lump r has seed s0 + r at
// every energy) and a calibration's points (whose parameters rarely touch the packing) then pack each
// lump once instead of once per energy and point. Thread-safe: the lumps of a calibration run side by
// side: a packing asked for while another lump packs it waits for that one (unless the cache has
// dropped it meanwhile, when it is packed again: the same bits).
#include "scenario/envelope.hpp"
#include "scenario/packing.hpp"

#include <cstddef>
#include <cstdint>
#include <deque>
#include <future>
#include <memory>
#include <mutex>
#include <vector>

namespace ob {

class PackingCache {
public:
    /// Keeps the `capacity` packings made last (at least one).
    explicit PackingCache(std::size_t capacity = 64) : m_capacity(capacity < 1 ? 1 : capacity) {}

    /// pack_spheres(envelope, radii, seed, settings), from the cache when it holds it. A polyhedron
    /// envelope must be the one drawn from `seed` (Envelope::drawn_for), as build_specimen packs it: the
    /// cache tells polyhedra apart by their spec and the seed.
    PackingResult pack(const Envelope& envelope, const std::vector<double>& radii, std::uint64_t seed,
                       const PackingSettings& settings);

    std::size_t hits() const;
    std::size_t misses() const;

private:
    struct Key {
        Envelope::Shape shape = Envelope::Shape::prism;
        Vec3 size = Vec3::Zero();
        RockPolyhedronSpec polyhedron;
        std::vector<double> radii;
        std::uint64_t seed = 0;
        PackingSettings settings;  ///< threads and parallel_threshold zeroed: the result ignores them
        bool operator==(const Key&) const = default;
    };
    using Shared = std::shared_future<std::shared_ptr<const PackingResult>>;
    struct Entry {
        Key key;
        Shared result;         ///< ready once its first asker has packed it
        std::uint64_t id = 0;  ///< which asker made the entry (a failed packing removes its own only)
    };
    const Entry* find(const Key& key) const;  ///< under m_lock

    std::size_t m_capacity;
    mutable std::mutex m_lock;
    std::deque<Entry> m_entries;
    std::uint64_t m_next_id = 0;
    std::size_t m_hits = 0;
    std::size_t m_misses = 0;
};

}  // namespace ob
