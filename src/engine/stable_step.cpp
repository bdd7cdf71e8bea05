#include "engine/stable_step.hpp"

#include "integrate/time_step.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace ob {

namespace {

/// Tangent stiffnesses of a Hertz-Mindlin contact at overlap delta (N/m).
struct HertzTangent {
    double normal = 0.0;
    double shear = 0.0;
};

HertzTangent hertz_tangent(const PairCoefficients& c, double effective_radius, double delta) {
    const double a = std::sqrt(effective_radius * delta);
    return {2.0 * c.effective_youngs * a, 8.0 * c.effective_shear * a};
}

}  // namespace

RunningStepLimits running_step_limits(const Simulation& sim) {
    const ParticleStore& p = sim.particles();
    const MaterialTable& mt = sim.materials();
    const std::size_t n = p.size();
    GershgorinSums sums(n);
    RunningStepLimits out;
    auto add_contact = [&](std::size_t i, const HertzTangent& k) {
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
        const HertzTangent kt =
            hertz_tangent(mt.pair(p.material[i], p.material[j]), ri * rj / (ri + rj), delta);
        add_contact(i, kt);
        add_contact(j, kt);
        out.deepest_overlap_ratio = std::max(out.deepest_overlap_ratio, delta / std::min(ri, rj));
    }
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t w = 0; w < sim.walls().size(); ++w) {
            const double delta = sim.wall_contact(w, i).overlap;
            if (!(delta > 0.0)) continue;
            add_contact(i,
                        hertz_tangent(mt.pair(p.material[i], sim.walls()[w].material), p.radius[i], delta));
            out.deepest_overlap_ratio = std::max(out.deepest_overlap_ratio, delta / p.radius[i]);
        }
        if (sim.hammer()) {
            const double delta = sim.hammer_contact(i).overlap;
            if (!(delta > 0.0)) continue;
            add_contact(i, hertz_tangent(mt.pair(p.material[i], sim.hammer()->material), p.radius[i], delta));
            out.deepest_overlap_ratio = std::max(out.deepest_overlap_ratio, delta / p.radius[i]);
        }
    }

    add_bond_stiffness(p, sim.bonds(), sums);
    const BondStepLimits l = gershgorin_step_limits(p, sums);
    out.translational = l.translational;
    out.rotational = l.rotational;
    return out;
}

}  // namespace ob
