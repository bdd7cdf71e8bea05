#pragma once
// Hertz-Mindlin (no slip) contact law, EDEM form (models.md §2; EDEM "Hertz-Mindlin (no slip)").
//
// Normal (overlap d > 0, unit normal n pointing from body j to body i):
//   F_n^el = 4/3 E* sqrt(R*) d^{3/2},        stiffness S_n = 2 E* sqrt(R* d)
//   F_n^d  = -2 sqrt(5/6) beta sqrt(S_n m*) v_n,   beta = ln e / sqrt(ln^2 e + pi^2)  (beta <= 0)
// Tangential (Mindlin no-slip spring with history delta_t):
//   S_t = 8 G* sqrt(R* d);  delta_t is rotated into the current tangent plane (magnitude kept) and
//   incremented by v_t dt;  F_t = -S_t delta_t - 2 sqrt(5/6) beta sqrt(S_t m*) v_t
//   Coulomb limit |F_t| <= mu |F_n|; on slip F_t is scaled to the limit, delta_t = -F_t / S_t and the
//   tangential damping is dropped (MUSEN).
//   The spring's energy S_t/2 |delta_t|^2 changes with S_t at a fixed delta_t, without work: the law
//   creates energy where a sheared contact is pressed deeper and destroys it where it unloads. The ledger
//   counts that change in the dissipation (negative where the law creates energy), so the dissipation is
//   the work done on the contact minus the change of its stored energy (docs/models/hertz_mindlin.md).
// Rolling resistance (optional):
//   constant_torque (EDEM "standard", type A):  tau_i = -mu_r |F_n^el| R_i w_i/|w_i|  per body
//   epsd (EDEM type C; Ai, Chen, Rotter & Ooi 2011): spring k_r = 2.25 S_n mu_r^2 R*^2 on the relative
//   rolling rotation, limit mu_r R* |F_n^el|, viscous part eta_r 2 sqrt(I_r k_r) w_r while not at limit.
//
// Attractive tail: with `clip_attractive = true` the total normal force is clipped at 0 (no tension);
// with false (EDEM) it may turn slightly attractive just before separation. How beta is mapped from e
// for each choice is in normal_damping.hpp; the default (no_tension) clips and solves beta so that
// the restitution is exactly e. The Coulomb limit uses the compressive part of the normal force,
// mu max(F_n, 0): an attractive tail carries no friction.
//
// Sign conventions: every vector result is the action on body i; body j receives -force.
// Elastic-plastic option: with a limiting contact pressure p_y > 0 (PairCoefficients::yield_pressure) the
// elastic normal force is Thornton's (1997) elastic-perfectly plastic one instead of Hertz's, and the
// Mindlin stiffness uses that model's contact radius: physics/contact/plastic_normal.hpp.
//
// History owned per contact: tangential spring displacement delta_t (m), rolling spring torque (N m),
// the largest overlap so far d_max (m, read only by the elastic-plastic option).
#include "core/lanes.hpp"
#include "core/types.hpp"
#include "physics/contact/plastic_normal.hpp"
#include "physics/material.hpp"

#include <algorithm>
#include <cmath>
#include <concepts>

namespace ob {

enum class RollingModel { none, constant_torque, epsd };

struct ContactHistory {
    Vec3 tangential = Vec3::Zero();  ///< tangential spring displacement delta_t (m)
    Vec3 rolling = Vec3::Zero();     ///< EPSD rolling spring torque on body i (N m)
    double max_overlap = 0.0;        ///< d_max of the elastic-plastic normal force (m)
};

/// Geometric and kinematic state of one contact at the current step.
struct ContactKinematics {
    double overlap = 0.0;                   ///< d > 0 (m)
    Vec3 normal = Vec3::UnitZ();            ///< unit vector from j to i
    Vec3 relative_velocity = Vec3::Zero();  ///< contact-point velocity of i minus j over the step (m/s)
    /// The same at the end of the step, for the viscous terms. Velocity Verlet evaluates forces between
    /// the two half kicks, when velocities are half a step old; the engine passes v + a dt/2 here so
    /// the damping is second-order accurate (with the half-step value it is only first order).
    Vec3 damping_velocity = Vec3::Zero();
    Vec3 damping_angular_velocity_i = Vec3::Zero();  ///< end-of-step angular velocities (rad/s)
    Vec3 damping_angular_velocity_j = Vec3::Zero();
    Vec3 lever_i = Vec3::Zero();             ///< contact point minus centre of i (m)
    Vec3 lever_j = Vec3::Zero();             ///< contact point minus centre of j (m); zero for walls
    Vec3 angular_velocity_i = Vec3::Zero();  ///< rad/s
    Vec3 angular_velocity_j = Vec3::Zero();  ///< rad/s (zero for walls)
    double effective_radius = 0.0;           ///< R* (m)
    double effective_mass = 0.0;             ///< m* (kg)
    double rolling_inertia = 0.0;            ///< I_r for EPSD damping (kg m^2)
};

struct ContactResponse {
    Vec3 force = Vec3::Zero();       ///< total force on i (N)
    Vec3 torque_i = Vec3::Zero();    ///< torque on i about its centre (N m)
    Vec3 torque_j = Vec3::Zero();    ///< torque on j about its centre (N m)
    double normal_force = 0.0;       ///< signed total normal force (N), > 0 repulsive
    double elastic_energy = 0.0;     ///< stored energy of the springs (J)
    double dissipation_power = 0.0;  ///< rate of dissipation (W); < 0 in damped slip and where the
                                     ///< tangential stiffness grows under a sheared spring (header)
};

/// Tangent stiffnesses of a contact at its current overlap (N/m), for the stable-step estimates.
struct ContactStiffness {
    double normal = 0.0;
    double shear = 0.0;
};

/// Rotates a history vector into the plane normal to n, keeping its magnitude (MUSEN's projection).
/// Any lane type (core/lanes.hpp); a zero vector stays zero.
template <class T>
inline V3<T> projected_into_plane(const V3<T>& v, const V3<T>& n) {
    const T old_len2 = dot(v, v);
    const V3<T> w = v - dot(v, n) * n;
    const T new_len2 = dot(w, w);
    const V3<T> scaled = w * lane_sqrt(old_len2 / new_len2);  // not finite where new_len2 = 0: discarded
    return sel(old_len2 == 0.0, v, sel(new_len2 > 0.0, scaled, w));
}

inline void project_into_plane(Vec3& v, const Vec3& n) {
    v = vec3_of(projected_into_plane(lanes_of<double>(v), lanes_of<double>(n)));
}

// --- The normal and sliding parts written once for any lane type T (double, or F64x4 for four contacts at a
// time). Branches are selects, so a contact gives the same bits alone or in a batch of four.

/// The kinematics the normal and sliding parts read (ContactKinematics' fields of the same names).
template <class T>
struct HertzMotion {
    T overlap;
    V3<T> normal, relative_velocity, damping_velocity, lever_i, lever_j;
    T effective_radius, effective_mass;
};

/// Kinematics of a contact between spheres i and j (any lane type): n from j to i, contact point in the
/// middle of the overlap, contact-point velocities of i minus j at the step's half-kicked velocities and at
/// its end (for the viscous terms).
template <class T>
HertzMotion<T> sphere_contact_motion(const V3<T>& xi, const V3<T>& xj, T ri, T rj, T mi, T mj,
                                     const V3<T>& vi, const V3<T>& vj, const V3<T>& wi, const V3<T>& wj,
                                     const V3<T>& vi_end, const V3<T>& vj_end, const V3<T>& wi_end,
                                     const V3<T>& wj_end) {
    HertzMotion<T> m;
    const V3<T> d = xi - xj;
    const T rsum = ri + rj;
    const T dist = lane_sqrt(dot(d, d));
    m.overlap = rsum - dist;
    m.normal = d * (1.0 / dist);
    m.lever_i = -(ri - 0.5 * m.overlap) * m.normal;
    m.lever_j = (rj - 0.5 * m.overlap) * m.normal;
    m.relative_velocity = (vi + cross(wi, m.lever_i)) - (vj + cross(wj, m.lever_j));
    m.damping_velocity = (vi_end + cross(wi_end, m.lever_i)) - (vj_end + cross(wj_end, m.lever_j));
    m.effective_radius = ri * rj / rsum;
    m.effective_mass = mi * mj / (mi + mj);
    return m;
}

/// PairCoefficients' fields that the normal and sliding parts read.
template <class T>
struct HertzCoefficients {
    T effective_youngs, effective_shear, damping_ratio, friction;
    T yield_pressure;  ///< p_y (Pa), read only by the elastic-plastic instantiation; 0 there is Hertz
};

template <class T>
struct HertzResult {
    V3<T> force, torque_i, torque_j;
    T normal_force, elastic_energy, dissipation_power;
    T elastic_normal_force;  ///< F_n^el, for the rolling resistance
    T normal_stiffness;      ///< S_n, for the EPSD rolling spring
};

/// The normal part of a Hertz-Mindlin contact at overlap d: the elastic force, its stiffness dF/dd, the
/// contact radius, the stored energy, and with Plastic the plastic work's power over dt and d_max before
/// this step (`*max_overlap` advanced).
template <class T>
struct HertzNormal {
    T elastic_force, stiffness, contact_radius, energy;
    T plastic_power{};
    T max_overlap_before{};
};

template <class T, bool Plastic>
[[gnu::always_inline]] inline HertzNormal<T> hertz_normal(const T& d, const T& effective_radius,
                                                          const HertzCoefficients<T>& c, T* max_overlap,
                                                          double dt) {
    HertzNormal<T> out;
    if constexpr (Plastic) {
        out.max_overlap_before = *max_overlap;
        const PlasticNormal<T> pn =
            plastic_normal(d, out.max_overlap_before, effective_radius, c.effective_youngs, c.yield_pressure);
        out.elastic_force = pn.elastic_force;
        out.stiffness = pn.stiffness;
        out.contact_radius = pn.contact_radius;
        out.energy = pn.energy;
        if (dt > 0.0)
            out.plastic_power = (pn.plastic_work - plastic_work_at(out.max_overlap_before, effective_radius,
                                                                   c.effective_youngs, c.yield_pressure)) /
                                dt;
        *max_overlap = pn.max_overlap;
    } else {
        out.contact_radius = lane_sqrt(effective_radius * d);
        out.elastic_force = 4.0 / 3.0 * c.effective_youngs * out.contact_radius * d;
        out.stiffness = 2.0 * c.effective_youngs * out.contact_radius;
        out.energy = 0.4 * out.elastic_force * d;  // 8/15 E* sqrt(R*) d^{5/2} = 2/5 F_el d
    }
    return out;
}

/// The power of the tangential stiffness change over the step, (S_t - S_t,prev)/2 |d_rot|^2 / dt: S_t,prev at
/// last step's overlap d + v_n dt (the drift along n; v_n is the mid-step velocity the drift used;
/// elastic-plastic: with last step's d_max `before`), zero for a contact new in this step (its history is
/// zero too).
template <class T, bool Plastic>
[[gnu::always_inline]] inline T stiffening_power_of(const HertzMotion<T>& k, const HertzCoefficients<T>& c,
                                                    const T& before, const T& s_t, const V3<T>& rotated,
                                                    double dt) {
    if (!(dt > 0.0)) return T{};
    const T d_prev = k.overlap + dot(k.relative_velocity, k.normal) * dt;
    const T d_prev_touching = sel(d_prev > 0.0, d_prev, T{});
    T radius_prev;
    if constexpr (Plastic)
        radius_prev =
            plastic_normal(d_prev_touching, before, k.effective_radius, c.effective_youngs, c.yield_pressure)
                .contact_radius;
    else
        radius_prev = lane_sqrt(k.effective_radius * d_prev_touching);
    const T s_t_prev = 8.0 * c.effective_shear * radius_prev;
    return 0.5 * (s_t - s_t_prev) * dot(rotated, rotated) / dt;
}

/// Normal force with damping and the Mindlin no-slip tangential spring with Coulomb limit (see the header
/// comment); advances the tangential history `tangential` by dt, and with Plastic the largest overlap
/// `*max_overlap` (the elastic-plastic normal force; Plastic = false is Hertz's and never reads it).
template <class T, bool Plastic>
inline HertzResult<T> hertz_mindlin_step(const HertzMotion<T>& k, const HertzCoefficients<T>& c,
                                         V3<T>& tangential, T* max_overlap, double dt, bool clip_attractive) {
    constexpr double damping_factor = 1.8257418583505538;  // 2 sqrt(5/6)
    HertzResult<T> out;
    const V3<T>& n = k.normal;
    const T d = k.overlap;

    // Normal: Hertz, or Thornton's elastic-perfectly plastic force with its plastic work.
    const HertzNormal<T> hn = hertz_normal<T, Plastic>(d, k.effective_radius, c, max_overlap, dt);
    const T f_el = hn.elastic_force, s_n = hn.stiffness, radius = hn.contact_radius;
    const T normal_energy = hn.energy, plastic_power = hn.plastic_power, before = hn.max_overlap_before;
    const T v_n = dot(k.damping_velocity, n);
    T f_damp = -damping_factor * c.damping_ratio * lane_sqrt(s_n * k.effective_mass) * v_n;
    T f_n = f_el + f_damp;
    if (clip_attractive) {
        const auto tension = f_n < 0.0;
        f_n = sel(tension, T{}, f_n);
        f_damp = sel(tension, -f_el, f_damp);
    }
    out.normal_force = f_n;
    out.elastic_normal_force = f_el;
    out.normal_stiffness = s_n;
    out.elastic_energy = normal_energy;
    out.dissipation_power = -f_damp * v_n + plastic_power;

    // Tangential: rotate the history into the current tangent plane, keeping its magnitude.
    const V3<T> v_t = k.relative_velocity - dot(k.relative_velocity, n) * n;
    const V3<T> v_t_end = k.damping_velocity - v_n * n;
    const V3<T> rotated = projected_into_plane(tangential, n);
    const V3<T> trial = rotated + v_t * dt;
    const T s_t = 8.0 * c.effective_shear * radius;
    const V3<T> f_t_spring = -s_t * trial;
    const V3<T> f_t_damp = -damping_factor * c.damping_ratio * lane_sqrt(s_t * k.effective_mass) * v_t_end;
    const V3<T> f_t_trial = f_t_spring + f_t_damp;
    const T f_t_max = c.friction * sel(f_n < 0.0, T{}, f_n);  // std::max(f_n, 0) lane by lane
    const T f_t_len2 = dot(f_t_trial, f_t_trial);
    const auto slip = f_t_len2 > f_t_max * f_t_max;
    // Gross slip: force at the Coulomb limit along the trial direction, spring re-set to it. (Where the lane
    // does not slip these are not finite when |F_t| = 0: discarded.)
    const V3<T> f_t_slip = f_t_trial * (f_t_max / lane_sqrt(f_t_len2));
    const V3<T> zero{T{}, T{}, T{}};
    const V3<T> reset = sel(s_t > 0.0, (-f_t_slip) / s_t, zero);
    // Dissipation over the step = work done on the contact minus the change of spring energy,
    //   -F_t . v_t dt - S_t/2 (|d_new|^2 - |d_rot|^2) - (S_t - S_t,prev)/2 |d_rot|^2
    // (S_t,prev: last step's stiffness; the history's rotation keeps its magnitude). With S_t fixed,
    //   -F_t . v_t dt - S_t/2 (|d_new|^2 - |d_rot|^2)
    //     = -F_t . (d_trial - d_new) + S_t/2 |d_new - d_rot|^2     (d_rot: history before v_t dt),
    // written in the second form, which is >= 0 term by term when the trial force is the spring alone.
    // (-F_t . v_t alone misses the energy the spring releases when the limit drops or the motion reverses,
    // and turns negative even without damping.) With damping in the trial, the re-set can load the spring
    // beyond the displacement (MUSEN's reset creates that energy), by at most |F_t| c_t |v_t| / S_t per step;
    // the ledger then shows it as negative dissipation.
    T slip_power{};
    if (dt > 0.0) {
        const V3<T> moved = reset - rotated;
        slip_power = (-dot(f_t_slip, trial - reset) + 0.5 * s_t * dot(moved, moved)) / dt;
    }
    // The stiffness change (stiffening_power_of).
    const T stiffening_power = stiffening_power_of<T, Plastic>(k, c, before, s_t, rotated, dt);
    out.dissipation_power =
        out.dissipation_power + sel(slip, slip_power, -dot(f_t_damp, v_t_end)) - stiffening_power;
    const V3<T> f_t = sel(slip, f_t_slip, f_t_trial);
    tangential = sel(slip, reset, trial);
    out.elastic_energy = out.elastic_energy + 0.5 * s_t * dot(tangential, tangential);

    out.force = f_n * n + f_t;
    out.torque_i = cross(k.lever_i, f_t);
    out.torque_j = cross(k.lever_j, -f_t);
    return out;
}

/// Hertz's normal force (the default law).
template <class T>
inline HertzResult<T> hertz_mindlin_sliding(const HertzMotion<T>& k, const HertzCoefficients<T>& c,
                                            V3<T>& tangential, double dt, bool clip_attractive) {
    return hertz_mindlin_step<T, false>(k, c, tangential, nullptr, dt, clip_attractive);
}

/// The elastic-plastic normal force where c.yield_pressure > 0 (Hertz's, bit for bit, where it is 0).
template <class T>
inline HertzResult<T> hertz_mindlin_sliding_plastic(const HertzMotion<T>& k, const HertzCoefficients<T>& c,
                                                    V3<T>& tangential, T& max_overlap, double dt,
                                                    bool clip_attractive) {
    return hertz_mindlin_step<T, true>(k, c, tangential, &max_overlap, dt, clip_attractive);
}

struct HertzMindlin {
    RollingModel rolling = RollingModel::none;
    double rolling_viscous_ratio = 0.0;  ///< eta_r of the EPSD model (dimensionless)
    bool clip_attractive = true;

    /// Whether respond() reads ContactKinematics::rolling_inertia (the engine skips it otherwise).
    bool uses_rolling_inertia() const { return rolling == RollingModel::epsd; }
    /// Whether evaluate() is the whole law as configured, so the engine may run it four contacts at a time
    /// (rolling resistance is evaluated one contact at a time, in respond()).
    bool batches() const { return rolling == RollingModel::none; }

    /// The normal and sliding parts for any lane type T (double, or four contacts in F64x4): the one
    /// evaluation that respond() and the engine's batches both call. Advances the tangential history and,
    /// with `plastic` (the elastic-plastic normal force), the largest overlap.
    template <class T>
    HertzResult<T> evaluate(const HertzMotion<T>& m, const HertzCoefficients<T>& c, V3<T>& tangential,
                            T& max_overlap, double dt, bool plastic) const {
        return plastic ? hertz_mindlin_sliding_plastic(m, c, tangential, max_overlap, dt, clip_attractive)
                       : hertz_mindlin_sliding(m, c, tangential, dt, clip_attractive);
    }

    /// The coefficients evaluate() reads, from the pair table's (the batches load them lane by lane).
    static HertzCoefficients<double> lane_coefficients(const PairCoefficients& c) {
        return {c.effective_youngs, c.effective_shear, c.damping_ratio, c.friction, c.yield_pressure};
    }

    /// Tangent stiffnesses at overlap d: S_n = 2 E* sqrt(R* d), S_t = 8 G* sqrt(R* d) (N/m).
    static ContactStiffness tangent_stiffness(const PairCoefficients& c, double effective_radius,
                                              double overlap) {
        const double a = std::sqrt(effective_radius * overlap);
        return {2.0 * c.effective_youngs * a, 8.0 * c.effective_shear * a};
    }

    /// Elastic normal force 4/3 E* sqrt(R*) d^{3/2} (N).
    static double normal_elastic_force(double e_star, double r_star, double overlap) {
        return 4.0 / 3.0 * e_star * std::sqrt(r_star) * overlap * std::sqrt(overlap);
    }
    /// Elastic normal energy 8/15 E* sqrt(R*) d^{5/2} (J), so that F = dU/dd.
    static double normal_elastic_energy(double e_star, double r_star, double overlap) {
        return 8.0 / 15.0 * e_star * std::sqrt(r_star) * overlap * overlap * std::sqrt(overlap);
    }

    /// Evaluates the law for one step of length dt, updating the history.
    ContactResponse respond(const ContactKinematics& k, const PairCoefficients& c, ContactHistory& h,
                            double dt) const {
        auto v3 = [](const Vec3& v) { return lanes_of<double>(v); };
        const Vec3& n = k.normal;
        const HertzMotion<double> m{
            k.overlap,     v3(n),         v3(k.relative_velocity), v3(k.damping_velocity),
            v3(k.lever_i), v3(k.lever_j), k.effective_radius,      k.effective_mass};
        V3<double> tangential = v3(h.tangential);
        const HertzCoefficients<double> hc = lane_coefficients(c);
        const HertzResult<double> r =
            evaluate<double>(m, hc, tangential, h.max_overlap, dt, c.yield_pressure > 0.0);
        h.tangential = vec3_of(tangential);
        ContactResponse out;
        out.force = vec3_of(r.force);
        out.torque_i = vec3_of(r.torque_i);
        out.torque_j = vec3_of(r.torque_j);
        out.normal_force = r.normal_force;
        out.elastic_energy = r.elastic_energy;
        out.dissipation_power = r.dissipation_power;
        const double f_el = r.elastic_normal_force;
        const double s_n = r.normal_stiffness;

        // Rolling resistance.
        if (rolling == RollingModel::constant_torque && c.rolling_friction > 0.0) {
            const double m_roll = c.rolling_friction * f_el;
            const double wi = k.angular_velocity_i.norm();
            const double wj = k.angular_velocity_j.norm();
            if (wi > 0.0) {
                const Vec3 t = -m_roll * k.lever_i.norm() / wi * k.angular_velocity_i;
                out.torque_i += t;
                out.dissipation_power += -t.dot(k.angular_velocity_i);
            }
            if (wj > 0.0 && k.lever_j.squaredNorm() > 0.0) {
                const Vec3 t = -m_roll * k.lever_j.norm() / wj * k.angular_velocity_j;
                out.torque_j += t;
                out.dissipation_power += -t.dot(k.angular_velocity_j);
            }
        } else if (rolling == RollingModel::epsd && c.rolling_friction > 0.0) {
            const double r_r = k.effective_radius;
            const double k_r = 2.25 * s_n * c.rolling_friction * c.rolling_friction * r_r * r_r;
            Vec3 w_r = k.angular_velocity_i - k.angular_velocity_j;
            w_r -= w_r.dot(n) * n;  // rolling only: twisting about the normal is not resisted
            Vec3& m_k = h.rolling;
            project_into_plane(m_k, n);
            const Vec3 m_rotated = m_k;
            m_k -= k_r * w_r * dt;
            const double m_max = c.rolling_friction * r_r * f_el;
            const double len2 = m_k.squaredNorm();
            Vec3 m_total;
            if (len2 > m_max * m_max) {
                const Vec3 trial = m_k;
                m_k *= m_max / std::sqrt(len2);
                m_total = m_k;
                // As for sliding: work done minus the change of spring energy, >= 0 term by term since
                // the spring is scaled along its trial (no viscous part in the trial).
                if (dt > 0.0)
                    out.dissipation_power +=
                        (m_k.dot(trial - m_k) + 0.5 * (m_k - m_rotated).squaredNorm()) / (k_r * dt);
            } else {
                Vec3 w_r_end = k.damping_angular_velocity_i - k.damping_angular_velocity_j;
                w_r_end -= w_r_end.dot(n) * n;
                const Vec3 m_d = -rolling_viscous_ratio * 2.0 * std::sqrt(k.rolling_inertia * k_r) * w_r_end;
                m_total = m_k + m_d;
                out.dissipation_power += -m_d.dot(w_r_end);
            }
            if (k_r > 0.0) out.elastic_energy += 0.5 * m_k.squaredNorm() / k_r;
            out.torque_i += m_total;
            out.torque_j -= m_total;
        }
        return out;
    }
};

/// A contact law the engine can evaluate four contacts at a time: batches() says whether evaluate() is the
/// whole law as configured, lane_coefficients() what evaluate() reads of a pair's coefficients, and
/// evaluate() runs on lanes with the same bits as on one contact.
template <class Law>
concept LaneContactLaw = requires(const Law& law, const HertzMotion<F64x4>& m,
                                  const HertzCoefficients<F64x4>& c, V3<F64x4>& tangential,
                                  F64x4& max_overlap, double dt, const PairCoefficients& pc) {
    { law.batches() } -> std::convertible_to<bool>;
    { law.lane_coefficients(pc) } -> std::same_as<HertzCoefficients<double>>;
    law.evaluate(m, c, tangential, max_overlap, dt, true);
};

/// What every contact law gives besides respond(): whether it reads ContactKinematics::rolling_inertia, and
/// its tangent stiffness at an overlap, which the running step check sums (engine/stable_step.cpp). The
/// engine's visits require it, so a law without its own stiffness does not compile there.
template <class Law>
concept ContactLawStiffness = requires(const Law& law, const PairCoefficients& c, double r, double d) {
    { law.uses_rolling_inertia() } -> std::convertible_to<bool>;
    { law.tangent_stiffness(c, r, d) } -> std::same_as<ContactStiffness>;
};

}  // namespace ob
