#pragma once
// Config of an imported specimen ([import]: a sphere text file, an optional bond list, the bond
// parameters) and of scenario wall_press ([wall_press]). See docs/case_file.md.
#include "io/config_reader.hpp"
#include "scenario/case_spec.hpp"

#include <map>
#include <string>

namespace ob {

/// Reads [import], [[particle_types]], [bonds] or [import.bond], and [wall_press], reading the text files
/// (relative paths are relative to the case file); the bond law and the bonded-contact policy go into `spec`.
WallPressCase read_wall_press(ConfigReader& root, const std::map<std::string, MaterialIndex>& materials,
                              const std::string& file, CaseSpec& spec);

/// The [import] and [wall_press] tables of the resolved case (a wall_press case; absolute paths).
void insert_wall_press(toml::table& root, const CaseSpec& spec);

}  // namespace ob
