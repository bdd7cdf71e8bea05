#pragma once
// Parallel bond (Potyondy & Cundall 2004; EDEM "Bonding"; seed paper §2, Eqs. 1-4, Table 3).
//
// A bond is a cylinder of cement of radius R_B between two spheres, with
//   A = pi R_B^2,  I = pi R_B^4 / 4 (bending),  J = pi R_B^4 / 2 (polar),
// normal and shear stiffness per unit area S_n, S_t (N/m^3) and strengths sigma_c, tau_c (Pa).
// Forces and moments start at zero when the bond forms and are updated incrementally each step from the
// relative motion at the contact point (n is the unit vector from j to i; everything acts on i):
//   dF_n = -v_n S_n A dt            (F_n scalar, POSITIVE IN COMPRESSION, as in EDEM)
//   dF_t = -v_t S_t A dt            (vector in the bond plane)
//   dM_n = -w_n S_t J dt            (twist, scalar about n)
//   dM_t = -w_t S_n I dt            (bending, vector in the bond plane; S_n J/2 = S_n I)
// with v the contact-point relative velocity and w = w_i - w_j split into twist (along n) and bending.
// The shear force and bending moment are carried in the current bond frame: each step they are rotated by
// the rotation that takes last step's normal to this one, then by the mean spin of the pair about n
// (so a rigid rotation of the pair leaves them unchanged relative to the pair).
//
// Failure (Eqs. 3-4, corrected): the bond breaks when
//   sigma = -F_n / A + |M_t| R_B / I >= sigma_c      (tension mode)
//   tau   = |F_t| / A + |M_n| R_B / J >= tau_c       (shear mode)
// The seed paper prints 2 M_s / I in Eq. 3; the physically consistent form is 2 M / J = M / I (models.md
// §1a). A broken bond transmits nothing. Compression alone (F_n > 0, no moment) never breaks a bond.
//
// Optional viscous bond damping (off by default, ratio beta_b of critical per degree of freedom):
//   F_d = -2 beta_b sqrt(m* k) v   with k = S_n A, S_t A, and for the moments I* with S_t J, S_n I.
// v is BondKinematics' damping velocity; the engine passes the step's mid-step velocity (the one the
// increments use), for which the explicit damped step is stable up to dt = (2/w)(sqrt(1 + zeta^2) - zeta)
// (docs/models/parallel_bond.md, "Damping"). The response carries F_d and M_d, so the engine can book
// the work they do over the kicks that apply them.
// History owned per bond: F_n, F_t, M_n, M_t and the previous normal.
#include "core/lanes.hpp"
#include "core/trig.hpp"
#include "core/types.hpp"

#include <cmath>
#include <cstdint>
#include <type_traits>

namespace ob {

struct BondParameters {
    double radius = 0.0;            ///< R_B (m)
    double normal_stiffness = 0.0;  ///< S_n, per unit area (N/m^3)
    double shear_stiffness = 0.0;   ///< S_t, per unit area (N/m^3)
    double tensile_strength = 0.0;  ///< sigma_c (Pa)
    double shear_strength = 0.0;    ///< tau_c (Pa)
    double damping_ratio = 0.0;     ///< beta_b, fraction of critical (0 = undamped)

    double area() const { return pi * radius * radius; }
    double bending_inertia() const { return 0.25 * pi * radius * radius * radius * radius; }
    double polar_inertia() const { return 0.5 * pi * radius * radius * radius * radius; }
};

struct BondState {
    double normal_force = 0.0;           ///< F_n (N), positive in compression
    Vec3 shear_force = Vec3::Zero();     ///< F_t on i (N)
    double twisting_moment = 0.0;        ///< M_n on i about n (N m)
    Vec3 bending_moment = Vec3::Zero();  ///< M_t on i (N m)
    Vec3 normal = Vec3::Zero();          ///< n at the last update (zero before the first)
};

struct BondKinematics {
    Vec3 normal = Vec3::UnitZ();            ///< unit, from j to i
    Vec3 relative_velocity = Vec3::Zero();  ///< contact-point velocity of i minus j over the step (m/s)
    Vec3 relative_angular_velocity = Vec3::Zero();  ///< w_i - w_j over the step (rad/s)
    Vec3 mean_angular_velocity = Vec3::Zero();      ///< (w_i + w_j) / 2, for the frame spin (rad/s)
    Vec3 damping_velocity = Vec3::Zero();           ///< contact-point velocity for the damping terms (m/s)
    Vec3 damping_angular_velocity = Vec3::Zero();   ///< w_i - w_j for the damping terms (rad/s)
    Vec3 lever_i = Vec3::Zero();                    ///< contact point minus centre of i (m)
    Vec3 lever_j = Vec3::Zero();                    ///< contact point minus centre of j (m)
    double effective_mass = 0.0;                    ///< m* (kg)
    double effective_inertia = 0.0;                 ///< I* (kg m^2)
};

/// How a bond broke: by its own stresses, or because one of its particles crushed (engine/crushing.cpp).
enum class BondFailure : std::uint8_t { none = 0, tension = 1, shear = 2, crushed = 3 };

struct BondResponse {
    Vec3 force = Vec3::Zero();     ///< on i (N)
    Vec3 torque_i = Vec3::Zero();  ///< N m
    Vec3 torque_j = Vec3::Zero();
    double tensile_stress = 0.0;         ///< sigma (Pa) after the update
    double shear_stress = 0.0;           ///< tau (Pa)
    double elastic_energy = 0.0;         ///< strain energy stored in the bond (J)
    double dissipation_power = 0.0;      ///< bond damping at the damping velocities (W)
    Vec3 damping_force = Vec3::Zero();   ///< F_d on i, part of `force` (N)
    Vec3 damping_moment = Vec3::Zero();  ///< M_d on i, part of torque_i and (negated) of torque_j (N m)
    BondFailure failure = BondFailure::none;
};

// --- The bond update written once for any lane type T (double, or F64x4 for four bonds at a time) --------
// Branches are selects (core/lanes.hpp), so a bond gives the same bits alone or in a batch of four.

/// A bond's history in lanes (BondState's fields).
template <class T>
struct BondLanes {
    T normal_force;
    V3<T> shear_force;
    T twisting_moment;
    V3<T> bending_moment;
    V3<T> normal;
};

/// Relative motion at the bond from the two spheres' states (the kinematics of BondKinematics).
template <class T>
struct BondMotion {
    V3<T> normal, lever_i, lever_j, relative_velocity, relative_angular_velocity, mean_angular_velocity;
};

/// Kinematics of a bond between spheres i and j: n from j to i, contact point in the middle of the gap (or
/// of the overlap) on the line of centres, contact-point relative velocity of i minus j.
template <class T>
inline BondMotion<T> bond_motion(const V3<T>& xi, const V3<T>& xj, T ri, T rj, const V3<T>& vi,
                                 const V3<T>& vj, const V3<T>& wi, const V3<T>& wj) {
    BondMotion<T> m;
    const V3<T> d = xi - xj;
    const T dist = lane_sqrt(dot(d, d));
    m.normal = d * (1.0 / dist);
    const T gap = dist - ri - rj;
    m.lever_i = -(ri + 0.5 * gap) * m.normal;
    m.lever_j = (rj + 0.5 * gap) * m.normal;
    m.relative_velocity = (vi + cross(wi, m.lever_i)) - (vj + cross(wj, m.lever_j));
    m.relative_angular_velocity = wi - wj;
    m.mean_angular_velocity = 0.5 * (wi + wj);
    return m;
}

/// Stresses (Eqs. 3-4 with the corrected bending term). With q = 1 / (A R_B): 1/A = q R_B, R_B/I = 4 q,
/// R_B/J = 2 q (one division instead of four).
template <class T>
inline void bond_stresses(T radius, const BondLanes<T>& s, T& sigma, T& tau) {
    const T area = pi * radius * radius;
    const T q = 1.0 / (area * radius);
    const T inv_area = q * radius;
    sigma = -s.normal_force * inv_area + lane_sqrt(dot(s.bending_moment, s.bending_moment)) * (4.0 * q);
    tau = lane_sqrt(dot(s.shear_force, s.shear_force)) * inv_area + lane_abs(s.twisting_moment) * (2.0 * q);
}

/// Carries the in-plane history into the current frame (the minimal rotation from last step's normal to
/// this one, then the pair's mean spin about n), adds this step's increments, and evaluates the stresses.
template <class T>
inline void advance_bond(const BondMotion<T>& k, T radius, T normal_stiffness, T shear_stiffness, double dt,
                         BondLanes<T>& s, T& sigma, T& tau) {
    const V3<T>& n = k.normal;
    const auto has_previous = dot(s.normal, s.normal) > 0.0;  // no rotation at the first update
    {
        V3<T> u = s.shear_force, v = s.bending_moment;
        // Minimal rotation taking the previous normal a to n (Rodrigues about a x n, written without its axis
        // and angle): R x = x + 2 (a.x) n - ((a+n).x / (1 + a.n)) (a + n). The history is projected onto the
        // plane normal to n below, and the spin about n keeps that plane, so R's terms along n are left
        // out: x -> x - ((a+n).x / (1 + a.n)) a. A normal reversed in one step: x -> -x.
        const V3<T>& a = s.normal;
        const T cs = dot(a, n);
        const V3<T> an = a + n;
        const T inv = 1.0 / (1.0 + cs);  // not finite where cs = -1: that side is discarded below
        const V3<T> u_rot = u - (dot(an, u) * inv) * a;
        const V3<T> v_rot = v - (dot(an, v) * inv) * a;
        const auto reversed = cs < -1.0 + 1e-12;
        u = sel(reversed, -u, u_rot);
        v = sel(reversed, -v, v_rot);
        // Spin about n by the pair's mean angular velocity (Rodrigues' n (n.x)(1 - cos) term, along n, is
        // projected out below too).
        const T spin = dot(k.mean_angular_velocity, n) * dt;
        T ss, cc;
        sin_cos(spin, ss, cc);
        const V3<T> u_spun = u * cc + cross(n, u) * ss;
        const V3<T> v_spun = v * cc + cross(n, v) * ss;
        const auto spinning = spin != 0.0;
        u = sel(spinning, u_spun, u);
        v = sel(spinning, v_spun, v);
        u = u - dot(u, n) * n;
        v = v - dot(v, n) * n;
        s.shear_force = sel(has_previous, u, s.shear_force);
        s.bending_moment = sel(has_previous, v, s.bending_moment);
    }
    s.normal = n;

    const T area = pi * radius * radius;
    const T inertia = 0.25 * pi * radius * radius * radius * radius;
    const T polar = 0.5 * pi * radius * radius * radius * radius;
    const T v_n = dot(k.relative_velocity, n);
    const V3<T> v_t = k.relative_velocity - v_n * n;
    const T w_n = dot(k.relative_angular_velocity, n);
    const V3<T> w_t = k.relative_angular_velocity - w_n * n;
    s.normal_force = s.normal_force - v_n * normal_stiffness * area * dt;
    s.shear_force = s.shear_force - v_t * (shear_stiffness * area * dt);
    s.twisting_moment = s.twisting_moment - w_n * shear_stiffness * polar * dt;
    s.bending_moment = s.bending_moment - w_t * (normal_stiffness * inertia * dt);
    bond_stresses(radius, s, sigma, tau);
}

/// Torques on i and j about their centres from the bond's total force f and moment m on i.
template <class T>
inline void bond_torques(const BondMotion<T>& k, const V3<T>& f, const V3<T>& m, V3<T>& torque_i,
                         V3<T>& torque_j) {
    const V3<T> f_t = f - dot(f, k.normal) * k.normal;
    torque_i = m + cross(k.lever_i, f_t);
    torque_j = -m + cross(k.lever_j, -f_t);
}

template <class T>
inline BondLanes<T> bond_lanes(const BondState& s) {
    return {s.normal_force, lanes_of<T>(s.shear_force), s.twisting_moment, lanes_of<T>(s.bending_moment),
            lanes_of<T>(s.normal)};
}

struct ParallelBond {
    /// The incremental update for any lane type T (double, or four bonds in F64x4): the one that respond()
    /// and the engine's batches of undamped bonds both run (advance_bond).
    template <class T>
    static void advance(const BondMotion<T>& k, T radius, T normal_stiffness, T shear_stiffness, double dt,
                        BondLanes<T>& s, T& sigma, T& tau) {
        advance_bond(k, radius, normal_stiffness, shear_stiffness, dt, s, sigma, tau);
    }

    /// Stresses of a bond state (Eqs. 3-4 with the corrected bending term).
    static void stresses(const BondParameters& p, const BondState& s, double& sigma, double& tau) {
        bond_stresses(p.radius, bond_lanes<double>(s), sigma, tau);
    }

    static double strain_energy(const BondParameters& p, const BondState& s) {
        const double kn = p.normal_stiffness * p.area();
        const double kt = p.shear_stiffness * p.area();
        const double ktw = p.shear_stiffness * p.polar_inertia();
        const double kb = p.normal_stiffness * p.bending_inertia();
        return 0.5 * (s.normal_force * s.normal_force / kn + s.shear_force.squaredNorm() / kt +
                      s.twisting_moment * s.twisting_moment / ktw + s.bending_moment.squaredNorm() / kb);
    }

    /// Whether a bond at stresses (sigma, tau) fails: sigma >= sigma_c or tau >= tau_c (false for NaN). Over
    /// T = double or the 4-wide lanes (a mask), so the batched bond pass tests exactly what failure_mode
    /// does.
    template <class T>
    static auto reaches_strength(const T& sigma, const T& tau, const T& tensile_strength,
                                 const T& shear_strength) {
        if constexpr (std::is_same_v<T, double>)
            return sigma >= tensile_strength || tau >= shear_strength;
        else
            return (sigma >= tensile_strength) | (tau >= shear_strength);
    }

    /// Failure mode of a bond at stresses (sigma, tau): the criterion exceeded by the larger ratio
    /// (tension on a tie), none if neither is reached.
    static BondFailure failure_mode(const BondParameters& p, double sigma, double tau) {
        if (!reaches_strength(sigma, tau, p.tensile_strength, p.shear_strength)) return BondFailure::none;
        return sigma / p.tensile_strength >= tau / p.shear_strength ? BondFailure::tension
                                                                    : BondFailure::shear;
    }

    /// Advances the bond by dt and evaluates it. If it fails the response carries the failure and zero
    /// force: a bond that breaks in this step transmits nothing from this step on.
    BondResponse respond(const BondKinematics& k, const BondParameters& p, BondState& s, double dt) const {
        BondResponse out;
        BondMotion<double> m{lanes_of<double>(k.normal),
                             lanes_of<double>(k.lever_i),
                             lanes_of<double>(k.lever_j),
                             lanes_of<double>(k.relative_velocity),
                             lanes_of<double>(k.relative_angular_velocity),
                             lanes_of<double>(k.mean_angular_velocity)};
        BondLanes<double> st = bond_lanes<double>(s);
        advance<double>(m, p.radius, p.normal_stiffness, p.shear_stiffness, dt, st, out.tensile_stress,
                        out.shear_stress);
        s = {st.normal_force, vec3_of(st.shear_force), st.twisting_moment, vec3_of(st.bending_moment),
             vec3_of(st.normal)};
        out.failure = failure_mode(p, out.tensile_stress, out.shear_stress);
        if (out.failure != BondFailure::none) {
            out.elastic_energy = strain_energy(p, s);  // released by the break
            return out;
        }

        V3<double> fl = st.normal_force * m.normal + st.shear_force;
        V3<double> ml = st.twisting_moment * m.normal + st.bending_moment;
        if (p.damping_ratio > 0.0) {
            const Vec3& n = k.normal;
            Vec3 f = vec3_of(fl);
            Vec3 mt = vec3_of(ml);
            const double area = p.area();
            const double inertia = p.bending_inertia();
            const double polar = p.polar_inertia();
            const double b = 2.0 * p.damping_ratio;
            const double vd_n = k.damping_velocity.dot(n);
            const Vec3 vd_t = k.damping_velocity - vd_n * n;
            const double wd_n = k.damping_angular_velocity.dot(n);
            const Vec3 wd_t = k.damping_angular_velocity - wd_n * n;
            const double cn = b * std::sqrt(k.effective_mass * p.normal_stiffness * area);
            const double ct = b * std::sqrt(k.effective_mass * p.shear_stiffness * area);
            const double ctw = b * std::sqrt(k.effective_inertia * p.shear_stiffness * polar);
            const double cb = b * std::sqrt(k.effective_inertia * p.normal_stiffness * inertia);
            const Vec3 fd = -cn * vd_n * n - ct * vd_t;
            const Vec3 md = -ctw * wd_n * n - cb * wd_t;
            f += fd;
            mt += md;
            out.dissipation_power = -fd.dot(k.damping_velocity) - md.dot(k.damping_angular_velocity);
            out.damping_force = fd;
            out.damping_moment = md;
            fl = lanes_of<double>(f);
            ml = lanes_of<double>(mt);
        }
        V3<double> ti, tj;
        bond_torques(m, fl, ml, ti, tj);
        out.force = vec3_of(fl);
        out.torque_i = vec3_of(ti);
        out.torque_j = vec3_of(tj);
        out.elastic_energy = strain_energy(p, s);
        return out;
    }
};

}  // namespace ob
