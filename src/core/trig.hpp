#pragma once
// sin and cos of the small angles a DEM step turns through (|w| dt ~ 1e-6 rad), without the libm call.
//
// For |phi| <= 2^-7 the Taylor polynomials below are exact to well under one ulp: the first omitted term
// of sin is phi^9/9! (relative to phi: phi^8/9! < 2e-23), of cos phi^10/10! (< 2e-28), so the result
// differs from the correctly rounded value only by the rounding of the few products and sums (<= 1 ulp).
// Larger angles go to std::sin / std::cos. The choice depends only on phi, so results stay deterministic.
#include <cmath>

namespace ob {

inline constexpr double small_angle_limit = 0.0078125;  // 2^-7 rad

/// s = sin(phi), c = cos(phi).
inline void sin_cos(double phi, double& s, double& c) {
    if (std::abs(phi) <= small_angle_limit) {
        const double p2 = phi * phi;
        s = phi * (1.0 - p2 * (1.0 / 6.0) * (1.0 - p2 * (1.0 / 20.0) * (1.0 - p2 * (1.0 / 42.0))));
        c = 1.0 -
            p2 * 0.5 * (1.0 - p2 * (1.0 / 12.0) * (1.0 - p2 * (1.0 / 30.0) * (1.0 - p2 * (1.0 / 56.0))));
        return;
    }
    s = std::sin(phi);
    c = std::cos(phi);
}

}  // namespace ob
