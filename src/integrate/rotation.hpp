#pragma once
// Orientation update for spheres: the exact rotation by |w| dt about w/|w| (constant angular velocity
// over the step), composed on the left in the world frame and renormalised.
#include "core/trig.hpp"
#include "core/types.hpp"

#include <cmath>

namespace ob {

inline Quat rotate_orientation(const Quat& q, const Vec3& omega, double dt) {
    // dq = (cos(angle/2), sin(angle/2) w/|w|), angle = |w| dt. For step-sized angles both parts are series in
    // h2 = (angle/2)^2 = |w|^2 dt^2 / 4, which needs neither |w| (a square root) nor a division by it; the
    // series are those of core/trig.hpp (exact to under one ulp for angle/2 <= 2^-7).
    const double h2 = 0.25 * omega.squaredNorm() * dt * dt;
    if (h2 == 0.0) return q;
    double c = 1.0;
    double k = 0.0;  // sin(angle/2) / |w|
    if (h2 <= small_angle_limit * small_angle_limit) {
        c = 1.0 - h2 * 0.5 * (1.0 - h2 * (1.0 / 12.0) * (1.0 - h2 * (1.0 / 30.0) * (1.0 - h2 * (1.0 / 56.0))));
        k = 0.5 * dt * (1.0 - h2 * (1.0 / 6.0) * (1.0 - h2 * (1.0 / 20.0) * (1.0 - h2 * (1.0 / 42.0))));
    } else {
        const double rate = omega.norm();
        double s = 0.0;
        sin_cos(0.5 * rate * dt, s, c);
        k = s / rate;
    }
    const Vec3 v = k * omega;
    const Quat dq(c, v.x(), v.y(), v.z());
    Quat out = dq * q;
    out.coeffs() *= 1.0 / std::sqrt(out.coeffs().squaredNorm());  // renormalise: one division, not four
    return out;
}

}  // namespace ob
