// sin_cos (core/trig.hpp): the small-angle polynomials against libm, and the rotations built on them.
// Reference: std::sin / std::cos (correctly rounded to within 1 ulp in glibc). Tolerance: 2 ulp of the
// value over the whole polynomial range (truncation < 1e-22 relative, the rest is the rounding of a few
// products); outside the range sin_cos must return libm's values exactly.
#include "core/lanes.hpp"
#include "core/rng.hpp"
#include "core/trig.hpp"
#include "integrate/rotation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace ob;

namespace {

double ulps(double got, double want) {
    const double ulp = std::nextafter(std::abs(want), std::numeric_limits<double>::infinity()) - std::abs(want);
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
    for (double dt : {1e-7, 2 * 0.99 * ob::small_angle_limit / rate, 2 * 1.01 * ob::small_angle_limit / rate, 0.3}) {
        const Vec3 w(120.0, -40.0, 75.0);
        const Quat got = rotate_orientation(q0, w, dt);
        Quat want = Quat(Eigen::AngleAxisd(w.norm() * dt, w.normalized())) * q0;
        want.normalize();
        EXPECT_NEAR(got.angularDistance(want), 0.0, 1e-15) << "dt = " << dt;
        EXPECT_NEAR(got.norm(), 1.0, 1e-15);
    }
}

}  // namespace
