#include "io/platen_test_config.hpp"

#include "io/case_config.hpp"
#include "io/config_names.hpp"

namespace ob {

PlatenCase read_platen_test(ConfigReader& r, const std::map<std::string, MaterialIndex>& names,
                            const std::string& file, Scenario which, CaseSpec& spec) {
    PlatenCase pc;
    pc.recipe = read_specimen_recipe(r, names, file, spec);

    const bool brazilian = which == Scenario::brazilian;
    const std::string scenario(scenario_name(which));
    PlatenTestSpec& t = pc.platen_test;
    t.test = brazilian ? PlatenTest::brazilian : PlatenTest::uniaxial_compression;
    {
        // The specimen's axis is the envelope's z: the platens need it where the envelope puts it.
        ConfigReader s = r.table("specimen");
        const Envelope& e = pc.recipe.specimen.envelope;
        if (pc.recipe.specimen.random_rotation)
            s.fail("random_rotation",
                   "must be false for " + scenario + " (the platens load the envelope's axes)");
        if (brazilian && e.shape != Envelope::Shape::cylinder)
            s.fail("shape",
                   "the Brazilian test loads a disc: shape = \"cylinder\" (axis z, height = thickness)");
        if (!brazilian && e.shape != Envelope::Shape::cylinder && e.shape != Envelope::Shape::prism)
            s.fail("shape", "uniaxial compression loads a cylinder or a prism along z");
        if (brazilian && !(e.size.z() <= e.size.x()))
            s.fail("height_mm",
                   "a Brazilian disc's thickness must not exceed its diameter (ISRM: t/D about 0.5)");
    }
    ConfigReader d = r.table(scenario);
    auto material_ref = [&](std::string_view key) {
        const std::string name = d.string(key);
        auto it = names.find(name);
        if (it == names.end()) {
            std::string list;
            for (const auto& [n, i] : names) list += (list.empty() ? "" : ", ") + ("\"" + n + "\"");
            d.fail(key, "unknown material \"" + name + "\"; defined materials: " + list);
        }
        return it->second;
    };
    t.platen_material = material_ref("platen_material");
    t.strain_rate = d.number_or("strain_rate_per_s", t.strain_rate, Range::open_closed(0.0, 1.0e4));
    t.stop_load_fraction = d.number_or("stop_load_fraction", t.stop_load_fraction, Range::open(0.0, 1.0));
    t.max_strain = d.number_or("max_strain", t.max_strain, Range::open_closed(0.0, 0.5));
    t.max_time = d.number_or("max_time_s", t.max_time, Range::positive());
    t.curve_interval_strain =
        d.number_or("curve_interval_strain", t.curve_interval_strain, Range::open_closed(0.0, 0.01));
    if (!(t.curve_interval_strain < t.max_strain))
        d.fail("curve_interval_strain",
               "must be smaller than max_strain (the curve needs more than one row)");
    t.rate_check = d.boolean_or("rate_check", t.rate_check);
    t.frame_interval_strain =
        d.number_or("frame_interval_strain", t.frame_interval_strain, Range::closed(0.0, 0.5));
    d.finish();
    return pc;
}

void insert_platen_test(toml::table& root, const CaseSpec& spec) {
    const PlatenTestSpec& t = std::get<PlatenCase>(spec.scenario).platen_test;
    root.insert(scenario_name(scenario_of(spec)),
                toml::table{{"platen_material", spec.materials[t.platen_material].name},
                            {"strain_rate_per_s", t.strain_rate},
                            {"stop_load_fraction", t.stop_load_fraction},
                            {"max_strain", t.max_strain},
                            {"max_time_s", t.max_time},
                            {"curve_interval_strain", t.curve_interval_strain},
                            {"rate_check", t.rate_check},
                            {"frame_interval_strain", t.frame_interval_strain}});
}

}  // namespace ob
