// Fragment size measures (analysis/fragment_size.hpp): the sieve size of shapes whose true value is
// derived below, the invariants every fragment satisfies, the search against a far finer search on random
// clusters, and the exact measures (Feret, equivalent volume, OBB) against their formulas.
//
// Notation: spheres of diameter d (radius d/2) on a simple cubic lattice of spacing d (touching). The
// extent of the union along a unit u is E(u) = W(u) + d, where W(u) is the extent of the centres, i.e. of
// their convex hull. The sieve size is S = min over orthonormal (e1, e2) of max(E(e1), E(e2)); any frame
// gives an upper bound, so a lower bound that some frame attains is the true value.
#include "analysis/fragment_size.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <random>
#include <stdexcept>

using namespace ob;

namespace {

struct Cluster {
    std::vector<Vec3> centres;
    std::vector<double> radii;
};

Cluster lattice(int nx, int ny, int nz, double d) {
    Cluster c;
    for (int i = 0; i < nx; ++i)
        for (int j = 0; j < ny; ++j)
            for (int k = 0; k < nz; ++k) {
                c.centres.push_back(Vec3(i * d, j * d, k * d));
                c.radii.push_back(0.5 * d);
            }
    return c;
}

/// Uniform double in [0, 1) from the raw 64-bit stream (std distributions are implementation-defined;
/// this keeps the test data identical on every platform).
double uniform(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

Eigen::Matrix3d random_rotation(std::mt19937_64& g) {
    Eigen::Quaterniond q(uniform(g) - 0.5, uniform(g) - 0.5, uniform(g) - 0.5, uniform(g) - 0.5);
    return q.normalized().toRotationMatrix();
}

Cluster moved(Cluster c, const Eigen::Matrix3d& r, const Vec3& t) {
    for (Vec3& x : c.centres) x = r * x + t;
    return c;
}

/// A random aggregate: each new sphere (radius 0.5..1.5 mm) touches a random earlier one.
Cluster random_aggregate(std::mt19937_64& g, int n) {
    Cluster c;
    c.centres.push_back(Vec3::Zero());
    c.radii.push_back(1e-3 * (0.5 + uniform(g)));
    while (static_cast<int>(c.centres.size()) < n) {
        const std::size_t parent =
            std::min(c.centres.size() - 1, static_cast<std::size_t>(uniform(g) * c.centres.size()));
        Vec3 dir(2 * uniform(g) - 1, 2 * uniform(g) - 1, 2 * uniform(g) - 1);
        if (dir.norm() < 1e-3) continue;
        const double r = 1e-3 * (0.5 + uniform(g));
        c.centres.push_back(c.centres[parent] + dir.normalized() * (c.radii[parent] + r));
        c.radii.push_back(r);
    }
    return c;
}

double frame_value(const Cluster& c, const Vec3& e1, const Vec3& e2) {
    return std::max(extent_along(c.centres, c.radii, e1), extent_along(c.centres, c.radii, e2));
}

}  // namespace

// One sphere passes any hole of its diameter and no smaller one: exactly 2r, for every measure but the
// equivalent-volume diameter (cube root: to rounding).
TEST(SieveSize, SingleSphereIsExactlyItsDiameter) {
    for (const double r : {0.5e-3, 1e-3, 1.5e-3, 0.37}) {
        const std::vector<Vec3> c{Vec3(0.1, -2.0, 3.3)};
        const std::vector<double> rr{r};
        EXPECT_EQ(sieve_size(c, rr), 2 * r);
        EXPECT_EQ(obb_intermediate_size(c, rr), 2 * r);
        EXPECT_EQ(feret_max_diameter(c, rr), 2 * r);
        EXPECT_NEAR(equivalent_volume_diameter(rr), 2 * r, 1e-15 * r);
    }
}

// A straight chain of n touching spheres passes end-on: the projection along the chain is one disc, so
// S = d (and no hole smaller than a sphere passes). Tolerance: rounding of the chain's axis, 1e-12 d.
TEST(SieveSize, StraightChainPassesEndOn) {
    std::mt19937_64 g(11);
    const double d = 2e-3;
    for (int n = 2; n <= 7; ++n) {
        const Cluster c = moved(lattice(n, 1, 1, d), random_rotation(g), Vec3(0.01, 0.02, -0.03));
        const SieveFit f = sieve_fit(c.centres, c.radii);
        EXPECT_NEAR(f.size, d, 1e-12 * d) << n;
        // The passing direction is the chain's axis.
        const Vec3 axis = (c.centres.back() - c.centres.front()).normalized();
        EXPECT_NEAR(std::abs(f.direction.dot(axis)), 1.0, 1e-12);
    }
}

// Two spheres of different radii pass end-on through a hole of the larger diameter (concentric discs).
TEST(SieveSize, UnequalDimer) {
    const std::vector<Vec3> c{Vec3(0, 0, 0), Vec3(0.8e-3, 1.1e-3, -0.4e-3)};
    const std::vector<double> r{0.5e-3, 1.5e-3};
    EXPECT_NEAR(sieve_size(c, r), 3e-3, 1e-15);
}

// 2x2 plate of touching spheres (centres on the unit square in the plane z = 0, in units of d).
// W(u) = |ux| + |uy| (the square's width), so E(u) = d (1 + |ux| + |uy|).
//   Face-on (d = z, e1 = x, e2 = y): E = 2d on both axes. Edge-on (passing along y, e1 = x, e2 = z): the
//   projection is a stadium 2d long and d high, E(x) = 2d, E(z) = d, so max = 2d again. Neither is optimal.
// Lower bound: |ux| + |uy| >= sqrt(ux^2 + uy^2) = |P u| (P: projection on the plate's plane), and since
//   e1, e2, d are an orthonormal basis, e1z^2 + e2z^2 + dz^2 = 1, so |P e1|^2 + |P e2|^2 = 2 - e1z^2 - e2z^2
//   >= 1 and max(|P e1|, |P e2|) >= 1/√2. Hence S >= d (1 + 1/√2).
// Attained: pass along the edge direction y with the hole turned 45°, e1 = (x + z)/√2, e2 = (-x + z)/√2:
//   |P e1| = |P e2| = 1/√2, both along x, so E = d (1 + 1/√2) on both axes. The stadium's smallest
//   bounding square is the diamond one: its centre segment (length d) projects to d/√2 on both diagonals.
// So S = (1 + 1/√2) d = 1.7071 d; equality needs dz = 0 and P e1, P e2 along x or y, so the optimal
// passing directions are the plate's edge directions. Tolerance 1e-8 relative: the search stops at a
// 1e-9 rad step on a V-shaped minimum (observed error 2e-10).
TEST(SieveSize, SquarePlateOfFourSpheres) {
    const double d = 1e-3;
    const double truth = (1.0 + 1.0 / std::sqrt(2.0)) * d;
    const Cluster plate = lattice(2, 2, 1, d);
    EXPECT_NEAR(frame_value(plate, Vec3::UnitX(), Vec3::UnitY()), 2 * d, 1e-15);  // face-on
    EXPECT_NEAR(frame_value(plate, Vec3::UnitX(), Vec3::UnitZ()), 2 * d, 1e-15);  // edge-on
    EXPECT_NEAR(frame_value(plate, Vec3(1, 0, 1).normalized(), Vec3(-1, 0, 1).normalized()), truth, 1e-15);

    std::mt19937_64 g(5);
    for (int trial = 0; trial < 4; ++trial) {
        const Eigen::Matrix3d r = trial == 0 ? Eigen::Matrix3d::Identity() : random_rotation(g);
        const Cluster c = moved(plate, r, Vec3(0.3, -0.1, 0.2));
        const SieveFit f = sieve_fit(c.centres, c.radii);
        EXPECT_NEAR(f.size, truth, 1e-8 * truth) << trial;
        EXPECT_GE(f.size, truth * (1 - 1e-15));  // a frame's value is never below the true minimum
        // The passing direction lies in the plate's plane, along an edge (x or y of the plate).
        const Vec3 dir = r.transpose() * f.direction;
        EXPECT_NEAR(dir.z(), 0.0, 1e-5) << trial;
        EXPECT_NEAR(std::max(std::abs(dir.x()), std::abs(dir.y())), 1.0, 1e-5) << trial;
    }
}

// 3x3x3 simple cubic block (centres on {0, 1, 2}^3 in units of d): W(u) = 2 (|ux| + |uy| + |uz|) = 2 |u|_1
// (the width of the cube [0, 2d]^3). Since |u|_1 >= |u|_2 = 1 with equality only on the coordinate axes,
// E(u) >= 3d for every u, so max(E(e1), E(e2)) >= 3d for any tilt; face-on (e1 = x, e2 = y) attains 3d.
// So S = 3d and no tilted orientation does better (unlike the plate, the bound holds for each axis
// alone). Rotated copies check that the search finds it without the coordinate-axis seeds (the centres'
// scatter is isotropic, so the principal axes are arbitrary). Tolerance as for the plate.
TEST(SieveSize, SimpleCubicBlock) {
    const double d = 1e-3;
    std::mt19937_64 g(3);
    for (int trial = 0; trial < 4; ++trial) {
        const Cluster c =
            moved(lattice(3, 3, 3, d), trial == 0 ? Eigen::Matrix3d::Identity() : random_rotation(g),
                  Vec3(-0.2, 0.1, 0.05));
        const double s = sieve_size(c.centres, c.radii);
        EXPECT_NEAR(s, 3 * d, 1e-8 * d) << trial;
        EXPECT_GE(s, 3 * d * (1 - 1e-15));
    }
}

// The plate argument for other flat lattices. An n x n plate (hull: a square of side (n-1) d):
// W(u) = (n-1)(|ux| + |uy|) >= (n-1)|P u|, so S >= d (1 + (n-1)/√2), attained passing along an edge with the
// hole at 45°; 3x3: (1 + √2) d. A 2 x 4 plate (centres {0,1} x {0} x {0..3}, hull a 1 x 3 rectangle in the
// xz-plane): W(u) = |ux| + 3|uz| >= |ux| + |uz| >= |P u|, so S >= (1 + 1/√2) d, attained passing along its
// long axis z, where the projection is the two-sphere stadium of the square plate.
TEST(SieveSize, LargerPlates) {
    const double d = 1e-3;
    const Cluster p3 = lattice(3, 3, 1, d);
    EXPECT_NEAR(sieve_size(p3.centres, p3.radii), (1 + std::sqrt(2.0)) * d, 1e-8 * d);
    const Cluster p24 = lattice(2, 1, 4, d);
    const SieveFit f = sieve_fit(p24.centres, p24.radii);
    EXPECT_NEAR(f.size, (1 + 1 / std::sqrt(2.0)) * d, 1e-8 * d);
    EXPECT_NEAR(std::abs(f.direction.z()), 1.0, 1e-5);
}

// Invariants for any fragment: 2 r_max <= sieve (no hole smaller than a sphere) <= OBB intermediate (the
// principal frames are among the seeds: passing along the axis of largest extent needs the middle one),
// and sieve <= max Feret (an extent never exceeds the Feret diameter); the returned frame is orthonormal
// and its value is the returned size, so the size is attained (an upper bound of the true minimum).
TEST(SieveSize, InvariantsOnRandomClusters) {
    std::mt19937_64 g(2024);
    for (int trial = 0; trial < 40; ++trial) {
        const Cluster c = random_aggregate(g, 3 + trial % 25);
        const SieveFit f = sieve_fit(c.centres, c.radii);
        const double rmax = *std::max_element(c.radii.begin(), c.radii.end());
        EXPECT_GE(f.size, 2 * rmax * (1 - 1e-15));
        EXPECT_LE(f.size, obb_intermediate_size(c.centres, c.radii) * (1 + 1e-12));
        EXPECT_LE(f.size, feret_max_diameter(c.centres, c.radii) * (1 + 1e-12));
        EXPECT_NEAR(f.axis1.norm(), 1.0, 1e-14);
        EXPECT_NEAR(f.axis2.norm(), 1.0, 1e-14);
        EXPECT_NEAR(f.axis1.dot(f.axis2), 0.0, 1e-14);
        EXPECT_NEAR((f.axis1.cross(f.axis2) - f.direction).norm(), 0.0, 1e-14);
        EXPECT_NEAR(f.size, frame_value(c, f.axis1, f.axis2), 1e-15);
    }
}

// Accuracy of the default search against a search with 16x the directions, ~4x the angles, 8x the
// refinement starts and 2x the polls (the oracle; itself an upper bound). Over 300 random aggregates of
// 2..41 spheres the default was at most 7.6e-4 above it (grid alone, without refinement: 4e-2); the
// requirement is 1 %, the assertion 2e-3 on 30 fresh aggregates. The default may also come out lower.
TEST(SieveSize, DefaultSearchAgainstFineSearch) {
    std::mt19937_64 g(77);
    SieveSearch fine;
    fine.directions = 4096;
    fine.angle_steps = 90;
    fine.refine_starts = 32;
    fine.polls_per_step = 4;
    double worst = 0.0;
    for (int trial = 0; trial < 30; ++trial) {
        const Cluster c = random_aggregate(g, 4 + trial);
        const double coarse = sieve_size(c.centres, c.radii);
        const double oracle = sieve_size(c.centres, c.radii, fine);
        worst = std::max(worst, (coarse - oracle) / oracle);
    }
    EXPECT_LT(worst, 2e-3);
}

// Rigid motions change the sieve size only by the search's accuracy (the grid is built in the principal
// frame); a far translation does not degrade it (centres are re-centred first).
TEST(SieveSize, RigidMotionInvariance) {
    std::mt19937_64 g(8);
    const Cluster c = random_aggregate(g, 15);
    const double s0 = sieve_size(c.centres, c.radii);
    for (int k = 0; k < 3; ++k) {
        const Cluster m = moved(c, random_rotation(g), Vec3(100.0, -50.0, 20.0));
        EXPECT_NEAR(sieve_size(m.centres, m.radii), s0, 2e-3 * s0);
    }
}

// Maximum Feret diameter: the pruned search equals the all-pairs maximum of |x_i - x_j| + r_i + r_j.
TEST(FeretMax, EqualsAllPairs) {
    std::mt19937_64 g(99);
    for (int trial = 0; trial < 20; ++trial) {
        const Cluster c = random_aggregate(g, 2 + 7 * trial);
        double brute = 0.0;
        for (std::size_t i = 0; i < c.centres.size(); ++i)
            for (std::size_t j = i; j < c.centres.size(); ++j)
                brute = std::max(brute, (c.centres[i] - c.centres[j]).norm() + c.radii[i] + c.radii[j]);
        EXPECT_DOUBLE_EQ(feret_max_diameter(c.centres, c.radii), brute);
    }
    // A 3x3x3 block: the body diagonal 2√3 d plus d.
    const Cluster b = lattice(3, 3, 3, 1.0);
    EXPECT_NEAR(feret_max_diameter(b.centres, b.radii), 2 * std::sqrt(3.0) + 1, 1e-14);
}

// Equivalent-volume diameter: 8 equal spheres of radius r have V = 8 (4/3) π r^3, so d = 4 r.
TEST(EquivalentVolume, EightSpheres) {
    const std::vector<double> r(8, 0.7e-3);
    EXPECT_NEAR(equivalent_volume_diameter(r), 2.8e-3, 1e-15);
}

// OBB intermediate extent of a 4 x 2 x 1 lattice block (principal axes x, y, z with distinct variances):
// extents 4d, 2d, d, the middle is 2d. The sieve size is smaller: the block is a flat 3 x 1 rectangle of
// centres, W(u) = 3|ux| + |uy| >= |P u|, so as for the plates S = (1 + 1/√2) d, passing along x with the
// hole at 45°. The OBB measure overestimates it by 17 % here.
TEST(ObbIntermediate, LatticeBlock) {
    const double d = 1e-3;
    const Cluster c = lattice(4, 2, 1, d);
    EXPECT_NEAR(obb_intermediate_size(c.centres, c.radii), 2 * d, 1e-15);
    EXPECT_NEAR(sieve_size(c.centres, c.radii), (1 + 1 / std::sqrt(2.0)) * d, 1e-8 * d);
}

TEST(FragmentSize, DispatchAndPerFragment) {
    ParticleStore p;
    for (int i = 0; i < 4; ++i)
        p.add({.position = Vec3(1e-3 * i, 0, 0), .radius = 0.5e-3, .density = 2700.0});
    p.add({.position = Vec3(0, 5e-3, 0), .radius = 0.75e-3, .density = 2700.0});
    BondStore b;
    for (ParticleId i = 0; i + 1 < 4; ++i) b.add(i, i + 1, BondParameters{});
    const FragmentSet f = find_fragments(p, b);
    ASSERT_EQ(f.fragments.size(), 2u);
    const std::vector<Vec3> chain{p.position.begin(), p.position.begin() + 4};
    const std::vector<double> chain_r(4, 0.5e-3);
    for (const SizeMeasure m : {SizeMeasure::sieve, SizeMeasure::obb_intermediate,
                                SizeMeasure::equivalent_volume, SizeMeasure::feret_max}) {
        const std::vector<double> s = fragment_sizes(p, f, m);
        ASSERT_EQ(s.size(), 2u);
        EXPECT_EQ(s[0], fragment_size(m, chain, chain_r));
    }
    EXPECT_NEAR(fragment_sizes(p, f, SizeMeasure::sieve)[0], 1e-3, 1e-15);
    EXPECT_NEAR(fragment_sizes(p, f, SizeMeasure::feret_max)[0], 4e-3, 1e-15);
    EXPECT_EQ(fragment_sizes(p, f, SizeMeasure::sieve)[1], 1.5e-3);
}

TEST(FragmentSize, BadInput) {
    const std::vector<Vec3> none;
    const std::vector<double> no_r;
    EXPECT_THROW(sieve_size(none, no_r), std::invalid_argument);
    const std::vector<Vec3> two{Vec3::Zero(), Vec3::UnitX()};
    const std::vector<double> one{1.0};
    EXPECT_THROW(sieve_size(two, one), std::invalid_argument);
    EXPECT_THROW(feret_max_diameter(two, one), std::invalid_argument);
    SieveSearch bad;
    bad.directions = 0;
    EXPECT_THROW(sieve_size(two, std::vector<double>{1.0, 1.0}, bad), std::invalid_argument);
}

// Determinism: fragments are sized independently, each in its own slot, so 1 and 2 threads give
// bit-identical sizes (STYLE principle 7).
TEST(FragmentSize, OneAndTwoThreadsBitIdentical) {
    std::mt19937_64 g(31);
    ParticleStore p;
    BondStore b;
    for (int k = 0; k < 24; ++k) {
        const Cluster c = random_aggregate(g, 1 + k % 9);
        const auto first = static_cast<ParticleId>(p.size());
        for (std::size_t i = 0; i < c.centres.size(); ++i) {
            p.add({.position = c.centres[i] + Vec3(0.1 * k, 0, 0), .radius = c.radii[i], .density = 2700.0});
            if (i > 0) b.add(first, static_cast<ParticleId>(first + i), BondParameters{});
        }
    }
    const FragmentSet f = find_fragments(p, b);
    ASSERT_EQ(f.fragments.size(), 24u);
    const int saved = omp_get_max_threads();
    omp_set_num_threads(1);
    const std::vector<double> one = fragment_sizes(p, f, SizeMeasure::sieve);
    omp_set_num_threads(2);
    const std::vector<double> two = fragment_sizes(p, f, SizeMeasure::sieve);
    omp_set_num_threads(saved);
    EXPECT_EQ(one, two);
}
