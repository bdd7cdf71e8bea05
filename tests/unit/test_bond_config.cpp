// Bond configuration: the seed paper's Table 3 read from shared/data, inline rules, the modulus form,
// formation by the contact-radius rule, and the errors for missing pairs and malformed CSV files; the
// rock-style keys (strengths in MPa, shear as a ratio, [bonds.all_pairs]) and the strength scatter keys.
#include "core/error.hpp"
#include "io/bond_config.hpp"
#include "io/case_config.hpp"
#include "io/csv.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace ob;

namespace {

const std::string shared = OREBREAK_SHARED_DIR;

std::vector<BasicType> paper_types() { return {{"d1", 1e-3, 0}, {"d2", 2e-3, 0}, {"d3", 3e-3, 0}}; }

BondSpec read(const std::string& toml_text, const std::vector<BasicType>& types = paper_types()) {
    static toml::table root;
    root = toml::parse(toml_text, std::string_view("case.toml"));
    ConfigReader r(root, "", "case.toml");
    return read_bond_section(r.table("bonds"), types, shared + "/data");
}

// Table 3 (seed paper) group 2: the six size pairs with the paper's values (the CSV's own numbers are
// the reference; they are the paper's).
TEST(BondConfig, PaperTable3Group2) {
    const BondSpec s = read(
        "[bonds]\ntable_csv = \"bond_parameters_table3.csv\"\ngroup = 2\ncontact_radius_offset_mm = 0.1\n");
    ASSERT_EQ(s.rules.pairs.size(), 6u);
    const BondPairRule* r33 = s.rules.find(2, 2);
    ASSERT_NE(r33, nullptr);
    EXPECT_EQ(r33->normal_stiffness, 5e7);
    EXPECT_EQ(r33->shear_stiffness, 2e7);
    EXPECT_EQ(r33->tensile_strength, 32000);
    EXPECT_NEAR(*r33->bond_radius, 1.6e-3, 1e-15);
    const BondPairRule* r13 = s.rules.find(2, 0);  // either order
    ASSERT_NE(r13, nullptr);
    EXPECT_EQ(r13->normal_stiffness, 4e7);
    EXPECT_EQ(r13->shear_stiffness, 1e7);
    EXPECT_EQ(r13->shear_strength, 35000);
    EXPECT_DOUBLE_EQ(s.rules.contact_radius_offset, 1e-4);
    // In every row r0 = smaller radius + 0.1 mm (the observation behind the paper's contact radius).
    for (const auto& r : s.rules.pairs) {
        const double smaller =
            std::min(paper_types()[r.type_a].diameter, paper_types()[r.type_b].diameter) / 2;
        EXPECT_NEAR(*r.bond_radius, smaller + 1e-4, 1e-12);
    }
    // Group 3 differs in stiffness only.
    const BondSpec g3 = read("[bonds]\ntable_csv = \"bond_parameters_table3.csv\"\ngroup = 3\n");
    EXPECT_EQ(g3.rules.find(0, 2)->normal_stiffness, 2e7);
    EXPECT_EQ(g3.rules.find(0, 2)->tensile_strength, 35000);
}

TEST(BondConfig, InlineRulesModulusAndOverride) {
    const BondSpec s = read(R"(
[bonds]
table_csv = "bond_parameters_table3.csv"
group = 1
bonded_contact = "bond_only"
[[bonds.pairs]]
types = ["d3", "d1"]
normal_modulus_pa = 1e9
shear_stiffness_n_m3 = 3e7
tensile_strength_pa = 1e5
shear_strength_pa = 2e5
bond_radius_factor = 0.8
)");
    EXPECT_EQ(s.bonded_contact, BondedContact::bond_only);
    const BondPairRule* r = s.rules.find(0, 2);
    EXPECT_EQ(*r->normal_modulus, 1e9);
    EXPECT_FALSE(r->bond_radius.has_value());
    const BondParameters p = bond_parameters(*r, 1.5e-3, 0.5e-3);
    EXPECT_DOUBLE_EQ(p.normal_stiffness, 1e9 / 2e-3);  // S = E / (r_i + r_j)
    EXPECT_DOUBLE_EQ(p.radius, 0.8 * 0.5e-3);
    EXPECT_EQ(s.rules.pairs.size(), 6u);
}

TEST(BondConfig, MissingPairNamesIt) {
    try {
        read(R"(
[bonds]
[[bonds.pairs]]
types = ["d1", "d1"]
normal_stiffness_n_m3 = 1e7
shear_stiffness_n_m3 = 1e7
tensile_strength_pa = 1e5
shear_strength_pa = 1e5
)");
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("d1 - d2"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("case.toml"), std::string::npos) << e.what();
    }
}

TEST(BondConfig, BadInputIsNamed) {
    auto fails_with = [](const std::string& text, const std::string& what) {
        try {
            read(text);
            ADD_FAILURE() << "no error for " << text;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
    };
    fails_with("[bonds]\ntable_csv = \"bond_parameters_table3.csv\"\ngroup = 4\n", "kn_g4");
    fails_with("[bonds]\ntable_csv = \"missing.csv\"\ngroup = 1\n", "no such file");
    fails_with("[bonds]\ntable_csv = \"bond_parameters_table3.csv\"\ngroup = 1\nbogus = 1\n", "bonds.bogus");
    fails_with("[bonds]\ntable_csv = \"bond_parameters_table3.csv\"\n", "bonds.group");
    fails_with("[bonds]\n[[bonds.pairs]]\ntypes = [\"d1\", \"d9\"]\n", "unknown particle type \"d9\"");
}

TEST(BondConfig, MalformedCsvIsAnInputErrorWithLine) {
    auto csv = [](const std::string& text) { return CsvTable::parse(text, "t.csv"); };
    EXPECT_THROW(csv(""), InputError);
    EXPECT_THROW(csv("a,b\n1,2,3\n"), InputError);
    const CsvTable t = csv("# comment\na,b\n1,x\n");
    try {
        t.number(0, "b");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("t.csv:3"), std::string::npos) << e.what();
    }
    EXPECT_THROW(t.number(0, "c"), InputError);
}

// Formation with the paper's rule: contact radius = radius + 0.1 mm, so two spheres bond when their gap
// is at most 0.2 mm; the bond radius comes from the table.
TEST(BondConfig, FormationUsesContactRadius) {
    const BondSpec s = read(
        "[bonds]\ntable_csv = \"bond_parameters_table3.csv\"\ngroup = 2\ncontact_radius_offset_mm = 0.1\n");
    ParticleStore p;
    p.add({.position = Vec3(0, 0, 0), .radius = 0.5e-3, .density = 2700, .type = 0});
    p.add({.position = Vec3(0.5e-3 + 1e-3 + 0.19e-3, 0, 0),
           .radius = 1e-3,
           .density = 2700,
           .type = 1});  // gap 0.19 mm
    p.add({.position = Vec3(0, 3e-3 + 0.21e-3 + 0.5e-3, 0),
           .radius = 1.5e-3,
           .density = 2700,
           .type = 2});  // gap 0.21 mm
    const BondStore b = form_bonds(p, s.rules);
    ASSERT_EQ(b.size(), 1u);
    EXPECT_EQ(b.id_a[0], 0u);
    EXPECT_EQ(b.id_b[0], 1u);
    EXPECT_NEAR(b.params[0].radius, 0.6e-3, 1e-15);
    EXPECT_EQ(b.params[0].normal_stiffness, 5.5e7);
}

// Strengths in MPa convert to Pa (x 1e6), the shear stiffness as a ratio applies to the normal stiffness
// or modulus (whichever is given), the shear strength as a ratio to the tensile one. Reference: the
// definitions (docs/case_file.md); exact up to the one multiplication, hence DOUBLE_EQ.
TEST(BondConfig, MegapascalsAndRatios) {
    const BondSpec s = read(R"(
[bonds]
[bonds.all_pairs]
normal_stiffness_n_m3 = 2e12
shear_to_normal_stiffness_ratio = 0.4
tensile_strength_mpa = 30
shear_to_tensile_strength_ratio = 1.5
[[bonds.pairs]]
types = ["d1", "d3"]
normal_modulus_pa = 2e10
shear_to_normal_stiffness_ratio = 0.35
tensile_strength_pa = 2.5e7
shear_strength_mpa = 40
)");
    const BondPairRule* r11 = s.rules.find(0, 0);
    EXPECT_DOUBLE_EQ(r11->normal_stiffness, 2e12);
    EXPECT_DOUBLE_EQ(r11->shear_stiffness, 0.4 * 2e12);
    EXPECT_FALSE(r11->normal_modulus || r11->shear_modulus);
    EXPECT_DOUBLE_EQ(r11->tensile_strength, 3e7);
    EXPECT_DOUBLE_EQ(r11->shear_strength, 4.5e7);
    const BondPairRule* r13 = s.rules.find(2, 0);
    EXPECT_DOUBLE_EQ(*r13->normal_modulus, 2e10);
    EXPECT_DOUBLE_EQ(*r13->shear_modulus, 0.35 * 2e10);  // a modulus ratio: S_t = 0.35 E_b / L per bond
    EXPECT_DOUBLE_EQ(r13->tensile_strength, 2.5e7);
    EXPECT_DOUBLE_EQ(r13->shear_strength, 4e7);
    const BondParameters p = bond_parameters(*r13, 0.5e-3, 1.5e-3);
    EXPECT_DOUBLE_EQ(p.normal_stiffness, 2e10 / 2e-3);
    EXPECT_DOUBLE_EQ(p.shear_stiffness, 0.35 * 2e10 / 2e-3);
}

// [bonds.all_pairs] alone covers every type pair; an inline [[bonds.pairs]] entry overrides it for its
// pair; the section's damping and bond radius factor defaults apply to it; the scale factors multiply it.
// Reference: the precedence in docs/case_file.md. Exact values (one multiplication at most).
TEST(BondConfig, AllPairsCoverEveryPairAndInlinePairsOverride) {
    const BondSpec s = read(R"(
[bonds]
damping_ratio = 0.05
bond_radius_factor = 0.8
stiffness_scale = 2.0
strength_scale = 0.5
[bonds.all_pairs]
normal_modulus_pa = 1e10
shear_modulus_pa = 4e9
tensile_strength_mpa = 20
shear_strength_mpa = 30
[[bonds.pairs]]
types = ["d2", "d3"]
normal_stiffness_n_m3 = 1e12
shear_stiffness_n_m3 = 5e11
tensile_strength_mpa = 10
shear_strength_mpa = 10
damping_ratio = 0.0
)");
    ASSERT_EQ(s.rules.pairs.size(), 6u);
    for (std::uint16_t a = 0; a < 3; ++a)
        for (std::uint16_t b = a; b < 3; ++b) {
            const BondPairRule* r = s.rules.find(a, b);
            ASSERT_NE(r, nullptr);
            EXPECT_EQ(r->bond_radius_factor, 0.8);
            if (a == 1 && b == 2) {
                EXPECT_EQ(r->normal_stiffness, 2e12);
                EXPECT_EQ(r->tensile_strength, 5e6);
                EXPECT_EQ(r->damping_ratio, 0.0);
            } else {
                EXPECT_EQ(*r->normal_modulus, 2e10);
                EXPECT_EQ(*r->shear_modulus, 8e9);
                EXPECT_EQ(r->tensile_strength, 1e7);
                EXPECT_EQ(r->shear_strength, 1.5e7);
                EXPECT_EQ(r->damping_ratio, 0.05);
            }
        }
    EXPECT_EQ(s.rules.strength_scatter.distribution, StrengthScatter::Distribution::none);
}

// With table_csv, the table's rows win and [bonds.all_pairs] fills the pairs the table has no row for (a
// 4 mm type here); an inline rule still overrides both. Reference: Table 3 group 2's d1-d2 row (5.5e7).
TEST(BondConfig, AllPairsFillWhatTheTableLeaves) {
    const std::vector<BasicType> types{{"d1", 1e-3, 0}, {"d2", 2e-3, 0}, {"d4", 4e-3, 0}};
    const BondSpec s = read(R"(
[bonds]
table_csv = "bond_parameters_table3.csv"
group = 2
[bonds.all_pairs]
normal_stiffness_n_m3 = 3e12
shear_to_normal_stiffness_ratio = 0.5
tensile_strength_mpa = 25
shear_to_tensile_strength_ratio = 2
bond_radius_mm = 0.9
[[bonds.pairs]]
types = ["d2", "d2"]
normal_stiffness_n_m3 = 1e12
shear_stiffness_n_m3 = 1e12
tensile_strength_pa = 1e7
shear_strength_pa = 1e7
)",
                            types);
    ASSERT_EQ(s.rules.pairs.size(), 6u);
    EXPECT_EQ(s.rules.find(0, 1)->normal_stiffness, 5.5e7);  // the table's row
    EXPECT_EQ(s.rules.find(0, 0)->tensile_strength, 30000);
    EXPECT_EQ(s.rules.find(1, 1)->normal_stiffness, 1e12);  // inline
    for (std::uint16_t a : {0, 1, 2}) {
        const BondPairRule* r = s.rules.find(a, 2);  // any pair with d4: all_pairs
        EXPECT_EQ(r->normal_stiffness, 3e12);
        EXPECT_EQ(r->shear_stiffness, 1.5e12);
        EXPECT_EQ(r->tensile_strength, 2.5e7);
        EXPECT_EQ(r->shear_strength, 5e7);
        EXPECT_NEAR(*r->bond_radius, 0.9e-3, 1e-18);
    }
}

// The scatter keys: weibull with its modulus, lognormal with its cov; default none. Malformed values are
// named with file:line:key (the binary's messages are checked in test_malformed_inputs).
TEST(BondConfig, StrengthScatterKeys) {
    const std::string base = "[bonds]\ntable_csv = \"bond_parameters_table3.csv\"\ngroup = 2\n";
    const BondSpec w = read(base + "strength_distribution = \"weibull\"\nweibull_modulus = 6\n");
    EXPECT_EQ(w.rules.strength_scatter.distribution, StrengthScatter::Distribution::weibull);
    EXPECT_EQ(w.rules.strength_scatter.weibull_modulus, 6.0);
    const BondSpec l = read(base + "strength_distribution = \"lognormal\"\nstrength_cov = 0.3\n");
    EXPECT_EQ(l.rules.strength_scatter.distribution, StrengthScatter::Distribution::lognormal);
    EXPECT_EQ(l.rules.strength_scatter.cov, 0.3);
    auto fails_with = [&](const std::string& text, const std::string& what) {
        try {
            read(base + text);
            ADD_FAILURE() << "no error for " << text;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
    };
    fails_with("strength_distribution = \"weibull\"\n", "case.toml:1: bonds.weibull_modulus: required");
    fails_with("strength_distribution = \"lognormal\"\nweibull_modulus = 5\nstrength_cov = 0.2\n",
               "case.toml:5: bonds.weibull_modulus: only used");
    fails_with("strength_distribution = \"normal\"\n", "case.toml:4: bonds.strength_distribution");
    fails_with(
        "[bonds.all_pairs]\nnormal_stiffness_n_m3 = 1e12\nshear_to_normal_stiffness_ratio = 0.5\n"
        "shear_stiffness_n_m3 = 1e12\ntensile_strength_mpa = 1\nshear_strength_mpa = 1\n",
        "case.toml:7: bonds.all_pairs.shear_stiffness_n_m3: give exactly one of");
}

// The flaw keys: a Poisson mean of planes and the crossing bonds' strength factor; default none (mean 0,
// factor 1); a mean needs its factor; with a mean of 0 a factor is accepted and unused (a calibration may
// sweep the mean down to 0).
TEST(BondConfig, FlawKeys) {
    const std::string base = "[bonds]\ntable_csv = \"bond_parameters_table3.csv\"\ngroup = 2\n";
    const BondSpec none = read(base);
    EXPECT_EQ(none.rules.flaws.mean_count, 0.0);
    EXPECT_EQ(none.rules.flaws.strength_factor, 1.0);
    const BondSpec f = read(base + "flaw_count_mean = 2.5\nflaw_strength_factor = 0.2\n");
    EXPECT_EQ(f.rules.flaws.mean_count, 2.5);
    EXPECT_EQ(f.rules.flaws.strength_factor, 0.2);
    const BondSpec zero = read(base + "flaw_count_mean = 0\nflaw_strength_factor = 0.2\n");
    EXPECT_EQ(zero.rules.flaws.mean_count, 0.0);
    try {
        read(base + "flaw_count_mean = 1\n");
        ADD_FAILURE() << "no error for a mean without its factor";
    } catch (const InputError& e) {
        EXPECT_NE(
            std::string(e.what()).find("case.toml:4: bonds.flaw_count_mean: needs flaw_strength_factor"),
            std::string::npos)
            << e.what();
    }
}

// config.resolved.toml writes the bond rules as inline pairs (SI values, ratios and MPa resolved) and the
// scatter and flaw keys, so the rerun reads the same rules, scatter and flaws (and, from the same seed,
// builds the same bonds). Reference: the first read. Tolerance: exact (values are written with full
// precision).
TEST(BondConfig, ResolvedCaseKeepsTheRulesAndTheScatter) {
    const std::string file = std::string(OREBREAK_SOURCE_DIR) + "/examples/drop_weight/small_dwt.toml";
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    std::string t = text.str();
    const std::string table = "table_csv = \"../../../shared/data/bond_parameters_table3.csv\"\ngroup = 2\n";
    ASSERT_NE(t.find(table), std::string::npos);
    t.replace(t.find(table), table.size(),
              "strength_distribution = \"lognormal\"\nstrength_cov = 0.35\nstrength_scale = 1.5\n"
              "flaw_count_mean = 3\nflaw_strength_factor = 0.25\n");
    t.replace(t.find("[specimen]"), 10,
              "[bonds.all_pairs]\nnormal_modulus_pa = 2e10\nshear_to_normal_stiffness_ratio = 0.4\n"
              "tensile_strength_mpa = 30\nshear_to_tensile_strength_ratio = 1.5\n[specimen]");
    const CaseSpec a = load_case_text(file, t, {});
    std::ostringstream resolved;
    resolved << resolved_case_table(a, TimeStepReport{}, 0.0) << "\n";
    const CaseSpec b =
        read_case(parse_toml_text(resolved.str(), "config.resolved.toml"), "config.resolved.toml");
    EXPECT_EQ(std::get<DropWeightCase>(b.scenario).recipe.bond_rules.strength_scatter.distribution,
              StrengthScatter::Distribution::lognormal);
    EXPECT_EQ(std::get<DropWeightCase>(b.scenario).recipe.bond_rules.strength_scatter.cov, 0.35);
    EXPECT_EQ(std::get<DropWeightCase>(b.scenario).recipe.bond_rules.flaws.mean_count, 3.0);
    EXPECT_EQ(std::get<DropWeightCase>(b.scenario).recipe.bond_rules.flaws.strength_factor, 0.25);
    ASSERT_EQ(std::get<DropWeightCase>(b.scenario).recipe.bond_rules.pairs.size(),
              std::get<DropWeightCase>(a.scenario).recipe.bond_rules.pairs.size());
    for (const BondPairRule& r : std::get<DropWeightCase>(a.scenario).recipe.bond_rules.pairs) {
        const BondPairRule* q =
            std::get<DropWeightCase>(b.scenario).recipe.bond_rules.find(r.type_a, r.type_b);
        ASSERT_NE(q, nullptr);
        EXPECT_EQ(*q->normal_modulus, *r.normal_modulus);
        EXPECT_EQ(*q->shear_modulus, *r.shear_modulus);
        EXPECT_EQ(q->tensile_strength, r.tensile_strength);
        EXPECT_EQ(q->shear_strength, r.shear_strength);
    }
    EXPECT_EQ(std::get<DropWeightCase>(a.scenario).recipe.bond_rules.find(0, 0)->tensile_strength,
              4.5e7);  // 30 MPa x strength_scale 1.5
    // Without scatter the resolved file has no scatter keys (its text, which a checkpoint's fingerprint
    // covers, is as before the option existed) and reads again as "none".
    const CaseSpec plain = load_case(file, {});
    std::ostringstream plain_text;
    plain_text << resolved_case_table(plain, TimeStepReport{}, 0.0);
    EXPECT_EQ(plain_text.str().find("strength_distribution"), std::string::npos) << plain_text.str();
    EXPECT_EQ(plain_text.str().find("flaw_"), std::string::npos) << plain_text.str();
    const CaseSpec plain_again =
        read_case(parse_toml_text(plain_text.str(), "config.resolved.toml"), "config.resolved.toml");
    EXPECT_EQ(std::get<DropWeightCase>(plain_again.scenario).recipe.bond_rules.strength_scatter.distribution,
              StrengthScatter::Distribution::none);
}

}  // namespace
