#pragma once
// Config for basic particle types and parallel bonds:
//   [[particle_types]]  name, diameter_mm, material
//   [bonds]             table_csv (+ group), contact_radius_offset_mm / contact_radius_factor,
//                       bond_radius_factor, damping_ratio, bonded_contact, law, stiffness_scale,
//                       strength_scale, strength_distribution (+ weibull_modulus | strength_cov),
//                       flaw_count_mean (+ flaw_strength_factor),
//                       [[bonds.pairs]] inline rules, [bonds.all_pairs] one rule for every pair the table and
//                       inline rules leave
// See docs/case_file.md. Table 3 of the seed paper is read from its CSV (shared/data).
#include "io/config_reader.hpp"
#include "physics/material.hpp"
#include "scenario/bonding.hpp"
#include "engine/simulation.hpp"

#include <map>
#include <string>
#include <vector>

namespace ob {

std::vector<BasicType> read_particle_types(ConfigReader& root,
                                           const std::map<std::string, MaterialIndex>& materials);

struct BondSpec {
    BondFormationRules rules;
    BondedContact bonded_contact = BondedContact::additive;
    BondLaw law = ParallelBond{};  ///< `law`
    std::string table_csv;         ///< resolved path, empty if none
    int group = 0;
};

/// Reads the parameter keys of one bond rule (everything of a [[bonds.pairs]] entry except `types` and
/// `max_gap_mm`; all of [bonds.all_pairs] and [import.bond]): stiffness or modulus, the shear one possibly
/// as a ratio to the normal one, strengths in Pa or MPa, the shear one possibly as a ratio to the tensile
/// one, bond radius, damping. Each quantity takes exactly one of its keys; the rule holds SI values only.
/// The caller calls finish().
BondPairRule read_bond_rule_values(ConfigReader& rule, double default_damping,
                                   std::optional<double> radius_factor);

/// The inverse of read_bond_rule_values for config.resolved.toml: a rule's values under their SI keys
/// (the modulus or the stiffness, whichever the rule holds; the bond radius or its factor).
toml::table bond_rule_table(const BondPairRule& rule);

/// The `bonded_contact` key of `table` ([bonds] or [import.bond]): what a bonded pair's contact does
/// (BondedContact), "additive" when absent.
BondedContact read_bonded_contact(ConfigReader& table);

/// The `law` key of `table` ([bonds] or [import.bond]): the bond law, "parallel_bond" (the only one) when
/// absent; another name is refused with the valid ones listed (io/config_names.hpp).
BondLaw read_bond_law(ConfigReader& table);

/// Reads [bonds]; relative CSV paths are resolved against `base_dir` (the case file's directory).
/// Precedence per type pair: an inline [[bonds.pairs]] rule, then the table's row, then [bonds.all_pairs];
/// the scale factors then multiply every rule. Every pair of types must have parameters; a missing pair
/// is an InputError naming it.
BondSpec read_bond_section(ConfigReader bonds, const std::vector<BasicType>& types,
                           const std::string& base_dir);

}  // namespace ob
