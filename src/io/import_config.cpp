#include "io/import_config.hpp"

#include "io/bond_config.hpp"
#include "io/config_names.hpp"
#include "io/sphere_text.hpp"

#include <cmath>
#include <filesystem>

namespace ob {

namespace {

std::string mm(double metres) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", metres * 1e3);
    return b;
}

/// The type whose diameter matches 2r to a relative 1e-6; an InputError naming the line otherwise.
std::uint16_t match_type(const SphereLine& s, const std::vector<BasicType>& types, const std::string& file) {
    for (std::size_t t = 0; t < types.size(); ++t)
        if (std::abs(2.0 * s.radius - types[t].diameter) <= 1e-6 * types[t].diameter)
            return static_cast<std::uint16_t>(t);
    std::string list;
    for (const auto& t : types) list += (list.empty() ? "" : ", ") + t.name + " (" + mm(t.diameter) + " mm)";
    throw InputError(file, s.line, "",
                     "sphere of diameter " + mm(2.0 * s.radius) +
                         " mm matches no [[particle_types]] diameter; defined: " + list);
}

/// The types: the case's [[particle_types]] (spheres matched by diameter), or one type of `material`.
void read_import_types(ConfigReader& r, ConfigReader& in, const std::map<std::string, MaterialIndex>& names,
                       ImportSpec& im) {
    ImportedSpecimen& sp = im.specimen;
    sp.types = read_particle_types(r, names);
    const bool by_type = !sp.types.empty();
    if (by_type && in.has("material"))
        in.fail("material",
                "with [[particle_types]] each sphere takes its type's material (matched by diameter); "
                "remove import.material or the particle types");
    if (!by_type) {
        const std::string m = in.string("material");
        auto it = names.find(m);
        if (it == names.end()) in.fail("material", "unknown material \"" + m + "\"");
        sp.types.push_back(BasicType{"imported", 0.0, it->second});
        im.material = it->second;
    }
}

/// The bond parameters: [bonds] rules by the types' size pairs, or one inline rule [import.bond].
void read_import_bonds(ConfigReader& r, ConfigReader& in, const std::string& file, ImportSpec& im,
                       CaseSpec& spec) {
    ImportedSpecimen& sp = im.specimen;
    const bool by_type = !im.material.has_value();
    const bool has_inline = in.has("bond");
    const bool has_section = r.has("bonds");
    if (has_inline && has_section)
        in.fail("bond", "give the bond parameters either as [import.bond] or as [bonds] rules, not both");
    if (im.bonds_txt.empty() && (has_inline || has_section))
        in.fail(has_inline ? "bond" : "bonds_txt",
                "bond parameters are given but no import.bonds_txt lists the bonds");
    if (!im.bonds_txt.empty() && !has_inline && !has_section)
        in.fail("bonds_txt",
                "the listed bonds need parameters: an [import.bond] table or [bonds] rules with "
                "[[particle_types]]");
    if (has_inline) {
        ConfigReader b = in.table("bond");
        BondPairRule rule = read_bond_rule_values(b, 0.0, std::nullopt);
        spec.bonded_contact = read_bonded_contact(b);
        spec.bond_law = read_bond_law(b);
        b.finish();
        if (by_type) {
            for (std::uint16_t a = 0; a < sp.types.size(); ++a)
                for (std::uint16_t c = a; c < sp.types.size(); ++c) {
                    BondPairRule x = rule;
                    x.type_a = a;
                    x.type_b = c;
                    sp.rules.pairs.push_back(x);
                }
        } else {
            sp.rules.pairs.push_back(rule);
        }
        for (const auto& t : sp.types) sp.rules.type_names.push_back(t.name);
        im.inline_rule = true;
    } else if (has_section) {
        if (!by_type)
            r.fail("bonds",
                   "[bonds] rules are matched by particle type: define [[particle_types]] (or use "
                   "a single [import.bond] rule)");
        ConfigReader b = r.table("bonds");
        for (const char* k : {"contact_radius_offset_mm", "contact_radius_factor"})
            if (b.has(k))
                b.fail(k, "not used by an imported specimen: import.bonds_txt lists the bonded pairs");
        for (const char* k : {"strength_distribution", "weibull_modulus", "strength_cov", "flaw_count_mean",
                              "flaw_strength_factor"})
            if (b.has(k)) b.fail(k, "not used by an imported specimen: its bonds are not built from a seed");
        for (ConfigReader pr : b.tables("pairs"))
            if (pr.has("max_gap_mm"))
                pr.fail("max_gap_mm",
                        "not used by an imported specimen: import.bonds_txt lists the bonded pairs");
        const std::string base = std::filesystem::path(file).parent_path().string();
        BondSpec bs = read_bond_section(r.table("bonds"), sp.types, base.empty() ? "." : base);
        sp.rules = bs.rules;
        spec.bonded_contact = bs.bonded_contact;
        spec.bond_law = bs.law;
    }
}

/// The moving top plane and the fixed bottom one; no sphere centre may lie beyond either.
void read_press_planes(ConfigReader& r, const std::map<std::string, MaterialIndex>& names,
                       const std::vector<SphereLine>& spheres, WallPressSpec& ws) {
    ConfigReader w = r.table("wall_press");
    const std::string wm = w.string("wall_material");
    auto it = names.find(wm);
    if (it == names.end()) w.fail("wall_material", "unknown material \"" + wm + "\"");
    ws.wall_material = it->second;
    ws.bottom_z = w.number_or("bottom_z_m", 0.0);
    ws.top_z = w.optional_number("top_z_m");
    ws.top_speed = w.number("top_speed_m_s", Range::non_negative());
    ws.steps = static_cast<std::uint64_t>(w.integer("steps", 1, 1000000000));
    // Spheres may start touching or slightly overlapping a plane (a deposited packing rests on it), but no
    // centre may lie beyond one.
    double lowest = std::numeric_limits<double>::infinity();
    double highest = -lowest;
    for (const SphereLine& s : spheres) {
        lowest = std::min(lowest, s.position.z());
        highest = std::max(highest, s.position.z());
    }
    if (!(lowest > ws.bottom_z))
        w.fail("bottom_z_m", "the bottom plane is above a sphere centre (lowest centre at z = " +
                                 std::to_string(lowest) + " m)");
    if (ws.top_z && !(highest < *ws.top_z))
        w.fail("top_z_m", "the top plane is below a sphere centre (highest centre at z = " +
                              std::to_string(highest) + " m)");
    w.finish();
}

}  // namespace

WallPressCase read_wall_press(ConfigReader& r, const std::map<std::string, MaterialIndex>& names,
                              const std::string& file, CaseSpec& spec) {
    WallPressCase wp;
    ImportSpec& im = wp.import;
    ImportedSpecimen& sp = im.specimen;
    ConfigReader in = r.table("import");
    im.spheres_txt = resolve_relative_to(file, in.string("spheres_txt"));
    if (in.has("bonds_txt")) im.bonds_txt = resolve_relative_to(file, in.string("bonds_txt"));
    read_import_types(r, in, names, im);
    read_import_bonds(r, in, file, im, spec);
    in.finish();

    // The files.
    const bool by_type = !im.material.has_value();
    const std::vector<SphereLine> spheres = read_sphere_text(im.spheres_txt);
    sp.spheres.reserve(spheres.size());
    for (const SphereLine& s : spheres)
        sp.spheres.push_back(ImportedSphere{
            s.position, s.radius, by_type ? match_type(s, sp.types, im.spheres_txt) : std::uint16_t{0}});
    if (!im.bonds_txt.empty())
        for (const BondLine& b : read_bond_text(im.bonds_txt, spheres.size()))
            sp.bonds.emplace_back(b.i, b.j);
    read_press_planes(r, names, spheres, wp.wall_press);
    return wp;
}

void insert_wall_press(toml::table& root, const CaseSpec& spec) {
    const WallPressCase& wp = std::get<WallPressCase>(spec.scenario);
    const ImportSpec& im = wp.import;
    auto abs = [](const std::string& p) { return std::filesystem::absolute(p).lexically_normal().string(); };
    toml::table t{{"spheres_txt", abs(im.spheres_txt)}};
    if (!im.bonds_txt.empty()) t.insert("bonds_txt", abs(im.bonds_txt));
    if (im.material) t.insert("material", spec.materials[*im.material].name);
    const std::string_view policy = name_of(bonded_contact_names, spec.bonded_contact);
    if (!im.bonds_txt.empty()) {
        const auto& rules = im.specimen.rules.pairs;
        if (im.inline_rule && !rules.empty()) {
            toml::table b = bond_rule_table(rules.front());
            b.insert("bonded_contact", policy);
            b.insert("law", name_of(bond_law_names, kind_of(spec.bond_law)));
            t.insert("bond", std::move(b));
        } else {
            toml::table b{{"bonded_contact", policy},
                          {"law", name_of(bond_law_names, kind_of(spec.bond_law))}};
            toml::array pairs;
            for (const BondPairRule& r : rules) {
                toml::table e = bond_rule_table(r);
                e.insert("types",
                         toml::array{im.specimen.types[r.type_a].name, im.specimen.types[r.type_b].name});
                pairs.push_back(std::move(e));
            }
            b.insert("pairs", std::move(pairs));
            root.insert("bonds", std::move(b));
        }
    }
    if (!im.material) {
        toml::array types;
        for (const BasicType& bt : im.specimen.types)
            types.push_back(toml::table{{"name", bt.name},
                                        {"diameter_mm", bt.diameter * 1e3},
                                        {"material", spec.materials[bt.material].name}});
        root.insert("particle_types", std::move(types));
    }
    root.insert("import", std::move(t));
    const WallPressSpec& w = wp.wall_press;
    toml::table wt{{"wall_material", spec.materials[w.wall_material].name},
                   {"bottom_z_m", w.bottom_z},
                   {"top_speed_m_s", w.top_speed},
                   {"steps", static_cast<std::int64_t>(w.steps)}};
    if (w.top_z) wt.insert("top_z_m", *w.top_z);
    root.insert("wall_press", std::move(wt));
}

}  // namespace ob
