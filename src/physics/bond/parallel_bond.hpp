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
// History owned per bond: F_n, F_t, M_n, M_t and the previous normal.
#include "core/types.hpp"

#include <cmath>
#include <cstdint>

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
    Vec3 normal = Vec3::UnitZ();           ///< unit, from j to i
    Vec3 relative_velocity = Vec3::Zero();   ///< contact-point velocity of i minus j over the step (m/s)
    Vec3 relative_angular_velocity = Vec3::Zero();  ///< w_i - w_j over the step (rad/s)
    Vec3 mean_angular_velocity = Vec3::Zero();      ///< (w_i + w_j) / 2, for the frame spin (rad/s)
    Vec3 damping_velocity = Vec3::Zero();           ///< end-of-step estimates for the damping terms
    Vec3 damping_angular_velocity = Vec3::Zero();
    Vec3 lever_i = Vec3::Zero();  ///< contact point minus centre of i (m)
    Vec3 lever_j = Vec3::Zero();  ///< contact point minus centre of j (m)
    double effective_mass = 0.0;     ///< m* (kg)
    double effective_inertia = 0.0;  ///< I* (kg m^2)
};

enum class BondFailure : std::uint8_t { none = 0, tension = 1, shear = 2 };

struct BondResponse {
    Vec3 force = Vec3::Zero();     ///< on i (N)
    Vec3 torque_i = Vec3::Zero();  ///< N m
    Vec3 torque_j = Vec3::Zero();
    double tensile_stress = 0.0;   ///< sigma (Pa) after the update
    double shear_stress = 0.0;     ///< tau (Pa)
    double elastic_energy = 0.0;   ///< strain energy stored in the bond (J)
    double dissipation_power = 0.0;  ///< bond damping (W)
    BondFailure failure = BondFailure::none;
};

/// Rotates v by the minimal rotation taking unit vector a to unit vector b.
inline Vec3 rotate_between(const Vec3& v, const Vec3& a, const Vec3& b) {
    const Vec3 axis = a.cross(b);
    const double s = axis.norm();
    const double c = a.dot(b);
    if (s < 1e-300) return c > 0.0 ? v : Vec3(-v);  // parallel: nothing to do; antiparallel cannot happen per step
    const Vec3 k = axis / s;
    // Rodrigues: v cos + (k x v) sin + k (k.v)(1 - cos)
    return v * c + k.cross(v) * s + k * (k.dot(v) * (1.0 - c));
}

/// Rotates u and v in place by the minimal rotation taking unit vector a to unit vector b (as
/// rotate_between(u, a, b) and rotate_between(v, a, b), sharing the rotation: the same bits, half the work).
inline void rotate_between(Vec3& u, Vec3& v, const Vec3& a, const Vec3& b) {
    const Vec3 axis = a.cross(b);
    const double s = axis.norm();
    const double c = a.dot(b);
    if (s < 1e-300) {
        if (!(c > 0.0)) {
            u = -u;
            v = -v;
        }
        return;
    }
    const Vec3 k = axis / s;
    u = u * c + k.cross(u) * s + k * (k.dot(u) * (1.0 - c));
    v = v * c + k.cross(v) * s + k * (k.dot(v) * (1.0 - c));
}

/// Rotates u and v in place about unit axis k by angle phi (as rotate_about for each, one sine and cosine).
inline void rotate_about(Vec3& u, Vec3& v, const Vec3& k, double phi) {
    const double c = std::cos(phi);
    const double s = std::sin(phi);
    u = u * c + k.cross(u) * s + k * (k.dot(u) * (1.0 - c));
    v = v * c + k.cross(v) * s + k * (k.dot(v) * (1.0 - c));
}

/// Rotates v about unit axis k by angle phi.
inline Vec3 rotate_about(const Vec3& v, const Vec3& k, double phi) {
    const double c = std::cos(phi);
    const double s = std::sin(phi);
    return v * c + k.cross(v) * s + k * (k.dot(v) * (1.0 - c));
}

struct ParallelBond {
    /// Stresses of a bond state (Eqs. 3-4 with the corrected bending term).
    static void stresses(const BondParameters& p, const BondState& s, double& sigma, double& tau) {
        sigma = -s.normal_force / p.area() + s.bending_moment.norm() * p.radius / p.bending_inertia();
        tau = s.shear_force.norm() / p.area() + std::abs(s.twisting_moment) * p.radius / p.polar_inertia();
    }

    static double strain_energy(const BondParameters& p, const BondState& s) {
        const double kn = p.normal_stiffness * p.area();
        const double kt = p.shear_stiffness * p.area();
        const double ktw = p.shear_stiffness * p.polar_inertia();
        const double kb = p.normal_stiffness * p.bending_inertia();
        return 0.5 * (s.normal_force * s.normal_force / kn + s.shear_force.squaredNorm() / kt +
                      s.twisting_moment * s.twisting_moment / ktw + s.bending_moment.squaredNorm() / kb);
    }

    /// Advances the bond by dt and evaluates it. If it fails the response carries the failure and zero
    /// force: a bond that breaks in this step transmits nothing from this step on.
    BondResponse respond(const BondKinematics& k, const BondParameters& p, BondState& s, double dt) const {
        BondResponse out;
        const Vec3& n = k.normal;
        // Carry the in-plane history into the current frame.
        if (s.normal.squaredNorm() > 0.0) {
            rotate_between(s.shear_force, s.bending_moment, s.normal, n);
            const double spin = k.mean_angular_velocity.dot(n) * dt;
            if (spin != 0.0) rotate_about(s.shear_force, s.bending_moment, n, spin);
            s.shear_force -= s.shear_force.dot(n) * n;
            s.bending_moment -= s.bending_moment.dot(n) * n;
        }
        s.normal = n;

        const double area = p.area();
        const double inertia = p.bending_inertia();
        const double polar = p.polar_inertia();
        const double v_n = k.relative_velocity.dot(n);
        const Vec3 v_t = k.relative_velocity - v_n * n;
        const double w_n = k.relative_angular_velocity.dot(n);
        const Vec3 w_t = k.relative_angular_velocity - w_n * n;
        s.normal_force -= v_n * p.normal_stiffness * area * dt;
        s.shear_force -= v_t * (p.shear_stiffness * area * dt);
        s.twisting_moment -= w_n * p.shear_stiffness * polar * dt;
        s.bending_moment -= w_t * (p.normal_stiffness * inertia * dt);

        stresses(p, s, out.tensile_stress, out.shear_stress);
        const double r_sigma = out.tensile_stress / p.tensile_strength;
        const double r_tau = out.shear_stress / p.shear_strength;
        if (r_sigma >= 1.0 || r_tau >= 1.0) {
            out.failure = r_sigma >= r_tau ? BondFailure::tension : BondFailure::shear;
            out.elastic_energy = strain_energy(p, s);  // released by the break
            return out;
        }

        Vec3 f = s.normal_force * n + s.shear_force;
        Vec3 m = s.twisting_moment * n + s.bending_moment;
        if (p.damping_ratio > 0.0) {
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
            m += md;
            out.dissipation_power = -fd.dot(k.damping_velocity) - md.dot(k.damping_angular_velocity);
        }
        const Vec3 f_t = f - f.dot(n) * n;
        out.force = f;
        out.torque_i = m + k.lever_i.cross(f_t);
        out.torque_j = -m + k.lever_j.cross(-f_t);
        out.elastic_energy = strain_energy(p, s);
        return out;
    }
};

}  // namespace ob
