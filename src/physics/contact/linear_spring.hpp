#pragma once
// Linear spring-dashpot contact law with Coulomb friction (Cundall & Strack 1979, "A discrete numerical
// model for granular assemblies", Geotechnique 29(1), Eqs. 4-8; docs/models/linear_spring.md).
//
// Normal (overlap d > 0, unit normal n pointing from body j to body i, v_n = v_rel . n, < 0 approaching):
//   F_n = k_n d - c_n v_n,         c_n = 2 beta sqrt(m* k_n)
// Tangential (spring with history delta_t, rotated into the current tangent plane with its magnitude kept,
// incremented by v_t dt, as in HertzMindlin):
//   F_t = -k_t delta_t - c_t v_t,  c_t = 2 beta sqrt(m* k_t),  k_t = ratio k_n
//   Coulomb limit |F_t| <= mu max(F_n, 0); on slip F_t is scaled to the limit, delta_t = -F_t / k_t and the
//   tangential dashpot is dropped (HertzMindlin's rule).
// Damping from the coefficient of restitution e: the free response of m* d'' + c_n d' + k_n d = 0 from
// d = 0 at approach speed v0 is d(t) = v0/w_d exp(-beta w_0 t) sin(w_d t), w_0 = sqrt(k_n/m*),
// w_d = w_0 sqrt(1 - beta^2), so the contact lasts t_c = pi / w_d and leaves at
//   e = exp(-beta w_0 t_c) = exp(-pi beta / sqrt(1 - beta^2)),  i.e.  beta = -ln e / sqrt(pi^2 + ln^2 e)
// (Tsuji, Tanaka & Ishida 1992; Schaefer, Dippel & Wolf 1996). The total normal force is not clipped: the
// dashpot pulls just before separation, which is what makes the restitution exactly e. The Coulomb limit
// uses the compressive part, so that attractive tail carries no friction.
//
// Where the parameters come from: k_n and k_t / k_n are the law's own (one value for every pair, walls and
// hammer included: the law has no material stiffness); e (as beta, PairCoefficients::linear_damping_ratio)
// and mu are the material pair's, mixed as for HertzMindlin (physics/material.hpp). The law is elastic
// (no contact_yield_pressure) and has no rolling resistance.
//
// Energy: U = k_n d^2 / 2 + k_t |delta_t|^2 / 2, so F_n^el = dU/dd. The dissipation is the dashpots' power,
// and in slip the work done on the spring minus the change of its energy (HertzMindlin's slip term; k_t is
// constant, so there is no stiffening term).
//
// Sign conventions: every vector result is the action on body i; body j receives -force.
// History owned per contact: tangential spring displacement delta_t (m).
#include "core/lanes.hpp"
#include "core/types.hpp"
#include "physics/contact/hertz_mindlin.hpp"
#include "physics/material.hpp"

#include <cmath>

namespace ob {

struct LinearSpring {
    double normal_stiffness = 1.0e5;                ///< k_n (N/m)
    double tangential_stiffness_ratio = 2.0 / 7.0;  ///< k_t / k_n (dimensionless)

    double tangential_stiffness() const { return tangential_stiffness_ratio * normal_stiffness; }

    bool uses_rolling_inertia() const { return false; }
    /// evaluate() is the whole law: the engine may always run it four contacts at a time.
    bool batches() const { return true; }

    /// What evaluate() reads of a pair's coefficients: beta (the linear mapping of e) and mu. The stiffness
    /// fields are the law's own, so they are not loaded (zero).
    static HertzCoefficients<double> lane_coefficients(const PairCoefficients& c) {
        return {0.0, 0.0, c.linear_damping_ratio, c.friction, 0.0};
    }

    /// k_n and k_t, independent of the overlap (N/m).
    ContactStiffness tangent_stiffness(const PairCoefficients&, double, double) const {
        return {normal_stiffness, tangential_stiffness()};
    }

    /// Duration of an undamped contact of effective mass m*: pi sqrt(m* / k_n) (s); damping lengthens it.
    double contact_duration(double effective_mass) const {
        return pi * std::sqrt(effective_mass / normal_stiffness);
    }

    /// The law for any lane type T (double, or four contacts in F64x4): the one evaluation that respond()
    /// and the engine's batches both call. Advances the tangential history; max_overlap and `plastic` are
    /// not read (the law is elastic).
    template <class T>
    HertzResult<T> evaluate(const HertzMotion<T>& k, const HertzCoefficients<T>& c, V3<T>& tangential,
                            T& /*max_overlap*/, double dt, bool /*plastic*/) const {
        const double k_n = normal_stiffness;
        const double k_t = tangential_stiffness();
        HertzResult<T> out;
        const V3<T>& n = k.normal;
        const T d = k.overlap;

        // Normal spring and dashpot (c_n = 2 beta sqrt(m* k_n)).
        const T f_el = k_n * d;
        const T v_n = dot(k.damping_velocity, n);
        const T f_damp = -2.0 * c.damping_ratio * lane_sqrt(k_n * k.effective_mass) * v_n;
        const T f_n = f_el + f_damp;
        out.normal_force = f_n;
        out.elastic_normal_force = f_el;
        out.normal_stiffness = T{} + k_n;
        out.elastic_energy = 0.5 * f_el * d;
        out.dissipation_power = -f_damp * v_n;

        // Tangential spring and dashpot with the Coulomb limit.
        const V3<T> v_t = k.relative_velocity - dot(k.relative_velocity, n) * n;
        const V3<T> v_t_end = k.damping_velocity - v_n * n;
        const V3<T> rotated = projected_into_plane(tangential, n);
        const V3<T> trial = rotated + v_t * dt;
        const V3<T> f_t_spring = -k_t * trial;
        const V3<T> f_t_damp = -2.0 * c.damping_ratio * lane_sqrt(k_t * k.effective_mass) * v_t_end;
        const V3<T> f_t_trial = f_t_spring + f_t_damp;
        const T f_t_max = c.friction * sel(f_n < 0.0, T{}, f_n);
        const T f_t_len2 = dot(f_t_trial, f_t_trial);
        const auto slip = f_t_len2 > f_t_max * f_t_max;
        // Gross slip: the force at the limit along the trial direction, the spring re-set to it (not finite
        // where the lane does not slip and |F_t| = 0: discarded).
        const V3<T> f_t_slip = f_t_trial * (f_t_max / lane_sqrt(f_t_len2));
        const V3<T> zero{T{}, T{}, T{}};
        const V3<T> reset = k_t > 0.0 ? (-f_t_slip) / (T{} + k_t) : zero;
        // In slip: work done on the contact minus the change of the spring's energy, as HertzMindlin writes
        // it (>= 0 term by term when the trial force is the spring alone).
        T slip_power{};
        if (dt > 0.0) {
            const V3<T> moved = reset - rotated;
            slip_power = (-dot(f_t_slip, trial - reset) + 0.5 * k_t * dot(moved, moved)) / dt;
        }
        out.dissipation_power = out.dissipation_power + sel(slip, slip_power, -dot(f_t_damp, v_t_end));
        const V3<T> f_t = sel(slip, f_t_slip, f_t_trial);
        tangential = sel(slip, reset, trial);
        out.elastic_energy = out.elastic_energy + 0.5 * k_t * dot(tangential, tangential);

        out.force = f_n * n + f_t;
        out.torque_i = cross(k.lever_i, f_t);
        out.torque_j = cross(k.lever_j, -f_t);
        return out;
    }

    /// Evaluates the law for one step of length dt, updating the history.
    ContactResponse respond(const ContactKinematics& k, const PairCoefficients& c, ContactHistory& h,
                            double dt) const {
        auto v3 = [](const Vec3& v) { return lanes_of<double>(v); };
        const HertzMotion<double> m{
            k.overlap,     v3(k.normal),  v3(k.relative_velocity), v3(k.damping_velocity),
            v3(k.lever_i), v3(k.lever_j), k.effective_radius,      k.effective_mass};
        V3<double> tangential = v3(h.tangential);
        const HertzResult<double> r =
            evaluate<double>(m, lane_coefficients(c), tangential, h.max_overlap, dt, false);
        h.tangential = vec3_of(tangential);
        ContactResponse out;
        out.force = vec3_of(r.force);
        out.torque_i = vec3_of(r.torque_i);
        out.torque_j = vec3_of(r.torque_j);
        out.normal_force = r.normal_force;
        out.elastic_energy = r.elastic_energy;
        out.dissipation_power = r.dissipation_power;
        return out;
    }
};

}  // namespace ob
