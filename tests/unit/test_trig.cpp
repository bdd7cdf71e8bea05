// sin_cos (core/trig.hpp): the small-angle polynomials against libm, and the rotations built on them.
// Reference: std::sin / std::cos (correctly rounded to within 1 ulp in glibc). Tolerance: 2 ulp of the
// value over the whole polynomial range (truncation < 1e-22 relative, the rest is the rounding of a few
// products); outside the range sin_cos must return libm's values exactly.
#include "core/lanes.hpp"
#include "core/rng.hpp"
#include "core/trig.hpp"
#include "integrate/rotation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

using namespace ob;

namespace {

double ulps(double got, double want) {
    const double ulp =
        std::nextafter(std::abs(want), std::numeric_limits<double>::infinity()) - std::abs(want);
    return std::abs(got - want) / ulp;
}

TEST(SinCos, SmallAnglesWithinTwoUlpOfLibm) {
    Rng rng(7);
    for (int e = -40; e <= -7; ++e) {  // angles from 1e-12 to the 2^-7 limit, both signs
        for (int k = 0; k < 200; ++k) {
            const double phi = std::ldexp(1.0 + rng.uniform(), e - 1) * (k % 2 ? -1.0 : 1.0);
            if (std::abs(phi) > small_angle_limit) continue;
            double s = 0.0, c = 0.0;
            sin_cos(phi, s, c);
            EXPECT_LE(ulps(s, std::sin(phi)), 2.0) << "phi = " << phi;
            EXPECT_LE(ulps(c, std::cos(phi)), 2.0) << "phi = " << phi;
        }
    }
    double s = 1.0, c = 0.0;
    sin_cos(0.0, s, c);
    EXPECT_EQ(s, 0.0);
    EXPECT_EQ(c, 1.0);
}

TEST(SinCos, LargeAnglesAreLibmExactly) {
    for (double phi : {0.0078126, -0.01, 0.5, 3.0, -100.0}) {
        double s = 0.0, c = 0.0;
        sin_cos(phi, s, c);
        EXPECT_EQ(s, std::sin(phi));
        EXPECT_EQ(c, std::cos(phi));
    }
}

// The four-lane sin_cos gives each lane exactly what the one-item version gives (same operations; lanes
// beyond the polynomial range fall back to libm one by one). Tolerance: none (bit for bit).
TEST(SinCos, FourLanesEqualOneAtATime) {
    const F64x4 phi{3e-7, -0.004, 0.0, 0.2};
    F64x4 s, c;
    sin_cos(phi, s, c);
    for (int l = 0; l < lane_count; ++l) {
        double s1 = 0.0, c1 = 0.0;
        sin_cos(phi[l], s1, c1);
        EXPECT_EQ(s[l], s1) << "lane " << l;
        EXPECT_EQ(c[l], c1) << "lane " << l;
    }
}

// rotate_orientation against Eigen's angle-axis quaternion, for a DEM-sized step, half angles just inside
// and just outside the series' limit (2^-7), and a large step. Tolerance 1e-15 rad (a few ulp).
TEST(SinCos, OrientationUpdateMatchesAngleAxis) {
    const Quat q0 = Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
    const double rate = Vec3(120.0, -40.0, 75.0).norm();
    for (double dt :
         {1e-7, 2 * 0.99 * ob::small_angle_limit / rate, 2 * 1.01 * ob::small_angle_limit / rate, 0.3}) {
        const Vec3 w(120.0, -40.0, 75.0);
        const Quat got = rotate_orientation(q0, w, dt);
        Quat want = Quat(Eigen::AngleAxisd(w.norm() * dt, w.normalized())) * q0;
        want.normalize();
        EXPECT_NEAR(got.angularDistance(want), 0.0, 1e-15) << "dt = " << dt;
        EXPECT_NEAR(got.norm(), 1.0, 1e-15);
    }
}

// Four orientations at a time (the engine's first pass): a particle's bits do not depend on the other
// lanes of its batch nor on its lane. Each input is computed in a batch of random others, at every lane
// position, and compared with the one-orientation call (lane 0 of a batch of copies): random unit
// quaternions, spins from rest to large angles (the series, the libm fallback, w = 0) and a few inputs
// off unit norm (the exact renormalisation). Reference: the one-orientation call; exact.
TEST(SinCos, OrientationLanesAreIndependent) {
    Rng rng(11);
    auto random_input = [&](int kind, Quat& q, Vec3& w) {
        q = Quat(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
        if (kind % 17 != 0) q.normalize();
        w = kind % 7 == 0 ? Vec3(Vec3::Zero())
                          : Vec3(std::pow(10.0, 4.0 * rng.uniform()) *
                                 Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5));
    };
    int large = 0, still = 0, off_unit = 0;
    for (int item = 0; item < 2000; ++item) {
        const double dt = item % 3 == 0 ? 1e-3 : 2e-7;
        Quat q0;
        Vec3 w0;
        random_input(item, q0, w0);
        still += w0 == Vec3::Zero();
        off_unit += std::abs(q0.norm() - 1.0) > 1e-12;
        large += 0.5 * w0.norm() * dt > small_angle_limit;
        const Quat one = rotate_orientation(q0, w0, dt);
        for (int at = 0; at < lane_count; ++at) {
            QuatLanes<F64x4> q4{};
            V3<F64x4> w4{};
            for (int l = 0; l < lane_count; ++l) {
                Quat q = q0;
                Vec3 w = w0;
                if (l != at) random_input(item + l + 1, q, w);
                q4.w[l] = q.w(), q4.x[l] = q.x(), q4.y[l] = q.y(), q4.z[l] = q.z();
                w4.x[l] = w.x(), w4.y[l] = w.y(), w4.z[l] = w.z();
            }
            const QuatLanes<F64x4> r = rotate_orientation(q4, w4, dt);
            ASSERT_EQ(r.w[at], one.w()) << "item " << item << " lane " << at;
            ASSERT_EQ(r.x[at], one.x()) << "item " << item << " lane " << at;
            ASSERT_EQ(r.y[at], one.y()) << "item " << item << " lane " << at;
            ASSERT_EQ(r.z[at], one.z()) << "item " << item << " lane " << at;
        }
    }
    EXPECT_GT(large, 100);
    EXPECT_GT(still, 100);
    EXPECT_GT(off_unit, 50);
}

// A million steps of a tumbling sphere (the spin changes every step): the orientation stays a unit
// quaternion (the renormalisation is first order, so the error must not accumulate) and equals the
// product of the exact step rotations. Tolerances: |q| within 1e-14 of 1; 1e-9 rad from the reference
// composed with exact normalisation every step (a million steps of ulp-sized differences).
TEST(SinCos, OrientationStaysUnitOverAMillionSteps) {
    Quat q = Quat::Identity();
    Quat ref = Quat::Identity();
    double worst = 0.0;
    const double dt = 2e-7;
    for (int k = 0; k < 1000000; ++k) {
        const double t = k * dt;
        const Vec3 w(300.0 * std::sin(7.0 * t + 1.0), 200.0 * std::cos(11.0 * t),
                     150.0 + 50.0 * std::sin(3.0 * t));
        q = rotate_orientation(q, w, dt);
        ref = Quat(Eigen::AngleAxisd(w.norm() * dt, w.normalized())) * ref;
        ref.normalize();
        worst = std::max(worst, std::abs(q.norm() - 1.0));
    }
    EXPECT_LT(worst, 1e-14);
    EXPECT_NEAR(q.angularDistance(ref), 0.0, 1e-9);
}

}  // namespace
