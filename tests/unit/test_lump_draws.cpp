// The drop weight test's per-lump draws (scenario/drop_weight.hpp): the strength factor against the
// lognormal it is drawn from, the pose against a uniform choice of face and turn (and a uniform random
// rotation for random_3d), and both reproducible by seed. Reference: the distributions' closed forms.
// Tolerances: the Kolmogorov-Smirnov statistic against 1.63 / sqrt(n), the critical value at alpha = 0.01;
// counts and means within 5 standard errors of their expectation (a false alarm about once in 1.7 million).
#include "scenario/drop_weight.hpp"

#include "support/ks_statistic.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

using namespace ob;
using ob::test::ks_statistic;

namespace {

TEST(LumpDraws, StrengthFactorsAreLognormalWithMeanOne) {
    const double cov = 0.3;
    const int n = 4000;
    std::vector<double> f;
    for (int s = 1; s <= n; ++s) f.push_back(draw_lump_strength_factor(cov, static_cast<std::uint64_t>(s)));
    const double sigma = std::sqrt(std::log(1.0 + cov * cov)), mu = -0.5 * sigma * sigma;
    const double d = ks_statistic(
        f, [&](double x) { return 0.5 * std::erfc(-(std::log(x) - mu) / (sigma * std::sqrt(2.0))); });
    EXPECT_LT(d, 1.63 / std::sqrt(static_cast<double>(n)));
    double mean = 0.0;
    for (double v : f) mean += v / n;
    EXPECT_NEAR(mean, 1.0, 5.0 * cov / std::sqrt(static_cast<double>(n)));
    EXPECT_EQ(draw_lump_strength_factor(cov, 17), draw_lump_strength_factor(cov, 17));
    EXPECT_NE(draw_lump_strength_factor(cov, 17), draw_lump_strength_factor(cov, 18));
    EXPECT_EQ(draw_lump_strength_factor(0.0, 17), 1.0);
}

TEST(LumpDraws, RandomFaceLaysEachFaceDownAsOftenAndTurnsUniformly) {
    const int n = 6000;
    std::vector<int> count(6, 0);
    std::vector<double> turns;
    const Vec3 normals[6] = {-Vec3::UnitZ(), Vec3::UnitZ(),  -Vec3::UnitX(),
                             Vec3::UnitX(),  -Vec3::UnitY(), Vec3::UnitY()};
    for (int s = 1; s <= n; ++s) {
        const LumpPoseDraw d = draw_lump_pose(LumpPose::random_face, static_cast<std::uint64_t>(s));
        ASSERT_GE(d.face, 0);
        ASSERT_LT(d.face, 6);
        ++count[static_cast<std::size_t>(d.face)];
        turns.push_back(d.turn);
        // The chosen face's outward normal points down: the lump rests on that face.
        EXPECT_NEAR((d.rotation * normals[d.face] + Vec3::UnitZ()).norm(), 0.0, 1e-12);
    }
    const double p = 1.0 / 6.0, se = std::sqrt(n * p * (1 - p));
    for (int c : count) EXPECT_NEAR(c, n * p, 5.0 * se);
    const double two_pi = 2.0 * std::numbers::pi;
    EXPECT_LT(ks_statistic(turns, [&](double x) { return x / two_pi; }),
              1.63 / std::sqrt(static_cast<double>(n)));
    const LumpPoseDraw a = draw_lump_pose(LumpPose::random_face, 5),
                       b = draw_lump_pose(LumpPose::random_face, 5);
    EXPECT_EQ(a.face, b.face);
    EXPECT_EQ(a.turn, b.turn);
    EXPECT_EQ(draw_lump_pose(LumpPose::as_built, 5).rotation.coeffs(), Quat::Identity().coeffs());
}

TEST(LumpDraws, Random3dTurnsTheVerticalUniformlyOverTheSphere) {
    // For a uniform rotation, the image of the z axis is uniform on the sphere: its z component is uniform
    // on [-1, 1].
    const int n = 4000;
    std::vector<double> z;
    for (int s = 1; s <= n; ++s)
        z.push_back(
            (draw_lump_pose(LumpPose::random_3d, static_cast<std::uint64_t>(s)).rotation * Vec3::UnitZ())
                .z());
    EXPECT_LT(ks_statistic(z, [](double x) { return 0.5 * (x + 1.0); }),
              1.63 / std::sqrt(static_cast<double>(n)));
    EXPECT_EQ(draw_lump_pose(LumpPose::random_3d, 3).face, -1);
}

}  // namespace
