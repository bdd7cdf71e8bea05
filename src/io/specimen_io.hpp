#pragma once
// The specimen directory format (docs/specimen_format.md):
//   particles.csv   id,type,material,x_m,y_m,z_m,radius_m,mass_kg    (full precision)
//   bonds.csv       id_a,id_b,radius_m,normal_stiffness_n_m3,shear_stiffness_n_m3,tensile_strength_pa,
//                   shear_strength_pa,damping_ratio
//   specimen.json   metadata and statistics; specimen.vtu for ParaView.
// Reading it back gives the same particles and bonds bit for bit.
#include "analysis/specimen_stats.hpp"
#include "scenario/bonding.hpp"
#include "scenario/specimen.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace ob {

std::string particles_csv(const ParticleStore& p, const std::vector<std::string>& material_names);
std::string bonds_csv(const BondStore& b);

nlohmann::json specimen_json(const Specimen& s, const SpecimenStats& stats,
                             const std::vector<BasicType>& types,
                             const std::vector<std::string>& material_names, double build_seconds);

/// Writes particles.csv, bonds.csv, specimen.json and specimen.vtu into dir (atomically, file by file).
void write_specimen(const std::filesystem::path& dir, const Specimen& s, const SpecimenStats& stats,
                    const std::vector<BasicType>& types, const std::vector<std::string>& material_names,
                    double build_seconds);

struct LoadedSpecimen {
    ParticleStore particles;
    BondStore bonds;
};

/// Reads particles.csv and bonds.csv from dir (InputError if its status.json says the build is not complete);
/// material names are resolved with `material_index` (InputError naming the file and line for unknown names
/// or malformed rows).
LoadedSpecimen read_specimen(
    const std::filesystem::path& dir,
    const std::function<std::optional<MaterialIndex>(const std::string&)>& material_index);

/// read_specimen's particles and bonds as the Specimen a drop weight test lays on the anvil (materials
/// resolved by name in `materials`).
Specimen read_prebuilt_specimen(const std::filesystem::path& dir, const MaterialTable& materials);

}  // namespace ob
