// Malformed inputs through the real `orebreak` executable (a child process with a time limit): case
// files, specimen files, PSD and bond-table CSVs, referenced files that are missing, and bad --set
// overrides. Each must give exit code 2 and a message naming the file, the line and the key -- never a
// signal, a sanitizer abort, an internal error (exit 1) or a hang.
// Reference: the exit-code contract of core/error.hpp and README ("2 bad input (`file:line: key:
// message`)"). Tolerance: none, these are exact contracts; the 30 s limit per case is generous (each
// fails during validation, in milliseconds) so that only a real hang trips it.
#include <gtest/gtest.h>

#include "support/cli_runner.hpp"
#include "support/process_runner.hpp"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace ob::test;
namespace fs = std::filesystem;

namespace {

const std::string source_dir = OREBREAK_SOURCE_DIR;
const std::string shared_data = std::string(OREBREAK_SHARED_DIR) + "/data";

struct Fixture {
    std::string name;  ///< file name in the case's directory (may contain one sub-directory)
    std::string text;
};

/// One malformed input. In `args` and `expect`, {0}, {1}, ... stand for the paths of the fixtures and
/// {dir} for the case's directory. `expect` lists substrings of stderr: the file:line, the key, a word
/// of the message.
struct Malformed {
    std::string name;
    std::vector<Fixture> files;
    std::vector<std::string> args;
    std::vector<std::string> expect;
};

void PrintTo(const Malformed& m, std::ostream* os) { *os << m.name; }

std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const auto pos = text.find(from);
    if (pos == std::string::npos) throw std::runtime_error("fixture edit: no \"" + from + "\"");
    return text.replace(pos, from.size(), to);
}

/// ":N:" for the 1-based line of the first occurrence of `needle` in `text`.
std::string at(const std::string& text, const std::string& needle) {
    const auto pos = text.find(needle);
    if (pos == std::string::npos) throw std::runtime_error("fixture line: no \"" + needle + "\"");
    const std::size_t start = needle.front() == '\n' ? pos + 1 : pos;  // "\nkey" anchors at a line start
    return ":" +
           std::to_string(1 +
                          std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(start), '\n')) +
           ":";
}

std::string glass() { return read_text(source_dir + "/examples/chung_ooi/test1_glass.toml"); }
/// The small drop weight case with absolute paths to the shared data (fixtures live in a temp dir).
std::string dwt() {
    std::string t = read_text(source_dir + "/examples/drop_weight/small_dwt.toml");
    for (std::size_t pos; (pos = t.find("../../../shared/data")) != std::string::npos;)
        t.replace(pos, 20, shared_data);
    return t;
}
std::string prism() {
    return replaced(read_text(source_dir + "/examples/specimen/paper_prism.toml"), "../../../shared/data",
                    shared_data);
}
/// The rock test examples with absolute paths to the shared data.
std::string rock(const std::string& name) {
    return replaced(read_text(source_dir + "/examples/rock_tests/" + name), "../../../shared/data",
                    shared_data);
}
std::string table2() { return read_text(shared_data + "/dwt_gold_ore_table2.csv"); }
std::string table6() { return read_text(shared_data + "/paper_simulated_psd_table6.csv"); }

/// Deterministic bytes (a linear congruential generator), optionally without NUL.
std::string garbage(std::size_t n, bool nul) {
    std::string s;
    std::uint32_t x = 12345;
    while (s.size() < n) {
        x = x * 1664525u + 1013904223u;
        const char c = static_cast<char>(x >> 24);
        if (c != '\0' || nul) s.push_back(c);
    }
    return s;
}

/// A drop weight case that reads a prebuilt specimen directory `spec/` beside it.
std::string dwt_with_specimen_dir() {
    std::string t = dwt();
    t = t.substr(0, t.find("[bonds]")) + t.substr(t.find("[time]"));
    return replaced(t, "[drop_weight]", "[drop_weight]\nspecimen_dir = \"spec\"");
}
const std::string particles_header = "id,type,material,x_m,y_m,z_m,radius_m,mass_kg\n";
const std::string bonds_header =
    "id_a,id_b,radius_m,normal_stiffness_n_m3,shear_stiffness_n_m3,tensile_strength_pa,"
    "shear_strength_pa,damping_ratio\n";

std::vector<Malformed> cases() {
    std::vector<Malformed> c;
    const std::vector<std::string> check{"check", "{0}"};
    auto glass_case = [&](const std::string& name, const std::string& text, std::vector<std::string> expect) {
        c.push_back({name, {{"case.toml", text}}, check, std::move(expect)});
    };
    const std::string g = glass();

    // --- case files: syntax, empty, truncated, binary ---
    glass_case("empty_file", "", {"{0}:1:", "scenario", "missing"});
    glass_case("comments_only", "# nothing here\n\n", {"{0}:1:", "scenario", "missing"});
    glass_case("truncated", g.substr(0, g.find("radius_m = 0.010") + 8),
               {"{0}" + at(g, "radius_m = 0.010"), "syntax"});
    glass_case("binary_garbage", garbage(4096, false), {"{0}:", "syntax"});
    glass_case("binary_with_nul", "scenario = \"impact\"\n" + garbage(512, true), {"{0}:", "NUL"});
    glass_case("invalid_utf8",
               replaced(g, "name = \"glass\"",
                        "name = \"gl\xff\xfe"
                        "ass\""),
               {"{0}" + at(g, "name = \"glass\""), "utf-8"});
    glass_case(
        "duplicate_key", replaced(g, "friction = 0.35", "friction = 0.35\nfriction = 0.4"),
        {"{0}" + std::string(":") + std::to_string(std::stoi(at(g, "friction = 0.35").substr(1)) + 1) + ":",
         "syntax"});
    glass_case("float_overflow", replaced(g, "density_kg_m3 = 2800.0", "density_kg_m3 = 1e400"),
               {"{0}" + at(g, "density_kg_m3"), "1e400"});
    glass_case("integer_overflow",
               replaced(g, "target = \"sphere\"", "target = \"sphere\"\nseries_every = 99999999999999999999"),
               {"{0}:", "syntax"});
    glass_case("deeply_nested_arrays",
               replaced(g, "gravity_m_s2 = [0.0, 0.0, 0.0]", "gravity_m_s2 = " + std::string(100000, '[')),
               {"{0}" + at(g, "gravity_m_s2"), "syntax"});
    // --- unknown keys and sections (the message lists the valid keys) ---
    glass_case("unknown_top_level_key",
               replaced(g, "scenario = \"impact\"", "scenario = \"impact\"\ncolour = 1"),
               {"{0}" + std::string(":") + std::to_string(std::stoi(at(g, "scenario =").substr(1)) + 1) + ":",
                "colour", "unknown key", "scenario"});
    glass_case("unknown_section", g + "\n[foo]\nx = 1\n", {"{0}:", "foo", "unknown key"});
    glass_case("unknown_key_in_time", replaced(g, "steps_per_contact = 100", "steps_per_contac = 100"),
               {"{0}" + at(g, "steps_per_contact"), "time.steps_per_contac", "safety_factor"});
    glass_case("unknown_key_in_body", replaced(g, "radius_m = 0.010", "radius_m = 0.010\nradius_mm = 10"),
               {"{0}:", "impact.projectile.radius_mm", "unknown key"});
    // --- wrong types ---
    glass_case("string_for_number", replaced(g, "density_kg_m3 = 2800.0", "density_kg_m3 = \"2800\""),
               {"{0}" + at(g, "density_kg_m3"), "materials[0].density_kg_m3", "expected a number"});
    glass_case("bool_for_number", replaced(g, "dt_s = \"auto\"", "dt_s = true"),
               {"{0}" + at(g, "dt_s"), "time.dt_s", "boolean"});
    glass_case("date_for_number", replaced(g, "dt_s = \"auto\"", "dt_s = 1979-05-27"),
               {"{0}" + at(g, "dt_s"), "time.dt_s", "date"});
    glass_case("scalar_for_vector", replaced(g, "gravity_m_s2 = [0.0, 0.0, 0.0]", "gravity_m_s2 = 9.81"),
               {"{0}" + at(g, "gravity_m_s2"), "gravity_m_s2", "expected an array"});
    glass_case("short_vector", replaced(g, "gravity_m_s2 = [0.0, 0.0, 0.0]", "gravity_m_s2 = [0.0, 0.0]"),
               {"{0}" + at(g, "gravity_m_s2"), "gravity_m_s2", "3 numbers"});
    glass_case("string_in_vector",
               replaced(g, "velocity_m_s = [0.0, 0.0, -10.0]", "velocity_m_s = [0.0, \"up\", -10.0]"),
               {"{0}" + at(g, "velocity_m_s"), "impact.projectile.velocity_m_s", "element 1"});
    glass_case("table_for_array_of_tables", replaced(g, "[[materials]]", "[materials]"),
               {"{0}" + at(g, "[[materials]]"), "materials", "array of tables"});
    glass_case("float_for_integer",
               replaced(g, "target = \"sphere\"", "target = \"sphere\"\nseries_every = 1.5"),
               {"{0}:", "impact.series_every", "integer"});
    // --- missing sections and keys ---
    glass_case("missing_scenario", replaced(g, "scenario = \"impact\"", ""),
               {"{0}:1:", "scenario", "missing"});
    glass_case("missing_impact_section", g.substr(0, g.find("[impact]")), {"{0}:1:", "impact", "missing"});
    glass_case("missing_materials", replaced(g, "[[materials]]", "[[materialz]]"),
               {"{0}:", "materials", "at least one"});
    glass_case("missing_required_number", replaced(g, "youngs_modulus_pa = 4.8e10", ""),
               {"{0}" + at(g, "[[materials]]"), "materials[0].youngs_modulus_pa", "missing"});
    // --- non-finite and out-of-range numbers ---
    glass_case("nan", replaced(g, "density_kg_m3 = 2800.0", "density_kg_m3 = nan"),
               {"{0}" + at(g, "density_kg_m3"), "finite"});
    glass_case("inf", replaced(g, "youngs_modulus_pa = 4.8e10", "youngs_modulus_pa = inf"),
               {"{0}" + at(g, "youngs_modulus_pa"), "materials[0].youngs_modulus_pa", "finite"});
    glass_case("minus_inf", replaced(g, "friction = 0.35", "friction = -inf"),
               {"{0}" + at(g, "friction"), "materials[0].friction", "finite"});
    glass_case("nan_in_vector",
               replaced(g, "velocity_m_s = [0.0, 0.0, -10.0]", "velocity_m_s = [0.0, nan, -10.0]"),
               {"{0}" + at(g, "velocity_m_s"), "impact.projectile.velocity_m_s", "element 1"});
    glass_case("poisson_out_of_range", replaced(g, "poisson_ratio = 0.20", "poisson_ratio = 0.7"),
               {"{0}" + at(g, "poisson_ratio"), "materials[0].poisson_ratio", "(-1, 0.5)"});
    glass_case("yield_pressure_zero",
               replaced(g, "poisson_ratio = 0.20", "poisson_ratio = 0.20\ncontact_yield_pressure_mpa = 0"),
               {"{0}" + std::string(":") +
                    std::to_string(std::stoi(at(g, "poisson_ratio = 0.20").substr(1)) + 1) + ":",
                "materials[0].contact_yield_pressure_mpa", "(0,"});
    glass_case("crush_outside_drop_weight",
               replaced(g, "poisson_ratio = 0.20",
                        "poisson_ratio = 0.20\ncrush_strength_mpa = 300\ncrush_reference_diameter_mm = 1\n"
                        "crush_weibull_modulus = 6"),
               {"{0}" + at(g, "\nscenario"), "scenario", "drop_weight"});
    glass_case("negative_radius", replaced(g, "radius_m = 0.010", "radius_m = -0.010"),
               {"{0}" + at(g, "radius_m"), "impact.projectile.radius_m", "positive"});
    glass_case("zero_integer", replaced(g, "target = \"sphere\"", "target = \"sphere\"\nseries_every = 0"),
               {"{0}" + std::string(":") + std::to_string(std::stoi(at(g, "target = ").substr(1)) + 1) + ":",
                "impact.series_every", "[1,"});
    glass_case("safety_factor_zero", replaced(g, "[time]", "[time]\nsafety_factor = 0"),
               {"{0}" + std::string(":") + std::to_string(std::stoi(at(g, "[time]").substr(1)) + 1) + ":",
                "time.safety_factor", "(0, 1]"});
    glass_case("negative_skin", g + "\n[neighbor]\nskin_m = -1e-4\n",
               {"{0}:", "neighbor.skin_m", "(0, 0.1]"});
    glass_case("huge_skin", g + "\n[neighbor]\nskin_m = 5.0\n", {"{0}:", "neighbor.skin_m", "(0, 0.1]"});
    // [contact]: the law's name and each law's own keys (physics/contact/linear_spring.hpp).
    auto contact_case = [&](const std::string& name, const std::string& table, const std::string& line_of,
                            const std::string& key, const std::string& word) {
        const std::string text = g + "\n[contact]\n" + table;
        glass_case(name, text, {"{0}" + at(text, "\n" + line_of), key, word});
    };
    const std::string linear = "law = \"linear_spring\"\n";
    contact_case("contact_law_unknown", "law = \"hooke\"\n", "law", "contact.law", "\"linear_spring\"");
    contact_case("linear_stiffness_missing", linear, "[contact]", "contact.normal_stiffness_n_m", "missing");
    contact_case("linear_stiffness_zero", linear + "normal_stiffness_n_m = 0\n", "normal_stiffness_n_m",
                 "contact.normal_stiffness_n_m", "(0,");
    contact_case("linear_stiffness_huge", linear + "normal_stiffness_n_m = 1e16\n", "normal_stiffness_n_m",
                 "contact.normal_stiffness_n_m", "(0,");
    contact_case("linear_ratio_negative",
                 linear + "normal_stiffness_n_m = 1e7\ntangential_stiffness_ratio = -1\n",
                 "tangential_stiffness_ratio", "contact.tangential_stiffness_ratio", "[0, 10]");
    contact_case("linear_with_rolling", linear + "normal_stiffness_n_m = 1e7\nrolling = \"epsd\"\n",
                 "rolling", "contact.rolling", "only used");
    contact_case("linear_with_normal_damping",
                 linear + "normal_stiffness_n_m = 1e7\nnormal_damping = \"edem\"\n", "normal_damping",
                 "contact.normal_damping", "only used");
    contact_case("hertz_with_linear_stiffness", "normal_stiffness_n_m = 1e7\n", "normal_stiffness_n_m",
                 "contact.normal_stiffness_n_m", "only used");
    {
        const std::string text =
            replaced(g, "poisson_ratio = 0.20", "poisson_ratio = 0.20\ncontact_yield_pressure_mpa = 500") +
            "\n[contact]\n" + linear + "normal_stiffness_n_m = 1e7\n";
        glass_case("linear_with_yield_pressure", text,
                   {"{0}" + at(text, "\nlaw ="), "contact.law", "elastic"});
    }
    glass_case("skin_word", g + "\n[neighbor]\nskin_m = \"large\"\n",
               {"{0}:", "neighbor.skin_m", "\"auto\""});
    glass_case("unknown_neighbor_key", g + "\n[neighbor]\nevery = 10\n",
               {"{0}:", "neighbor.every", "unknown key"});
    // --- wrong names and inconsistent values ---
    glass_case("unknown_choice", replaced(g, "target = \"sphere\"", "target = \"ball\""),
               {"{0}" + at(g, "target ="), "impact.target", "\"wall\""});
    glass_case("unknown_material", replaced(g, "material = \"glass\"", "material = \"glas\""),
               {"{0}" + at(g, "material = \"glass\""), "impact.projectile.material", "unknown material"});
    glass_case("duplicate_material",
               replaced(g, "[time]",
                        "[[materials]]\nname = \"glass\"\ndensity_kg_m3 = 1.0\n"
                        "youngs_modulus_pa = 1.0\npoisson_ratio = 0.2\n\n[time]"),
               {"{0}" + std::string(":") + std::to_string(std::stoi(at(g, "[time]").substr(1)) + 1) + ":",
                "materials[1].name", "twice"});
    glass_case("not_approaching",
               replaced(g, "velocity_m_s = [0.0, 0.0, -10.0]", "velocity_m_s = [0.0, 0.0, 10.0]"),
               {"{0}:", "impact.projectile", "approach"});

    // --- drop weight cases and the files they refer to ---
    const std::string d = dwt();
    auto dwt_case = [&](const std::string& name, const std::string& text, std::vector<std::string> expect,
                        std::vector<Fixture> more = {}) {
        std::vector<Fixture> files{{"case.toml", text}};
        files.insert(files.end(), more.begin(), more.end());
        c.push_back({name, files, check, std::move(expect)});
    };
    {
        std::string no_tests = d.substr(0, d.find("[[drop_weight.tests]]"));
        dwt_case("dwt_no_tests", no_tests,
                 {"{0}" + at(d, "[drop_weight]"), "drop_weight.tests", "at least one"});
    }
    dwt_case("yield_pressure_on_rigid",
             replaced(d, "rigid = true", "rigid = true\ncontact_yield_pressure_mpa = 500"),
             {"{0}" + std::string(":") + std::to_string(std::stoi(at(d, "rigid = true").substr(1)) + 1) + ":",
              "contact_yield_pressure_mpa", "does not yield"});
    {
        const std::string ore = "restitution = 0.5\nfriction = 0.5\n";
        auto crushable = [&](const std::string& keys) { return replaced(d, ore, ore + keys); };
        const std::string zero =
            crushable("crush_strength_mpa = 0\ncrush_reference_diameter_mm = 1\ncrush_weibull_modulus = 6\n");
        dwt_case("crush_strength_zero", zero,
                 {"{0}" + at(zero, "crush_strength_mpa"), "materials[0].crush_strength_mpa", "(0,"});
        const std::string no_strength = crushable("crush_weibull_modulus = 6\n");
        dwt_case("crush_without_strength", no_strength,
                 {"{0}" + at(no_strength, "crush_weibull_modulus"), "materials[0].crush_weibull_modulus",
                  "crush_strength_mpa"});
        const std::string no_modulus =
            crushable("crush_strength_mpa = 300\ncrush_reference_diameter_mm = 1\n");
        dwt_case("crush_without_modulus", no_modulus,
                 {"{0}:", "materials[0].crush_weibull_modulus", "missing"});
        const std::string remnant = crushable(
            "crush_strength_mpa = 300\ncrush_reference_diameter_mm = 1\ncrush_weibull_modulus = 6\n"
            "crush_remnant_ratio = 1.0\n");
        dwt_case("crush_remnant_whole", remnant,
                 {"{0}" + at(remnant, "crush_remnant_ratio"), "materials[0].crush_remnant_ratio", "(0, 1)"});
        const std::string rigid = replaced(d, "rigid = true", "rigid = true\ncrush_strength_mpa = 300");
        dwt_case("crush_on_rigid", rigid,
                 {"{0}" + at(rigid, "crush_strength_mpa"), "crush_strength_mpa", "does not crush"});
    }
    dwt_case(
        "dwt_sieves_ascending", replaced(d, "replicates = 1", "replicates = 1\nsieves_mm = [1.0, 2.0]"),
        {"{0}" + std::string(":") + std::to_string(std::stoi(at(d, "replicates = 1").substr(1)) + 1) + ":",
         "drop_weight.sieves_mm", "descending"});
    dwt_case("dwt_energy_and_height",
             replaced(d, "ecs_kwh_t = 0.10", "ecs_kwh_t = 0.10\ndrop_height_cm = 50"),
             {"{0}" + at(d, "ecs_kwh_t = 0.10"), "drop_weight.tests[0].ecs_kwh_t", "exactly one"});
    dwt_case("dwt_replicates_zero", replaced(d, "replicates = 1", "replicates = 0"),
             {"{0}" + at(d, "replicates = 1"), "drop_weight.replicates", "[1,"});
    {
        // The full-stroke, pose and side-by-side keys, each on the line after `replicates`.
        const std::string next =
            std::string(":") + std::to_string(std::stoi(at(d, "replicates = 1").substr(1)) + 1) + ":";
        auto after_replicates = [&](const std::string& name, const std::string& line, const std::string& key,
                                    const std::string& why) {
            dwt_case(name, replaced(d, "replicates = 1", "replicates = 1\n" + line),
                     {"{0}" + next, key, why});
        };
        after_replicates("dwt_quiet_fraction_above_one", "quiet_break_fraction = 2",
                         "drop_weight.quiet_break_fraction", "[0, 1]");
        after_replicates("dwt_rest_speed_zero", "rest_speed_fraction = 0.0",
                         "drop_weight.rest_speed_fraction", "(0, 1]");
        after_replicates("dwt_quiet_time_zero", "quiet_time_s = 0", "drop_weight.quiet_time_s", "positive");
        after_replicates("dwt_unknown_pose", "pose = \"tumbled\"", "drop_weight.pose", "\"random_face\"");
        after_replicates("dwt_lump_cov_negative", "lump_strength_cov = -0.1", "drop_weight.lump_strength_cov",
                         "[0, 10]");
        after_replicates("dwt_lumps_at_once_negative", "lumps_at_once = -1", "drop_weight.lumps_at_once",
                         "[0,");
        after_replicates("dwt_frame_replicates_negative", "frame_replicates = -2",
                         "drop_weight.frame_replicates", "[0,");
        after_replicates("dwt_series_interval_zero", "series_interval_s = 0.0",
                         "drop_weight.series_interval_s", "positive");
        after_replicates("dwt_failed_lumps_word", "failed_lumps = \"ignore\"", "drop_weight.failed_lumps",
                         "\"keep\"");
        after_replicates("dwt_max_time_negative", "max_time_s = -1.0", "drop_weight.max_time_s", "positive");
        after_replicates("dwt_bootstrap_samples_few", "bootstrap_samples = 50",
                         "drop_weight.bootstrap_samples", "at least 100");
        after_replicates("dwt_bootstrap_samples_negative", "bootstrap_samples = -1",
                         "drop_weight.bootstrap_samples", "[0,");
        after_replicates("dwt_lumps_per_test_zero", "lumps_per_test = 0", "drop_weight.lumps_per_test",
                         "[1,");
    }
    dwt_case("dwt_recheck_negative", replaced(d, "[time]", "[time]\nrecheck_every_steps = -5"),
             {"{0}" + std::string(":") + std::to_string(std::stoi(at(d, "[time]").substr(1)) + 1) + ":",
              "time.recheck_every_steps", "[0,"});
    dwt_case("dwt_bond_step_unknown", replaced(d, "[time]", "[time]\nbond_step = \"lanczos\""),
             {"{0}" + std::string(":") + std::to_string(std::stoi(at(d, "[time]").substr(1)) + 1) + ":",
              "time.bond_step", "spectral"});
    dwt_case("dwt_missing_measured_csv", replaced(d, "dwt_gold_ore_table2.csv", "no_such_table.csv"),
             {"{0}" + at(d, "measured_psd_csv"), "drop_weight.measured_psd_csv", "no such file"});
    dwt_case("dwt_missing_paper_csv", replaced(d, "paper_simulated_psd_table6.csv", "no_such_table.csv"),
             {"{0}" + at(d, "paper_psd_csv"), "drop_weight.paper_psd_csv", "no such file"});
    dwt_case(
        "dwt_paper_csv_without_measured",
        replaced(d, "measured_psd_csv = \"" + shared_data + "/dwt_gold_ore_table2.csv\"\n", ""),
        {"{0}" + std::string(":") + std::to_string(std::stoi(at(d, "paper_psd_csv").substr(1)) - 1) + ":",
         "drop_weight.paper_psd_csv", "needs measured_psd_csv"});
    {
        // An energy the measured table lacks: the paper's table names the column (check scores it).
        const std::string wrong = replaced(table6(), "pct_E1.00", "pct_E2.00");
        dwt_case("dwt_paper_csv_energy_not_measured",
                 replaced(d, shared_data + "/paper_simulated_psd_table6.csv", "paper.csv"),
                 {"{1}" + at(wrong, "\nsieve_mm,"), "pct_E2.00", "no measured series"},
                 {{"paper.csv", wrong}});
    }
    dwt_case("dwt_missing_bond_table", replaced(d, "bond_parameters_table3.csv", "no_such_table.csv"),
             {"{0}" + at(d, "table_csv"), "bonds.table_csv", "no such file"});
    // A name the file system rejects (longer than NAME_MAX and PATH_MAX): found by libFuzzer, it used to
    // escape as std::filesystem_error and abort.
    dwt_case("dwt_bond_table_name_too_long",
             replaced(d, "bond_parameters_table3.csv", std::string(5000, 'x') + ".csv"),
             {"{0}" + at(d, "table_csv"), "bonds.table_csv", "no such file"});
    dwt_case("dwt_measured_csv_name_too_long",
             replaced(d, "dwt_gold_ore_table2.csv", std::string(5000, 'y') + ".csv"),
             {"{0}" + at(d, "measured_psd_csv"), "drop_weight.measured_psd_csv", "no such file"});
    {
        const std::string wrong = replaced(table2(), "\nsieve_mm,", "\nsieve,");
        dwt_case("dwt_measured_csv_wrong_columns",
                 replaced(d, shared_data + "/dwt_gold_ore_table2.csv", "measured.csv"),
                 {"{1}" + at(wrong, "\nsieve,"), "sieve_mm", "missing column"}, {{"measured.csv", wrong}});
    }
    {
        const std::string hdr = "d_a_mm,d_b_mm,kn_g2,kt_g2,sigma_c_pa,tau_c_pa,r0_mm\n";
        const std::string dd = replaced(d, shared_data + "/bond_parameters_table3.csv", "bonds.csv");
        dwt_case("dwt_bond_table_not_a_number", dd, {"{1}:3:", "kn_g2", "finite number"},
                 {{"bonds.csv", "# Table 3\n" + hdr + "1,1,x,1,1,1,1.1\n"}});
        dwt_case("dwt_bond_table_missing_column", dd, {"{1}:1:", "r0_mm", "no such column"},
                 {{"bonds.csv", "d_a_mm,d_b_mm,kn_g2,kt_g2,sigma_c_pa,tau_c_pa\n1,1,1,1,1,1\n"}});
        dwt_case(
            "dwt_bond_table_duplicate_column", dd, {"{1}:1:", "kn_g2", "duplicate column"},
            {{"bonds.csv", "d_a_mm,d_b_mm,kn_g2,kt_g2,sigma_c_pa,tau_c_pa,r0_mm,kn_g2\n1,1,1,1,1,1,1,1\n"}});
        dwt_case("dwt_bond_table_short_row", dd, {"{1}:2:", "expected 7 fields"},
                 {{"bonds.csv", hdr + "1,1,1,1\n"}});
        dwt_case("dwt_bond_table_nan", dd, {"{1}:2:", "sigma_c_pa", "finite"},
                 {{"bonds.csv", hdr + "1,1,1,1,nan,1,1\n"}});
    }
    {
        // Rock-style bond keys and the strength scatter: a case with one rule for every pair,
        // [bonds.all_pairs].
        const std::string rock =
            "[bonds.all_pairs]\nnormal_modulus_pa = 2e10\nshear_to_normal_stiffness_ratio = 0.4\n"
            "tensile_strength_mpa = 30\nshear_to_tensile_strength_ratio = 1.5\n\n[specimen]";
        const std::string a_bonds = replaced(
            replaced(replaced(d, "table_csv = \"" + shared_data + "/bond_parameters_table3.csv\"\n", ""),
                     "group = 2\n", ""),
            "[specimen]", rock);
        // The expected line: that of `anchor` (default: `from`) in the unedited text, plus `offset`.
        auto bond_key = [&](const std::string& name, const std::string& from, const std::string& to,
                            const std::string& key, const std::string& word, int offset = 0,
                            std::string anchor = "") {
            const std::string line = at(a_bonds, anchor.empty() ? from : anchor);
            dwt_case(name, replaced(a_bonds, from, to),
                     {"{0}:" + std::to_string(std::stoi(line.substr(1)) + offset) + ":", key, word});
        };
        bond_key("bond_tensile_mpa_negative", "tensile_strength_mpa = 30", "tensile_strength_mpa = -30",
                 "bonds.all_pairs.tensile_strength_mpa", "positive");
        bond_key("bond_tensile_mpa_and_pa", "tensile_strength_mpa = 30",
                 "tensile_strength_mpa = 30\ntensile_strength_pa = 3e7",
                 "bonds.all_pairs.tensile_strength_pa", "exactly one", 1);
        bond_key("bond_tensile_missing", "tensile_strength_mpa = 30\n", "",
                 "bonds.all_pairs.tensile_strength_pa", "exactly one", 0, "[bonds.all_pairs]");
        bond_key("bond_shear_mpa_zero", "shear_to_tensile_strength_ratio = 1.5", "shear_strength_mpa = 0",
                 "bonds.all_pairs.shear_strength_mpa", "positive");
        bond_key("bond_shear_strength_ratio_out_of_range", "shear_to_tensile_strength_ratio = 1.5",
                 "shear_to_tensile_strength_ratio = 20", "bonds.all_pairs.shear_to_tensile_strength_ratio",
                 "(0, 10]");
        bond_key("bond_shear_strength_ratio_and_mpa", "shear_to_tensile_strength_ratio = 1.5",
                 "shear_to_tensile_strength_ratio = 1.5\nshear_strength_mpa = 40",
                 "bonds.all_pairs.shear_strength_mpa", "exactly one", 1);
        bond_key("bond_stiffness_ratio_zero", "shear_to_normal_stiffness_ratio = 0.4",
                 "shear_to_normal_stiffness_ratio = 0", "bonds.all_pairs.shear_to_normal_stiffness_ratio",
                 "(0, 10]");
        bond_key("bond_stiffness_ratio_and_modulus", "shear_to_normal_stiffness_ratio = 0.4",
                 "shear_to_normal_stiffness_ratio = 0.4\nshear_modulus_pa = 8e9",
                 "bonds.all_pairs.shear_modulus_pa", "exactly one", 1);
        bond_key("bond_all_pairs_with_types", "normal_modulus_pa = 2e10",
                 "normal_modulus_pa = 2e10\ntypes = [\"d1\", \"d2\"]", "bonds.all_pairs.types", "unknown key",
                 1);
        bond_key("bond_all_pairs_not_a_table", "[bonds.all_pairs]", "[[bonds.all_pairs]]", "bonds.all_pairs",
                 "table");
        // An inline pair with both tensile forms given (the error at the second, 5 lines below its header).
        bond_key("bond_pair_tensile_mpa_and_pa", "[bonds.all_pairs]",
                 "[[bonds.pairs]]\ntypes = [\"d1\", \"d1\"]\nnormal_stiffness_n_m3 = "
                 "1e12\nshear_stiffness_n_m3 = 4e11\n"
                 "tensile_strength_pa = 3e7\ntensile_strength_mpa = 30\nshear_strength_mpa = "
                 "45\n[bonds.all_pairs]",
                 "bonds.pairs[0].tensile_strength_mpa", "exactly one", 5);
        // The scatter keys, in [bonds] (after contact_radius_offset_mm); a missing one is named at [bonds].
        const std::string off = "contact_radius_offset_mm = 0.1";
        bond_key("bond_law_unknown", off, off + "\nlaw = \"hertz_mindlin\"", "bonds.law", "\"parallel_bond\"",
                 1);
        bond_key("scatter_unknown_distribution", off, off + "\nstrength_distribution = \"gaussian\"",
                 "bonds.strength_distribution", "\"weibull\"", 1);
        bond_key("scatter_weibull_without_modulus", off, off + "\nstrength_distribution = \"weibull\"",
                 "bonds.weibull_modulus", "required", 0, "[bonds]");
        bond_key("scatter_lognormal_without_cov", off, off + "\nstrength_distribution = \"lognormal\"",
                 "bonds.strength_cov", "required", 0, "[bonds]");
        bond_key("scatter_weibull_modulus_zero", off,
                 off + "\nweibull_modulus = 0\nstrength_distribution = \"weibull\"", "bonds.weibull_modulus",
                 "[0.5, 100]", 1);
        bond_key("scatter_cov_negative", off,
                 off + "\nstrength_cov = -0.2\nstrength_distribution = \"lognormal\"", "bonds.strength_cov",
                 "(0, 10]", 1);
        bond_key("scatter_modulus_without_weibull", off, off + "\nweibull_modulus = 5",
                 "bonds.weibull_modulus", "only used", 1);
        bond_key("scatter_cov_with_weibull", off,
                 off + "\nstrength_cov = 0.3\nstrength_distribution = \"weibull\"\nweibull_modulus = 5",
                 "bonds.strength_cov", "only used", 1);
        bond_key("flaw_count_mean_negative", off, off + "\nflaw_count_mean = -1\nflaw_strength_factor = 0.2",
                 "bonds.flaw_count_mean", "[0, 50]", 1);
        bond_key("flaw_count_mean_without_factor", off, off + "\nflaw_count_mean = 2",
                 "bonds.flaw_count_mean", "flaw_strength_factor", 1);
        bond_key("flaw_strength_factor_above_one", off,
                 off + "\nflaw_count_mean = 2\nflaw_strength_factor = 1.5", "bonds.flaw_strength_factor",
                 "(0, 1]", 2);
        bond_key("flaw_strength_factor_zero", off, off + "\nflaw_count_mean = 2\nflaw_strength_factor = 0",
                 "bonds.flaw_strength_factor", "(0, 1]", 2);
    }
    {
        // The irregular envelope's keys, after `shape` in [specimen] (its line + 1); size_mm stays as the
        // prism the counts were set for.
        const std::string poly = replaced(d, "shape = \"prism\"", "shape = \"polyhedron\"");
        const int shape_line = std::stoi(at(poly, "shape = ").substr(1));
        auto poly_key = [&](const std::string& name, const std::string& text, const std::string& key,
                            const std::string& word, int line) {
            dwt_case(name, text, {"{0}:" + std::to_string(line) + ":", key, word});
        };
        auto with = [&](const std::string& lines) {
            return replaced(poly, "shape = \"polyhedron\"", "shape = \"polyhedron\"\n" + lines);
        };
        poly_key("polyhedron_faces_too_few", with("faces = 3"), "specimen.faces", "[6, 100]", shape_line + 1);
        poly_key("polyhedron_faces_not_whole", with("faces = 12.5"), "specimen.faces", "whole number",
                 shape_line + 1);
        poly_key("polyhedron_faces_range_reversed", with("faces = [20, 12]"), "specimen.faces", "lo <= hi",
                 shape_line + 1);
        poly_key("polyhedron_faces_range_too_many", with("faces = [101, 120]"), "specimen.faces", "[6, 100]",
                 shape_line + 1);
        poly_key("polyhedron_elongation_above_one", with("elongation = 1.5"), "specimen.elongation",
                 "[0.3, 1]", shape_line + 1);
        poly_key("polyhedron_elongation_range_low", with("elongation = [0.1, 0.8]"), "specimen.elongation",
                 "[0.3, 1]", shape_line + 1);
        poly_key("polyhedron_flatness_three_values", with("flatness = [0.5, 0.6, 0.7]"), "specimen.flatness",
                 "two values", shape_line + 1);
        poly_key("polyhedron_flatness_not_a_number", with("flatness = \"flat\""), "specimen.flatness",
                 "number", shape_line + 1);
        poly_key("polyhedron_fraction_reversed", with("sieve_fraction_mm = [45.0, 37.5]"),
                 "specimen.sieve_fraction_mm", "lower sieve", shape_line + 1);
        poly_key("polyhedron_fraction_negative", with("sieve_fraction_mm = [-1.0, 45.0]"),
                 "specimen.sieve_fraction_mm", "positive", shape_line + 1);
        poly_key("polyhedron_fraction_one_value", with("sieve_fraction_mm = [40.0]"),
                 "specimen.sieve_fraction_mm", "[lower, upper]", shape_line + 1);
        poly_key("polyhedron_fill_and_size", with("fill_fraction = 0.5"), "specimen.fill_fraction",
                 "not both", shape_line + 1);
        poly_key("polyhedron_fill_too_high",
                 replaced(with("fill_fraction = 0.7"), "size_mm = [16.0, 16.0, 16.0]\n", ""),
                 "specimen.fill_fraction", "0.64", shape_line + 1);
        poly_key("polyhedron_no_solid_fraction", replaced(poly, "size_mm = [16.0, 16.0, 16.0]\n", ""),
                 "specimen.counts", "fill_fraction", std::stoi(at(poly, "counts = ").substr(1)) - 1);
        poly_key("polyhedron_keys_with_a_prism",
                 replaced(d, "shape = \"prism\"", "shape = \"prism\"\nfaces = 12"), "specimen.faces",
                 "only used with shape", shape_line + 1);
    }
    {
        const std::string ds = dwt_with_specimen_dir();
        dwt_case("dwt_specimen_dir_missing", ds,
                 {"{0}" + at(ds, "specimen_dir"), "drop_weight.specimen_dir", "particles.csv"});
        dwt_case("dwt_specimen_dir_failed_build", ds,
                 {"{0}" + at(ds, "specimen_dir"), "drop_weight.specimen_dir", "failed"},
                 {{"spec/particles.csv", particles_header},
                  {"spec/bonds.csv", bonds_header},
                  {"spec/status.json", R"({"status": "failed", "reason": "packing did not relax"})"}});
        dwt_case("dwt_specimen_dir_bad_status_file", ds,
                 {"{0}" + at(ds, "specimen_dir"), "{3}", "not an orebreak status file"},
                 {{"spec/particles.csv", particles_header},
                  {"spec/bonds.csv", bonds_header},
                  {"spec/status.json", "{]"}});
        // Rows of a prebuilt specimen are read when the run starts.
        c.push_back(
            {"dwt_specimen_particles_bad_row",
             {{"case.toml", ds},
              {"spec/particles.csv",
               particles_header + "0,0,gold_ore,0,0,0,0.0005,1e-6\n1,0,gold_ore,0.001,zero,0,0.0005,1e-6\n"},
              {"spec/bonds.csv", bonds_header}},
             {"run", "{0}", "--out", "{dir}/out", "--threads", "1"},
             {"{1}:3:", "y_m", "finite number"}});
        c.push_back({"dwt_specimen_unknown_material",
                     {{"case.toml", ds},
                      {"spec/particles.csv", particles_header + "0,0,granite,0,0,0,0.0005,1e-6\n"},
                      {"spec/bonds.csv", bonds_header}},
                     {"run", "{0}", "--out", "{dir}/out", "--threads", "1"},
                     {"{1}:2:", "material", "granite"}});
        c.push_back({"dwt_specimen_bond_to_nowhere",
                     {{"case.toml", ds},
                      {"spec/particles.csv", particles_header + "0,0,gold_ore,0,0,0,0.0005,1e-6\n"},
                      {"spec/bonds.csv", bonds_header + "0,7,1e-4,1,1,1,1,0\n"}},
                     {"run", "{0}", "--out", "{dir}/out", "--threads", "1"},
                     {"{2}:2:", "id_a", "particle ids"}});
    }

    // --- specimen files ---
    const std::string p = prism();
    auto spec_case = [&](const std::string& name, const std::string& text, std::vector<std::string> expect) {
        c.push_back({name,
                     {{"spec.toml", text}},
                     {"specimen", "{0}", "--out", "{dir}/out", "--threads", "1"},
                     std::move(expect)});
    };
    spec_case("spec_unknown_key", replaced(p, "seed = 1", "seed = 1\ncolour = \"grey\""),
              {"{0}" + std::string(":") + std::to_string(std::stoi(at(p, "seed = 1").substr(1)) + 1) + ":",
               "specimen.colour", "unknown key"});
    spec_case("spec_negative_count", replaced(p, "d1 = 2500", "d1 = -5"),
              {"{0}" + at(p, "counts"), "specimen.counts.d1", "[0,"});
    spec_case("spec_unknown_type_count", replaced(p, "d1 = 2500", "d1 = 2500, d9 = 1"),
              {"{0}" + at(p, "counts"), "specimen.counts.d9", "unknown key"});
    spec_case("spec_missing_bonds", replaced(p, "[bonds]", "[bondz]"), {"{0}:", "bonds", "missing"});
    spec_case("spec_nan_diameter", replaced(p, "diameter_mm = 1.0", "diameter_mm = nan"),
              {"{0}" + at(p, "diameter_mm = 1.0"), "particle_types[0].diameter_mm", "finite"});
    spec_case("spec_huge_envelope_from_fractions",
              replaced(replaced(p, "counts = { d1 = 2500, d2 = 1500, d3 = 2000 }",
                                "volume_fractions = { d1 = 0.5, d3 = 0.5 }\nfill_fraction = 0.6"),
                       "size_mm = [40.0, 40.0, 39.0]", "size_mm = [40000.0, 40000.0, 39000.0]"),
              {"{0}" + at(p, "counts"), "specimen.volume_fractions", "at most"});
    spec_case("spec_counts_and_fractions",
              replaced(p, "seed = 1", "seed = 1\nvolume_fractions = { d1 = 1.0 }"),
              {"{0}" + at(p, "counts"), "specimen.counts", "either"});
    spec_case("spec_empty_file", "", {"{0}:1:", "materials", "at least one"});
    spec_case(
        "spec_scatter_cov_zero",
        replaced(p, "contact_radius_offset_mm = 0.1",
                 "contact_radius_offset_mm = 0.1\nstrength_distribution = \"lognormal\"\nstrength_cov = 0"),
        {"{0}:" + std::to_string(std::stoi(at(p, "contact_radius_offset_mm").substr(1)) + 2) + ":",
         "bonds.strength_cov", "(0, 10]"});

    // --- PSD CSVs (score) ---
    auto score_case = [&](const std::string& name, const std::string& text, std::vector<std::string> expect) {
        c.push_back({name,
                     {{"simulated.csv", text}},
                     {"score", "--measured", shared_data + "/dwt_gold_ore_table2.csv", "--simulated", "{0}"},
                     std::move(expect)});
    };
    const std::string t6 = table6();
    score_case("csv_empty", "", {"{0}", "empty CSV"});
    score_case("csv_header_only", "sieve_mm,pct_E0.10\n", {"{0}:1:", "sieve_mm", "pan row"});
    score_case("csv_bad_energy_column", replaced(t6, "pct_E0.10", "pct_Efoo"),
               {"{0}" + at(t6, "\nsieve_mm,"), "pct_Efoo", "positive number"});
    score_case("csv_unknown_column", replaced(t6, "pct_E0.10", "percent"),
               {"{0}" + at(t6, "\nsieve_mm,"), "percent", "unknown column"});
    score_case("csv_empty_column_name", replaced(t6, "sieve_mm,pct_E0.10", "sieve_mm,,pct_E0.10"),
               {"{0}" + at(t6, "\nsieve_mm,"), "no name"});
    score_case("csv_duplicate_column", replaced(t6, "pct_E0.25", "pct_E0.10"),
               {"{0}" + at(t6, "\nsieve_mm,"), "pct_E0.10", "duplicate"});
    score_case("csv_missing_sieve_column", replaced(t6, "\nsieve_mm,", "\nsieve,"),
               {"{0}" + at(t6, "\nsieve_mm,"), "sieve_mm", "missing column"});
    score_case("csv_nan", replaced(t6, "14.75", "nan"), {"{0}" + at(t6, "14.75"), "pct_E0.10", "finite"});
    score_case("csv_inf", replaced(t6, "14.75", "inf"), {"{0}" + at(t6, "14.75"), "pct_E0.10", "finite"});
    score_case("csv_short_row", replaced(t6, "37.50,14.75,0.00,0.00", "37.50,14.75,0.00"),
               {"{0}" + at(t6, "37.50,"), "expected 4 fields"});
    score_case("csv_truncated", t6.substr(0, t6.find("26.50") + 9),
               {"{0}" + at(t6, "26.50"), "expected 4 fields"});
    score_case("csv_binary_garbage", garbage(4096, true), {"{0}:", "NUL"});
    score_case("csv_text_garbage", garbage(4096, false), {"{0}:"});
    score_case("csv_percent_out_of_range", replaced(t6, "14.75", "120.0"),
               {"{0}" + at(t6, "14.75"), "pct_E0.10", "[0, 100]"});
    score_case("csv_sum_not_100", replaced(t6, "14.75", "24.75"),
               {"{0}" + at(t6, "\nsieve_mm,"), "pct_E0.10", "sum"});
    score_case("csv_sieves_ascending", replaced(t6, "26.50", "46.50"),
               {"{0}" + at(t6, "26.50"), "sieve_mm", "descending"});
    c.push_back({"csv_missing_file",
                 {},
                 {"score", "--measured", "{dir}/no_such.csv", "--simulated", "{dir}/no_such.csv"},
                 {"{dir}/no_such.csv", "cannot open"}});

    // --- rock tests: uniaxial_compression and brazilian ---
    {
        const std::string u = rock("ucs.toml");
        const std::string b = rock("brazilian.toml");
        const std::string rate = "strain_rate_per_s = 10.0";
        auto rock_case = [&](const std::string& name, const std::string& text,
                             std::vector<std::string> expect) {
            c.push_back({name, {{"case.toml", text}}, check, std::move(expect)});
        };
        rock_case("ucs_rate_zero", replaced(u, rate, "strain_rate_per_s = 0.0"),
                  {"{0}" + at(u, rate), "uniaxial_compression.strain_rate_per_s", "(0, 10000]"});
        rock_case("ucs_rate_word", replaced(u, rate, "strain_rate_per_s = \"slow\""),
                  {"{0}" + at(u, rate), "uniaxial_compression.strain_rate_per_s", "expected a number"});
        rock_case("ucs_stop_fraction_one",
                  replaced(u, "stop_load_fraction = 0.7", "stop_load_fraction = 1.0"),
                  {"{0}" + at(u, "stop_load_fraction"), "uniaxial_compression.stop_load_fraction", "(0, 1)"});
        rock_case("ucs_max_strain_negative", replaced(u, "max_strain = 0.03", "max_strain = -0.01"),
                  {"{0}" + at(u, "max_strain"), "uniaxial_compression.max_strain", "(0, 0.5]"});
        rock_case("ucs_frame_interval_negative",
                  replaced(u, "frame_interval_strain = 5e-4", "frame_interval_strain = -1"),
                  {"{0}" + at(u, "frame_interval_strain"), "uniaxial_compression.frame_interval_strain",
                   "[0, 0.5]"});
        rock_case("ucs_rate_check_number", replaced(u, "rate_check = true", "rate_check = 2"),
                  {"{0}" + at(u, "rate_check"), "uniaxial_compression.rate_check", "true or false"});
        rock_case("ucs_curve_interval_too_big", replaced(u, rate, rate + "\ncurve_interval_strain = 0.05"),
                  {"{0}" + std::string(":") + std::to_string(std::stoi(at(u, rate).substr(1)) + 1) + ":",
                   "uniaxial_compression.curve_interval_strain", "(0, 0.01]"});
        rock_case(
            "ucs_unknown_platen",
            replaced(u, "platen_material = \"steel_platen\"", "platen_material = \"glass\""),
            {"{0}" + at(u, "platen_material"), "uniaxial_compression.platen_material", "unknown material"});
        rock_case("ucs_unknown_key", replaced(u, rate, rate + "\nplaten_speed_m_s = 1"),
                  {"{0}:", "uniaxial_compression.platen_speed_m_s", "unknown key"});
        rock_case("ucs_missing_table", u.substr(0, u.find("[uniaxial_compression]")),
                  {"{0}:", "uniaxial_compression", "missing"});
        rock_case("ucs_sphere_specimen",
                  replaced(replaced(u, "shape = \"cylinder\"", "shape = \"sphere\""),
                           "diameter_mm = 20.0\nheight_mm = 40.0", "diameter_mm = 40.0"),
                  {"{0}" + at(u, "shape = \"cylinder\""), "specimen.shape", "cylinder or a prism"});
        rock_case(
            "ucs_random_rotation", replaced(u, "seed = 1", "seed = 1\nrandom_rotation = true"),
            {"{0}" + std::string(":") + std::to_string(std::stoi(at(u, "seed = 1").substr(1)) + 1) + ":",
             "specimen.random_rotation", "must be false"});
        rock_case("brazilian_prism",
                  replaced(replaced(b, "shape = \"cylinder\"", "shape = \"prism\""),
                           "diameter_mm = 30.0\nheight_mm = 15.0", "size_mm = [30.0, 30.0, 15.0]"),
                  {"{0}" + at(b, "shape = \"cylinder\""), "specimen.shape", "disc"});
        rock_case("brazilian_thick_disc", replaced(b, "height_mm = 15.0", "height_mm = 60.0"),
                  {"{0}" + at(b, "height_mm"), "specimen.height_mm", "thickness"});
        rock_case("brazilian_max_time_zero", replaced(b, rate, rate + "\nmax_time_s = 0"),
                  {"{0}" + std::string(":") + std::to_string(std::stoi(at(b, rate).substr(1)) + 1) + ":",
                   "brazilian.max_time_s", "positive"});
    }

    // --- --set overrides ---
    auto set_case = [&](const std::string& name, const std::string& assignment,
                        std::vector<std::string> expect) {
        c.push_back({name, {{"case.toml", g}}, {"check", "{0}", "--set", assignment}, std::move(expect)});
    };
    set_case("set_no_equals", "time.dt_s", {"--set", "time.dt_s", "key.path=value"});
    set_case("set_empty_key", "=1", {"--set", "key.path=value"});
    set_case("set_unknown_key", "time.bogus=1", {"--set", "time.bogus", "unknown key"});
    set_case("set_wrong_type", "impact.projectile.radius_m=big",
             {"--set", "impact.projectile.radius_m", "expected a number"});
    set_case("set_out_of_range", "materials.0.poisson_ratio=0.9",
             {"--set", "materials[0].poisson_ratio", "(-1, 0.5)"});
    set_case("set_nan", "time.safety_factor=nan", {"--set", "time.safety_factor", "finite"});
    set_case("set_index_out_of_range", "materials.5.friction=1",
             {"--set", "materials.5.friction", "out of range"});
    set_case("set_unknown_element", "materials.granite.friction=1",
             {"--set", "materials.granite.friction", "granite"});
    set_case("set_empty_part", "time..dt_s=1e-7", {"--set", "time..dt_s", "empty part"});
    set_case("set_through_scalar", "scenario.kind=1", {"--set", "scenario.kind", "not a table"});
    set_case("set_two_lines", "impact.projectile.radius_m=0.01\nx = 2",
             {"--set", "impact.projectile.radius_m", "one line"});

    // --- command line and output paths ---
    c.push_back({"missing_case_file",
                 {},
                 {"check", "{dir}/no_such_case.toml"},
                 {"{dir}/no_such_case.toml", "cannot open"}});
    c.push_back({"out_is_a_file",
                 {{"case.toml", g}, {"taken", "not a directory"}},
                 {"run", "{0}", "--out", "{1}"},
                 {"{1}", "not a directory"}});
    return c;
}

std::string substitute(std::string s, const fs::path& dir, const std::vector<Fixture>& files) {
    auto put = [&](const std::string& from, const std::string& to) {
        for (std::size_t pos = 0; (pos = s.find(from, pos)) != std::string::npos; pos += to.size())
            s.replace(pos, from.size(), to);
    };
    for (std::size_t k = 0; k < files.size(); ++k)
        put("{" + std::to_string(k) + "}", (dir / files[k].name).string());
    put("{dir}", dir.string());
    return s;
}

class MalformedInput : public ::testing::TestWithParam<Malformed> {};

TEST_P(MalformedInput, ExitCode2NamingFileLineAndKey) {
    const Malformed& m = GetParam();
    const fs::path dir = fs::temp_directory_path() / "orebreak_malformed" / m.name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (const Fixture& f : m.files) {
        fs::create_directories((dir / f.name).parent_path());
        std::ofstream(dir / f.name, std::ios::binary) << f.text;
    }
    std::vector<std::string> args;
    for (const std::string& a : m.args) args.push_back(substitute(a, dir, m.files));
    const ProcessResult r = run_process(OREBREAK_BINARY, args, 30.0);
    ASSERT_FALSE(r.timed_out) << "hang";
    ASSERT_EQ(r.signal, 0) << "killed by signal " << r.signal << "\n" << r.err;
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
    for (const std::string& e : m.expect)
        EXPECT_NE(r.err.find(substitute(e, dir, m.files)), std::string::npos)
            << "expected \"" << substitute(e, dir, m.files) << "\" in:\n"
            << r.err;
    fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Table, MalformedInput, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Malformed>& i) { return i.param.name; });

}  // namespace
