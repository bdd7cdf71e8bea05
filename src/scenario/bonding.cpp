#include "scenario/bonding.hpp"

#include "neighbor/verlet_list.hpp"

#include <algorithm>
#include <tuple>

namespace ob {

const BondPairRule* BondFormationRules::find(std::uint16_t a, std::uint16_t b) const {
    for (const auto& r : pairs)
        if ((r.type_a == a && r.type_b == b) || (r.type_a == b && r.type_b == a)) return &r;
    return nullptr;
}

BondParameters bond_parameters(const BondPairRule& rule, double r_i, double r_j) {
    BondParameters p;
    const double length = r_i + r_j;
    p.normal_stiffness = rule.normal_modulus ? *rule.normal_modulus / length : rule.normal_stiffness;
    p.shear_stiffness = rule.shear_modulus ? *rule.shear_modulus / length : rule.shear_stiffness;
    p.tensile_strength = rule.tensile_strength;
    p.shear_strength = rule.shear_strength;
    p.radius = rule.bond_radius ? *rule.bond_radius : rule.bond_radius_factor * std::min(r_i, r_j);
    p.damping_ratio = rule.damping_ratio;
    return p;
}

BondStore form_bonds(const ParticleStore& p, const BondFormationRules& rules, int threads) {
    // The widest gap any rule can bond sets the search distance.
    double r_max = 0.0;
    for (double r : p.radius) r_max = std::max(r_max, r);
    double reach =
        std::max(0.0, 2.0 * ((rules.contact_radius_factor - 1.0) * r_max + rules.contact_radius_offset));
    for (const auto& r : rules.pairs)
        if (r.max_gap) reach = std::max(reach, *r.max_gap);
    VerletList search(NeighborSettings{std::max(reach, 1e-12), threads});
    search.build(p);

    std::vector<std::tuple<ParticleId, ParticleId, std::uint32_t, std::uint32_t>> chosen;
    for (std::size_t k = 0; k < search.size(); ++k) {
        const std::uint32_t i = search.pair_i[k];
        const std::uint32_t j = search.pair_j[k];
        const double dist = (p.position[i] - p.position[j]).norm();
        const BondPairRule* rule = rules.find(p.type[i], p.type[j]);
        double limit;
        if (rule && rule->max_gap) {
            limit = p.radius[i] + p.radius[j] + *rule->max_gap;
        } else {
            limit =
                rules.contact_radius_factor * (p.radius[i] + p.radius[j]) + 2.0 * rules.contact_radius_offset;
        }
        if (dist > limit) continue;
        if (!rule) {
            auto name = [&](std::uint16_t t) {
                return t < rules.type_names.size() ? rules.type_names[t] : "type " + std::to_string(t);
            };
            throw MissingBondRule(p.type[i], p.type[j],
                                  "no bond parameters for the particle pair " + name(p.type[i]) + " - " +
                                      name(p.type[j]) + " (particles " + std::to_string(p.id[i]) + " and " +
                                      std::to_string(p.id[j]) + " are within bonding distance)");
        }
        chosen.emplace_back(std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j]), i, j);
    }
    std::sort(chosen.begin(), chosen.end());
    BondStore bonds;
    for (const auto& [a, b, i, j] : chosen)
        bonds.add(a, b, bond_parameters(*rules.find(p.type[i], p.type[j]), p.radius[i], p.radius[j]));
    return bonds;
}

}  // namespace ob
