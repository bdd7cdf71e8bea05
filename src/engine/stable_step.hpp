#pragma once
// The stable step of the state as it is now: the set-up criteria (integrate/time_step.hpp) look at one
// contact at the impact speed and at the bonds of the intact specimen, but a bed pinched between a heavy
// hammer and the anvil loads each particle through many contacts at overlaps far deeper than one impact
// reaches. This estimate sums, per particle, the tangent stiffness of every touching contact
//     Hertz:  k_n = 2 E* sqrt(R* delta),  k_t = 8 G* sqrt(R* delta)      (R* = r for a wall or the hammer)
//     linear spring:  the law's k_n and k_t, whatever the overlap
// (each law's tangent_stiffness(); the sum is taken with the simulation's law, visited once)
// and of every intact bond (k_n A, k_t A, the bond's moment stiffnesses, the set-up criteria's own sums),
// and bounds the highest frequency by Gershgorin's theorem as the bond criteria do:
//     dt_translational = min_i sqrt(2 m_i / sum_j max(k_n, k_t)),
//     dt_rotational    = min_i sqrt(2 I_i / sum_j (k_t r_i^2 + k_moment)).
// With the spectral bond criterion (time.bond_step = "spectral") the set-up network's omega_max^2 bounds the
// bonds for the whole run, and the contacts' own row estimate is added to it (limit()).
// The drop weight loop re-checks it every few steps and lowers (or restores) the step
// (docs/models/drop_weight.md, "Time step").
#include "engine/simulation.hpp"

#include <string>

namespace ob {

struct RunningStepLimits {
    double translational = std::numeric_limits<double>::infinity();  ///< s
    double rotational = std::numeric_limits<double>::infinity();     ///< s
    double deepest_overlap_ratio = 0.0;  ///< largest overlap / smaller radius among the contacts now
    /// The contacts' own estimate of omega^2 (rad^2/s^2): the largest 2 k / m and 2 k_rot / I over the
    /// spheres' contact rows (the rows as above), added to the spectral bond criterion's omega_max^2 (Weyl:
    /// the largest eigenvalue of a sum is at most the sum of the largest ones)
    double contact_omega_squared = 0.0;
    double min() const { return std::min(translational, rotational); }
    /// The limit on the step: min() with Gershgorin's criteria (bond_omega_squared = 0), else the larger of
    /// min() and 2 / sqrt(bond_omega_squared + contact_omega_squared): never shorter than the default
    /// criteria's step (the set-up step, which the run never exceeds, already holds the bonds' own limit).
    double limit(double bond_omega_squared) const;
};

// The set-up criteria per contact law (integrate/time_step.hpp; the scenarios' *_time_step):
//   hertz_mindlin   "rayleigh" (the materials' moduli set the contact stiffness) and "hertz_contact",
//                   t_c = 2.87 (m*^2 / (R* E*^2 v))^{1/5} at the highest expected speed v
//   linear_spring   "linear_contact" only: t_c = pi sqrt(m* / k_n), the undamped duration at any speed
//                   (damping lengthens it), so t_c / steps_per_contact is (pi / N) sqrt(m* / k_n), with the
//                   default N = 50 a small fraction of the critical step 2 sqrt(m* / k_n) of the pair
// Each is resolved with one visit of the law per call (set-up code, not a step loop).

/// Duration of the fastest contact of effective mass m* (kg) and radius R* (m) with pair coefficients c at
/// impact speed v (m/s) under `law` (s).
double contact_duration(const ContactLaw& law, double effective_mass, double effective_radius,
                        const PairCoefficients& c, double impact_speed);
/// The criterion's name in the report ("hertz_contact", "linear_contact").
const char* contact_criterion_name(const ContactLaw& law);
/// The criterion's detail line: its duration t_c, the divisor N and what t_c depends on.
std::string contact_criterion_detail(const ContactLaw& law, double steps_per_contact, double duration,
                                     double impact_speed);
/// Whether the Rayleigh criterion limits the step: only where the materials' moduli set the contact's
/// stiffness (Hertz); the linear spring's stiffness is its own.
bool uses_rayleigh_criterion(const ContactLaw& law);

/// The limits of `sim`'s last evaluated state (its contacts' overlaps and its intact bonds). A pure
/// function of the state: the same on any thread count.
RunningStepLimits running_step_limits(const Simulation& sim);

}  // namespace ob
