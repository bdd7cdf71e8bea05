#include "io/case_config.hpp"

#include "io/config_names.hpp"
#include "io/config_reader.hpp"
#include "io/import_config.hpp"
#include "io/platen_test_config.hpp"
#include "io/run_directory.hpp"
#include "physics/material.hpp"
#include "io/specimen_config.hpp"

#include <filesystem>

#include <cmath>
#include <map>

namespace ob {

namespace {

MaterialIndex material_ref(ConfigReader& r, std::string_view key,
                           const std::map<std::string, MaterialIndex>& names) {
    const std::string name = r.string(key);
    auto it = names.find(name);
    if (it == names.end()) {
        std::string list;
        for (const auto& [n, i] : names) list += (list.empty() ? "" : ", ") + ("\"" + n + "\"");
        r.fail(key, "unknown material \"" + name + "\"; defined materials: " + list);
    }
    return it->second;
}

void read_time(ConfigReader t, TimeSpec& out) {
    if (t.has("dt_s")) {
        out.dt_source =
            SourceRef{t.file(), t.line_of("dt_s"), t.path().empty() ? "dt_s" : t.path() + ".dt_s"};
        if (t.is_string("dt_s")) {
            if (t.string("dt_s") != "auto")
                t.fail("dt_s", "expected a positive number of seconds or \"auto\"");
        } else {
            out.dt = t.number("dt_s", Range::positive());
        }
    }
    out.criteria.safety_factor =
        t.number_or("safety_factor", out.criteria.safety_factor, Range::open_closed(0.0, 1.0));
    out.criteria.rayleigh_fraction =
        t.number_or("rayleigh_fraction", out.criteria.rayleigh_fraction, Range::open_closed(0.0, 1.0));
    out.criteria.steps_per_contact =
        t.number_or("steps_per_contact", out.criteria.steps_per_contact, Range::closed(1.0, 1e9));
    out.criteria.max_impact_speed = t.number_or("max_impact_speed_m_s", 0.0, Range::non_negative());
    out.criteria.bond_step = t.choice_or("bond_step", bond_step_names, BondStepMethod::gershgorin);
    out.force_dt = t.boolean_or("force_dt", false);
    out.max_time = t.optional_number("max_time_s", Range::positive());
    out.recheck_every_steps =
        static_cast<int>(t.integer_or("recheck_every_steps", out.recheck_every_steps, 0, 1000000));
    t.finish();
}

/// [contact]: the law and its own parameters. Each law's keys are refused under the other law.
void read_contact(ConfigReader c, const std::vector<Material>& materials, ContactLaw& law,
                  NormalDamping& damping) {
    const ContactLawKind kind = c.choice_or("law", contact_law_names, ContactLawKind::hertz_mindlin);
    auto refuse = [&](std::initializer_list<const char*> keys, const char* law_name) {
        for (const char* k : keys)
            if (c.has(k)) c.fail(k, std::string("only used with law = \"") + law_name + "\"");
    };
    if (kind == ContactLawKind::linear_spring) {
        refuse({"normal_damping", "rolling", "rolling_viscous_ratio"}, "hertz_mindlin");
        for (const Material& m : materials)
            if (m.contact_yield_pressure > 0.0)
                c.fail("law",
                       "the linear_spring law is elastic, but material \"" + m.name +
                           "\" sets contact_yield_pressure_mpa; remove it or use law = \"hertz_mindlin\"");
        LinearSpring ls;
        ls.normal_stiffness = c.number("normal_stiffness_n_m", Range::open_closed(0.0, 1.0e15));
        ls.tangential_stiffness_ratio = c.number_or("tangential_stiffness_ratio",
                                                    ls.tangential_stiffness_ratio, Range::closed(0.0, 10.0));
        law = ls;
    } else {
        refuse({"normal_stiffness_n_m", "tangential_stiffness_ratio"}, "linear_spring");
        HertzMindlin hm;
        damping = c.choice_or("normal_damping", normal_damping_names, NormalDamping::no_tension);
        hm.clip_attractive = damping != NormalDamping::edem;
        hm.rolling = c.choice_or("rolling", rolling_model_names, RollingModel::none);
        hm.rolling_viscous_ratio = c.number_or("rolling_viscous_ratio", 0.0, Range::non_negative());
        law = hm;
    }
    c.finish();
}

/// The crushable-particle keys of a [[materials]] entry (physics/particle_crushing.hpp): all or none of
/// strength, reference diameter and modulus; the fines exponent and the remnant ratio are optional.
void read_crushing(ConfigReader& m, Material& mat) {
    const char* keys[] = {"crush_strength_mpa", "crush_reference_diameter_mm", "crush_weibull_modulus",
                          "crush_fines_exponent", "crush_remnant_ratio"};
    bool any = false;
    for (const char* k : keys) any = any || m.has(k);
    if (!any) return;
    if (mat.rigid)
        for (const char* k : keys)
            if (m.has(k)) m.fail(k, "a rigid material does not crush; remove the key or set rigid = false");
    if (!m.has("crush_strength_mpa"))
        m.fail(m.has("crush_reference_diameter_mm") ? "crush_reference_diameter_mm" : "crush_weibull_modulus",
               "crushable particles need crush_strength_mpa as well");
    ParticleCrushing c;
    c.characteristic_strength = m.number("crush_strength_mpa", Range::open_closed(0.0, 1.0e5)) * 1.0e6;
    c.reference_diameter = m.number("crush_reference_diameter_mm", Range::open_closed(0.0, 1.0e4)) * 1.0e-3;
    c.weibull_modulus = m.number("crush_weibull_modulus", Range::open_closed(0.0, 100.0));
    c.fines_exponent = m.number_or("crush_fines_exponent", c.fines_exponent, Range::open_closed(0.0, 10.0));
    c.remnant_ratio = m.number_or("crush_remnant_ratio", c.remnant_ratio, Range::open(0.0, 1.0));
    mat.crushing = c;
}

Material read_material(ConfigReader m) {
    Material mat;
    mat.name = m.string("name");
    if (mat.name.empty()) m.fail("name", "must not be empty");
    mat.rigid = m.boolean_or("rigid", false);
    if (mat.rigid) {
        mat.density = m.number_or("density_kg_m3", 0.0, Range::non_negative());
        mat.youngs_modulus = std::numeric_limits<double>::infinity();
        m.accept("youngs_modulus_pa");
        if (m.has("youngs_modulus_pa"))
            m.fail("youngs_modulus_pa",
                   "a rigid material has no finite modulus; remove the key or set rigid = false");
        mat.poisson_ratio = m.number_or("poisson_ratio", 0.25, Range::open(-1.0, 0.5));
    } else {
        mat.density = m.number("density_kg_m3", Range::positive());
        mat.youngs_modulus = m.number("youngs_modulus_pa", Range::positive());
        mat.poisson_ratio = m.number("poisson_ratio", Range::open(-1.0, 0.5));
    }
    mat.restitution = m.optional_number("restitution", Range::open_closed(0.0, 1.0));
    mat.friction = m.optional_number("friction", Range::non_negative());
    mat.rolling_friction = m.optional_number("rolling_friction", Range::non_negative());
    if (m.has("contact_yield_pressure_mpa")) {
        if (mat.rigid)
            m.fail("contact_yield_pressure_mpa",
                   "a rigid material does not yield; remove the key or set rigid = false");
        mat.contact_yield_pressure =
            m.number("contact_yield_pressure_mpa", Range::open_closed(0.0, 1.0e5)) * 1.0e6;
    }
    read_crushing(m, mat);
    m.finish();
    return mat;
}

ImpactBody read_body(ConfigReader b, const std::map<std::string, MaterialIndex>& names, bool projectile) {
    ImpactBody body;
    body.material = material_ref(b, "material", names);
    body.radius = b.number("radius_m", Range::positive());
    const bool has_v = b.has("velocity_m_s");
    const bool has_speed = b.has("speed_m_s");
    if (has_v && has_speed)
        b.fail("speed_m_s", "give either velocity_m_s or speed_m_s (+ incidence_angle_deg), not both");
    if (has_speed) {
        const double speed = b.number("speed_m_s", Range::non_negative());
        const double angle = b.number_or("incidence_angle_deg", 0.0, Range::closed(0.0, 90.0)) * pi / 180.0;
        // Incidence angle from the contact normal (+z); tangential motion along +x.
        const double sign = projectile ? -1.0 : 1.0;
        body.velocity = Vec3(speed * std::sin(angle), 0.0, sign * speed * std::cos(angle));
    } else {
        if (b.has("incidence_angle_deg")) b.fail("incidence_angle_deg", "needs speed_m_s");
        body.velocity = projectile ? b.vec3("velocity_m_s") : b.vec3_or("velocity_m_s", Vec3::Zero());
    }
    body.angular_velocity = b.vec3_or("angular_velocity_rad_s", Vec3::Zero());
    b.finish();
    return body;
}

void read_impact(ConfigReader& r, const std::map<std::string, MaterialIndex>& names, ImpactSpec& s) {
    ConfigReader im = r.table("impact");
    s.wall_target = im.choice("target", {"wall", "sphere"}) == "wall";
    s.projectile = read_body(im.table("projectile"), names, true);
    if (s.wall_target) {
        s.wall_material = material_ref(im, "wall_material", names);
        if (im.has("target_sphere")) im.fail("target_sphere", "only used with target = \"sphere\"");
    } else {
        s.target = read_body(im.table("target_sphere"), names, false);
        if (im.has("wall_material")) im.fail("wall_material", "only used with target = \"wall\"");
    }
    s.gap = im.number_or("gap_m", 0.0);
    if (s.gap < 0.0)
        im.fail("gap_m", "the bodies overlap at the start by " + std::to_string(-s.gap) +
                             " m; the initial gap must be >= 0");
    s.time_series = im.boolean_or("time_series", true);
    s.series_every = im.integer_or("series_every", 1, 1, 1000000000);
    const double v_rel = s.projectile.velocity.z() - (s.wall_target ? 0.0 : s.target.velocity.z());
    if (!(v_rel < 0.0))
        im.fail("projectile", "the projectile must approach the target (relative velocity along -z)");
    im.finish();
}

}  // namespace

namespace {

/// A path of the case file, relative to its directory unless absolute.
std::string resolve_case_path(const std::string& file, const std::string& path) {
    const std::string base = std::filesystem::path(file).parent_path().string();
    const std::filesystem::path p = path;
    return p.is_absolute()
               ? p.string()
               : (std::filesystem::path(base.empty() ? "." : base) / p).lexically_normal().string();
}

/// drop_weight.specimen_dir: a prebuilt specimen; its particles and bonds come from the directory, the
/// types name the pairs.
void read_prebuilt_specimen(ConfigReader& r, ConfigReader& d,
                            const std::map<std::string, MaterialIndex>& names, const std::string& file,
                            CaseSpec& spec, DropWeightCase& dw) {
    auto resolve = [&](const std::string& path) { return resolve_case_path(file, path); };
    dw.specimen_dir = resolve(d.string("specimen_dir"));
    for (const char* f : {"particles.csv", "bonds.csv"})
        if (!is_existing_file(std::filesystem::path(dw.specimen_dir) / f))
            d.fail("specimen_dir",
                   "no " + std::string(f) + " in " + dw.specimen_dir + " (write one with orebreak specimen)");
    std::optional<std::string> status;
    try {
        status = read_run_status(dw.specimen_dir);
    } catch (const InputError& e) {
        d.fail("specimen_dir", e.what());
    }
    if (status && *status != "complete")
        d.fail("specimen_dir", dw.specimen_dir + " holds an unfinished specimen build (status \"" + *status +
                                   "\"); rebuild it with orebreak specimen");
    if (r.has("specimen"))
        r.fail("specimen", "not used with drop_weight.specimen_dir (the specimen is read from it)");
    dw.recipe.types = read_particle_types(r, names);
    ConfigReader b = r.table_or_empty("bonds");
    spec.bonded_contact = read_bonded_contact(b);
    spec.bond_law = read_bond_law(b);
    b.finish();
    dw.recipe.specimen.envelope =
        Envelope{Envelope::Shape::prism, Vec3::Constant(0.04)};  // for the defaults below
}

/// The sieves, the fragment size measure and the size the t-family is relative to.
void read_sieving(ConfigReader& d, DropWeightCase& dw) {
    DropWeightSpec& w = dw.drop_weight;
    w.size_measure = d.choice_or("size_measure", size_measure_names, SizeMeasure::sieve);
    if (d.has("sieves_mm")) {
        for (double v : d.numbers("sieves_mm", Range::positive())) w.sieves.push_back(v * 1e-3);
        for (std::size_t k = 1; k < w.sieves.size(); ++k)
            if (!(w.sieves[k] < w.sieves[k - 1])) d.fail("sieves_mm", "sieves must be strictly descending");
        if (w.sieves.empty()) d.fail("sieves_mm", "at least one sieve is needed");
    } else {
        w.sieves = dwt_sieve_series();
    }
    if (!dw.specimen_dir.empty() && !d.has("original_size_mm"))
        d.fail("original_size_mm", "required with specimen_dir (the size the t-family is relative to)");
    const Envelope& envelope = dw.recipe.specimen.envelope;
    const Vec3& e = envelope.size;
    const RockPolyhedronSpec& ps = envelope.polyhedron_spec;
    // The geometric mean of the envelope's dimensions, or of a polyhedron's sieve fraction.
    const double nominal = envelope.shape == Envelope::Shape::polyhedron
                               ? std::sqrt(ps.sieve_min * ps.sieve_max)
                               : std::cbrt(e.x() * e.y() * e.z());
    w.original_size = d.number_or("original_size_mm", nominal * 1e3, Range::positive()) * 1e-3;
}

/// The measured PSD and the paper's simulated one, for the scores.
void read_psd_files(ConfigReader& d, const std::string& file, DropWeightCase& dw) {
    auto resolve = [&](const std::string& path) { return resolve_case_path(file, path); };
    if (d.has("measured_psd_csv")) {
        dw.measured_psd_csv = resolve(d.string("measured_psd_csv"));
        if (!is_existing_file(dw.measured_psd_csv))
            d.fail("measured_psd_csv", "no such file: " + dw.measured_psd_csv);
    }
    if (d.has("paper_psd_csv")) {
        dw.paper_psd_csv = resolve(d.string("paper_psd_csv"));
        if (dw.measured_psd_csv.empty())
            d.fail("paper_psd_csv",
                   "needs measured_psd_csv: the paper's PSD is scored against the measured one");
        if (!is_existing_file(dw.paper_psd_csv)) d.fail("paper_psd_csv", "no such file: " + dw.paper_psd_csv);
    }
}

/// [[drop_weight.tests]]: a hammer mass and the specific energy or the drop height of each test.
void read_drop_weight_tests(ConfigReader& d, DropWeightSpec& w) {
    for (ConfigReader t : d.tables("tests")) {
        DropWeightTest test;
        test.hammer_mass = t.number("hammer_mass_kg", Range::positive());
        if (t.has("ecs_kwh_t") == t.has("drop_height_cm"))
            t.fail("ecs_kwh_t",
                   "give exactly one of ecs_kwh_t (the drop height then follows from the specimen mass) "
                   "and drop_height_cm");
        if (t.has("ecs_kwh_t")) {
            const double ecs = t.number("ecs_kwh_t", Range::positive());
            test.specific_energy = ecs * 3600.0;
            char b[32];
            std::snprintf(b, sizeof b, "%.2f", ecs);
            test.label = b;
        } else {
            test.drop_height = t.number("drop_height_cm", Range::positive()) * 1e-2;
            char b[32];
            std::snprintf(b, sizeof b, "h%.4gcm", *test.drop_height * 100);
            test.label = b;
        }
        t.finish();
        w.tests.push_back(test);
    }
    if (w.tests.empty()) d.fail("tests", "at least one [[drop_weight.tests]] table is required");
}

DropWeightCase read_drop_weight(ConfigReader& r, const std::map<std::string, MaterialIndex>& names,
                                const std::string& file, CaseSpec& spec) {
    DropWeightCase dw;
    ConfigReader d = r.table("drop_weight");
    if (d.has("specimen_dir"))
        read_prebuilt_specimen(r, d, names, file, spec, dw);
    else
        dw.recipe = read_specimen_recipe(r, names, file, spec);
    DropWeightSpec& w = dw.drop_weight;
    w.hammer_material = material_ref(d, "hammer_material", names);
    w.anvil_material = material_ref(d, "anvil_material", names);
    if (!(spec.materials[w.hammer_material].density > 0.0))
        d.fail("hammer_material",
               "the hammer material needs a density (its height follows from mass and diameter)");
    w.hammer_diameter = d.number_or("hammer_diameter_mm", 100.0, Range::positive()) * 1e-3;
    // A polyhedron's size is its sieve fraction's upper size until each lump's shape is drawn (the run
    // then checks the drawn lump against the hammer face).
    if (dw.specimen_dir.empty() && w.hammer_diameter < dw.recipe.specimen.envelope.size.head<2>().maxCoeff())
        d.fail("hammer_diameter_mm", "the hammer face must be at least as wide as the specimen");
    w.replicates = static_cast<int>(d.integer_or("replicates", 1, 1, 1000));
    w.start_gap = d.number_or("start_gap_mm", 0.1, Range::non_negative()) * 1e-3;
    w.max_time = d.number_or("max_time_s", w.max_time, Range::positive());
    w.quiet_time = d.number_or("quiet_time_s", w.quiet_time, Range::positive());
    w.rest_speed_fraction =
        d.number_or("rest_speed_fraction", w.rest_speed_fraction, Range::open_closed(0.0, 1.0));
    w.quiet_break_fraction =
        d.number_or("quiet_break_fraction", w.quiet_break_fraction, Range::closed(0.0, 1.0));
    w.pose = d.choice_or("pose", lump_pose_names, LumpPose::random_face);
    w.lump_strength_cov = d.number_or("lump_strength_cov", 0.0, Range::closed(0.0, 10.0));
    w.lumps_at_once = static_cast<int>(d.integer_or("lumps_at_once", 0, 0, 1024));
    w.keep_failed_lumps = d.choice_or("failed_lumps", {"stop", "keep"}, "stop") == "keep";
    w.frame_replicates = static_cast<int>(d.integer_or("frame_replicates", w.frame_replicates, 0, 1000));
    w.series_interval = d.number_or("series_interval_s", w.series_interval, Range::positive());
    read_sieving(d, dw);
    w.frame_interval = d.number_or("frame_interval_s", 0.0, Range::non_negative());
    w.bootstrap_samples =
        static_cast<int>(d.integer_or("bootstrap_samples", w.bootstrap_samples, 0, 1000000));
    if (w.bootstrap_samples > 0 && w.bootstrap_samples < 100)
        d.fail("bootstrap_samples",
               "must be 0 (no band) or at least 100 (the 5th and 95th percentiles "
               "need some 5 resamples beyond each), got " +
                   std::to_string(w.bootstrap_samples));
    w.lumps_per_test = static_cast<int>(d.integer_or("lumps_per_test", w.lumps_per_test, 1, 1000));
    read_psd_files(d, file, dw);
    read_drop_weight_tests(d, w);
    d.finish();
    return dw;
}

}  // namespace

void read_materials(ConfigReader& r, std::vector<Material>& materials,
                    std::vector<MaterialPairOverride>& pairs, std::map<std::string, MaterialIndex>& names) {
    for (ConfigReader m : r.tables("materials")) {
        Material mat = read_material(m);
        if (names.count(mat.name)) m.fail("name", "material \"" + mat.name + "\" is defined twice");
        names[mat.name] = static_cast<MaterialIndex>(materials.size());
        materials.push_back(mat);
    }
    if (materials.empty()) r.fail("materials", "at least one [[materials]] table is required");
    for (ConfigReader pr : r.tables("material_pairs")) {
        MaterialPairOverride o;
        std::vector<std::string> pair = pr.strings("materials");
        if (pair.size() != 2) pr.fail("materials", "expected two material names");
        for (int k = 0; k < 2; ++k)
            if (!names.count(pair[k])) pr.fail("materials", "unknown material \"" + pair[k] + "\"");
        o.a = names[pair[0]];
        o.b = names[pair[1]];
        o.restitution = pr.optional_number("restitution", Range::open_closed(0.0, 1.0));
        o.friction = pr.optional_number("friction", Range::non_negative());
        o.rolling_friction = pr.optional_number("rolling_friction", Range::non_negative());
        pr.finish();
        pairs.push_back(o);
    }
    try {
        MaterialTable check(materials, pairs, NormalDamping::edem);  // every pair has its coefficients?
    } catch (const std::invalid_argument& e) {
        r.fail("material_pairs",
               std::string(e.what()) + "; give it in the materials or in a [[material_pairs]] table");
    }
}

SpecimenRecipe read_specimen_recipe(ConfigReader& r, const std::map<std::string, MaterialIndex>& names,
                                    const std::string& file, CaseSpec& spec) {
    SpecimenCase parts;
    read_specimen_parts(r, names, file, parts);
    SpecimenRecipe recipe;
    recipe.types = parts.types;
    recipe.bond_rules = parts.bonds.rules;
    spec.bonded_contact = parts.bonds.bonded_contact;
    spec.bond_law = parts.bonds.law;
    recipe.bond_table_csv = parts.bonds.table_csv;
    recipe.bond_group = parts.bonds.group;
    recipe.specimen = parts.specimen;
    return recipe;
}

CaseSpec read_case(const toml::table& root, const std::string& file,
                   std::shared_ptr<const std::set<std::string>> overridden) {
    ConfigReader r(root, "", file, std::move(overridden));
    CaseSpec spec;
    spec.file = file;
    const Scenario scenario = r.choice("scenario", scenario_names);

    std::map<std::string, MaterialIndex> names;
    read_materials(r, spec.materials, spec.material_pairs, names);
    if (scenario != Scenario::drop_weight)
        for (const Material& m : spec.materials)
            if (m.crushing)
                r.fail("scenario", "material \"" + m.name +
                                       "\" sets crush_strength_mpa, but crushable particles are built for "
                                       "scenario = \"drop_weight\" only; remove the crush_ keys");
    read_time(r.table_or_empty("time"), spec.time);
    read_contact(r.table_or_empty("contact"), spec.materials, spec.contact, spec.normal_damping);
    {
        ConfigReader l = r.table_or_empty("limits");
        spec.limits.max_overlap_ratio = l.number_or("max_overlap_ratio", 0.25, Range::open(0.0, 2.0));
        l.finish();
    }
    {
        ConfigReader nb = r.table_or_empty("neighbor");
        // "auto" or absent: the engine's choice; a number: metres, up to 10 cm (a larger skin lists
        // every pair of a specimen and only costs memory and time).
        if (nb.is_string("skin_m")) {
            if (nb.string("skin_m") != "auto") nb.fail("skin_m", "expected a skin in metres or \"auto\"");
        } else if (nb.has("skin_m")) {
            spec.neighbor.skin = nb.number("skin_m", Range::open_closed(0.0, 0.1));
        }
        nb.finish();
    }
    spec.gravity = r.vec3_or("gravity_m_s2", Vec3::Zero());
    r.accept("derived");  // written into config.resolved.toml for the record; ignored on input

    switch (scenario) {
        case Scenario::impact: {
            ImpactCase c;
            read_impact(r, names, c.impact);
            spec.scenario = std::move(c);
            break;
        }
        case Scenario::drop_weight: {
            DropWeightCase c = read_drop_weight(r, names, file, spec);
            spec.scenario = std::move(c);
            break;
        }
        case Scenario::wall_press: {
            WallPressCase c = read_wall_press(r, names, file, spec);
            spec.scenario = std::move(c);
            break;
        }
        case Scenario::uniaxial_compression:
        case Scenario::brazilian: {
            PlatenCase c = read_platen_test(r, names, file, scenario, spec);
            spec.scenario = std::move(c);
            break;
        }
    }
    auto* dw = std::get_if<DropWeightCase>(&spec.scenario);
    if (r.has("checkpoint") && !dw)
        r.fail("checkpoint",
               "checkpoints are supported by scenario \"drop_weight\" only (an impact runs for seconds; "
               "wall_press is a timed benchmark); remove the [checkpoint] table");
    if (dw) {
        CheckpointSpec& cp = dw->checkpoint;
        ConfigReader c = r.table_or_empty("checkpoint");
        cp.every_steps = static_cast<std::uint64_t>(
            c.integer_or("every_steps", static_cast<std::int64_t>(cp.every_steps), 0, 1000000000000));
        cp.every_wall_s = c.number_or("every_wall_s", cp.every_wall_s, Range::non_negative());
        c.finish();
    }
    r.finish();
    return spec;
}

CaseSpec load_case(const std::string& file, const std::vector<std::string>& overrides) {
    toml::table root = parse_toml_file(file);
    auto keys = std::make_shared<std::set<std::string>>();
    for (const auto& o : overrides) keys->insert(apply_override(root, o));
    return read_case(root, file, keys);
}

CaseSpec load_case_text(const std::string& file, const std::string& text,
                        const std::vector<std::string>& overrides) {
    toml::table root = parse_toml_text(text, file);
    auto keys = std::make_shared<std::set<std::string>>();
    for (const auto& o : overrides) keys->insert(apply_override(root, o));
    return read_case(root, file, keys);
}

}  // namespace ob
