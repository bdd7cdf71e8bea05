#pragma once
// Case files: TOML -> CaseSpec (once, at the edge), and CaseSpec -> the resolved TOML that records
// every value a run used, derived ones included. See docs/case_file.md for the keys.
#include "integrate/time_step.hpp"
#include "io/config_reader.hpp"
#include "scenario/case_spec.hpp"

#include <toml++/toml.h>

#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace ob {

/// Reads a case file, applies "--set key=value" overrides, validates everything.
CaseSpec load_case(const std::string& file, const std::vector<std::string>& overrides);
/// The same for a case file's text held in memory (`file` names it and anchors its relative paths): a
/// resumed run rebuilds its case from the text its checkpoint holds.
CaseSpec load_case_text(const std::string& file, const std::string& text,
                        const std::vector<std::string>& overrides);
/// Validates an already parsed table (overrides applied) into a CaseSpec.
/// `overridden`: keys given with --set, so messages name them as such.
CaseSpec read_case(const toml::table& root, const std::string& file,
                   std::shared_ptr<const std::set<std::string>> overridden = nullptr);

/// Reads [[materials]] and [[material_pairs]] of `root`; fills `names`.
void read_materials(ConfigReader& root, std::vector<Material>& materials,
                    std::vector<MaterialPairOverride>& pairs, std::map<std::string, MaterialIndex>& names);

/// Reads the specimen recipe ([[particle_types]], [bonds] and [specimen]) of `root` (scenarios drop_weight,
/// uniaxial_compression and brazilian); the bond law and the bonded-contact policy go into `spec`.
SpecimenRecipe read_specimen_recipe(ConfigReader& root, const std::map<std::string, MaterialIndex>& names,
                                    const std::string& file, CaseSpec& spec);

/// Every value used by the run, including the chosen step and the criteria behind it.
toml::table resolved_case_table(const CaseSpec& spec, const TimeStepReport& report, double dt);

}  // namespace ob
