// Convex polyhedra and the rock polyhedron envelope (scenario/polyhedron.hpp, scenario/envelope.hpp):
// the exact volume against closed forms and against Monte Carlo, containment of sampled and pushed
// spheres, the sieve size within the fraction, reproducibility by seed, and the stable-facet pose.
// References: the cube's and the octahedron's volume and centroid (closed form); the Monte Carlo estimate
// of a volume from n uniform points in the bounding box, whose standard error is V_box sqrt(p (1 - p) / n)
// (tolerance: 5 standard errors, a false alarm about once in 1.7 million); the centroid's projection
// inside the resting facet (the static stability condition of a rigid body on a plane).
#include "core/rng.hpp"
#include "scenario/drop_weight.hpp"
#include "scenario/envelope.hpp"
#include "scenario/polyhedron.hpp"

#include "analysis/fragment_size.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>
#include <stdexcept>
#include <vector>

using namespace ob;

namespace {

ConvexPolyhedron cube(double half) {
    std::vector<Vec3> n;
    std::vector<double> d;
    for (int c = 0; c < 3; ++c)
        for (double s : {-1.0, 1.0}) {
            n.push_back(s * Vec3::Unit(c));
            d.push_back(half);
        }
    return ConvexPolyhedron::from_planes(n, d);
}

RockPolyhedronSpec lump_fraction() { return RockPolyhedronSpec{}; }  // 12-20 faces, the -45 +37.5 mm fraction

Vec3 uniform3(Rng& rng) {
    const double x = rng.uniform();
    const double y = rng.uniform();
    const double z = rng.uniform();
    return {x, y, z};
}

TEST(Polyhedron, CubeAndOctahedronAreExact) {
    const ConvexPolyhedron c = cube(0.5);
    EXPECT_EQ(c.vertices().size(), 8u);
    EXPECT_EQ(c.facets().size(), 6u);
    EXPECT_NEAR(c.volume(), 1.0, 1e-14);
    EXPECT_NEAR(c.centroid().norm(), 0.0, 1e-14);
    for (const PolyhedronFacet& f : c.facets()) EXPECT_NEAR(f.area, 1.0, 1e-14);
    // The octahedron |x| + |y| + |z| <= 1: volume 4/3.
    std::vector<Vec3> n;
    std::vector<double> d;
    for (double sx : {-1.0, 1.0})
        for (double sy : {-1.0, 1.0})
            for (double sz : {-1.0, 1.0}) {
                n.push_back(Vec3(sx, sy, sz).normalized());
                d.push_back(1.0 / std::sqrt(3.0));
            }
    const ConvexPolyhedron o = ConvexPolyhedron::from_planes(n, d);
    EXPECT_EQ(o.vertices().size(), 6u);
    EXPECT_NEAR(o.volume(), 4.0 / 3.0, 1e-13);
    // Half-spaces that leave a direction open are refused.
    EXPECT_THROW(ConvexPolyhedron::from_planes(
                     {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(), -Vec3(1, 1, 1).normalized()},
                     {1.0, 1.0, 1.0, -0.5}),
                 std::invalid_argument);
    EXPECT_THROW(ConvexPolyhedron::from_planes({Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY()},
                                               {1.0, 1.0, 1.0, 1.0}),
                 std::invalid_argument);
}

TEST(Polyhedron, RockVolumeAgreesWithMonteCarlo) {
    const int n = 200000;
    for (std::uint64_t seed : {1u, 2u, 3u}) {
        const RockPolyhedron rock = draw_rock_polyhedron(lump_fraction(), seed);
        const ConvexPolyhedron& p = rock.shape;
        Vec3 lo = Vec3::Constant(1e9), hi = -lo;
        for (const Vec3& v : p.vertices()) {
            lo = lo.cwiseMin(v);
            hi = hi.cwiseMax(v);
        }
        const double box = (hi - lo).prod();
        Rng rng(100 + seed);
        int inside = 0;
        Vec3 sum = Vec3::Zero();
        for (int k = 0; k < n; ++k) {
            const Vec3 x = lo + uniform3(rng).cwiseProduct(hi - lo);
            if (p.protrusion(x, 0.0) <= 0.0) {
                ++inside;
                sum += x;
            }
        }
        const double q = static_cast<double>(inside) / n;
        const double se = box * std::sqrt(q * (1.0 - q) / n);
        EXPECT_NEAR(p.volume(), q * box, 5.0 * se) << "seed " << seed;
        // The centroid too: each coordinate's standard error is at most the box's half-width / sqrt(count).
        const Vec3 mc = sum / inside;
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(p.centroid()[c], mc[c], 5.0 * 0.5 * (hi - lo)[c] / std::sqrt(inside));
    }
}

TEST(Polyhedron, RockHasItsFacesAxisRatiosAndSieveSize) {
    const RockPolyhedronSpec spec = lump_fraction();
    for (std::uint64_t seed = 1; seed <= 30; ++seed) {
        const RockPolyhedron rock = draw_rock_polyhedron(spec, seed);
        EXPECT_GE(rock.faces, spec.faces_min);
        EXPECT_LE(rock.faces, spec.faces_max);
        // Every tangent plane touches the ellipsoid inside all the others: one facet per plane.
        EXPECT_EQ(rock.shape.facets().size(), static_cast<std::size_t>(rock.faces));
        EXPECT_GE(rock.elongation, spec.elongation_min);
        EXPECT_LE(rock.elongation, spec.elongation_max);
        EXPECT_GE(rock.flatness, spec.flatness_min);
        EXPECT_LE(rock.flatness, spec.flatness_max);
        // The sieve size (re-measured from the vertices) lies in the fraction; the scaling makes it the
        // drawn size to rounding and to the search's resolution.
        const std::vector<double> zero(rock.shape.vertices().size(), 0.0);
        const double s = sieve_size(rock.shape.vertices(), zero);
        EXPECT_GE(s, spec.sieve_min * (1.0 - 1e-6)) << "seed " << seed;
        EXPECT_LE(s, spec.sieve_max * (1.0 + 1e-6)) << "seed " << seed;
        EXPECT_NEAR(s, rock.sieve_size, 1e-9);
        // The ellipsoid's centre is inside, as far from every plane as its minor semi-axis at least.
        EXPECT_GE(rock.shape.inner_radius(), rock.semi_axes.z() * (1.0 - 1e-12));
    }
}

TEST(Polyhedron, SameSeedSameShapeOtherSeedsDiffer) {
    const RockPolyhedron a = draw_rock_polyhedron(lump_fraction(), 7),
                         b = draw_rock_polyhedron(lump_fraction(), 7);
    ASSERT_EQ(a.shape.vertices().size(), b.shape.vertices().size());
    EXPECT_EQ(std::memcmp(a.shape.vertices().data(), b.shape.vertices().data(),
                          a.shape.vertices().size() * sizeof(Vec3)),
              0);
    EXPECT_EQ(a.shape.volume(), b.shape.volume());
    std::set<double> volumes;
    for (std::uint64_t seed = 1; seed <= 10; ++seed)
        volumes.insert(draw_rock_polyhedron(lump_fraction(), seed).shape.volume());
    EXPECT_EQ(volumes.size(), 10u);
    // Through the envelope: a specimen seed draws its shape.
    Envelope e;
    e.shape = Envelope::Shape::polyhedron;
    EXPECT_EQ(e.drawn_for(7).volume(), a.shape.volume());
    EXPECT_NE(e.drawn_for(8).volume(), a.shape.volume());
    EXPECT_THROW((void)e.volume(), std::logic_error);
}

TEST(Polyhedron, SampledAndPushedSpheresAreInside) {
    Envelope e;
    e.shape = Envelope::Shape::polyhedron;
    Rng rng(5);
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        const Envelope d = e.drawn_for(seed);
        const double tol = 1e-12 * d.polyhedron->sieve_size;
        Vec3 mean = Vec3::Zero();
        const int n = 20000;
        for (int k = 0; k < n; ++k) {
            const double r = 0.5e-3 * (1 + k % 3);  // the 1, 2 and 3 mm spheres
            const Vec3 x = d.sample(uniform3(rng), r);
            EXPECT_LE(d.protrusion(x, r), tol);
            mean += d.sample(uniform3(rng), 0.0) / n;
        }
        // Uniform over the polyhedron at r = 0: the sample mean is the centroid (5 standard errors; each
        // coordinate's spread is below the half extent).
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(mean[c], d.polyhedron->shape.centroid()[c], 5.0 * 0.5 * d.size[c] / std::sqrt(n));
        // Spheres anywhere around it are pushed just inside.
        for (int k = 0; k < 2000; ++k) {
            const double r = 1.5e-3;
            const Vec3 x = 1.5 * (uniform3(rng) - Vec3::Constant(0.5)).cwiseProduct(d.size);
            const Vec3 y = x + d.push_inside(x, r);
            EXPECT_LE(d.protrusion(y, r), tol);
            if (d.protrusion(x, r) <= 0.0) {
                EXPECT_EQ(y, x);
            }
        }
    }
}

TEST(Polyhedron, RandomFaceRestsTheLumpOnAStableFacet) {
    Envelope e;
    e.shape = Envelope::Shape::polyhedron;
    std::set<int> faces_used;
    for (std::uint64_t seed = 1; seed <= 40; ++seed) {
        const Envelope d = e.drawn_for(seed);
        const ConvexPolyhedron& p = d.polyhedron->shape;
        const Quat built(Eigen::AngleAxisd(0.3 * static_cast<double>(seed), Vec3(1, 2, 3).normalized()));
        const LumpPoseDraw pose = draw_lump_pose(LumpPose::random_face, seed, d, built);
        ASSERT_GE(pose.face, 0);
        ASSERT_GT(pose.stable_facets, 0);
        EXPECT_GT(p.stability_margin(static_cast<std::size_t>(pose.face)), 0.0);
        faces_used.insert(pose.face);
        // Turned: the facet is the lowest plane (all its vertices at the bottom) and the centroid lies over
        // it.
        const Quat q = pose.rotation * built;
        double bottom = 1e9;
        for (const Vec3& v : p.vertices()) bottom = std::min(bottom, (q * v).z());
        const PolyhedronFacet& f = p.facets()[static_cast<std::size_t>(pose.face)];
        const double tol = 1e-12 * d.polyhedron->sieve_size;
        for (std::size_t v : f.vertices) EXPECT_NEAR((q * p.vertices()[v]).z(), bottom, tol);
        const Vec3 g = q * p.centroid();
        const std::size_t nv = f.vertices.size();
        for (std::size_t k = 0; k < nv; ++k) {
            // Seen from above, the facet's loop is clockwise (it is counter-clockwise about its outward
            // normal, now -z): the centroid is to the right of every edge.
            const Vec3 a = q * p.vertices()[f.vertices[k]], b = q * p.vertices()[f.vertices[(k + 1) % nv]];
            const double cross = (b - a).x() * (g - a).y() - (b - a).y() * (g - a).x();
            EXPECT_LT(cross, 0.0) << "seed " << seed;
        }
        // Other poses are unchanged by the envelope.
        const LumpPoseDraw r3 = draw_lump_pose(LumpPose::random_3d, seed, d, built);
        EXPECT_EQ(r3.rotation.coeffs(), draw_lump_pose(LumpPose::random_3d, seed).rotation.coeffs());
        EXPECT_EQ(draw_lump_pose(LumpPose::as_built, seed, d, built).rotation.coeffs(),
                  Quat::Identity().coeffs());
    }
    EXPECT_GT(faces_used.size(), 3u);
    // A prism keeps its six faces and their draws.
    const Envelope prism{Envelope::Shape::prism, Vec3(0.04, 0.04, 0.039)};
    const LumpPoseDraw a = draw_lump_pose(LumpPose::random_face, 9, prism),
                       b = draw_lump_pose(LumpPose::random_face, 9);
    EXPECT_EQ(a.face, b.face);
    EXPECT_EQ(a.rotation.coeffs(), b.rotation.coeffs());
}

}  // namespace
