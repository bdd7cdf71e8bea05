#pragma once
// Elastic-perfectly plastic normal contact of Thornton (1997), the optional normal part of Hertz-Mindlin
// (docs/models/hertz_mindlin.md, "Elastic-plastic normal contact").
//
// Hertz's pressure distribution is cut off at a limiting contact pressure p_y (the rock's crushing
// pressure at a contact). With overlap d, effective radius R*, effective modulus E*:
//   yield at   d_y = R* (pi p_y / (2 E*))^2,   F_y = 4/3 E* sqrt(R*) d_y^{3/2}
//   loading    F = 4/3 E* sqrt(R*) d^{3/2}                 d <= d_y
//              F = F_y + pi p_y R* (d - d_y)                d > d_y, d at its largest so far (d_max)
//   unloading  F = 4/3 E* sqrt(R_p) (d - d_p)^{3/2}         d < d_max, zero below d_p
// The unloading curve is Hertz's for the flattened contact: it passes through (d_max, F_max) with the
// contact radius a_p = sqrt(R* d_max) that the loading reached, so
//   R_p = 4 E* a_p^3 / (3 F_max),   d_p = d_max (1 - R* / R_p)
// (the same as Thornton's R_p = 4E*/(3F_max) ((2F_max + F_y)/(2 pi p_y))^{3/2}; R_p = R*, d_p = 0 while
// elastic). Reloading follows the unloading curve back to d_max. The contact radius (for the Mindlin
// tangential stiffness 8 G* a) is sqrt(R* d) elastic, a_p while loading plastically, sqrt(R_p (d - d_p))
// on the unloading curve; the normal tangent stiffness is 2 E* a elastic or unloading, pi p_y R* on the
// plastic loading line.
// Energy: the stored normal energy is 8/15 E* sqrt(R_p) (d - d_p)^{5/2} = 2/5 F (d - d_p); the plastic
// work dissipated when d_max grows is D(d_max) = W(d_max) - 2/5 F_max (d_max - d_p) with W the work
// along the loading curve, W = 2/5 F_y d_y + F_y (d_max - d_y) + pi p_y R* (d_max - d_y)^2 / 2.
// For a sphere striking a rigid wall this gives Thornton's restitution coefficient exactly, with the
// yield velocity V_y = 1.56 sqrt(p_y^5 / (E*^4 rho)) (tests/physics/test_plastic_impact.cpp).
//
// History owned: d_max, the largest overlap of the contact so far (m), in ContactHistory::max_overlap.
// Any lane type (core/lanes.hpp); a lane with p_y = 0 gets Hertz's values bit for bit.
#include "core/lanes.hpp"

namespace ob {

template <class T>
struct PlasticNormal {
    T elastic_force;   ///< F (N), >= 0
    T stiffness;       ///< dF/dd along the branch followed (N/m)
    T contact_radius;  ///< a (m)
    T energy;          ///< stored normal energy (J)
    T plastic_work;    ///< D(d_max) after the update (J), accumulated plastic dissipation of the contact
    T max_overlap;     ///< d_max after the update (m)
};

namespace plastic_detail {
template <class T>
inline T lane_max(T a, T b) {
    return sel(a > b, a, b);
}
}  // namespace plastic_detail

/// The plastic work D of a contact whose largest overlap is d_max (zero while it has not yielded).
template <class T>
inline T plastic_work_at(T d_max, T r, T e, T p) {
    constexpr double pi = 3.14159265358979323846;
    const T q = pi * p / (2.0 * e);
    const T d_y = r * q * q;
    const T f_y = 4.0 / 3.0 * e * lane_sqrt(r * d_y) * d_y;
    const T excess = d_max - d_y;
    const T f_max = f_y + pi * p * r * excess;
    const T a_p = lane_sqrt(r * d_max);
    const T r_p = 4.0 * e * a_p * a_p * a_p / (3.0 * f_max);
    const T work = 0.4 * f_y * d_y + f_y * excess + 0.5 * pi * p * r * excess * excess;
    const T stored = 0.4 * f_max * d_max * r / r_p;
    const auto yielded = (p > 0.0) & (d_max > d_y);
    return sel(yielded, work - stored, T{});
}

/// The normal elastic part at overlap d > 0 of a contact whose largest overlap so far was d_max_before;
/// r = R* (m), e = E* (Pa), p = p_y (Pa, 0: elastic).
template <class T>
inline PlasticNormal<T> plastic_normal(T d, T d_max_before, T r, T e, T p) {
    constexpr double pi = 3.14159265358979323846;
    using plastic_detail::lane_max;
    PlasticNormal<T> out;
    const T sqrt_rd = lane_sqrt(r * d);
    const T hertz = 4.0 / 3.0 * e * sqrt_rd * d;
    const T d_max = lane_max(d, d_max_before);
    const T q = pi * p / (2.0 * e);
    const T d_y = r * q * q;
    const auto yielded = (p > 0.0) & (d_max > d_y);
    const auto loading = d >= d_max;

    const T f_y = 4.0 / 3.0 * e * lane_sqrt(r * d_y) * d_y;
    const T f_max = f_y + pi * p * r * (d_max - d_y);
    const T a_p = lane_sqrt(r * d_max);
    const T r_p = 4.0 * e * a_p * a_p * a_p / (3.0 * f_max);
    const T d_p = d_max - d_max * r / r_p;
    const T u = lane_max(d - d_p, T{});
    const T a_u = lane_sqrt(r_p * u);
    const T f_u = 4.0 / 3.0 * e * a_u * a_u * a_u / r_p;

    const T f_plastic = sel(loading, f_max, f_u);
    out.elastic_force = sel(yielded, f_plastic, hertz);
    out.stiffness = sel(yielded, sel(loading, pi * p * r, 2.0 * e * a_u), 2.0 * e * sqrt_rd);
    out.contact_radius = sel(yielded, sel(loading, a_p, a_u), sqrt_rd);
    out.energy = sel(yielded, 0.4 * f_plastic * u, 0.4 * hertz * d);
    out.plastic_work = plastic_work_at(d_max, r, e, p);
    out.max_overlap = d_max;
    return out;
}

}  // namespace ob
