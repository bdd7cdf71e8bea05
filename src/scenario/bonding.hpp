#pragma once
// Bond formation: which neighbours get a parallel bond, and with which parameters.
//
// Two particles are bonded when their centres are within the sum of their contact radii,
//     |x_i - x_j| <= rc_i + rc_j,   rc = contact_radius_factor * r + contact_radius_offset,
// (EDEM's "contact radius", larger than the physical radius), or, for a pair rule with max_gap set,
// when their surface gap is at most max_gap. Parameters come from the rule of the two particles'
// basic types (ParticleStore::type), symmetric in the pair. The bond radius is the rule's absolute
// radius, or bond_radius_factor times the smaller particle radius. Stiffness is per unit area, or from a
// bond modulus as S = E_b / L with L = r_i + r_j (so parameter sets of modulus-based codes carry over).
#include "physics/bond/parallel_bond.hpp"
#include "state/bond_store.hpp"
#include "state/particle_store.hpp"

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ob {

/// A basic particle type: one of the few sizes the ore model is built from.
struct BasicType {
    std::string name;
    double diameter = 0.0;  ///< m
    MaterialIndex material = 0;
};

struct BondPairRule {
    std::uint16_t type_a = 0;
    std::uint16_t type_b = 0;
    double normal_stiffness = 0.0;         ///< S_n (N/m^3); used when normal_modulus is unset
    double shear_stiffness = 0.0;          ///< S_t (N/m^3); used when shear_modulus is unset
    std::optional<double> normal_modulus;  ///< E_b (Pa): S_n = E_b / (r_i + r_j)
    std::optional<double> shear_modulus;   ///< G_b (Pa): S_t = G_b / (r_i + r_j)
    double tensile_strength = 0.0;         ///< sigma_c (Pa)
    double shear_strength = 0.0;           ///< tau_c (Pa)
    std::optional<double> bond_radius;     ///< R_B (m), absolute
    double bond_radius_factor = 1.0;       ///< R_B = factor * min(r_i, r_j) when bond_radius is unset
    std::optional<double> max_gap;         ///< m; replaces the contact-radius rule for this pair
    double damping_ratio = 0.0;            ///< bond damping, fraction of critical
};

/// Multiplies a rule's stiffness (S_n, S_t or the moduli) and strengths (sigma_c, tau_c) by the factors.
inline void scale_bond_rule(BondPairRule& r, double stiffness_scale, double strength_scale) {
    r.normal_stiffness *= stiffness_scale;
    r.shear_stiffness *= stiffness_scale;
    if (r.normal_modulus) *r.normal_modulus *= stiffness_scale;
    if (r.shear_modulus) *r.shear_modulus *= stiffness_scale;
    r.tensile_strength *= strength_scale;
    r.shear_strength *= strength_scale;
}

/// Per-bond strength scatter (heterogeneity): each bond's sigma_c and tau_c are multiplied by one factor f
/// with E[f] = 1, drawn per bond in bond order from a stream of the specimen seed
/// (scenario/heterogeneity.hpp; docs/models/parallel_bond.md, "Setting bonds like rock").
struct StrengthScatter {
    enum class Distribution { none, weibull, lognormal };
    Distribution distribution = Distribution::none;  ///< none: the rules' strengths as they are
    double weibull_modulus = 0.0;                    ///< Weibull shape m (dimensionless), with weibull
    double cov = 0.0;                                ///< coefficient of variation of f, with lognormal
};

/// Pre-existing flaws (joints, veins, microcrack sets): planes through the specimen whose crossing bonds
/// are weaker. Their number is Poisson with mean `mean_count` per specimen, each through the centre of a
/// particle drawn uniformly and with a normal uniform on the sphere, from streams of the specimen seed
/// (scenario/heterogeneity.hpp; docs/models/parallel_bond.md, "Flaw planes").
struct BondFlaws {
    double mean_count = 0.0;       ///< Poisson mean of the planes per specimen; 0: none (no draw)
    double strength_factor = 1.0;  ///< sigma_c and tau_c of a bond crossing a plane x this, in (0, 1]
};

struct BondFormationRules {
    std::vector<BondPairRule> pairs;
    StrengthScatter strength_scatter;    ///< applied by build_specimen after form_bonds
    BondFlaws flaws;                     ///< applied by build_specimen after the scatter
    double contact_radius_factor = 1.0;  ///< rc = factor * r + offset
    double contact_radius_offset = 0.0;  ///< m
    /// Names of the basic types, for messages (index = type).
    std::vector<std::string> type_names;

    const BondPairRule* find(std::uint16_t a, std::uint16_t b) const;
};

/// A bondable pair whose types have no rule.
class MissingBondRule : public std::runtime_error {
public:
    MissingBondRule(std::uint16_t a, std::uint16_t b, const std::string& message)
        : std::runtime_error(message), type_a(a), type_b(b) {}
    std::uint16_t type_a, type_b;
};

/// Parameters of the bond between particles i and j (storage indices) under `rule`.
BondParameters bond_parameters(const BondPairRule& rule, double r_i, double r_j);

/// Bonds every qualifying pair of `p`, in ascending (id_a, id_b) order. Throws MissingBondRule.
BondStore form_bonds(const ParticleStore& p, const BondFormationRules& rules, int threads = 1);

}  // namespace ob
