#include "integrate/time_step.hpp"

#include "core/types.hpp"

#include <cmath>

namespace ob {

double rayleigh_time_step(double radius, double density, double shear_modulus, double poisson_ratio) {
    return pi * radius * std::sqrt(density / shear_modulus) / (0.1631 * poisson_ratio + 0.8766);
}

double hertz_contact_duration(double effective_mass, double effective_radius, double effective_youngs,
                              double impact_speed) {
    if (impact_speed <= 0.0) return std::numeric_limits<double>::infinity();
    const double m2 = effective_mass * effective_mass;
    return 2.87 * std::pow(m2 / (effective_radius * effective_youngs * effective_youngs * impact_speed), 0.2);
}

void finalise(TimeStepReport& r) {
    double best = std::numeric_limits<double>::infinity();
    r.governing.clear();
    for (const auto& c : r.criteria) {
        if (c.value < best) {
            best = c.value;
            r.governing = c.name;
        }
    }
    r.stable = r.safety_factor * best;
}

}  // namespace ob
