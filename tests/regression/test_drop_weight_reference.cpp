// Regression against a stored reference: the small drop weight example (360 bonded spheres, fixed seed),
// the 0.10 and 1.00 kWh/t tests cut at 4 ms, compared with tests/regression/data/drop_weight_small.json.
//
// There is no published answer for this specimen; the reference is orebreak's own earlier result, so the
// test catches unintended changes of the physics or the pipeline. With the same build the run is bit for
// bit the same; the tolerances absorb other compilers and libm versions, whose last-bit differences grow
// in a breaking granular assembly:
//   bonds broken, fragments:     10 % of the reference + 3
//   largest fragment, t10:       10 % of the reference + 0.5 (mm or %)
//   retained % per sieve class:  3 percentage points
//   delivered and dissipated energy, bond energy released: 5 % of the input energy
//
// A change of the arithmetic itself (the order of a sum) sends the breakage down another path that these
// tolerances do not cover: summing a bonded pair's bond and contact as one record moved the 1.00 kWh/t
// test's largest fragment from 20.1 to 16.5 mm (one fragment split in two) and regenerated the reference.
//
// Regenerate (after an intended change, say why in the commit):
//   OREBREAK_REGENERATE=1 build/release/tests/test_drop_weight_reference
// or tools/regenerate_references.sh.
#include "io/case_config.hpp"
#include "scenario/drop_weight.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>

using namespace ob;

namespace {

const std::string k_reference =
    std::string(OREBREAK_SOURCE_DIR) + "/tests/regression/data/drop_weight_small.json";

nlohmann::json outcome(const DropWeightResult& r) {
    const DropWeightRun& run = r.runs.at(0);
    nlohmann::json j;
    j["label"] = r.test.label;
    j["bonds_formed"] = run.bonds_formed;
    j["bonds_broken"] = run.bonds_broken;
    j["fragments"] = run.fragments.fragments.size();
    j["largest_fragment_mm"] = r.pooled.largest_size * 1e3;
    j["t10_pct"] = r.t.t10.value_or(0.0);
    j["retained_pct"] = r.pooled.retained_pct;
    j["input_energy_j"] = run.energy.input;
    j["delivered_energy_j"] = run.energy.delivered;
    j["contact_dissipation_j"] = run.energy.contact_dissipated;
    j["bond_energy_released_j"] = run.energy.bond_released;
    j["steps"] = run.steps;
    return j;
}

nlohmann::json simulate() {
    const std::string file = std::string(OREBREAK_SOURCE_DIR) + "/examples/drop_weight/small_dwt.toml";
    const CaseSpec spec = load_case(file, {"drop_weight.max_time_s=0.004"});
    const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    const DropWeightSetup setup = drop_weight_setup(spec, 1);
    nlohmann::json j;
    j["case"] = "examples/drop_weight/small_dwt.toml with drop_weight.max_time_s=0.004";
    for (std::size_t ti : {std::size_t{0}, std::size_t{2}})
        j["tests"].push_back(
            outcome(run_drop_weight(setup, std::get<DropWeightCase>(spec.scenario).drop_weight, ti, mt)));
    return j;
}

void expect_count(const nlohmann::json& got, const nlohmann::json& ref, const char* key) {
    const double g = got[key].get<double>(), r = ref[key].get<double>();
    EXPECT_NEAR(g, r, 0.10 * r + 3.0) << key << " of test " << ref["label"];
}

TEST(DropWeightReference, SmallExampleMatchesTheStoredReference) {
    const nlohmann::json got = simulate();
    if (std::getenv("OREBREAK_REGENERATE")) {
        std::filesystem::create_directories(std::filesystem::path(k_reference).parent_path());
        std::ofstream(k_reference) << got.dump(2) << "\n";
        GTEST_SKIP() << "reference regenerated: " << k_reference;
    }
    std::ifstream in(k_reference);
    ASSERT_TRUE(in) << "missing reference " << k_reference << " (see the header to regenerate it)";
    const nlohmann::json ref = nlohmann::json::parse(in);
    ASSERT_EQ(got["tests"].size(), ref["tests"].size());
    for (std::size_t t = 0; t < ref["tests"].size(); ++t) {
        const nlohmann::json& g = got["tests"][t];
        const nlohmann::json& r = ref["tests"][t];
        SCOPED_TRACE("test " + r["label"].get<std::string>());
        EXPECT_EQ(g["bonds_formed"], r["bonds_formed"]);  // the specimen itself is exact
        expect_count(g, r, "bonds_broken");
        expect_count(g, r, "fragments");
        for (const char* key : {"largest_fragment_mm", "t10_pct"}) {
            const double gv = g[key].get<double>(), rv = r[key].get<double>();
            EXPECT_NEAR(gv, rv, 0.10 * rv + 0.5) << key;
        }
        ASSERT_EQ(g["retained_pct"].size(), r["retained_pct"].size());
        for (std::size_t c = 0; c < r["retained_pct"].size(); ++c)
            EXPECT_NEAR(g["retained_pct"][c].get<double>(), r["retained_pct"][c].get<double>(), 3.0)
                << "class " << c;
        const double input = r["input_energy_j"].get<double>();
        EXPECT_NEAR(g["input_energy_j"].get<double>(), input, 1e-9 * input);
        for (const char* key : {"delivered_energy_j", "contact_dissipation_j", "bond_energy_released_j"})
            EXPECT_NEAR(g[key].get<double>(), r[key].get<double>(), 0.05 * input) << key;
    }
}

}  // namespace
