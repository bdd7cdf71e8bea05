#include "io/specimen_io.hpp"

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/config_names.hpp"
#include "io/csv.hpp"
#include "io/run_directory.hpp"
#include "io/vtk.hpp"

#include <fmt/format.h>

namespace ob {

std::string particles_csv(const ParticleStore& p, const std::vector<std::string>& names) {
    std::string out =
        "# orebreak specimen particles, format 1 (SI units)\nid,type,material,x_m,y_m,z_m,radius_m,mass_kg\n";
    for (std::size_t k = 0; k < p.size(); ++k)
        out += fmt::format("{},{},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", p.id[k], p.type[k],
                           names[p.material[k]], p.position[k].x(), p.position[k].y(), p.position[k].z(),
                           p.radius[k], p.mass[k]);
    return out;
}

std::string bonds_csv(const BondStore& b) {
    std::string out =
        "# orebreak specimen bonds, format 1 (SI units)\n"
        "id_a,id_b,radius_m,normal_stiffness_n_m3,shear_stiffness_n_m3,tensile_strength_pa,shear_strength_pa,"
        "damping_ratio\n";
    for (std::size_t k = 0; k < b.size(); ++k) {
        const BondParameters& q = b.params[k];
        out += fmt::format("{},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", b.id_a[k], b.id_b[k],
                           q.radius, q.normal_stiffness, q.shear_stiffness, q.tensile_strength,
                           q.shear_strength, q.damping_ratio);
    }
    return out;
}

nlohmann::json specimen_json(const Specimen& s, const SpecimenStats& st, const std::vector<BasicType>& types,
                             const std::vector<std::string>& names, double seconds) {
    nlohmann::json j;
    j["format"] = "orebreak specimen 1";
    j["shape"] = name_of(envelope_shape_names, s.envelope.shape);
    j["envelope_size_m"] = {s.envelope.size.x(), s.envelope.size.y(), s.envelope.size.z()};
    j["envelope_volume_m3"] = s.envelope.volume();
    if (s.envelope.polyhedron) {
        const RockPolyhedron& p = *s.envelope.polyhedron;
        j["polyhedron"] = {{"faces", p.faces},
                           {"elongation", p.elongation},
                           {"flatness", p.flatness},
                           {"semi_axes_m", {p.semi_axes.x(), p.semi_axes.y(), p.semi_axes.z()}},
                           {"sieve_size_m", p.sieve_size},
                           {"stable_facets", p.shape.stable_facets().size()}};
    }
    j["fill_fraction"] = st.solid_volume / s.envelope.volume();
    nlohmann::json counts = nlohmann::json::object();
    for (const auto& [d, c] : st.count_by_diameter) counts[fmt::format("{:g}", d * 1e3)] = c;
    j["count_by_diameter_mm"] = counts;
    j["particles"] = st.particles;
    j["mass_kg"] = st.mass;
    j["density_basis"] = s.density_basis;
    if (s.density_basis != "material") j["particle_density_kg_m3"] = s.particle_density;
    j["bulk_density_kg_m3"] = st.mass / s.envelope.volume();
    j["coordination_number"] = st.coordination_number;
    j["bonds_total"] = st.bonds;
    nlohmann::json by_pair = nlohmann::json::object();
    for (const auto& [k, c] : st.bonds_by_type_pair)
        by_pair[types[k.first].name + "-" + types[k.second].name] = c;
    j["bonds_by_pair"] = by_pair;
    j["flaws"] = {{"planes", s.flaw_planes}, {"bonds_weakened", s.flaw_bonds}};
    j["contacts"] = st.contacts;
    j["max_overlap_ratio"] = st.max_overlap_ratio;
    j["mean_overlap_ratio"] = st.mean_overlap_ratio;
    j["fabric_eigenvalues"] = {st.fabric_eigenvalues[0], st.fabric_eigenvalues[1], st.fabric_eigenvalues[2]};
    j["rotation_quaternion_wxyz"] = {s.rotation.w(), s.rotation.x(), s.rotation.y(), s.rotation.z()};
    nlohmann::json tj = nlohmann::json::array();
    for (const auto& t : types)
        tj.push_back({{"name", t.name}, {"diameter_mm", t.diameter * 1e3}, {"material", names[t.material]}});
    j["basic_types"] = tj;
    j["packing"] = {
        {"sweeps", s.packing.sweeps}, {"stages", s.packing.stages}, {"converged", s.packing.converged}};
    j["build_seconds"] = seconds;
    return j;
}

void write_specimen(const std::filesystem::path& dir, const Specimen& s, const SpecimenStats& st,
                    const std::vector<BasicType>& types, const std::vector<std::string>& names,
                    double seconds) {
    ensure_directory(dir);
    write_file_atomic(dir / "particles.csv", particles_csv(s.particles, names));
    write_file_atomic(dir / "bonds.csv", bonds_csv(s.bonds));
    write_file_atomic(dir / "specimen.vtu", particles_vtu(s.particles, &s.bonds));
    write_file_atomic(dir / "specimen.json", specimen_json(s, st, types, names, seconds).dump(2) + "\n");
}

LoadedSpecimen read_specimen(
    const std::filesystem::path& dir,
    const std::function<std::optional<MaterialIndex>(const std::string&)>& material_index) {
    // A directory whose build failed (or is still running) holds partial files: refuse it. Directories
    // written before status files existed have none and are read as they are.
    if (const auto status = read_run_status(dir); status && *status != "complete")
        throw InputError((dir / "status.json").string(), 0, "status",
                         "the specimen directory holds an unfinished build (status \"" + *status +
                             "\"); rebuild it with orebreak specimen");
    LoadedSpecimen out;
    const CsvTable pc = CsvTable::read((dir / "particles.csv").string());
    pc.require({"id", "type", "material", "x_m", "y_m", "z_m", "radius_m", "mass_kg"});
    for (std::size_t r = 0; r < pc.rows(); ++r) {
        const double id = pc.number(r, "id");
        if (id != static_cast<double>(out.particles.size()))
            throw InputError(pc.file(), pc.line(r), "id", "particle ids must be 0, 1, 2, ... in order");
        const auto m = material_index(pc.text(r, "material"));
        if (!m)
            throw InputError(pc.file(), pc.line(r), "material",
                             "unknown material \"" + pc.text(r, "material") + "\"");
        ParticleInit init;
        init.position = Vec3(pc.number(r, "x_m"), pc.number(r, "y_m"), pc.number(r, "z_m"));
        init.radius = pc.number(r, "radius_m");
        init.mass = pc.number(r, "mass_kg");
        if (!(init.radius > 0.0) || !(init.mass > 0.0))
            throw InputError(pc.file(), pc.line(r), "radius_m", "radius and mass must be positive");
        const double type = pc.number(r, "type");
        if (type < 0 || type > 65535 || type != std::floor(type))
            throw InputError(pc.file(), pc.line(r), "type", "expected a type index");
        init.type = static_cast<std::uint16_t>(type);
        init.material = *m;
        out.particles.add(init);
    }
    const CsvTable bc = CsvTable::read((dir / "bonds.csv").string());
    bc.require({"id_a", "id_b", "radius_m", "normal_stiffness_n_m3", "shear_stiffness_n_m3",
                "tensile_strength_pa", "shear_strength_pa", "damping_ratio"});
    for (std::size_t r = 0; r < bc.rows(); ++r) {
        const double a = bc.number(r, "id_a"), b = bc.number(r, "id_b");
        const double n = static_cast<double>(out.particles.size());
        if (a < 0 || b < 0 || a >= n || b >= n || a == b || a != std::floor(a) || b != std::floor(b))
            throw InputError(bc.file(), bc.line(r), "id_a", "bond ends must be two different particle ids");
        BondParameters q;
        q.radius = bc.number(r, "radius_m");
        q.normal_stiffness = bc.number(r, "normal_stiffness_n_m3");
        q.shear_stiffness = bc.number(r, "shear_stiffness_n_m3");
        q.tensile_strength = bc.number(r, "tensile_strength_pa");
        q.shear_strength = bc.number(r, "shear_strength_pa");
        q.damping_ratio = bc.number(r, "damping_ratio");
        for (double v :
             {q.radius, q.normal_stiffness, q.shear_stiffness, q.tensile_strength, q.shear_strength})
            if (!(v > 0.0)) throw InputError(bc.file(), bc.line(r), "", "bond parameters must be positive");
        out.bonds.add(static_cast<ParticleId>(a), static_cast<ParticleId>(b), q);
    }
    return out;
}

Specimen read_prebuilt_specimen(const std::filesystem::path& dir, const MaterialTable& materials) {
    LoadedSpecimen loaded = read_specimen(dir, [&](const std::string& name) { return materials.find(name); });
    Specimen s;
    s.particles = std::move(loaded.particles);
    s.bonds = std::move(loaded.bonds);
    return s;
}

}  // namespace ob
