#pragma once
// Orientation update for spheres: the exact rotation by |w| dt about w/|w| (constant angular velocity
// over the step), composed on the left in the world frame and renormalised.
#include "core/types.hpp"

#include <cmath>

namespace ob {

inline Quat rotate_orientation(const Quat& q, const Vec3& omega, double dt) {
    const double angle = omega.norm() * dt;
    if (angle == 0.0) return q;
    const Quat dq(Eigen::AngleAxisd(angle, omega / omega.norm()));
    Quat out = dq * q;
    out.normalize();
    return out;
}

}  // namespace ob
