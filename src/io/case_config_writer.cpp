// CaseSpec -> the resolved TOML (config.resolved.toml): every value a run used, derived ones included,
// in the case file's keys and SI units; names are written back through the config name tables.
#include "io/bond_config.hpp"
#include "io/case_config.hpp"
#include "io/config_names.hpp"
#include "io/import_config.hpp"
#include "io/platen_test_config.hpp"

#include <cmath>
#include <optional>
#include <string_view>

namespace ob {

namespace {
toml::array vec(const Vec3& v) { return toml::array{v.x(), v.y(), v.z()}; }
void put_optional(toml::table& t, const char* key, const std::optional<double>& v) {
    if (v) t.insert(key, *v);
}
toml::table body_table(const ImpactBody& b, const CaseSpec& spec) {
    return toml::table{{"material", spec.materials[b.material].name},
                       {"radius_m", b.radius},
                       {"velocity_m_s", vec(b.velocity)},
                       {"angular_velocity_rad_s", vec(b.angular_velocity)}};
}
}  // namespace

namespace {

/// [contact] as read_contact reads it: the law's name and its own keys.
toml::table contact_table(const CaseSpec& spec) {
    toml::table t{{"law", name_of(contact_law_names, kind_of(spec.contact))}};
    if (const auto* ls = std::get_if<LinearSpring>(&spec.contact)) {
        t.insert("normal_stiffness_n_m", ls->normal_stiffness);
        t.insert("tangential_stiffness_ratio", ls->tangential_stiffness_ratio);
    } else {
        const HertzMindlin& hm = std::get<HertzMindlin>(spec.contact);
        t.insert("normal_damping", name_of(normal_damping_names, spec.normal_damping));
        t.insert("rolling", name_of(rolling_model_names, hm.rolling));
        t.insert("rolling_viscous_ratio", hm.rolling_viscous_ratio);
    }
    return t;
}

/// [bonds] of a recipe: the bond rules as inline pairs, with the table's values.
toml::table recipe_bonds_table(const SpecimenRecipe& recipe, std::string_view policy, std::string_view law) {
    const BondFormationRules& r = recipe.bond_rules;
    toml::table bonds{{"bonded_contact", policy}, {"law", law}};
    if (r.contact_radius_factor != 1.0)
        bonds.insert("contact_radius_factor", r.contact_radius_factor);
    else
        bonds.insert("contact_radius_offset_mm", r.contact_radius_offset * 1e3);
    toml::array pairs;
    for (const BondPairRule& b : r.pairs) {
        toml::table t = bond_rule_table(b);
        t.insert("types", toml::array{recipe.types[b.type_a].name, recipe.types[b.type_b].name});
        if (b.max_gap) t.insert("max_gap_mm", *b.max_gap * 1e3);
        pairs.push_back(std::move(t));
    }
    bonds.insert("pairs", std::move(pairs));
    // The per-bond strength scatter, drawn again from the specimen seed, so the rerun has the same bonds
    // (nothing for "none": the resolved text, and a checkpoint's fingerprint of it, stay as before).
    const StrengthScatter& sc = r.strength_scatter;
    if (sc.distribution != StrengthScatter::Distribution::none)
        bonds.insert("strength_distribution", name_of(strength_distribution_names, sc.distribution));
    if (sc.distribution == StrengthScatter::Distribution::weibull)
        bonds.insert("weibull_modulus", sc.weibull_modulus);
    if (sc.distribution == StrengthScatter::Distribution::lognormal) bonds.insert("strength_cov", sc.cov);
    // The flaw planes, likewise drawn again from the seed (nothing without them).
    if (r.flaws.mean_count > 0.0) {
        bonds.insert("flaw_count_mean", r.flaws.mean_count);
        bonds.insert("flaw_strength_factor", r.flaws.strength_factor);
    }
    return bonds;
}

/// A polyhedron envelope's keys of [specimen]: the shape ranges, the sieve fraction, the counts'
/// proportions and the solid fraction (each lump's counts follow its drawn volume).
void insert_polyhedron_keys(toml::table& st, const SpecimenRecipe& recipe) {
    const SpecimenSpec& sp = recipe.specimen;
    const RockPolyhedronSpec& ps = sp.envelope.polyhedron_spec;
    st.insert("faces", toml::array{ps.faces_min, ps.faces_max});
    st.insert("elongation", toml::array{ps.elongation_min, ps.elongation_max});
    st.insert("flatness", toml::array{ps.flatness_min, ps.flatness_max});
    st.insert("sieve_fraction_mm", toml::array{ps.sieve_min * 1e3, ps.sieve_max * 1e3});
    const CountScaling& cs = *sp.count_scaling;
    toml::table shares;
    for (std::size_t k = 0; k < recipe.types.size(); ++k) {
        if (cs.from_counts)
            shares.insert(recipe.types[k].name, static_cast<std::int64_t>(std::llround(cs.weights[k])));
        else
            shares.insert(recipe.types[k].name,
                          cs.weights[k] * pi / 6.0 * std::pow(recipe.types[k].diameter, 3));
    }
    st.insert(cs.from_counts ? "counts" : "volume_fractions", std::move(shares));
    st.insert("fill_fraction", cs.solid_fraction);
}

/// [specimen] of a recipe.
toml::table recipe_specimen_table(const SpecimenRecipe& recipe) {
    const SpecimenSpec& sp = recipe.specimen;
    toml::table st;
    const Vec3 mm = sp.envelope.size * 1e3;
    st.insert("shape", name_of(envelope_shape_names, sp.envelope.shape));
    if (sp.envelope.shape == Envelope::Shape::polyhedron) {
        insert_polyhedron_keys(st, recipe);
    } else {
        if (sp.envelope.shape == Envelope::Shape::prism)
            st.insert("size_mm", toml::array{mm.x(), mm.y(), mm.z()});
        else
            st.insert("diameter_mm", mm.x());
        if (sp.envelope.shape == Envelope::Shape::cylinder) st.insert("height_mm", mm.z());
        toml::table counts;
        for (std::size_t k = 0; k < recipe.types.size(); ++k)
            counts.insert(recipe.types[k].name, static_cast<std::int64_t>(sp.counts[k]));
        st.insert("counts", std::move(counts));
    }
    st.insert("seed", static_cast<std::int64_t>(sp.seed));
    st.insert("random_rotation", sp.random_rotation);
    if (sp.particle_density) st.insert("particle_density_kg_m3", *sp.particle_density);
    if (sp.ore_density) st.insert("ore_density_kg_m3", *sp.ore_density);
    st.insert("max_overlap_ratio", sp.max_overlap_ratio);
    st.insert("mean_overlap_ratio", sp.mean_overlap_ratio);
    st.insert("packing", toml::table{{"initial_fill", sp.packing.initial_fill},
                                     {"growth_step", sp.packing.growth_step},
                                     {"relaxation", sp.packing.relaxation},
                                     {"max_sweeps", sp.packing.max_sweeps}});
    return st;
}

/// The specimen recipe ([[particle_types]], [bonds], [specimen]), written so that the resolved file runs
/// again (bond rules are written out as inline pairs, with the table's values). A prebuilt specimen
/// (`prebuilt`) has its types and the bond law only: its particles and bonds are read from its directory.
void insert_specimen_recipe(toml::table& root, const CaseSpec& spec, const SpecimenRecipe& recipe,
                            bool prebuilt) {
    toml::array types;
    for (const BasicType& t : recipe.types)
        types.push_back(toml::table{{"name", t.name},
                                    {"diameter_mm", t.diameter * 1e3},
                                    {"material", spec.materials[t.material].name}});
    root.insert("particle_types", std::move(types));
    const std::string_view policy = name_of(bonded_contact_names, spec.bonded_contact);
    const std::string_view bond_law = name_of(bond_law_names, kind_of(spec.bond_law));
    if (prebuilt) {
        root.insert("bonds", toml::table{{"bonded_contact", policy}, {"law", bond_law}});
        return;
    }
    root.insert("bonds", recipe_bonds_table(recipe, policy, bond_law));
    root.insert("specimen", recipe_specimen_table(recipe));
}

void insert_impact(toml::table& root, const CaseSpec& spec, const ImpactSpec& s) {
    toml::table im{{"target", s.wall_target ? "wall" : "sphere"},
                   {"gap_m", s.gap},
                   {"time_series", s.time_series},
                   {"series_every", s.series_every},
                   {"projectile", body_table(s.projectile, spec)}};
    if (s.wall_target)
        im.insert("wall_material", spec.materials[s.wall_material].name);
    else
        im.insert("target_sphere", body_table(s.target, spec));
    root.insert("impact", std::move(im));
}

/// The drop-weight sections: the specimen recipe and [drop_weight].
void insert_drop_weight(toml::table& root, const CaseSpec& spec, const DropWeightCase& dw) {
    insert_specimen_recipe(root, spec, dw.recipe, !dw.specimen_dir.empty());
    const DropWeightSpec& w = dw.drop_weight;
    toml::array sieves;
    for (double a : w.sieves) sieves.push_back(a * 1e3);
    toml::table d{{"hammer_material", spec.materials[w.hammer_material].name},
                  {"anvil_material", spec.materials[w.anvil_material].name},
                  {"hammer_diameter_mm", w.hammer_diameter * 1e3},
                  {"replicates", w.replicates},
                  {"start_gap_mm", w.start_gap * 1e3},
                  {"max_time_s", w.max_time},
                  {"quiet_time_s", w.quiet_time},
                  {"quiet_break_fraction", w.quiet_break_fraction},
                  {"rest_speed_fraction", w.rest_speed_fraction},
                  {"pose", name_of(lump_pose_names, w.pose)},
                  {"lump_strength_cov", w.lump_strength_cov},
                  {"lumps_at_once", w.lumps_at_once},
                  {"failed_lumps", w.keep_failed_lumps ? "keep" : "stop"},
                  {"frame_replicates", w.frame_replicates},
                  {"series_interval_s", w.series_interval},
                  {"size_measure", name_of(size_measure_names, w.size_measure)},
                  {"sieves_mm", std::move(sieves)},
                  {"original_size_mm", w.original_size * 1e3},
                  {"frame_interval_s", w.frame_interval},
                  {"bootstrap_samples", w.bootstrap_samples},
                  {"lumps_per_test", w.lumps_per_test}};
    // Absolute paths: the resolved file lives in the output directory, not beside the case.
    if (!dw.measured_psd_csv.empty())
        d.insert("measured_psd_csv",
                 std::filesystem::absolute(dw.measured_psd_csv).lexically_normal().string());
    if (!dw.paper_psd_csv.empty())
        d.insert("paper_psd_csv", std::filesystem::absolute(dw.paper_psd_csv).lexically_normal().string());
    if (!dw.specimen_dir.empty())
        d.insert("specimen_dir", std::filesystem::absolute(dw.specimen_dir).lexically_normal().string());
    toml::array tests;
    for (const DropWeightTest& t : w.tests) {
        toml::table tt{{"hammer_mass_kg", t.hammer_mass}};
        if (t.specific_energy)
            tt.insert("ecs_kwh_t", *t.specific_energy / 3600.0);
        else
            tt.insert("drop_height_cm", *t.drop_height * 100.0);
        tests.push_back(std::move(tt));
    }
    d.insert("tests", std::move(tests));
    root.insert("drop_weight", std::move(d));
    root.insert("checkpoint",
                toml::table{{"every_steps", static_cast<std::int64_t>(dw.checkpoint.every_steps)},
                            {"every_wall_s", dw.checkpoint.every_wall_s}});
}

}  // namespace

namespace {

/// [[materials]] as read_material reads them.
toml::array materials_array(const std::vector<Material>& materials) {
    toml::array mats;
    for (const Material& m : materials) {
        toml::table t{{"name", m.name},
                      {"rigid", m.rigid},
                      {"density_kg_m3", m.density},
                      {"poisson_ratio", m.poisson_ratio}};
        if (!m.rigid) t.insert("youngs_modulus_pa", m.youngs_modulus);
        put_optional(t, "restitution", m.restitution);
        put_optional(t, "friction", m.friction);
        put_optional(t, "rolling_friction", m.rolling_friction);
        if (m.contact_yield_pressure > 0.0)
            t.insert("contact_yield_pressure_mpa", m.contact_yield_pressure / 1.0e6);
        if (m.crushing) {
            t.insert("crush_strength_mpa", m.crushing->characteristic_strength / 1.0e6);
            t.insert("crush_reference_diameter_mm", m.crushing->reference_diameter * 1.0e3);
            t.insert("crush_weibull_modulus", m.crushing->weibull_modulus);
            t.insert("crush_fines_exponent", m.crushing->fines_exponent);
            t.insert("crush_remnant_ratio", m.crushing->remnant_ratio);
        }
        mats.push_back(std::move(t));
    }
    return mats;
}

/// [[material_pairs]] with every pair's coefficients, and (into `coefficients`) the derived ones.
toml::array material_pairs_array(const CaseSpec& spec, toml::array& coefficients) {
    toml::array pairs;
    const MaterialTable table(spec.materials, spec.material_pairs, spec.normal_damping);
    for (std::size_t a = 0; a < spec.materials.size(); ++a)
        for (std::size_t b = a; b < spec.materials.size(); ++b) {
            const PairCoefficients& c =
                table.pair(static_cast<MaterialIndex>(a), static_cast<MaterialIndex>(b));
            toml::table t{{"materials", toml::array{spec.materials[a].name, spec.materials[b].name}},
                          {"restitution", c.restitution},
                          {"friction", c.friction},
                          {"rolling_friction", c.rolling_friction}};
            pairs.push_back(std::move(t));
            coefficients.push_back(
                toml::table{{"materials", toml::array{spec.materials[a].name, spec.materials[b].name}},
                            {"damping_ratio", c.damping_ratio},
                            {"effective_youngs_modulus_pa", c.effective_youngs},
                            {"effective_shear_modulus_pa", c.effective_shear}});
        }
    return pairs;
}

/// [time] with the chosen step `dt` (0: chosen per test).
toml::table time_table(const TimeSpec& ts, double dt) {
    toml::table time{{"safety_factor", ts.criteria.safety_factor},
                     {"rayleigh_fraction", ts.criteria.rayleigh_fraction},
                     {"steps_per_contact", ts.criteria.steps_per_contact},
                     {"max_impact_speed_m_s", ts.criteria.max_impact_speed},
                     {"bond_step", name_of(bond_step_names, ts.criteria.bond_step)},
                     {"force_dt", ts.force_dt},
                     {"recheck_every_steps", ts.recheck_every_steps}};
    put_optional(time, "max_time_s", ts.max_time);
    if (dt > 0.0)
        time.insert("dt_s", dt);
    else
        time.insert("dt_s", "auto");  // chosen per test (drop weight): see summary.json
    return time;
}

/// The scenario's own tables.
void insert_scenario(toml::table& root, const CaseSpec& spec) {
    if (const auto* im = std::get_if<ImpactCase>(&spec.scenario)) {
        insert_impact(root, spec, im->impact);
    } else if (const auto* dw = std::get_if<DropWeightCase>(&spec.scenario)) {
        insert_drop_weight(root, spec, *dw);
    } else if (std::holds_alternative<WallPressCase>(spec.scenario)) {
        insert_wall_press(root, spec);
    } else {
        insert_specimen_recipe(root, spec, std::get<PlatenCase>(spec.scenario).recipe, false);
        insert_platen_test(root, spec);
    }
}

}  // namespace

toml::table resolved_case_table(const CaseSpec& spec, const TimeStepReport& report, double dt) {
    toml::table root;
    root.insert("scenario", scenario_name(scenario_of(spec)));
    root.insert("gravity_m_s2", vec(spec.gravity));
    root.insert("materials", materials_array(spec.materials));
    toml::array coefficients;
    root.insert("material_pairs", material_pairs_array(spec, coefficients));
    root.insert("time", time_table(spec.time, dt));
    root.insert("contact", contact_table(spec));
    root.insert("limits", toml::table{{"max_overlap_ratio", spec.limits.max_overlap_ratio}});
    if (spec.neighbor.skin > 0.0)
        root.insert("neighbor", toml::table{{"skin_m", spec.neighbor.skin}});
    else
        root.insert("neighbor", toml::table{{"skin_m", "auto"}});
    insert_scenario(root, spec);
    // Derived values, for the record: `run` accepts and ignores a [derived] table, so the resolved
    // file can be run again as it is.
    toml::array crit;
    for (const auto& c : report.criteria)
        crit.push_back(toml::table{{"name", c.name}, {"limit_s", c.value}, {"detail", c.detail}});
    root.insert("derived", toml::table{{"stable_dt_s", report.stable},
                                       {"governing_criterion", report.governing},
                                       {"pair_coefficients", std::move(coefficients)},
                                       {"time_step_criteria", std::move(crit)}});
    return root;
}

}  // namespace ob
