#pragma once
// Orientation update for spheres: the exact rotation by |w| dt about w/|w| (constant angular velocity
// over the step), composed on the left in the world frame and renormalised.
#include "core/trig.hpp"
#include "core/types.hpp"

#include <cmath>

namespace ob {

inline Quat rotate_orientation(const Quat& q, const Vec3& omega, double dt) {
    const double rate = omega.norm();
    const double angle = rate * dt;
    if (angle == 0.0) return q;
    // dq = (cos(angle/2), sin(angle/2) w/|w|)
    double s = 0.0, c = 1.0;
    sin_cos(0.5 * angle, s, c);
    const Vec3 v = (s / rate) * omega;
    const Quat dq(c, v.x(), v.y(), v.z());
    Quat out = dq * q;
    out.coeffs() *= 1.0 / std::sqrt(out.coeffs().squaredNorm());  // renormalise: one division, not four
    return out;
}

}  // namespace ob
