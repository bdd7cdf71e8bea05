#pragma once
// Materials and the per-pair interaction parameters derived from them (mixing rules).
//
// Effective properties for two bodies in contact (EDEM / MUSEN Hertz-Mindlin, models.md §2):
//   1/E* = (1 - v_i^2)/E_i + (1 - v_j^2)/E_j
//   1/G* = (2 - v_i)/G_i + (2 - v_j)/G_j,   G = E / (2 (1 + v))
// A rigid material contributes nothing to these sums (E = infinity), which gives the analytic rigid
// wall of Chung & Ooi (2011): E* = E/(1 - v^2), G* = G/(2 - v).
//
// Restitution e, sliding friction mu and rolling friction mu_r of a pair: an explicit pair override if
// given; else, if one partner is rigid and leaves the value unset, the other partner's value; else the
// arithmetic mean of the two materials' values (documented in docs/models/hertz_mindlin.md).
// Limiting contact pressure p_y of a pair: the smaller of the partners' values that are set (> 0), the one
// that yields first; 0 (Hertz) when neither sets one.
#include "core/types.hpp"
#include "physics/particle_crushing.hpp"
#include "physics/contact/normal_damping.hpp"

#include <optional>
#include <string>
#include <vector>

namespace ob {

struct Material {
    std::string name;
    double density = 0.0;                    ///< kg/m^3
    double youngs_modulus = 0.0;             ///< Pa (ignored when rigid)
    double poisson_ratio = 0.25;             ///< dimensionless, in (-1, 0.5)
    bool rigid = false;                      ///< infinitely stiff (walls, analytic rigid bodies)
    std::optional<double> restitution;       ///< coefficient of restitution, (0, 1]
    std::optional<double> friction;          ///< sliding friction coefficient mu_s >= 0
    std::optional<double> rolling_friction;  ///< rolling friction coefficient mu_r >= 0
    /// Limiting contact pressure p_y of the elastic-perfectly plastic normal contact (Pa); 0: Hertz
    /// (elastic).
    double contact_yield_pressure = 0.0;
    /// Crushable basic particles of this material (physics/particle_crushing.hpp); none: unbreakable.
    std::optional<ParticleCrushing> crushing;

    double shear_modulus() const { return youngs_modulus / (2.0 * (1.0 + poisson_ratio)); }
};

/// Optional per-pair overrides of the interaction coefficients.
struct MaterialPairOverride {
    MaterialIndex a = 0;
    MaterialIndex b = 0;
    std::optional<double> restitution;
    std::optional<double> friction;
    std::optional<double> rolling_friction;
};

/// Interaction coefficients of one material pair, precomputed once.
struct PairCoefficients {
    double effective_youngs = 0.0;  ///< E* (Pa); infinite if both rigid
    double effective_shear = 0.0;   ///< G* (Pa)
    double restitution = 1.0;       ///< e
    double damping_ratio = 0.0;     ///< |beta| of the Hertz damping, mapped from e (normal_damping.hpp)
    /// -ln e / sqrt(ln^2 e + pi^2): the damping ratio of a linear spring-dashpot whose restitution is e
    /// (the linear_spring law's; 0 for e = 1)
    double linear_damping_ratio = 0.0;
    double friction = 0.0;          ///< mu_s
    double rolling_friction = 0.0;  ///< mu_r
    double yield_pressure = 0.0;    ///< p_y (Pa) of the elastic-plastic normal contact; 0: Hertz
};

/// Square table of PairCoefficients for all material pairs.
class MaterialTable {
public:
    MaterialTable() = default;
    /// Throws std::invalid_argument naming the pair if a coefficient cannot be determined.
    MaterialTable(std::vector<Material> materials, const std::vector<MaterialPairOverride>& overrides,
                  NormalDamping damping);

    const Material& material(MaterialIndex m) const { return m_materials[m]; }
    std::size_t size() const { return m_materials.size(); }
    const PairCoefficients& pair(MaterialIndex a, MaterialIndex b) const { return m_pairs[a * m_n + b]; }
    NormalDamping damping() const { return m_damping; }
    std::optional<MaterialIndex> find(const std::string& name) const;

private:
    std::vector<Material> m_materials;
    std::vector<PairCoefficients> m_pairs;
    std::size_t m_n = 0;
    NormalDamping m_damping = NormalDamping::no_tension;
};

/// -ln e / sqrt(ln^2 e + pi^2): the damping ratio that the EDEM Hertz-Mindlin form maps from e.
double damping_ratio_from_restitution(double restitution);

}  // namespace ob
