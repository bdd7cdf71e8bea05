// PackingCache: a packing asked again (same envelope, radii, seed and settings; any thread count) is the
// one pack_spheres made, bit for bit, and any other input packs anew. Exact checks: the cache must not
// change a single bit of what it returns.
#include "scenario/packing_cache.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>
#include <thread>
#include <vector>

namespace ob {
namespace {

std::vector<double> radii() {
    std::vector<double> r;
    for (int k = 0; k < 120; ++k) r.push_back(k % 2 ? 1e-3 : 0.5e-3);
    return r;
}

Envelope prism() { return Envelope(Envelope::Shape::prism, Vec3(0.012, 0.012, 0.010)); }

void expect_same(const PackingResult& a, const PackingResult& b) {
    EXPECT_TRUE(a.positions == b.positions);
    EXPECT_EQ(a.sweeps, b.sweeps);
    EXPECT_EQ(a.stages, b.stages);
    EXPECT_EQ(a.converged, b.converged);
    EXPECT_EQ(a.max_overlap_ratio, b.max_overlap_ratio);
    EXPECT_EQ(a.max_protrusion, b.max_protrusion);
}

TEST(PackingCache, ReturnsThePackingItMadeAndPacksOtherInputsAnew) {
    PackingCache cache;
    PackingSettings s;
    const PackingResult direct = pack_spheres(prism(), radii(), 3, s);
    expect_same(cache.pack(prism(), radii(), 3, s), direct);
    EXPECT_EQ(cache.misses(), 1u);
    s.threads = 2;  // the result does not depend on it
    expect_same(cache.pack(prism(), radii(), 3, s), direct);
    EXPECT_EQ(cache.hits(), 1u);

    const PackingResult other_seed = cache.pack(prism(), radii(), 4, s);
    EXPECT_FALSE(other_seed.positions == direct.positions);
    std::vector<double> bigger = radii();
    bigger.back() *= 1.1;
    (void)cache.pack(prism(), bigger, 3, s);
    PackingSettings slower = s;
    slower.growth_step = 0.01;
    expect_same(cache.pack(prism(), radii(), 3, slower), pack_spheres(prism(), radii(), 3, slower));
    (void)cache.pack(Envelope(Envelope::Shape::prism, Vec3(0.012, 0.012, 0.011)), radii(), 3, s);
    EXPECT_EQ(cache.misses(), 5u);
    EXPECT_EQ(cache.hits(), 1u);
}

TEST(PackingCache, KeepsTheLastPackingsUpToItsCapacity) {
    PackingCache cache(2);
    const PackingSettings s;
    for (std::uint64_t seed : {1, 2, 3}) (void)cache.pack(prism(), radii(), seed, s);
    (void)cache.pack(prism(), radii(), 3, s);  // kept
    EXPECT_EQ(cache.hits(), 1u);
    (void)cache.pack(prism(), radii(), 1, s);  // the oldest: dropped
    EXPECT_EQ(cache.misses(), 4u);
}

TEST(PackingCache, TellsPolyhedraApartByTheirSeed) {
    Envelope e;
    e.shape = Envelope::Shape::polyhedron;
    e.polyhedron_spec.sieve_min = 0.016;
    e.polyhedron_spec.sieve_max = 0.018;
    std::vector<double> r(150, 0.75e-3);
    PackingCache cache;
    const PackingSettings s;
    const PackingResult a = cache.pack(e.drawn_for(5), r, 5, s);
    expect_same(cache.pack(e.drawn_for(5), r, 5, s), a);  // drawn again: another object, the same shape
    EXPECT_EQ(cache.hits(), 1u);
    expect_same(cache.pack(e.drawn_for(6), r, 6, s), pack_spheres(e.drawn_for(6), r, 6, s));
    EXPECT_EQ(cache.misses(), 2u);
}

TEST(PackingCache, PacksOnceForLumpsAskingAtOnceAndKeepsNoFailure) {
    PackingCache cache;
    const PackingSettings s;
    PackingResult a, b;
    std::thread t1([&] { a = cache.pack(prism(), radii(), 9, s); });
    std::thread t2([&] { b = cache.pack(prism(), radii(), 9, s); });
    t1.join();
    t2.join();
    expect_same(a, b);
    EXPECT_EQ(cache.misses(), 1u);  // the second waited for the first's packing (or found it made)
    EXPECT_EQ(cache.hits(), 1u);
    // A sphere larger than the envelope: pack_spheres refuses it, every time it is asked.
    const std::vector<double> huge(3, 0.02);
    EXPECT_THROW((void)cache.pack(prism(), huge, 1, s), std::invalid_argument);
    EXPECT_THROW((void)cache.pack(prism(), huge, 1, s), std::invalid_argument);
    EXPECT_EQ(cache.misses(), 3u);
}

}  // namespace
}  // namespace ob
