#pragma once
// Specimen files (`orebreak specimen SPEC.toml`): [[materials]], [[particle_types]], [bonds] and
// [specimen] (docs/case_file.md, "Specimen files").
#include "io/bond_config.hpp"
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

}  // namespace ob
