#include "physics/contact/normal_damping.hpp"

#include "physics/material.hpp"

#include <algorithm>
#include <cmath>

namespace ob {

double hertz_restitution(double damping_ratio, bool clip_attractive, double steps_per_unit) {
    const double c = std::sqrt(5.0) * damping_ratio;
    auto accel = [&](double x, double v) {
        if (x <= 0.0) return 0.0;
        double f = x * std::sqrt(x) + c * std::sqrt(std::sqrt(x)) * v;
        if (clip_attractive && f < 0.0) f = 0.0;
        return -f;
    };
    const double h = 1.0 / steps_per_unit;
    double x = 0.0;
    double v = 1.0;
    // The contact ends when x returns to 0; with heavy damping and clipping the return is slow, so
    // the integration is bounded (restitution ~ 0 is reported then).
    const long max_steps = static_cast<long>(400.0 * steps_per_unit);
    for (long k = 0; k < max_steps; ++k) {
        const double k1x = v, k1v = accel(x, v);
        const double k2x = v + 0.5 * h * k1v, k2v = accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
        const double k3x = v + 0.5 * h * k2v, k3v = accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
        const double k4x = v + h * k3v, k4v = accel(x + h * k3x, v + h * k3v);
        const double xn = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        const double vn = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if (k > 0 && xn <= 0.0) {
            // Interpolate the velocity at the zero crossing.
            const double w = x / (x - xn);
            return -(v + w * (vn - v));
        }
        x = xn;
        v = vn;
    }
    return 0.0;
}

double hertz_damping_ratio(double restitution, NormalDamping convention) {
    if (restitution >= 1.0) return 0.0;
    if (convention != NormalDamping::no_tension) return damping_ratio_from_restitution(restitution);
    // Bisection on beta: the restitution decreases monotonically as the damping grows.
    double lo = 0.0;
    double hi = std::max(2.0 * damping_ratio_from_restitution(restitution), 0.5);
    while (hertz_restitution(hi, true, 4000.0) > restitution && hi < 1e3) hi *= 2.0;
    for (int it = 0; it < 48; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (hertz_restitution(mid, true, it < 30 ? 4000.0 : 20000.0) > restitution)
            lo = mid;
        else
            hi = mid;
        if (hi - lo < 1e-12) break;
    }
    return 0.5 * (lo + hi);
}

}  // namespace ob
