#include "io/bond_config.hpp"

#include "io/csv.hpp"

#include <cmath>
#include <filesystem>

namespace ob {

std::vector<BasicType> read_particle_types(ConfigReader& root,
                                                  const std::map<std::string, MaterialIndex>& materials) {
    std::vector<BasicType> out;
    for (ConfigReader t : root.tables("particle_types")) {
        BasicType s;
        s.name = t.string("name");
        for (const auto& o : out)
            if (o.name == s.name) t.fail("name", "particle type \"" + s.name + "\" is defined twice");
        s.diameter = t.number("diameter_mm", Range::positive()) * 1e-3;
        const std::string m = t.string("material");
        auto it = materials.find(m);
        if (it == materials.end()) t.fail("material", "unknown material \"" + m + "\"");
        s.material = it->second;
        t.finish();
        out.push_back(s);
    }
    return out;
}

namespace {

std::uint16_t type_index(ConfigReader& r, std::string_view key, const std::string& name,
                         const std::vector<BasicType>& types) {
    for (std::size_t k = 0; k < types.size(); ++k)
        if (types[k].name == name) return static_cast<std::uint16_t>(k);
    std::string list;
    for (const auto& t : types) list += (list.empty() ? "" : ", ") + ("\"" + t.name + "\"");
    r.fail(key, "unknown particle type \"" + name + "\"; defined types: " + list);
}

void put_rule(std::vector<BondPairRule>& rules, const BondPairRule& r) {
    for (auto& e : rules)
        if ((e.type_a == r.type_a && e.type_b == r.type_b) || (e.type_a == r.type_b && e.type_b == r.type_a)) {
            e = r;
            return;
        }
    rules.push_back(r);
}

}  // namespace

BondPairRule read_bond_rule_values(ConfigReader& pr, double default_damping, std::optional<double> radius_factor) {
    BondPairRule r;
    if (pr.has("normal_modulus_pa") == pr.has("normal_stiffness_n_m3"))
        pr.fail("normal_stiffness_n_m3", "give exactly one of normal_stiffness_n_m3 and normal_modulus_pa");
    if (pr.has("shear_modulus_pa") == pr.has("shear_stiffness_n_m3"))
        pr.fail("shear_stiffness_n_m3", "give exactly one of shear_stiffness_n_m3 and shear_modulus_pa");
    r.normal_stiffness = pr.number_or("normal_stiffness_n_m3", 0.0, Range::positive());
    r.shear_stiffness = pr.number_or("shear_stiffness_n_m3", 0.0, Range::positive());
    r.normal_modulus = pr.optional_number("normal_modulus_pa", Range::positive());
    r.shear_modulus = pr.optional_number("shear_modulus_pa", Range::positive());
    r.tensile_strength = pr.number("tensile_strength_pa", Range::positive());
    r.shear_strength = pr.number("shear_strength_pa", Range::positive());
    if (pr.has("bond_radius_mm") && pr.has("bond_radius_factor"))
        pr.fail("bond_radius_factor", "give bond_radius_mm or bond_radius_factor, not both");
    if (auto mm = pr.optional_number("bond_radius_mm", Range::positive())) r.bond_radius = *mm * 1e-3;
    r.bond_radius_factor =
        pr.number_or("bond_radius_factor", radius_factor.value_or(1.0), Range::open_closed(0.0, 1.0));
    r.damping_ratio = pr.number_or("damping_ratio", default_damping, Range::closed(0.0, 10.0));
    return r;
}

BondSpec read_bond_section(ConfigReader b, const std::vector<BasicType>& types, const std::string& base_dir) {
    BondSpec spec;
    BondFormationRules& rules = spec.rules;
    for (const auto& t : types) rules.type_names.push_back(t.name);
    if (types.empty()) b.fail("pairs", "bonds need [[particle_types]] to match their size pairs");

    const double default_damping = b.number_or("damping_ratio", 0.0, Range::closed(0.0, 10.0));
    const std::string policy = b.choice_or("bonded_contact", {"additive", "bond_only"}, "additive");
    spec.bonded_contact = policy == "additive" ? BondedContact::additive : BondedContact::bond_only;
    if (b.has("contact_radius_offset_mm") && b.has("contact_radius_factor"))
        b.fail("contact_radius_factor", "give contact_radius_offset_mm or contact_radius_factor, not both");
    rules.contact_radius_offset = b.number_or("contact_radius_offset_mm", 0.0, Range::non_negative()) * 1e-3;
    rules.contact_radius_factor = b.number_or("contact_radius_factor", 1.0, Range::closed(1.0, 10.0));
    const std::optional<double> radius_factor = b.optional_number("bond_radius_factor", Range::open_closed(0.0, 1.0));

    // Table 3 CSV: d_a_mm, d_b_mm, kn_g<G>, kt_g<G>, sigma_c_pa, tau_c_pa, r0_mm; rows matched to types
    // by diameter (to 1e-6 mm).
    if (b.has("table_csv")) {
        const std::filesystem::path p = b.string("table_csv");
        spec.table_csv = p.is_absolute() ? p.string() : (std::filesystem::path(base_dir) / p).lexically_normal().string();
        if (!is_existing_file(spec.table_csv)) b.fail("table_csv", "no such file: " + spec.table_csv);
        spec.group = static_cast<int>(b.integer("group", 1, 99));
        const std::string kn = "kn_g" + std::to_string(spec.group);
        const std::string kt = "kt_g" + std::to_string(spec.group);
        CsvTable csv = CsvTable::read(spec.table_csv);
        if (!csv.has_column(kn)) b.fail("group", "the table has no column " + kn + " for group " + std::to_string(spec.group));
        csv.require({"d_a_mm", "d_b_mm", kt, "sigma_c_pa", "tau_c_pa", "r0_mm"});
        for (std::size_t row = 0; row < csv.rows(); ++row) {
            const double da = csv.number(row, "d_a_mm"), db = csv.number(row, "d_b_mm");
            for (std::size_t ta = 0; ta < types.size(); ++ta)
                for (std::size_t tb = ta; tb < types.size(); ++tb) {
                    auto is = [](double d_m, double d_mm) { return std::abs(d_m * 1e3 - d_mm) < 1e-6; };
                    const bool match = (is(types[ta].diameter, da) && is(types[tb].diameter, db)) ||
                                       (is(types[ta].diameter, db) && is(types[tb].diameter, da));
                    if (!match) continue;
                    BondPairRule r;
                    r.type_a = static_cast<std::uint16_t>(ta);
                    r.type_b = static_cast<std::uint16_t>(tb);
                    r.normal_stiffness = csv.number(row, kn);
                    r.shear_stiffness = csv.number(row, kt);
                    r.tensile_strength = csv.number(row, "sigma_c_pa");
                    r.shear_strength = csv.number(row, "tau_c_pa");
                    if (radius_factor) r.bond_radius_factor = *radius_factor;
                    else r.bond_radius = csv.number(row, "r0_mm") * 1e-3;
                    r.damping_ratio = default_damping;
                    for (double v : {r.normal_stiffness, r.shear_stiffness, r.tensile_strength, r.shear_strength})
                        if (!(v > 0.0))
                            throw InputError(spec.table_csv, csv.line(row), "", "stiffness and strength must be positive");
                    put_rule(rules.pairs, r);
                }
        }
    } else {
        b.accept("group");
        if (b.has("group")) b.fail("group", "only used with table_csv");
    }

    // Inline rules (they replace a table row of the same pair).
    for (ConfigReader pr : b.tables("pairs")) {
        const std::vector<std::string> names = pr.strings("types");
        if (names.size() != 2) pr.fail("types", "expected two particle type names");
        const std::uint16_t type_a = type_index(pr, "types", names[0], types);
        const std::uint16_t type_b = type_index(pr, "types", names[1], types);
        BondPairRule r = read_bond_rule_values(pr, default_damping, radius_factor);
        r.type_a = type_a;
        r.type_b = type_b;
        if (auto g = pr.optional_number("max_gap_mm", Range::non_negative())) r.max_gap = *g * 1e-3;
        pr.finish();
        put_rule(rules.pairs, r);
    }

    // Global scale factors (the calibration's knobs; 1 = as given). Applied after the table and the inline
    // rules, to every pair: stiffness scales k_n, k_t (or the moduli), strength scales sigma_c and tau_c.
    const double stiffness_scale = b.number_or("stiffness_scale", 1.0, Range::positive());
    const double strength_scale = b.number_or("strength_scale", 1.0, Range::positive());
    for (BondPairRule& r : rules.pairs) scale_bond_rule(r, stiffness_scale, strength_scale);

    // Every pair of types must be covered: any two types may end up neighbours.
    for (std::size_t ta = 0; ta < types.size(); ++ta)
        for (std::size_t tb = ta; tb < types.size(); ++tb)
            if (!rules.find(static_cast<std::uint16_t>(ta), static_cast<std::uint16_t>(tb)))
                b.fail(b.has("table_csv") ? "table_csv" : "pairs",
                       "no bond parameters for the particle pair " + types[ta].name + " - " + types[tb].name +
                           " (diameters " + std::to_string(types[ta].diameter * 1e3) + " and " +
                           std::to_string(types[tb].diameter * 1e3) + " mm)");
    b.finish();
    return spec;
}

}  // namespace ob
