// Unit tests of the Verlet list (neighbor/verlet_list.hpp) against the brute-force oracle.
//
// Reference: brute_force_pairs, which uses the same strict test |x_b - x_a| < r_a + r_b + skin, so the
// pair sets must agree exactly (no tolerance). History carry-over only copies and negates vectors, so
// it is also compared exactly.
#include "neighbor/verlet_list.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace {

using ob::ContactHistory;
using ob::ParticleId;
using ob::ParticleStore;
using ob::Vec3;
using ob::VerletList;
using PairSet = std::set<std::pair<std::uint32_t, std::uint32_t>>;
using IdPair = std::pair<ParticleId, ParticleId>;

constexpr double mm = 1e-3;

/// Random polydisperse cloud: radii uniform in [0.5, 1.5] mm, centres uniform in a cube of side `box`.
ParticleStore random_cloud(std::size_t n, double box, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> pos(0.0, box);
    std::uniform_real_distribution<double> rad(0.5 * mm, 1.5 * mm);
    ParticleStore p;
    p.reserve(n);
    for (std::size_t k = 0; k < n; ++k) {
        ob::ParticleInit init;
        init.position = Vec3(pos(rng), pos(rng), pos(rng));
        init.radius = rad(rng);
        init.density = 2700.0;
        p.add(init);
    }
    return p;
}

Vec3 random_unit(std::mt19937_64& rng) {
    std::normal_distribution<double> g(0.0, 1.0);
    Vec3 v;
    do {
        v = Vec3(g(rng), g(rng), g(rng));
    } while (v.squaredNorm() < 1e-12);
    return v.normalized();
}

/// Moves every particle by a random displacement of length in [0, max_move).
void jiggle(ParticleStore& p, double max_move, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> len(0.0, max_move);
    for (auto& x : p.position) x += len(rng) * random_unit(rng);
}

PairSet list_pairs(const VerletList& nl) {
    PairSet s;
    for (std::size_t k = 0; k < nl.size(); ++k) s.emplace(nl.pair_i[k], nl.pair_j[k]);
    return s;
}

PairSet oracle_pairs(const ParticleStore& p, double skin) {
    const auto v = ob::brute_force_pairs(p, skin);
    return PairSet(v.begin(), v.end());
}

/// Checks the pair arrays and both CSR indices against each other.
void expect_consistent(const VerletList& nl, std::size_t n) {
    const std::size_t np = nl.size();
    ASSERT_EQ(nl.pair_j.size(), np);
    ASSERT_EQ(nl.history.size(), np);
    ASSERT_EQ(nl.i_begin.size(), n + 1);
    ASSERT_EQ(nl.j_begin.size(), n + 1);
    ASSERT_EQ(nl.j_pairs.size(), np);
    EXPECT_EQ(nl.i_begin[0], 0u);
    EXPECT_EQ(nl.j_begin[0], 0u);
    EXPECT_EQ(nl.i_begin[n], np);
    EXPECT_EQ(nl.j_begin[n], np);

    std::vector<int> seen_i(np, 0);
    std::vector<int> seen_j(np, 0);
    for (std::size_t a = 0; a < n; ++a) {
        ASSERT_LE(nl.i_begin[a], nl.i_begin[a + 1]);
        ASSERT_LE(nl.j_begin[a], nl.j_begin[a + 1]);
        for (std::uint32_t k = nl.i_begin[a]; k < nl.i_begin[a + 1]; ++k) {
            ASSERT_EQ(nl.pair_i[k], a);
            ASSERT_GT(nl.pair_j[k], a);
            ASSERT_LT(nl.pair_j[k], n);
            if (k > nl.i_begin[a]) {
                ASSERT_LT(nl.pair_j[k - 1], nl.pair_j[k]) << "i-side not sorted by j";
            }
            ++seen_i[k];
        }
        for (std::uint32_t s = nl.j_begin[a]; s < nl.j_begin[a + 1]; ++s) {
            const std::uint32_t k = nl.j_pairs[s];
            ASSERT_LT(k, np);
            ASSERT_EQ(nl.pair_j[k], a);
            if (s > nl.j_begin[a]) {
                ASSERT_LT(nl.j_pairs[s - 1], k) << "j-side not ascending";
            }
            ++seen_j[k];
        }
    }
    for (std::size_t k = 0; k < np; ++k) {
        ASSERT_EQ(seen_i[k], 1) << "pair " << k << " on the i-side";
        ASSERT_EQ(seen_j[k], 1) << "pair " << k << " on the j-side";
    }
}

/// Deterministic pseudo-random history for a particle-id pair, oriented from the smaller id.
ContactHistory history_for(IdPair key) {
    std::mt19937_64 rng((static_cast<std::uint64_t>(key.first) << 32) ^ key.second ^ 0x9e3779b97f4a7c15ull);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    ContactHistory h;
    h.tangential = 1e-6 * Vec3(u(rng), u(rng), u(rng));
    h.rolling = 1e-3 * Vec3(u(rng), u(rng), u(rng));
    return h;
}

IdPair key_of(const ParticleStore& p, std::uint32_t i, std::uint32_t j) {
    return {std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j])};
}

/// Writes history on every third pair (oriented from pair_i to pair_j) and returns it by id pair,
/// oriented from the smaller id to the larger.
std::map<IdPair, ContactHistory> seed_history(VerletList& nl, const ParticleStore& p) {
    std::map<IdPair, ContactHistory> written;
    for (std::size_t k = 0; k < nl.size(); k += 3) {
        const IdPair key = key_of(p, nl.pair_i[k], nl.pair_j[k]);
        const ContactHistory h = history_for(key);
        const bool flipped = p.id[nl.pair_i[k]] != key.first;
        nl.history[k].tangential = flipped ? Vec3(-h.tangential) : h.tangential;
        nl.history[k].rolling = flipped ? Vec3(-h.rolling) : h.rolling;
        written[key] = h;
    }
    return written;
}

/// Every listed pair carries exactly the history written for its id pair (sign by storage order), or
/// zero if none was written. Returns how many written histories were found again.
std::size_t expect_history_found(const VerletList& nl, const ParticleStore& p,
                                 const std::map<IdPair, ContactHistory>& written,
                                 std::size_t* flipped_count) {
    std::size_t found = 0;
    std::size_t flipped = 0;
    for (std::size_t k = 0; k < nl.size(); ++k) {
        const IdPair key = key_of(p, nl.pair_i[k], nl.pair_j[k]);
        const auto it = written.find(key);
        if (it == written.end()) {
            EXPECT_EQ(nl.history[k].tangential, Vec3::Zero()) << "pair " << k;
            EXPECT_EQ(nl.history[k].rolling, Vec3::Zero()) << "pair " << k;
            continue;
        }
        ++found;
        const bool flip = p.id[nl.pair_i[k]] != key.first;
        if (flip) ++flipped;
        const double s = flip ? -1.0 : 1.0;
        EXPECT_EQ(nl.history[k].tangential, Vec3(s * it->second.tangential)) << "pair " << k;
        EXPECT_EQ(nl.history[k].rolling, Vec3(s * it->second.rolling)) << "pair " << k;
    }
    if (flipped_count) *flipped_count = flipped;
    return found;
}

constexpr std::size_t n_cloud = 3000;
constexpr double box = 30.0 * mm;  // about 40 % solid fraction with overlaps: many contacts and near misses

// The list equals brute force exactly for several skins (including the automatic 0.4 r_min) and its
// CSR indices are consistent. Reference: brute_force_pairs; exact because both use the same predicate.
TEST(VerletList, EqualsBruteForceForSeveralSkins) {
    const ParticleStore p = random_cloud(n_cloud, box, 12345);
    for (double skin : {0.0, 0.01 * mm, 0.1 * mm, 0.5 * mm, 2.0 * mm}) {
        VerletList nl(ob::NeighborSettings{skin, 1});
        nl.build(p);
        if (skin == 0.0) {
            const double r_min = *std::min_element(p.radius.begin(), p.radius.end());
            EXPECT_DOUBLE_EQ(nl.skin(), 0.4 * r_min);
        } else {
            EXPECT_EQ(nl.skin(), skin);
        }
        const auto oracle = ob::brute_force_pairs(p, nl.skin());
        EXPECT_GT(oracle.size(), n_cloud / 2)
            << "the test cloud should have many pairs (skin " << nl.skin() << ")";
        EXPECT_EQ(list_pairs(nl), PairSet(oracle.begin(), oracle.end())) << "skin " << skin;
        ASSERT_EQ(nl.size(), oracle.size());
        for (std::size_t k = 0; k < nl.size(); ++k) {
            ASSERT_EQ(nl.pair_i[k], oracle[k].first);
            ASSERT_EQ(nl.pair_j[k], oracle[k].second);
        }
        expect_consistent(nl, p.size());
        EXPECT_FALSE(nl.needs_rebuild(p));
    }
}

// The pair arrays do not depend on the thread count. Reference: the 1-thread build; exact (design
// property: deterministic search, each particle writes its own range).
TEST(VerletList, ThreadCountDoesNotChangeTheList) {
    const ParticleStore p = random_cloud(n_cloud, box, 777);
    VerletList one(ob::NeighborSettings{0.3 * mm, 1});
    VerletList two(ob::NeighborSettings{0.3 * mm, 2});
    one.build(p);
    two.build(p);
    EXPECT_EQ(one.pair_i, two.pair_i);
    EXPECT_EQ(one.pair_j, two.pair_j);
    EXPECT_EQ(one.i_begin, two.i_begin);
    EXPECT_EQ(one.j_begin, two.j_begin);
    EXPECT_EQ(one.j_pairs, two.j_pairs);
}

// Moves below skin/2 keep the list valid (no rebuild requested, every true contact still listed), both
// for random moves and for a contraction towards the centre (neighbours approach by up to ~skin); a
// larger move requests a rebuild, after which the list equals brute force again. Reference: the skin/2
// argument (two particles closing a gap of `skin`) and brute_force_pairs; exact.
TEST(VerletList, SkinCriterionAndRebuildAfterMoves) {
    ParticleStore p = random_cloud(n_cloud, box, 2024);
    const Vec3 centre = Vec3::Constant(0.5 * box);
    std::mt19937_64 rng(99);
    for (double skin : {0.05 * mm, 0.2 * mm, 1.0 * mm}) {
        VerletList nl(ob::NeighborSettings{skin, 1});
        nl.build(p);
        const std::size_t builds = nl.builds();
        const PairSet listed = list_pairs(nl);
        const PairSet contacts_at_build = oracle_pairs(p, 0.0);
        const std::vector<Vec3> x_build = p.position;

        jiggle(p, 0.49 * skin, rng);
        EXPECT_FALSE(nl.needs_rebuild(p)) << "skin " << skin;
        for (const auto& c : oracle_pairs(p, 0.0))  // gap < 0
            ASSERT_TRUE(listed.count(c)) << "true contact (" << c.first << ", " << c.second
                                         << ") missing after random moves, skin " << skin;

        p.position = x_build;
        for (auto& x : p.position) x += 0.49 * skin * (centre - x).normalized();
        EXPECT_FALSE(nl.needs_rebuild(p)) << "skin " << skin;
        std::size_t new_contacts = 0;
        for (const auto& c : oracle_pairs(p, 0.0)) {
            ASSERT_TRUE(listed.count(c)) << "true contact (" << c.first << ", " << c.second
                                         << ") missing after contraction, skin " << skin;
            if (!contacts_at_build.count(c)) ++new_contacts;
        }
        EXPECT_GT(new_contacts, 0u) << "the contraction should close some gaps, skin " << skin;

        p.position[n_cloud / 2] = x_build[n_cloud / 2] + 0.51 * skin * random_unit(rng);
        EXPECT_TRUE(nl.needs_rebuild(p)) << "skin " << skin;
        nl.build(p);
        EXPECT_EQ(nl.builds(), builds + 1);
        EXPECT_FALSE(nl.needs_rebuild(p));
        EXPECT_EQ(list_pairs(nl), oracle_pairs(p, skin)) << "skin " << skin;
        expect_consistent(nl, p.size());
    }
}

// Particles much faster than the rest at the build get wider margins: the list then equals brute force with
// those margins, the fast ones may travel several skin/2 without a rebuild while every true contact stays
// listed (each particle moves along its velocity, up to just below its own margin), and a move past a
// particle's own margin requests a rebuild. At rest, the margins are skin/2 (the list of the other tests).
// Reference: brute_force_pairs with the list's margins, and the margin argument; exact.
TEST(VerletList, FastParticlesGetWiderMargins) {
    ParticleStore p = random_cloud(n_cloud, box, 77);
    std::mt19937_64 rng(5);
    const double skin = 0.2 * mm;
    // A slow bulk at 1 m/s in random directions and every 100th particle at 50 m/s.
    for (std::size_t k = 0; k < p.size(); ++k) p.velocity[k] = (k % 100 == 0 ? 50.0 : 1.0) * random_unit(rng);
    VerletList nl(ob::NeighborSettings{skin, 1});
    nl.build(p);
    std::vector<double> margin(p.size());
    double widest = 0.0;
    for (std::size_t k = 0; k < p.size(); ++k) {
        margin[k] = nl.margin(k);
        EXPECT_GE(margin[k], 0.5 * skin);
        widest = std::max(widest, margin[k] / (0.5 * skin));
    }
    ASSERT_NE(nl.rebuild_limits2(), nullptr);
    EXPECT_GT(widest, 5.0) << "the fast particles should get much wider margins";
    for (std::size_t k = 1; k < p.size(); ++k)
        if (k % 100 != 0) {
            EXPECT_EQ(margin[k], 0.5 * skin) << k;
        }
    const auto oracle = ob::brute_force_pairs(p, margin);
    EXPECT_EQ(list_pairs(nl), PairSet(oracle.begin(), oracle.end()));
    expect_consistent(nl, p.size());

    const PairSet listed = list_pairs(nl);
    const std::vector<Vec3> x_build = p.position;
    for (std::size_t k = 0; k < p.size(); ++k) p.position[k] += 0.99 * margin[k] * p.velocity[k].normalized();
    EXPECT_FALSE(nl.needs_rebuild(p));
    for (const auto& c : oracle_pairs(p, 0.0))
        ASSERT_TRUE(listed.count(c)) << "true contact (" << c.first << ", " << c.second << ") missing";
    p.position = x_build;
    p.position[100] += 1.01 * margin[100] * p.velocity[100].normalized();
    EXPECT_TRUE(nl.needs_rebuild(p));

    // All at rest: every margin is skin/2 again.
    for (auto& v : p.velocity) v = Vec3::Zero();
    nl.build(p);
    EXPECT_EQ(nl.rebuild_limits2(), nullptr);
    EXPECT_EQ(list_pairs(nl), oracle_pairs(p, skin));
}

// Contact history survives a rebuild after small moves, keyed by the particle-id pair; pairs that were
// given no history stay zero. Reference: the id-keyed carry-over of verlet_list.hpp; exact (copies).
TEST(VerletList, HistoryCarriedAcrossRebuild) {
    ParticleStore p = random_cloud(n_cloud, box, 31337);
    VerletList nl(ob::NeighborSettings{0.3 * mm, 1});
    nl.build(p);
    const auto written = seed_history(nl, p);
    ASSERT_GT(written.size(), 100u);

    std::mt19937_64 rng(5);
    jiggle(p, 0.1 * mm, rng);
    nl.build(p);
    const std::size_t found = expect_history_found(nl, p, written, nullptr);
    // Pairs whose gap is still below the skin are listed again and must have their history back.
    std::size_t expected = 0;
    for (const auto& [key, h] : written) {
        const std::uint32_t i = static_cast<std::uint32_t>(p.index_of(key.first));
        const std::uint32_t j = static_cast<std::uint32_t>(p.index_of(key.second));
        const double reach = p.radius[i] + p.radius[j] + nl.skin();
        if ((p.position[i] - p.position[j]).squaredNorm() < reach * reach) ++expected;
    }
    EXPECT_EQ(found, expected);
    EXPECT_GT(found, written.size() / 2);
}

// After ParticleStore::reorder (random permutation) + invalidate() + build, the history is found by id
// pair with the right sign: it is oriented from pair_i to pair_j, so it is negated when the storage
// order of the two particles flips. Reference: sign convention of ContactHistory; exact (negation).
TEST(VerletList, HistorySurvivesReorderWithCorrectSign) {
    ParticleStore p = random_cloud(n_cloud, box, 4242);
    VerletList nl(ob::NeighborSettings{0.3 * mm, 2});
    nl.build(p);
    const auto written = seed_history(nl, p);
    const std::size_t listed_before = nl.size();

    std::mt19937_64 rng(8);
    for (int round = 0; round < 2; ++round) {
        std::vector<std::size_t> order(p.size());
        std::iota(order.begin(), order.end(), std::size_t{0});
        std::shuffle(order.begin(), order.end(), rng);
        p.reorder(order);
        for (std::size_t k = 0; k < p.size(); ++k) ASSERT_EQ(p.index_of(p.id[k]), k);

        nl.invalidate();
        EXPECT_TRUE(nl.needs_rebuild(p));
        nl.build(p);
        EXPECT_EQ(nl.size(), listed_before) << "a permutation does not change the geometry";
        EXPECT_EQ(list_pairs(nl), oracle_pairs(p, nl.skin()));
        expect_consistent(nl, p.size());
        std::size_t flipped = 0;
        EXPECT_EQ(expect_history_found(nl, p, written, &flipped), written.size()) << "round " << round;
        // A random permutation flips about half of the pairs, so the negation path is exercised.
        EXPECT_GT(flipped, written.size() / 4);
        EXPECT_LT(flipped, 3 * written.size() / 4);
    }
}

// Degenerate stores: 0 and 1 particles give an empty, consistent list. Reference: definition; exact.
TEST(VerletList, EmptyAndSingleParticle) {
    ParticleStore p;
    VerletList nl(ob::NeighborSettings{0.1 * mm, 1});
    EXPECT_TRUE(nl.needs_rebuild(p)) << "never built";
    nl.build(p);
    EXPECT_EQ(nl.size(), 0u);
    expect_consistent(nl, 0);
    EXPECT_FALSE(nl.needs_rebuild(p));

    ob::ParticleInit init;
    init.radius = 1.0 * mm;
    init.density = 2700.0;
    p.add(init);
    EXPECT_TRUE(nl.needs_rebuild(p)) << "the store grew";
    nl.build(p);
    EXPECT_EQ(nl.size(), 0u);
    expect_consistent(nl, 1);
    EXPECT_FALSE(nl.needs_rebuild(p));

    VerletList automatic;  // skin 0 = choose from the radii
    automatic.build(p);
    EXPECT_DOUBLE_EQ(automatic.skin(), 0.4 * 1.0 * mm);
}

// Particles flung kilometres away in several directions (extent ~2e6 cell edges per axis, ~1e19 cells
// if uncapped) must not make the grid allocate a cell per edge length: the build completes (the grid is
// capped) and still equals brute force, including a touching pair far out. Reference: brute_force_pairs;
// exact.
TEST(VerletList, FarFlungParticleDoesNotBlowUpTheGrid) {
    ParticleStore p = random_cloud(2000, 25.0 * mm, 6);
    ob::ParticleInit far;
    far.radius = 1.0 * mm;
    far.density = 2700.0;
    far.position = Vec3(3e3, -2e3, 5e3);
    p.add(far);
    far.position += Vec3(1.9 * mm, 0.0, 0.0);  // overlapping partner far out
    p.add(far);
    far.position = Vec3(-4e3, 1e3, -1e3);
    p.add(far);

    VerletList nl(ob::NeighborSettings{0.2 * mm, 1});
    nl.build(p);
    EXPECT_EQ(list_pairs(nl), oracle_pairs(p, nl.skin()));
    expect_consistent(nl, p.size());
    EXPECT_TRUE(list_pairs(nl).count({2000u, 2001u}));
}

// Once some particle is more than twice the reference speed, every particle faster than the reference gets
// a margin in proportion to its speed (those between one and two times it too), and a fast sphere of the
// largest size gets up to 4 skin/2 (the cell edge grows with it): the list equals brute force with those
// margins. Reference: the margin rule of verlet_list.hpp and brute_force_pairs; exact.
TEST(VerletList, MarginsGrowWithSpeedForEverySize) {
    ParticleStore p = random_cloud(n_cloud, box, 91);
    std::mt19937_64 rng(4);
    const double skin = 0.2 * mm;
    for (std::size_t k = 0; k < p.size(); ++k) p.velocity[k] = (k % 100 == 0 ? 30.0 : 1.0) * random_unit(rng);
    std::size_t largest = 0;
    for (std::size_t k = 0; k < p.size(); ++k)
        if (p.radius[k] > p.radius[largest]) largest = k;
    p.velocity[largest] = Vec3(0.0, 0.0, 200.0);             // the largest sphere, far faster than the rest
    p.velocity[largest == 7 ? 8 : 7] = Vec3(1.5, 0.0, 0.0);  // between one and two times the reference
    VerletList nl(ob::NeighborSettings{skin, 1});
    nl.build(p);
    ASSERT_NE(nl.rebuild_limits2(), nullptr);
    EXPECT_DOUBLE_EQ(nl.margin(largest), 4.0 * 0.5 * skin);
    EXPECT_DOUBLE_EQ(nl.margin(largest == 7 ? 8 : 7), 1.5 * 0.5 * skin);
    std::vector<double> margin(p.size());
    for (std::size_t k = 0; k < p.size(); ++k) margin[k] = nl.margin(k);
    const auto oracle = ob::brute_force_pairs(p, margin);
    EXPECT_EQ(list_pairs(nl), PairSet(oracle.begin(), oracle.end()));
    expect_consistent(nl, p.size());
}

// A broken lump: a dense cluster and its fragments scattered over a box hundreds of cell edges wide (more
// cells than 2 per particle, so the grid is the sparse one), some touching pairs out there, fast particles
// with wide margins. The list equals brute force, for any thread count and after the cloud moves.
// Reference: brute_force_pairs with the list's margins; exact.
TEST(VerletList, SparseGridOfAScatteredLumpEqualsBruteForce) {
    ParticleStore p = random_cloud(3000, 30.0 * mm, 21);
    std::mt19937_64 rng(8);
    std::uniform_real_distribution<double> far(-300.0 * mm, 300.0 * mm);
    for (int k = 0; k < 400; ++k) {
        ob::ParticleInit init;
        init.position = Vec3(far(rng), far(rng), 0.2 * far(rng));
        init.radius = (k % 3 == 0 ? 1.5 : 0.5) * mm;
        init.density = 2700.0;
        init.velocity = (k % 4 == 0 ? 80.0 : 5.0) * random_unit(rng);
        p.add(init);
        if (k % 5 == 0) {  // a touching partner: a two-particle fragment
            init.position += 0.9 * (init.radius + 0.5 * mm) * random_unit(rng);
            init.radius = 0.5 * mm;
            p.add(init);
        }
    }
    for (std::size_t k = 0; k < 3000; k += 50) p.velocity[k] = 40.0 * random_unit(rng);
    for (int threads : {1, 3}) {
        VerletList nl(ob::NeighborSettings{0.2 * mm, threads});
        for (int move = 0; move < 3; ++move) {
            nl.build(p);
            std::vector<double> margin(p.size());
            for (std::size_t k = 0; k < p.size(); ++k) margin[k] = nl.margin(k);
            const auto oracle = ob::brute_force_pairs(p, margin);
            EXPECT_EQ(list_pairs(nl), PairSet(oracle.begin(), oracle.end()))
                << threads << " threads, move " << move;
            expect_consistent(nl, p.size());
            jiggle(p, 2.0 * mm, rng);
        }
    }
}

}  // namespace

// import_state accepts an exported list as it is and refuses j-side lists that do not match the pairs
// (a pair listed under another particle, twice, out of order, or missing) and i-side ranges that leave a
// pair out: the force pass stores each pair's results for its two ends where those lists say. Reference: the
// exported list of a real build.
TEST(VerletList, ImportRefusesJSideListsThatDoNotMatchThePairs) {
    const ParticleStore p = random_cloud(n_cloud, box, 777);
    VerletList nl(ob::NeighborSettings{0.1 * mm, 1});
    nl.build(p);
    const ob::VerletListState good = nl.export_state();
    ASSERT_GT(good.j_pairs.size(), 10u);
    VerletList copy(ob::NeighborSettings{0.1 * mm, 1});
    EXPECT_NO_THROW(copy.import_state(good));
    EXPECT_EQ(copy.j_pairs, nl.j_pairs);

    // The first particle with at least two j-side pairs.
    std::size_t a = 0;
    while (good.j_begin[a + 1] - good.j_begin[a] < 2) ++a;
    const std::uint32_t s = good.j_begin[a];
    auto refused = [&](ob::VerletListState bad, const char* what) {
        VerletList target(ob::NeighborSettings{0.1 * mm, 1});
        try {
            target.import_state(std::move(bad));
            ADD_FAILURE() << what << ": accepted";
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find("j-side lists do not match"), std::string::npos) << e.what();
        }
    };
    ob::VerletListState swapped = good;
    std::swap(swapped.j_pairs[s], swapped.j_pairs[s + 1]);
    refused(swapped, "out of order");
    ob::VerletListState twice = good;
    twice.j_pairs[s + 1] = twice.j_pairs[s];
    refused(twice, "a pair twice");
    ob::VerletListState other = good;
    const std::size_t elsewhere =
        std::find_if(good.pair_j.begin(), good.pair_j.end(), [&](std::uint32_t j) { return j != a; }) -
        good.pair_j.begin();
    other.j_pairs[s] = static_cast<std::uint32_t>(elsewhere);
    refused(other, "a pair of another particle");

    // i-side ranges that leave the last pair out (still in order: every bound at the end is lowered).
    ob::VerletListState short_i = good;
    const auto np = static_cast<std::uint32_t>(good.pair_i.size());
    for (std::uint32_t& b : short_i.i_begin)
        if (b == np) b = np - 1;
    VerletList target(ob::NeighborSettings{0.1 * mm, 1});
    try {
        target.import_state(std::move(short_i));
        ADD_FAILURE() << "i-side ranges without the last pair: accepted";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("i-side ranges do not hold every pair"), std::string::npos)
            << e.what();
    }
}

namespace {

// Absent particles (crushed grains turned to dust): a build that leaves them out and a full build whose
// pairs of theirs are dropped afterwards give the same list, index for index, with the same histories; no
// pair names an absent particle.
TEST(VerletList, AbsentParticlesGetNoPairsBuiltOrDropped) {
    const ParticleStore p = random_cloud(600, 12 * mm, 5);
    std::vector<std::uint8_t> absent(p.size(), 0);
    for (std::size_t k = 0; k < p.size(); k += 7) absent[k] = 1;
    VerletList built(ob::NeighborSettings{0.3 * mm, 2});
    built.build(p, absent);
    VerletList dropped(ob::NeighborSettings{0.3 * mm, 2});
    dropped.build(p);
    for (std::size_t k = 0; k < dropped.size(); ++k) dropped.history[k].tangential = Vec3(1.0 * k, 0, 0);
    const std::size_t builds = dropped.builds();
    dropped.drop_pairs_of(absent);
    EXPECT_EQ(dropped.builds(), builds + 1);
    EXPECT_GT(built.size(), 0u);
    EXPECT_EQ(built.pair_i, dropped.pair_i);
    EXPECT_EQ(built.pair_j, dropped.pair_j);
    EXPECT_EQ(built.i_begin, dropped.i_begin);
    EXPECT_EQ(built.j_begin, dropped.j_begin);
    EXPECT_EQ(built.j_pairs, dropped.j_pairs);
    double last = -1.0;
    for (std::size_t k = 0; k < dropped.size(); ++k) {
        EXPECT_FALSE(absent[dropped.pair_i[k]] || absent[dropped.pair_j[k]]);
        EXPECT_GT(dropped.history[k].tangential.x(), last);  // the kept pairs' histories, in order
        last = dropped.history[k].tangential.x();
    }
}

}  // namespace
