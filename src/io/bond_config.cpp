#include "io/bond_config.hpp"

#include "io/config_names.hpp"
#include "io/csv.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <string_view>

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

/// The one of `keys` that is given. Several given: an error at the one given last in the file, naming
/// another; none: an error at the table's line.
std::string_view exactly_one(const ConfigReader& r, std::initializer_list<std::string_view> keys) {
    std::string list;
    std::size_t k = 0;
    for (std::string_view key : keys)
        list += (k++ == 0 ? "" : k == keys.size() ? " and " : ", ") + std::string(key);
    std::vector<std::string_view> given;
    for (std::string_view key : keys)
        if (r.has(key)) given.push_back(key);
    if (given.empty()) r.fail(*keys.begin(), "give exactly one of " + list);
    if (given.size() > 1) {
        std::stable_sort(given.begin(), given.end(),
                         [&](std::string_view x, std::string_view y) { return r.line_of(x) < r.line_of(y); });
        r.fail(given.back(),
               "give exactly one of " + list + " (" + std::string(given.front()) + " is given too)");
    }
    return given.front();
}

void put_rule(std::vector<BondPairRule>& rules, const BondPairRule& r) {
    for (auto& e : rules)
        if ((e.type_a == r.type_a && e.type_b == r.type_b) ||
            (e.type_a == r.type_b && e.type_b == r.type_a)) {
            e = r;
            return;
        }
    rules.push_back(r);
}

}  // namespace

BondPairRule read_bond_rule_values(ConfigReader& pr, double default_damping,
                                   std::optional<double> radius_factor) {
    BondPairRule r;
    // Normal stiffness: per unit area, or from a bond modulus (S_n = E_b / L per bond).
    if (exactly_one(pr, {"normal_stiffness_n_m3", "normal_modulus_pa"}) == "normal_modulus_pa")
        r.normal_modulus = pr.number("normal_modulus_pa", Range::positive());
    else
        r.normal_stiffness = pr.number("normal_stiffness_n_m3", Range::positive());
    // Shear stiffness: its own value, or a ratio to the normal one (in the form the normal one is given).
    const std::string_view shear =
        exactly_one(pr, {"shear_stiffness_n_m3", "shear_modulus_pa", "shear_to_normal_stiffness_ratio"});
    if (shear == "shear_stiffness_n_m3") {
        r.shear_stiffness = pr.number("shear_stiffness_n_m3", Range::positive());
    } else if (shear == "shear_modulus_pa") {
        r.shear_modulus = pr.number("shear_modulus_pa", Range::positive());
    } else {
        const double q = pr.number("shear_to_normal_stiffness_ratio", Range::open_closed(0.0, 10.0));
        if (r.normal_modulus)
            r.shear_modulus = q * *r.normal_modulus;
        else
            r.shear_stiffness = q * r.normal_stiffness;
    }
    if (exactly_one(pr, {"tensile_strength_pa", "tensile_strength_mpa"}) == "tensile_strength_mpa")
        r.tensile_strength = pr.number("tensile_strength_mpa", Range::positive()) * 1e6;
    else
        r.tensile_strength = pr.number("tensile_strength_pa", Range::positive());
    const std::string_view shear_strength =
        exactly_one(pr, {"shear_strength_pa", "shear_strength_mpa", "shear_to_tensile_strength_ratio"});
    if (shear_strength == "shear_strength_pa")
        r.shear_strength = pr.number("shear_strength_pa", Range::positive());
    else if (shear_strength == "shear_strength_mpa")
        r.shear_strength = pr.number("shear_strength_mpa", Range::positive()) * 1e6;
    else
        r.shear_strength =
            pr.number("shear_to_tensile_strength_ratio", Range::open_closed(0.0, 10.0)) * r.tensile_strength;
    if (pr.has("bond_radius_mm") && pr.has("bond_radius_factor"))
        pr.fail("bond_radius_factor", "give bond_radius_mm or bond_radius_factor, not both");
    if (auto mm = pr.optional_number("bond_radius_mm", Range::positive())) r.bond_radius = *mm * 1e-3;
    r.bond_radius_factor =
        pr.number_or("bond_radius_factor", radius_factor.value_or(1.0), Range::open_closed(0.0, 1.0));
    r.damping_ratio = pr.number_or("damping_ratio", default_damping, Range::closed(0.0, 10.0));
    return r;
}

toml::table bond_rule_table(const BondPairRule& b) {
    toml::table r{{"tensile_strength_pa", b.tensile_strength},
                  {"shear_strength_pa", b.shear_strength},
                  {"damping_ratio", b.damping_ratio}};
    if (b.normal_modulus)
        r.insert("normal_modulus_pa", *b.normal_modulus);
    else
        r.insert("normal_stiffness_n_m3", b.normal_stiffness);
    if (b.shear_modulus)
        r.insert("shear_modulus_pa", *b.shear_modulus);
    else
        r.insert("shear_stiffness_n_m3", b.shear_stiffness);
    if (b.bond_radius)
        r.insert("bond_radius_mm", *b.bond_radius * 1e3);
    else
        r.insert("bond_radius_factor", b.bond_radius_factor);
    return r;
}

BondedContact read_bonded_contact(ConfigReader& table) {
    return table.choice_or("bonded_contact", bonded_contact_names, BondedContact::additive);
}

BondLaw read_bond_law(ConfigReader& table) {
    switch (table.choice_or("law", bond_law_names, BondLawKind::parallel_bond)) {
        case BondLawKind::parallel_bond:
            break;
    }
    return ParallelBond{};
}

namespace {

/// What a rule takes when it does not give it: the section's damping_ratio and bond_radius_factor.
struct RuleDefaults {
    double damping = 0.0;
    std::optional<double> radius_factor;
};

/// The rule of the table row `row` for types ta, tb (columns kn, kt: the group's stiffnesses).
BondPairRule table_rule(const CsvTable& csv, std::size_t row, std::size_t ta, std::size_t tb,
                        const std::string& kn, const std::string& kt, const RuleDefaults& d,
                        const std::string& table_csv) {
    BondPairRule r;
    r.type_a = static_cast<std::uint16_t>(ta);
    r.type_b = static_cast<std::uint16_t>(tb);
    r.normal_stiffness = csv.number(row, kn);
    r.shear_stiffness = csv.number(row, kt);
    r.tensile_strength = csv.number(row, "sigma_c_pa");
    r.shear_strength = csv.number(row, "tau_c_pa");
    if (d.radius_factor)
        r.bond_radius_factor = *d.radius_factor;
    else
        r.bond_radius = csv.number(row, "r0_mm") * 1e-3;
    r.damping_ratio = d.damping;
    for (double v : {r.normal_stiffness, r.shear_stiffness, r.tensile_strength, r.shear_strength})
        if (!(v > 0.0))
            throw InputError(table_csv, csv.line(row), "", "stiffness and strength must be positive");
    return r;
}

/// table_csv and group: Table 3 CSV (d_a_mm, d_b_mm, kn_g<G>, kt_g<G>, sigma_c_pa, tau_c_pa, r0_mm), rows
/// matched to types by diameter (to 1e-6 mm).
void read_bond_table(ConfigReader& b, const std::vector<BasicType>& types, const std::string& base_dir,
                     const RuleDefaults& d, BondSpec& spec) {
    if (!b.has("table_csv")) {
        b.accept("group");
        if (b.has("group")) b.fail("group", "only used with table_csv");
        return;
    }
    const std::filesystem::path p = b.string("table_csv");
    spec.table_csv =
        p.is_absolute() ? p.string() : (std::filesystem::path(base_dir) / p).lexically_normal().string();
    if (!is_existing_file(spec.table_csv)) b.fail("table_csv", "no such file: " + spec.table_csv);
    spec.group = static_cast<int>(b.integer("group", 1, 99));
    const std::string kn = "kn_g" + std::to_string(spec.group);
    const std::string kt = "kt_g" + std::to_string(spec.group);
    CsvTable csv = CsvTable::read(spec.table_csv);
    if (!csv.has_column(kn))
        b.fail("group", "the table has no column " + kn + " for group " + std::to_string(spec.group));
    csv.require({"d_a_mm", "d_b_mm", kt, "sigma_c_pa", "tau_c_pa", "r0_mm"});
    auto is = [](double d_m, double d_mm) { return std::abs(d_m * 1e3 - d_mm) < 1e-6; };
    for (std::size_t row = 0; row < csv.rows(); ++row) {
        const double da = csv.number(row, "d_a_mm"), db = csv.number(row, "d_b_mm");
        for (std::size_t ta = 0; ta < types.size(); ++ta)
            for (std::size_t tb = ta; tb < types.size(); ++tb) {
                const bool match = (is(types[ta].diameter, da) && is(types[tb].diameter, db)) ||
                                   (is(types[ta].diameter, db) && is(types[tb].diameter, da));
                if (match)
                    put_rule(spec.rules.pairs, table_rule(csv, row, ta, tb, kn, kt, d, spec.table_csv));
            }
    }
}

/// [[bonds.pairs]]: inline rules (they replace a table row of the same pair).
void read_inline_rules(ConfigReader& b, const std::vector<BasicType>& types, const RuleDefaults& d,
                       BondFormationRules& rules) {
    for (ConfigReader pr : b.tables("pairs")) {
        const std::vector<std::string> names = pr.strings("types");
        if (names.size() != 2) pr.fail("types", "expected two particle type names");
        const std::uint16_t type_a = type_index(pr, "types", names[0], types);
        const std::uint16_t type_b = type_index(pr, "types", names[1], types);
        BondPairRule r = read_bond_rule_values(pr, d.damping, d.radius_factor);
        r.type_a = type_a;
        r.type_b = type_b;
        if (auto g = pr.optional_number("max_gap_mm", Range::non_negative())) r.max_gap = *g * 1e-3;
        pr.finish();
        put_rule(rules.pairs, r);
    }
}

/// [bonds.all_pairs]: one rule for every pair that neither the table nor an inline rule gives.
void read_all_pairs(ConfigReader& b, const std::vector<BasicType>& types, const RuleDefaults& d,
                    BondFormationRules& rules) {
    if (!b.has("all_pairs")) return;
    ConfigReader ar = b.table("all_pairs");
    const BondPairRule all = read_bond_rule_values(ar, d.damping, d.radius_factor);
    ar.finish();
    for (std::size_t ta = 0; ta < types.size(); ++ta)
        for (std::size_t tb = ta; tb < types.size(); ++tb) {
            if (rules.find(static_cast<std::uint16_t>(ta), static_cast<std::uint16_t>(tb))) continue;
            BondPairRule r = all;
            r.type_a = static_cast<std::uint16_t>(ta);
            r.type_b = static_cast<std::uint16_t>(tb);
            rules.pairs.push_back(r);
        }
}

/// The per-bond strength scatter (drawn when the specimen is built, from its seed).
StrengthScatter read_strength_scatter(ConfigReader& b) {
    StrengthScatter scatter;
    using Distribution = StrengthScatter::Distribution;
    scatter.distribution =
        b.choice_or("strength_distribution", strength_distribution_names, Distribution::none);
    auto scatter_value = [&](const char* key, Distribution needs, Range range, const char* what) {
        const std::string needs_name(name_of(strength_distribution_names, needs));
        if (scatter.distribution == needs) {
            if (!b.has(key))
                b.fail(key, "required with strength_distribution = \"" + needs_name + "\" (" + what + ")");
            return b.number(key, range);
        }
        b.accept(key);
        if (b.has(key)) b.fail(key, "only used with strength_distribution = \"" + needs_name + "\"");
        return 0.0;
    };
    scatter.weibull_modulus = scatter_value("weibull_modulus", Distribution::weibull,
                                            Range::closed(0.5, 100.0), "the Weibull modulus m, e.g. 3-10");
    scatter.cov = scatter_value("strength_cov", Distribution::lognormal, Range::open_closed(0.0, 10.0),
                                "the coefficient of variation of the strength factor, e.g. 0.2-0.5");
    return scatter;
}

/// Flaw planes (drawn when the specimen is built, from its seed): flaw_count_mean, flaw_strength_factor.
BondFlaws read_flaws(ConfigReader& b) {
    BondFlaws flaws;
    flaws.mean_count = b.number_or("flaw_count_mean", 0.0, Range::closed(0.0, 50.0));
    if (flaws.mean_count > 0.0 && !b.has("flaw_strength_factor"))
        b.fail("flaw_count_mean",
               "needs flaw_strength_factor (the strength of a bond across a flaw plane "
               "over its own, in (0, 1], e.g. 0.1-0.5)");
    // With a mean of 0 the factor is read and unused, so that a calibration may sweep the mean down to 0.
    flaws.strength_factor = b.number_or("flaw_strength_factor", 1.0, Range::open_closed(0.0, 1.0));
    return flaws;
}

/// Every pair of types must be covered: any two types may end up neighbours.
void check_every_pair_covered(ConfigReader& b, const std::vector<BasicType>& types,
                              const BondFormationRules& rules) {
    for (std::size_t ta = 0; ta < types.size(); ++ta)
        for (std::size_t tb = ta; tb < types.size(); ++tb)
            if (!rules.find(static_cast<std::uint16_t>(ta), static_cast<std::uint16_t>(tb)))
                b.fail(b.has("table_csv") ? "table_csv" : "pairs",
                       "no bond parameters for the particle pair " + types[ta].name + " - " + types[tb].name +
                           " (diameters " + std::to_string(types[ta].diameter * 1e3) + " and " +
                           std::to_string(types[tb].diameter * 1e3) +
                           " mm); give it in a [[bonds.pairs]] entry, or one rule for every pair in "
                           "[bonds.all_pairs]");
}

}  // namespace

BondSpec read_bond_section(ConfigReader b, const std::vector<BasicType>& types, const std::string& base_dir) {
    BondSpec spec;
    BondFormationRules& rules = spec.rules;
    for (const auto& t : types) rules.type_names.push_back(t.name);
    if (types.empty()) b.fail("pairs", "bonds need [[particle_types]] to match their size pairs");

    RuleDefaults defaults;
    defaults.damping = b.number_or("damping_ratio", 0.0, Range::closed(0.0, 10.0));
    spec.bonded_contact = read_bonded_contact(b);
    spec.law = read_bond_law(b);
    if (b.has("contact_radius_offset_mm") && b.has("contact_radius_factor"))
        b.fail("contact_radius_factor", "give contact_radius_offset_mm or contact_radius_factor, not both");
    rules.contact_radius_offset = b.number_or("contact_radius_offset_mm", 0.0, Range::non_negative()) * 1e-3;
    rules.contact_radius_factor = b.number_or("contact_radius_factor", 1.0, Range::closed(1.0, 10.0));
    defaults.radius_factor = b.optional_number("bond_radius_factor", Range::open_closed(0.0, 1.0));

    read_bond_table(b, types, base_dir, defaults, spec);
    read_inline_rules(b, types, defaults, rules);
    read_all_pairs(b, types, defaults, rules);
    rules.strength_scatter = read_strength_scatter(b);
    rules.flaws = read_flaws(b);

    // Global scale factors (the calibration's knobs; 1 = as given). Applied after the table, the inline
    // rules and all_pairs, to every pair: stiffness scales k_n, k_t (or the moduli), strength scales
    // sigma_c and tau_c.
    const double stiffness_scale = b.number_or("stiffness_scale", 1.0, Range::positive());
    const double strength_scale = b.number_or("strength_scale", 1.0, Range::positive());
    for (BondPairRule& r : rules.pairs) scale_bond_rule(r, stiffness_scale, strength_scale);

    check_every_pair_covered(b, types, rules);
    b.finish();
    return spec;
}

}  // namespace ob
