#include "integrate/time_step.hpp"

#include "integrate/bond_spectrum.hpp"

#include "core/types.hpp"
#include "state/bond_store.hpp"
#include "state/particle_store.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <cmath>
#include <string>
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

void add_bond_stiffness(const ParticleStore& p, const BondStore& b, GershgorinSums& sums) {
    for (std::size_t k = 0; k < b.size(); ++k) {
        if (!b.intact[k]) continue;
        const BondParameters& q = b.params[k];
        const std::size_t i = p.index_of(b.id_a[k]);
        const std::size_t j = p.index_of(b.id_b[k]);
        const double kn = q.normal_stiffness * q.area();
        const double kt = q.shear_stiffness * q.area();
        const double k_bend = q.normal_stiffness * q.bending_inertia();
        const double k_twist = q.shear_stiffness * q.polar_inertia();
        const double k_moment = std::max(k_bend, k_twist);
        const double gap = (p.position[i] - p.position[j]).norm() - p.radius[i] - p.radius[j];
        const double ri = p.radius[i] + 0.5 * gap;
        const double rj = p.radius[j] + 0.5 * gap;
        sums.k_trans[i] += std::max(kn, kt);
        sums.k_trans[j] += std::max(kn, kt);
        sums.k_rot[i] += k_moment + kt * ri * ri;
        sums.k_rot[j] += k_moment + kt * rj * rj;
        if (!(q.damping_ratio > 0.0)) continue;
        // The bond's viscous coefficients (physics/bond/parallel_bond.hpp).
        const double b2 = 2.0 * q.damping_ratio;
        const double m_star = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
        const double i_star = p.inertia[i] * p.inertia[j] / (p.inertia[i] + p.inertia[j]);
        const double cn = b2 * std::sqrt(m_star * kn);
        const double ct = b2 * std::sqrt(m_star * kt);
        const double c_moment = b2 * std::max(std::sqrt(i_star * k_bend), std::sqrt(i_star * k_twist));
        sums.c_trans[i] += std::max(cn, ct);
        sums.c_trans[j] += std::max(cn, ct);
        sums.c_rot[i] += c_moment + ct * ri * ri;
        sums.c_rot[j] += c_moment + ct * rj * rj;
    }
}

double damped_step_factor(double zeta) { return zeta > 0.0 ? std::sqrt(1.0 + zeta * zeta) - zeta : 1.0; }

namespace {

/// sqrt(2 m / k) (sqrt(1 + zeta^2) - zeta) with zeta = c / sqrt(2 k m): the damped step of a Gershgorin row.
double damped_row_step(double m, double k, double c) {
    const double undamped = std::sqrt(2.0 * m / k);
    if (!(c > 0.0)) return undamped;
    return undamped * damped_step_factor(c / std::sqrt(2.0 * k * m));
}

}  // namespace

double largest_damping_ratio(const ParticleStore& p, const GershgorinSums& sums) {
    double zeta = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (sums.k_trans[i] > 0.0 && sums.c_trans[i] > 0.0)
            zeta = std::max(zeta, sums.c_trans[i] / std::sqrt(2.0 * sums.k_trans[i] * p.mass[i]));
        if (sums.k_rot[i] > 0.0 && sums.c_rot[i] > 0.0)
            zeta = std::max(zeta, sums.c_rot[i] / std::sqrt(2.0 * sums.k_rot[i] * p.inertia[i]));
    }
    return zeta;
}

BondStepLimits gershgorin_step_limits(const ParticleStore& p, const GershgorinSums& sums) {
    BondStepLimits out;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (sums.k_trans[i] > 0.0)
            out.translational =
                std::min(out.translational, damped_row_step(p.mass[i], sums.k_trans[i], sums.c_trans[i]));
        if (sums.k_rot[i] > 0.0)
            out.rotational =
                std::min(out.rotational, damped_row_step(p.inertia[i], sums.k_rot[i], sums.c_rot[i]));
    }
    return out;
}

BondStepLimits bond_time_step_limits(const ParticleStore& p, const BondStore& b) {
    GershgorinSums sums(p.size());
    add_bond_stiffness(p, b, sums);
    return gershgorin_step_limits(p, sums);
}

void add_bond_criteria(TimeStepReport& r, const ParticleStore& p, const BondStore& b, BondStepMethod method) {
    GershgorinSums sums(p.size());
    add_bond_stiffness(p, b, sums);
    const BondStepLimits l = gershgorin_step_limits(p, sums);
    const bool damped = std::any_of(b.params.begin(), b.params.end(),
                                    [](const BondParameters& q) { return q.damping_ratio > 0.0; });
    const char* factor = damped ? " x (sqrt(1 + zeta^2) - zeta), bond damping" : "";
    if (method == BondStepMethod::spectral) {
        const BondSpectrum s = bond_network_spectrum(p, b);
        if (!(s.omega_max_squared > 0.0)) {
            finalise(r);
            return;
        }
        double zeta = largest_damping_ratio(p, sums);
        for (std::size_t k = 0; k < b.size(); ++k)
            if (b.intact[k]) zeta = std::max(zeta, b.params[k].damping_ratio);
        const double f = damped_step_factor(zeta);
        r.bond_omega_squared = s.omega_max_squared / (f * f);
        char d[200];
        std::snprintf(d, sizeof d, "2 / omega_max%s, Lanczos, %d iterations%s; Gershgorin's rows: %.5g s",
                      damped ? " x (sqrt(1 + zeta^2) - zeta), the largest beta or row zeta" : "",
                      s.iterations, s.converged ? "" : " (not converged: the row-sum bound)",
                      std::min(l.translational, l.rotational));
        r.criteria.push_back({"bond_spectral", 2.0 / std::sqrt(r.bond_omega_squared), d});
        finalise(r);
        return;
    }
    if (std::isfinite(l.translational))
        r.criteria.push_back({"bond_translational", l.translational,
                              std::string("min sqrt(2 m / sum k)") + factor + ", Gershgorin"});
    if (std::isfinite(l.rotational))
        r.criteria.push_back({"bond_rotational", l.rotational,
                              std::string("min sqrt(2 I / sum k_rot)") + factor + ", Gershgorin"});
    finalise(r);
}

double choose_time_step(std::optional<double> requested, bool force, const TimeStepReport& report) {
    if (!requested) return report.stable;
    if (*requested > report.stable && !force) {
        char buf[256];
        std::snprintf(
            buf, sizeof buf,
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
