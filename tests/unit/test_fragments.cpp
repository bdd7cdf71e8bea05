// Fragments = connected components of the intact-bond graph (analysis/fragments.hpp). Hand-built bond
// graphs (chains, rings, broken bonds, isolated particles) with the expected components written out;
// reference: the definition itself (reference/models.md §3). Masses are chosen as dyadic rationals where
// the test demands exact equality, so every sum is exact in floating point whatever its order.
#include "analysis/fragments.hpp"

#include <gtest/gtest.h>

#include <numeric>
#include <stdexcept>

using namespace ob;

namespace {

ParticleStore line_of_particles(std::size_t n, double spacing = 1e-3, double radius = 0.5e-3) {
    ParticleStore p;
    for (std::size_t i = 0; i < n; ++i)
        p.add({.position = Vec3(spacing * static_cast<double>(i), 0.0, 0.0),
               .radius = radius,
               .density = 2700.0});
    return p;
}

BondStore bonds_of(const std::vector<std::pair<ParticleId, ParticleId>>& pairs) {
    BondStore b;
    for (const auto& [i, j] : pairs) b.add(i, j, BondParameters{});
    return b;
}

void break_bond(BondStore& b, ParticleId i, ParticleId j) {
    for (std::size_t k = 0; k < b.size(); ++k)
        if ((b.id_a[k] == i && b.id_b[k] == j) || (b.id_a[k] == j && b.id_b[k] == i)) {
            b.intact[k] = 0;
            b.failure[k] = BondFailure::tension;
            return;
        }
    FAIL() << "no bond " << i << "-" << j;
}

std::vector<std::vector<ParticleId>> lists(const FragmentSet& f) {
    std::vector<std::vector<ParticleId>> out;
    for (const Fragment& x : f.fragments) out.push_back(x.particles);
    return out;
}

using Lists = std::vector<std::vector<ParticleId>>;

}  // namespace

// A chain 0-1-2-3-4 with every bond intact is one fragment; breaking 2-3 splits it into {0,1,2} and {3,4}.
TEST(Fragments, ChainAndBrokenBond) {
    const ParticleStore p = line_of_particles(5);
    BondStore b = bonds_of({{0, 1}, {1, 2}, {2, 3}, {3, 4}});
    FragmentSet f = find_fragments(p, b);
    EXPECT_EQ(lists(f), (Lists{{0, 1, 2, 3, 4}}));
    EXPECT_EQ(f.fragments[0].particle_count, 5u);

    break_bond(b, 2, 3);
    f = find_fragments(p, b);
    EXPECT_EQ(lists(f), (Lists{{0, 1, 2}, {3, 4}}));
    EXPECT_EQ(f.fragment_of, (std::vector<std::uint32_t>{0, 0, 0, 1, 1}));
    EXPECT_EQ(f.fragments[1].particle_count, 2u);
}

// A ring of 6 stays whole with one broken bond (still a path) and splits in two with two non-adjacent
// broken bonds; breaking both bonds of particle 3 isolates it as a one-particle fragment.
TEST(Fragments, Ring) {
    const ParticleStore p = line_of_particles(6);
    BondStore b = bonds_of({{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 5}, {5, 0}});
    break_bond(b, 0, 1);
    EXPECT_EQ(lists(find_fragments(p, b)), (Lists{{0, 1, 2, 3, 4, 5}}));
    break_bond(b, 3, 4);
    EXPECT_EQ(lists(find_fragments(p, b)), (Lists{{0, 4, 5}, {1, 2, 3}}));
    break_bond(b, 2, 3);
    EXPECT_EQ(lists(find_fragments(p, b)), (Lists{{0, 4, 5}, {1, 2}, {3}}));
}

// No bonds at all: every particle is its own fragment, numbered by id.
TEST(Fragments, IsolatedParticles) {
    const ParticleStore p = line_of_particles(4);
    const FragmentSet f = find_fragments(p, BondStore{});
    EXPECT_EQ(lists(f), (Lists{{0}, {1}, {2}, {3}}));
    for (std::size_t k = 0; k < 4; ++k) {
        EXPECT_EQ(f.fragments[k].mass, p.mass[k]);
        EXPECT_EQ(f.fragments[k].centroid, p.position[k]);
    }
}

// Numbering is by smallest particle id, whatever the order of the bonds, the order of each bond's ends
// and the storage order of the particles (ParticleStore::reorder).
TEST(Fragments, NumberingIndependentOfOrder) {
    ParticleStore p = line_of_particles(10);
    const BondStore b = bonds_of({{9, 5}, {7, 3}, {2, 1}, {5, 0}});
    const Lists expected{{0, 5, 9}, {1, 2}, {3, 7}, {4}, {6}, {8}};
    const FragmentSet f1 = find_fragments(p, b);
    EXPECT_EQ(lists(f1), expected);

    std::vector<std::size_t> order(10);
    std::iota(order.rbegin(), order.rend(), std::size_t{0});  // reverse the storage
    p.reorder(order);
    const FragmentSet f2 = find_fragments(p, b);
    EXPECT_EQ(lists(f2), expected);
    EXPECT_EQ(f2.fragment_of, f1.fragment_of);
    for (std::size_t k = 0; k < expected.size(); ++k) {
        EXPECT_EQ(f2.fragments[k].mass, f1.fragments[k].mass);  // summed in id order: bit-identical
        EXPECT_EQ(f2.fragments[k].centroid, f1.fragments[k].centroid);
    }
}

// Mass and mass-weighted centroid: a fragment of a 1 kg particle at x = 0 and a 3 kg particle at x = 4 m
// has mass 4 kg and centroid x = 3 m (exact in binary).
TEST(Fragments, MassAndCentroid) {
    ParticleStore p = line_of_particles(3, 4.0, 0.5);
    p.mass = {1.0, 3.0, 0.5};
    const FragmentSet f = find_fragments(p, bonds_of({{0, 1}}));
    ASSERT_EQ(f.fragments.size(), 2u);
    EXPECT_EQ(f.fragments[0].mass, 4.0);
    EXPECT_EQ(f.fragments[0].centroid, Vec3(3.0, 0.0, 0.0));
    EXPECT_EQ(f.fragments[1].mass, 0.5);
}

// Mass conservation: the fragment masses sum to the specimen mass. With dyadic masses (k / 64 kg) every
// partial sum is exact, so equality is exact; it shows no particle is lost or counted twice.
TEST(Fragments, MassConservationExact) {
    const std::size_t n = 200;
    ParticleStore p = line_of_particles(n);
    std::vector<std::pair<ParticleId, ParticleId>> pairs;
    for (ParticleId i = 0; i + 1 < n; ++i) pairs.push_back({i, i + 1});
    for (ParticleId i = 0; i + 7 < n; i += 5) pairs.push_back({i, i + 7});
    BondStore b = bonds_of(pairs);
    for (std::size_t k = 0; k < b.size(); k += 3) b.intact[k] = 0;  // break every third bond
    double specimen = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        p.mass[i] = static_cast<double>(1 + (i * 37) % 61) / 64.0;
        specimen += p.mass[i];
    }
    const FragmentSet f = find_fragments(p, b);
    EXPECT_GT(f.fragments.size(), 1u);
    double total = 0.0;
    std::size_t count = 0;
    for (const Fragment& x : f.fragments) {
        total += x.mass;
        count += x.particle_count;
    }
    EXPECT_EQ(total, specimen);
    EXPECT_EQ(count, n);
}

// Physical masses (from radius and density) are conserved to rounding: the sums differ only in order.
TEST(Fragments, MassConservationRounding) {
    ParticleStore p;
    for (int i = 0; i < 100; ++i)
        p.add({.position = Vec3(1e-3 * i, 0.0, 0.0),
               .radius = 1e-3 * (0.5 + 0.01 * (i % 17)),
               .density = 2700.0});
    BondStore b;
    for (ParticleId i = 0; i + 2 < 100; i += 2) b.add(i, i + 2, BondParameters{});
    double specimen = 0.0;
    for (const double m : p.mass) specimen += m;
    double total = 0.0;
    for (const Fragment& x : find_fragments(p, b).fragments) total += x.mass;
    EXPECT_NEAR(total, specimen, 1e-14 * specimen);
}

TEST(Fragments, BondToMissingParticleThrows) {
    const ParticleStore p = line_of_particles(3);
    const BondStore b = bonds_of({{0, 5}});
    EXPECT_THROW(find_fragments(p, b), std::invalid_argument);
}
