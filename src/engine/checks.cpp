// Simulation::check_state(): the step's checks (engine/checks.hpp) turned into one clear error.
#include "engine/checks.hpp"
#include "engine/simulation.hpp"

#include "core/error.hpp"

#include <omp.h>

#include <cmath>
#include <sstream>

namespace ob {

void Simulation::check_state() const {
    const ParticleStore& p = m_state.particles;
    const std::size_t n = p.size();
    const Vec3 lo = m_settings.domain_lo;
    const Vec3 hi = m_settings.domain_hi;
    int any = 0;
#pragma omp parallel for schedule(static) num_threads(m_settings.threads) reduction(| : any)
    for (std::size_t k = 0; k < n; ++k) {
        const CheckFlags f =
            check_particle(m_flags[k], p.position[k], p.velocity[k], p.angular_velocity[k], lo, hi);
        m_flags[k] = f;
        any |= f;
    }
    // Runaway overlap between particles.
    const double limit = m_settings.max_overlap_ratio;
    const auto& nl = m_neighbors;
    const std::size_t np = nl.size();
    std::size_t worst_pair = np;  // the first offending pair, as a serial scan would find
#pragma omp parallel for schedule(static) num_threads(m_settings.threads) reduction(min : worst_pair)
    for (std::size_t k = 0; k < np; ++k) {
        const double rmin = std::min(p.radius[nl.pair_i[k]], p.radius[nl.pair_j[k]]);
        if (m_state.pair_overlap[k] > limit * rmin) worst_pair = std::min(worst_pair, k);
    }
    if (!any && worst_pair == nl.size() && (!m_state.hammer || std::isfinite(m_state.hammer->velocity)))
        return;

    std::ostringstream msg;
    msg.precision(6);
    msg << "numerical failure at t = " << m_state.time << " s (step " << m_state.steps << "): ";
    for (std::size_t k = 0; k < n; ++k) {
        if (has_flag(m_flags[k], ParticleCheck::non_finite)) {
            msg << "particle " << p.id[k] << " has a non-finite position or velocity. Likely cause: the time "
                << "step is too large for the stiffest contact or bond; lower time.dt_s or "
                   "time.safety_factor.";
            throw NumericalError(msg.str());
        }
    }
    for (std::size_t k = 0; k < n; ++k) {
        if (has_flag(m_flags[k], ParticleCheck::outside_domain)) {
            msg << "particle " << p.id[k] << " left the domain at (" << p.position[k].transpose()
                << ") m with speed " << p.velocity[k].norm() << " m/s. Likely cause: a contact or bond "
                << "force that the time step cannot resolve (lower time.dt_s or time.safety_factor), or a "
                << "domain too small for the scenario.";
            throw NumericalError(msg.str());
        }
    }
    for (std::size_t k = 0; k < n; ++k) {
        if (has_flag(m_flags[k], ParticleCheck::inside_hammer)) {
            msg << "particle " << p.id[k] << " has its centre inside the hammer. Likely cause: the hammer is "
                << "too fast for the time step; lower time.dt_s or time.safety_factor.";
            throw NumericalError(msg.str());
        }
    }
    if (worst_pair < nl.size()) {
        const auto i = nl.pair_i[worst_pair];
        const auto j = nl.pair_j[worst_pair];
        msg << "particles " << p.id[i] << " and " << p.id[j] << " overlap by "
            << m_state.pair_overlap[worst_pair] << " m, more than " << limit
            << " of the smaller radius. Likely cause: impact speed too high for "
            << "the stiffness, or a time step too large; lower time.dt_s, or raise limits.max_overlap_ratio "
            << "if this is intended.";
        throw NumericalError(msg.str());
    }
    msg << "the hammer velocity is not finite; lower time.dt_s.";
    throw NumericalError(msg.str());
}
}  // namespace ob
