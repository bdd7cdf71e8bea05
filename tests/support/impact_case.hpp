#pragma once
// Test support: run an example impact case (with --set style overrides) in-process.
#include "io/case_config.hpp"
#include "scenario/impact.hpp"

#include <string>
#include <vector>

namespace ob::test {

inline std::string example(const std::string& name) {
    return std::string(OREBREAK_SOURCE_DIR) + "/examples/" + name;
}

inline ImpactResult run_example(const std::string& name, const std::vector<std::string>& sets = {}) {
    const CaseSpec spec = load_case(example(name), sets);
    const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    const TimeStepReport report = impact_time_step(spec, mt);
    return run_impact(spec, mt, spec.time.dt.value_or(report.stable), 1);
}

/// Closed-form elastic Hertz impact (verification.md §1.2), recomputed from the raw inputs.
struct Hertz {
    double overlap, force, duration;
};
inline Hertz hertz_closed_form(double m_star, double r_star, double e_star, double v) {
    const double d = std::pow(15.0 * m_star * v * v / (16.0 * e_star * std::sqrt(r_star)), 0.4);
    return {d, 4.0 / 3.0 * e_star * std::sqrt(r_star) * std::pow(d, 1.5), 2.9432751 * d / v};
}

inline double sphere_mass(double density, double radius) {
    return density * 4.0 / 3.0 * M_PI * std::pow(radius, 3);
}

}  // namespace ob::test
