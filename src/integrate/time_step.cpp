#include "integrate/time_step.hpp"

#include "core/types.hpp"
#include "state/bond_store.hpp"
#include "state/particle_store.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <cmath>
#include <vector>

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

void add_bond_stiffness(const ParticleStore& p, const BondStore& b, std::vector<double>& k_trans,
                        std::vector<double>& k_rot) {
    for (std::size_t k = 0; k < b.size(); ++k) {
        if (!b.intact[k]) continue;
        const BondParameters& q = b.params[k];
        const std::size_t i = p.index_of(b.id_a[k]);
        const std::size_t j = p.index_of(b.id_b[k]);
        const double kn = q.normal_stiffness * q.area();
        const double kt = q.shear_stiffness * q.area();
        const double k_moment = std::max(q.normal_stiffness * q.bending_inertia(), q.shear_stiffness * q.polar_inertia());
        const double gap = (p.position[i] - p.position[j]).norm() - p.radius[i] - p.radius[j];
        const double ri = p.radius[i] + 0.5 * gap;
        const double rj = p.radius[j] + 0.5 * gap;
        k_trans[i] += std::max(kn, kt);
        k_trans[j] += std::max(kn, kt);
        k_rot[i] += k_moment + kt * ri * ri;
        k_rot[j] += k_moment + kt * rj * rj;
    }
}

BondStepLimits gershgorin_step_limits(const ParticleStore& p, const std::vector<double>& k_trans,
                                      const std::vector<double>& k_rot) {
    BondStepLimits out;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (k_trans[i] > 0.0) out.translational = std::min(out.translational, std::sqrt(2.0 * p.mass[i] / k_trans[i]));
        if (k_rot[i] > 0.0) out.rotational = std::min(out.rotational, std::sqrt(2.0 * p.inertia[i] / k_rot[i]));
    }
    return out;
}

BondStepLimits bond_time_step_limits(const ParticleStore& p, const BondStore& b) {
    std::vector<double> k_trans(p.size(), 0.0), k_rot(p.size(), 0.0);
    add_bond_stiffness(p, b, k_trans, k_rot);
    return gershgorin_step_limits(p, k_trans, k_rot);
}

void add_bond_criteria(TimeStepReport& r, const ParticleStore& p, const BondStore& b) {
    const BondStepLimits l = bond_time_step_limits(p, b);
    if (std::isfinite(l.translational))
        r.criteria.push_back({"bond_translational", l.translational, "min sqrt(2 m / sum k), Gershgorin"});
    if (std::isfinite(l.rotational))
        r.criteria.push_back({"bond_rotational", l.rotational, "min sqrt(2 I / sum k_rot), Gershgorin"});
    finalise(r);
}

double choose_time_step(std::optional<double> requested, bool force, const TimeStepReport& report) {
    if (!requested) return report.stable;
    if (*requested > report.stable && !force) {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "%.4g s is above the stable step %.4g s (governing criterion: %s); lower it, use \"auto\", "
                      "or set time.force_dt = true to run anyway",
                      *requested, report.stable, report.governing.c_str());
        throw std::domain_error(buf);
    }
    return *requested;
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
