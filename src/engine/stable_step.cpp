#include "engine/stable_step.hpp"

#include "integrate/time_step.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace ob {

namespace {

/// The contacts' stiffness sums with the law's own tangent stiffness (ContactLawStiffness: a law without
/// one does not compile here, so no law runs with another's stiffness in its step check).
template <class Law>
void add_contact_stiffness(const Law& law, const Simulation& sim, GershgorinSums& sums,
                           RunningStepLimits& out) {
    static_assert(ContactLawStiffness<Law>, "a contact law needs tangent_stiffness() for the step check");
    const ParticleStore& p = sim.particles();
    const MaterialTable& mt = sim.materials();
    const std::size_t n = p.size();
    auto add_contact = [&](std::size_t i, const ContactStiffness& k) {
        sums.k_trans[i] += std::max(k.normal, k.shear);
        sums.k_rot[i] += k.shear * p.radius[i] * p.radius[i];
    };

    const VerletList& nl = sim.neighbors();
    const std::vector<double>& overlap = sim.pair_overlap();
    for (std::size_t k = 0; k < nl.size() && k < overlap.size(); ++k) {
        const double delta = overlap[k];
        if (!(delta > 0.0)) continue;
        const std::uint32_t i = nl.pair_i[k], j = nl.pair_j[k];
        const double ri = p.radius[i], rj = p.radius[j];
        const ContactStiffness kt =
            law.tangent_stiffness(mt.pair(p.material[i], p.material[j]), ri * rj / (ri + rj), delta);
        add_contact(i, kt);
        add_contact(j, kt);
        out.deepest_overlap_ratio = std::max(out.deepest_overlap_ratio, delta / std::min(ri, rj));
    }
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t w = 0; w < sim.walls().size(); ++w) {
            const double delta = sim.wall_contact(w, i).overlap;
            if (!(delta > 0.0)) continue;
            add_contact(i, law.tangent_stiffness(mt.pair(p.material[i], sim.walls()[w].material), p.radius[i],
                                                 delta));
            out.deepest_overlap_ratio = std::max(out.deepest_overlap_ratio, delta / p.radius[i]);
        }
        if (sim.hammer()) {
            const double delta = sim.hammer_contact(i).overlap;
            if (!(delta > 0.0)) continue;
            add_contact(
                i, law.tangent_stiffness(mt.pair(p.material[i], sim.hammer()->material), p.radius[i], delta));
            out.deepest_overlap_ratio = std::max(out.deepest_overlap_ratio, delta / p.radius[i]);
        }
    }
}

}  // namespace

double contact_duration(const ContactLaw& law, double effective_mass, double effective_radius,
                        const PairCoefficients& c, double impact_speed) {
    struct Duration {
        double m, r, v;
        const PairCoefficients& c;
        double operator()(const HertzMindlin&) const {
            return hertz_contact_duration(m, r, c.effective_youngs, v);
        }
        double operator()(const LinearSpring& l) const { return l.contact_duration(m); }
    };
    return std::visit(Duration{effective_mass, effective_radius, impact_speed, c}, law);
}

const char* contact_criterion_name(const ContactLaw& law) {
    struct Name {
        const char* operator()(const HertzMindlin&) const { return "hertz_contact"; }
        const char* operator()(const LinearSpring&) const { return "linear_contact"; }
    };
    return std::visit(Name{}, law);
}

std::string contact_criterion_detail(const ContactLaw& law, double steps_per_contact, double duration,
                                     double impact_speed) {
    struct Detail {
        double n, t_c, v;
        std::string operator()(const HertzMindlin&) const {
            char d[160];
            std::snprintf(d, sizeof d, "t_c / %.3g, t_c = %.4g s at %.4g m/s", n, t_c, v);
            return d;
        }
        std::string operator()(const LinearSpring& l) const {
            char d[160];
            std::snprintf(d, sizeof d, "t_c / %.3g, t_c = pi sqrt(m*/k_n) = %.4g s, k_n = %.4g N/m", n, t_c,
                          l.normal_stiffness);
            return d;
        }
    };
    return std::visit(Detail{steps_per_contact, duration, impact_speed}, law);
}

bool uses_rayleigh_criterion(const ContactLaw& law) {
    struct Rayleigh {
        bool operator()(const HertzMindlin&) const { return true; }
        bool operator()(const LinearSpring&) const { return false; }
    };
    return std::visit(Rayleigh{}, law);
}

double RunningStepLimits::limit(double bond_omega_squared) const {
    if (!(bond_omega_squared > 0.0)) return min();
    return std::max(min(), 2.0 / std::sqrt(bond_omega_squared + contact_omega_squared));
}

RunningStepLimits running_step_limits(const Simulation& sim) {
    const ParticleStore& p = sim.particles();
    GershgorinSums sums(p.size());
    RunningStepLimits out;
    std::visit([&](const auto& law) { add_contact_stiffness(law, sim, sums, out); }, sim.settings().contact);
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (sums.k_trans[i] > 0.0)
            out.contact_omega_squared =
                std::max(out.contact_omega_squared, 2.0 * sums.k_trans[i] / p.mass[i]);
        if (sums.k_rot[i] > 0.0)
            out.contact_omega_squared =
                std::max(out.contact_omega_squared, 2.0 * sums.k_rot[i] / p.inertia[i]);
    }

    add_bond_stiffness(p, sim.bonds(), sums);
    const BondStepLimits l = gershgorin_step_limits(p, sums);
    out.translational = l.translational;
    out.rotational = l.rotational;
    return out;
}

}  // namespace ob
