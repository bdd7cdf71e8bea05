// Bond configuration: the seed paper's Table 3 read from shared/data, inline rules, the modulus form,
// formation by the contact-radius rule, and the errors for missing pairs and malformed CSV files.
#include "core/error.hpp"
#include "io/bond_config.hpp"
#include "io/csv.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace ob;

namespace {

const std::string shared = OREBREAK_SHARED_DIR;

std::vector<BasicType> paper_types() {
    return {{"d1", 1e-3, 0}, {"d2", 2e-3, 0}, {"d3", 3e-3, 0}};
}

BondSpec read(const std::string& toml_text, const std::vector<BasicType>& types = paper_types()) {
    static toml::table root;
    root = toml::parse(toml_text, std::string_view("case.toml"));
    ConfigReader r(root, "", "case.toml");
    return read_bond_section(r.table("bonds"), types, shared + "/data");
}

// Table 3 (seed paper) group 2: the six size pairs with the paper's values (the CSV's own numbers are
// the reference; they are the paper's).
TEST(BondConfig, PaperTable3Group2) {
    const BondSpec s = read("[bonds]\ntable_csv = \"bond_parameters_table3.csv\"\ngroup = 2\ncontact_radius_offset_mm = 0.1\n");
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
        const double smaller = std::min(paper_types()[r.type_a].diameter, paper_types()[r.type_b].diameter) / 2;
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
    const BondSpec s = read("[bonds]\ntable_csv = \"bond_parameters_table3.csv\"\ngroup = 2\ncontact_radius_offset_mm = 0.1\n");
    ParticleStore p;
    p.add({.position = Vec3(0, 0, 0), .radius = 0.5e-3, .density = 2700, .type = 0});
    p.add({.position = Vec3(0.5e-3 + 1e-3 + 0.19e-3, 0, 0), .radius = 1e-3, .density = 2700, .type = 1});  // gap 0.19 mm
    p.add({.position = Vec3(0, 3e-3 + 0.21e-3 + 0.5e-3, 0), .radius = 1.5e-3, .density = 2700, .type = 2});  // gap 0.21 mm
    const BondStore b = form_bonds(p, s.rules);
    ASSERT_EQ(b.size(), 1u);
    EXPECT_EQ(b.id_a[0], 0u);
    EXPECT_EQ(b.id_b[0], 1u);
    EXPECT_NEAR(b.params[0].radius, 0.6e-3, 1e-15);
    EXPECT_EQ(b.params[0].normal_stiffness, 5.5e7);
}

}  // namespace
