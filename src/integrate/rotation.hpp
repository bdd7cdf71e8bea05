#pragma once
// Orientation update for spheres: the exact rotation by |w| dt about w/|w| (constant angular velocity
// over the step), composed on the left in the world frame and renormalised. The orientation is output
// only (spheres: no force depends on it).
//
// Written over a lane type (core/lanes.hpp) and used four particles at a time (F64x4); every lane is
// computed alone (no operation mixes lanes), so a particle's result does not depend on its neighbours in
// the batch.
#include "core/lanes.hpp"
#include "core/trig.hpp"
#include "core/types.hpp"

#include <cmath>

namespace ob {

/// A quaternion's components as lanes.
template <class T>
struct QuatLanes {
    T w, x, y, z;
};

inline QuatLanes<F64x4> rotate_orientation(const QuatLanes<F64x4>& q, const V3<F64x4>& omega, double dt) {
    // dq = (cos(angle/2), sin(angle/2) w/|w|), angle = |w| dt. For step-sized angles both parts are series in
    // h2 = (angle/2)^2 = |w|^2 dt^2 / 4, which needs neither |w| (a square root) nor a division by it; the
    // series are those of core/trig.hpp (exact to under one ulp for angle/2 <= 2^-7). Larger angles: libm.
    const F64x4 w2 = dot(omega, omega);
    const F64x4 h2 = 0.25 * w2 * dt * dt;
    F64x4 c =
        1.0 - h2 * 0.5 * (1.0 - h2 * (1.0 / 12.0) * (1.0 - h2 * (1.0 / 30.0) * (1.0 - h2 * (1.0 / 56.0))));
    F64x4 k = 0.5 * dt * (1.0 - h2 * (1.0 / 6.0) * (1.0 - h2 * (1.0 / 20.0) * (1.0 - h2 * (1.0 / 42.0))));
    constexpr double limit2 = small_angle_limit * small_angle_limit;
    for (int l = 0; l < lane_count; ++l)
        if (!(h2[l] <= limit2)) {
            const double rate = std::sqrt(w2[l]);
            double s = 0.0, cl = 0.0;
            sin_cos(0.5 * rate * dt, s, cl);
            c[l] = cl;
            k[l] = s / rate;
        }
    const V3<F64x4> v = k * omega;
    // out = dq * q (Hamilton product), in a fixed order.
    QuatLanes<F64x4> out{
        ((c * q.w - v.x * q.x) - v.y * q.y) - v.z * q.z, ((c * q.x + v.x * q.w) + v.y * q.z) - v.z * q.y,
        ((c * q.y - v.x * q.z) + v.y * q.w) + v.z * q.x, ((c * q.z + v.x * q.y) - v.y * q.x) + v.z * q.w};
    // Renormalise. A rotation by the unit dq keeps |q| = 1 up to rounding, so the first-order step
    // q (3 - |q|^2) / 2 (a norm error e becomes about 3e^2/4) holds it at 1 without a square root and a
    // division (their latency was half of the first pass over the particles); an input far from unit (the
    // engine makes none) is normalised exactly. No rotation (w = 0) leaves q as it is.
    const F64x4 n2 = ((out.w * out.w + out.x * out.x) + out.y * out.y) + out.z * out.z;
    F64x4 f = 0.5 * (3.0 - n2);
    for (int l = 0; l < lane_count; ++l)
        if (!(std::abs(n2[l] - 1.0) < 1e-6)) f[l] = 1.0 / std::sqrt(n2[l]);
    const Mask4 still = h2 == 0.0;
    return {sel(still, q.w, out.w * f), sel(still, q.x, out.x * f), sel(still, q.y, out.y * f),
            sel(still, q.z, out.z * f)};
}

/// One orientation, computed in lane 0 of the four-lane version: the engine updates every particle in
/// lanes, and GCC 12's SLP vectoriser fuses the double version's products into vfmaddsub despite
/// -ffp-contract=off, so the double instantiation alone could differ from the lanes in the last bit.
inline Quat rotate_orientation(const Quat& q, const Vec3& omega, double dt) {
    const QuatLanes<F64x4> q4{F64x4{} + q.w(), F64x4{} + q.x(), F64x4{} + q.y(), F64x4{} + q.z()};
    const V3<F64x4> w4{F64x4{} + omega.x(), F64x4{} + omega.y(), F64x4{} + omega.z()};
    const QuatLanes<F64x4> r = rotate_orientation(q4, w4, dt);
    return Quat(r.w[0], r.x[0], r.y[0], r.z[0]);
}

}  // namespace ob
