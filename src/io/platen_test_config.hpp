#pragma once
// Config of scenarios uniaxial_compression and brazilian: the specimen recipe ([[particle_types]], [bonds],
// [specimen], as for drop_weight) and the platens ([uniaxial_compression] or [brazilian]). See
// docs/case_file.md.
#include "io/config_reader.hpp"
#include "scenario/case_spec.hpp"

#include <map>
#include <string>

namespace ob {

/// Reads the specimen recipe and the table of `scenario` (uniaxial_compression or brazilian: the table is
/// named after it); the bond law and the bonded-contact policy go into `spec`.
PlatenCase read_platen_test(ConfigReader& root, const std::map<std::string, MaterialIndex>& materials,
                            const std::string& file, Scenario scenario, CaseSpec& spec);

/// The scenario's table of the resolved case (a platen case).
void insert_platen_test(toml::table& root, const CaseSpec& spec);

}  // namespace ob
