#pragma once
// Specimen files (`orebreak specimen SPEC.toml`): [[materials]], [[particle_types]], [bonds] and
// [specimen] (docs/case_file.md, "Specimen files").
#include "io/bond_config.hpp"
#include "io/config_reader.hpp"
#include "physics/material.hpp"
#include "scenario/specimen.hpp"

#include <string>
#include <vector>

namespace ob {

struct SpecimenCase {
    std::string file;
    std::vector<Material> materials;
    std::vector<MaterialPairOverride> material_pairs;
    std::vector<BasicType> types;
    BondSpec bonds;
    SpecimenSpec specimen;
    std::vector<double> volume_fractions;  ///< when counts were derived from fractions
    std::optional<double> target_fill_fraction;
};

SpecimenCase load_specimen_case(const std::string& file, const std::vector<std::string>& overrides);
/// Validates an already parsed table (overrides applied); `overridden` names the keys given with --set.
SpecimenCase read_specimen_case(const toml::table& root, const std::string& file,
                                std::shared_ptr<const std::set<std::string>> overridden = nullptr);

/// Reads [[particle_types]], [bonds] and [specimen] of `root` into `c` (materials already read).
void read_specimen_parts(ConfigReader& root, const std::map<std::string, MaterialIndex>& names,
                         const std::string& file, SpecimenCase& c);

}  // namespace ob
