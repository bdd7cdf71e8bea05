#pragma once
// The stable step of the state as it is now: the set-up criteria (integrate/time_step.hpp) look at one
// contact at the impact speed and at the bonds of the intact specimen, but a bed pinched between a heavy
// hammer and the anvil loads each particle through many contacts at overlaps far deeper than one impact
// reaches. This estimate sums, per particle, the tangent stiffness of every touching contact
//     Hertz:  k_n = 2 E* sqrt(R* delta),  k_t = 8 G* sqrt(R* delta)      (R* = r for a wall or the hammer)
// and of every intact bond (k_n A, k_t A, the bond's moment stiffnesses, the set-up criteria's own sums),
// and bounds the highest frequency by Gershgorin's theorem as the bond criteria do:
//     dt_translational = min_i sqrt(2 m_i / sum_j max(k_n, k_t)),
//     dt_rotational    = min_i sqrt(2 I_i / sum_j (k_t r_i^2 + k_moment)).
// The drop weight loop re-checks it every few steps and lowers (or restores) the step
// (docs/models/drop_weight.md, "Time step").
#include "engine/simulation.hpp"

namespace ob {

struct RunningStepLimits {
    double translational = std::numeric_limits<double>::infinity();  ///< s
    double rotational = std::numeric_limits<double>::infinity();     ///< s
    double deepest_overlap_ratio = 0.0;  ///< largest overlap / smaller radius among the contacts now
    double min() const { return std::min(translational, rotational); }
};

/// The limits of `sim`'s last evaluated state (its contacts' overlaps and its intact bonds). A pure
/// function of the state: the same on any thread count.
RunningStepLimits running_step_limits(const Simulation& sim);

}  // namespace ob
