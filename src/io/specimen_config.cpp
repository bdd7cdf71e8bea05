#include "io/specimen_config.hpp"

#include "io/case_config.hpp"
#include "io/config_names.hpp"
#include "io/config_reader.hpp"

#include <cmath>
#include <filesystem>
#include <tuple>

namespace ob {

namespace {

/// A value or a range [lo, hi] (lo <= hi) of `key`, each within `range`; `fallback` when absent.
std::pair<double, double> value_or_range(ConfigReader& s, std::string_view key,
                                         std::pair<double, double> fallback, Range range) {
    if (!s.has(key)) return fallback;
    if (!s.is_array(key)) {
        const double v = s.number(key, range);
        return {v, v};
    }
    const std::vector<double> v = s.numbers(key, range);
    if (v.size() != 2) s.fail(key, "give one value or a range [lo, hi] of two values");
    if (v[0] > v[1]) s.fail(key, "the range [lo, hi] needs lo <= hi");
    return {v[0], v[1]};
}

/// The rock polyhedron's keys (docs/case_file.md, "Irregular lumps").
RockPolyhedronSpec read_polyhedron(ConfigReader& s) {
    RockPolyhedronSpec p;
    const auto faces = value_or_range(s, "faces", {p.faces_min, p.faces_max}, Range::closed(6.0, 100.0));
    if (faces.first != std::floor(faces.first) || faces.second != std::floor(faces.second))
        s.fail("faces", "the number of faces must be a whole number");
    p.faces_min = static_cast<int>(faces.first);
    p.faces_max = static_cast<int>(faces.second);
    std::tie(p.elongation_min, p.elongation_max) =
        value_or_range(s, "elongation", {p.elongation_min, p.elongation_max}, Range::closed(0.3, 1.0));
    std::tie(p.flatness_min, p.flatness_max) =
        value_or_range(s, "flatness", {p.flatness_min, p.flatness_max}, Range::closed(0.3, 1.0));
    if (s.has("sieve_fraction_mm")) {
        const std::vector<double> f = s.numbers("sieve_fraction_mm", Range::positive());
        if (f.size() != 2) s.fail("sieve_fraction_mm", "give the fraction as [lower, upper] sieve in mm");
        if (f[0] > f[1]) s.fail("sieve_fraction_mm", "the lower sieve must not exceed the upper one");
        p.sieve_min = f[0] * 1e-3;
        p.sieve_max = f[1] * 1e-3;
    }
    return p;
}

Envelope read_envelope(ConfigReader& s) {
    Envelope e;
    e.shape = s.choice("shape", envelope_shape_names);
    switch (e.shape) {
        case Envelope::Shape::polyhedron:
            e.polyhedron_spec = read_polyhedron(s);
            e.size = Vec3::Constant(e.polyhedron_spec.sieve_max);
            break;
        case Envelope::Shape::prism:
            e.size = s.vec3("size_mm", Range::positive()) * 1e-3;
            break;
        case Envelope::Shape::sphere: {
            const double d = s.number("diameter_mm", Range::positive()) * 1e-3;
            e.size = Vec3(d, d, d);
            break;
        }
        case Envelope::Shape::cylinder: {
            const double d = s.number("diameter_mm", Range::positive()) * 1e-3;
            e.size = Vec3(d, d, s.number("height_mm", Range::positive()) * 1e-3);
            break;
        }
    }
    return e;
}

/// The counts of a polyhedron, drawn per seed: proportions (the counts, or volume fractions) and the solid
/// fraction (fill_fraction, or that of the counts in the prism size_mm they were set for), scaled to each
/// drawn volume (CountScaling).
void read_polyhedron_counts(ConfigReader& s, SpecimenCase& c, bool by_counts) {
    SpecimenSpec& sp = c.specimen;
    CountScaling cs;
    cs.from_counts = by_counts;
    double solid = 0.0;
    if (by_counts) {
        ConfigReader counts = s.table("counts");
        for (const BasicType& t : c.types) {
            const auto n = counts.integer_or(t.name, 0, 0, 100000000);
            cs.weights.push_back(static_cast<double>(n));
            solid += static_cast<double>(n) * pi / 6.0 * std::pow(t.diameter, 3);
        }
        counts.finish();
        if (!(solid > 0.0)) s.fail("counts", "all counts are zero: the specimen would be empty");
        if (s.has("fill_fraction") && s.has("size_mm"))
            s.fail("fill_fraction",
                   "give fill_fraction or size_mm (the prism the counts were set for), not both");
        if (!s.has("fill_fraction") && !s.has("size_mm"))
            s.fail("counts",
                   "with shape = \"polyhedron\" give the solid fraction: fill_fraction, or size_mm (the "
                   "prism the counts were set for)");
    } else {
        ConfigReader fr = s.table("volume_fractions");
        double sum = 0.0;
        for (const BasicType& t : c.types) {
            const double f = fr.number_or(t.name, 0.0, Range::closed(0.0, 1.0));
            c.volume_fractions.push_back(f);
            cs.weights.push_back(f / (pi / 6.0 * std::pow(t.diameter, 3)));
            sum += f;
        }
        fr.finish();
        if (std::abs(sum - 1.0) > 1e-6)
            s.fail("volume_fractions",
                   "the fractions must add up to 1 (they add up to " + std::to_string(sum) + ")");
        if (s.has("size_mm")) s.fail("size_mm", "only used with counts (the prism the counts were set for)");
    }
    if (s.has("fill_fraction") || !by_counts) {
        cs.solid_fraction = s.number("fill_fraction", Range::open_closed(0.0, 1.0));
        c.target_fill_fraction = cs.solid_fraction;
    } else {
        const Vec3 prism = s.vec3("size_mm", Range::positive()) * 1e-3;
        cs.solid_fraction = solid / (prism.x() * prism.y() * prism.z());
    }
    if (cs.solid_fraction > 0.64)
        s.fail(s.has("fill_fraction") ? "fill_fraction" : "size_mm",
               "the particles would fill " + std::to_string(cs.solid_fraction) +
                   " of the envelope; a random packing cannot exceed about 0.64");
    // A bound on the largest lump the ranges allow (its sieve size is at least twice the ellipsoid's minor
    // semi-axis c, its vertices within max_vertex_reach x a of the centre, a = c / (flatness elongation)):
    // refuse here what would exhaust memory later.
    const RockPolyhedronSpec& ps = sp.envelope.polyhedron_spec;
    const double v_max =
        std::pow(ps.max_vertex_reach * ps.sieve_max / (ps.flatness_min * ps.elongation_min), 3);
    double weighted = 0.0;
    for (std::size_t k = 0; k < c.types.size(); ++k)
        weighted += cs.weights[k] * pi / 6.0 * std::pow(c.types[k].diameter, 3);
    for (std::size_t k = 0; k < c.types.size(); ++k) {
        const double n = cs.weights[k] * cs.solid_fraction * v_max / weighted;
        if (!(n <= 1e8))
            s.fail(by_counts ? "counts" : "volume_fractions", "type \"" + c.types[k].name + "\" could need " +
                                                                  std::to_string(n) +
                                                                  " particles; at most 100000000 per type");
    }
    // The counts at the fraction's middle size for a cube, for messages and defaults; each lump has its own.
    sp.counts = scaled_counts(cs, c.types, std::pow(0.5 * (ps.sieve_min + ps.sieve_max), 3));
    sp.count_scaling = std::move(cs);
}

}  // namespace

SpecimenCase load_specimen_case(const std::string& file, const std::vector<std::string>& overrides) {
    toml::table root = parse_toml_file(file);
    auto keys = std::make_shared<std::set<std::string>>();
    for (const auto& o : overrides) keys->insert(apply_override(root, o));
    return read_specimen_case(root, file, keys);
}

SpecimenCase read_specimen_case(const toml::table& root, const std::string& file,
                                std::shared_ptr<const std::set<std::string>> overridden) {
    ConfigReader r(root, "", file, std::move(overridden));
    SpecimenCase c;
    c.file = file;
    std::map<std::string, MaterialIndex> names;
    read_materials(r, c.materials, c.material_pairs, names);
    read_specimen_parts(r, names, file, c);
    r.finish();
    return c;
}

namespace {

/// specimen.counts = {type = n, ...}: a count per particle type.
void read_type_counts(ConfigReader& s, SpecimenCase& c) {
    SpecimenSpec& sp = c.specimen;
    ConfigReader counts = s.table("counts");
    std::size_t total = 0;
    for (const BasicType& t : c.types) {
        const auto n = static_cast<std::size_t>(counts.integer_or(t.name, 0, 0, 100000000));
        sp.counts.push_back(n);
        total += n;
    }
    counts.finish();
    if (total == 0) s.fail("counts", "all counts are zero: the specimen would be empty");
    if (s.has("fill_fraction"))
        s.fail("fill_fraction", "only used with volume_fractions (counts fix the fill fraction)");
}

/// specimen.volume_fractions and fill_fraction: the counts that fill the envelope so.
void read_volume_fractions(ConfigReader& s, SpecimenCase& c) {
    SpecimenSpec& sp = c.specimen;
    ConfigReader fr = s.table("volume_fractions");
    double sum = 0.0;
    for (const BasicType& t : c.types) {
        const double f = fr.number_or(t.name, 0.0, Range::closed(0.0, 1.0));
        c.volume_fractions.push_back(f);
        sum += f;
    }
    fr.finish();
    if (std::abs(sum - 1.0) > 1e-6)
        s.fail("volume_fractions",
               "the fractions must add up to 1 (they add up to " + std::to_string(sum) + ")");
    c.target_fill_fraction = s.number("fill_fraction", Range::open_closed(0.0, 1.0));
    if (*c.target_fill_fraction > 0.64)
        s.fail("fill_fraction",
               "a random packing of spheres cannot exceed about 0.64; the method reaches 0.62 reliably");
    // The same cap as for counts: a huge envelope must be refused here, not exhaust memory later.
    for (std::size_t k = 0; k < c.types.size(); ++k) {
        const double n = c.volume_fractions[k] * *c.target_fill_fraction * sp.envelope.volume() /
                         (pi / 6.0 * std::pow(c.types[k].diameter, 3));
        if (!(n <= 1e8))
            s.fail("volume_fractions", "type \"" + c.types[k].name + "\" would need " + std::to_string(n) +
                                           " particles; at most 100000000 per type");
    }
    sp.counts = counts_from_fractions(sp.envelope, c.types, c.volume_fractions, *c.target_fill_fraction);
    std::size_t total = 0;
    for (auto n : sp.counts) total += n;
    if (total == 0) s.fail("fill_fraction", "the fractions and fill fraction give zero particles");
}

/// [specimen.packing]: the packing's growth and relaxation.
void read_packing_settings(ConfigReader& s, SpecimenSpec& sp) {
    ConfigReader pk = s.table_or_empty("packing");
    PackingSettings& ps = sp.packing;
    ps.initial_fill = pk.number_or("initial_fill", ps.initial_fill, Range::open(0.0, 0.4));
    ps.growth_step = pk.number_or("growth_step", ps.growth_step, Range::open_closed(0.0, 0.5));
    ps.relaxation = pk.number_or("relaxation", ps.relaxation, Range::open(0.0, 2.0));
    ps.max_sweeps = pk.integer_or("max_sweeps", ps.max_sweeps, 1, 100000000);
    pk.finish();
    ps.final_max_overlap = std::min(ps.final_max_overlap, 0.5 * sp.max_overlap_ratio);
    ps.stage_tolerance = std::max(ps.stage_tolerance, ps.final_max_overlap);
}

}  // namespace

void read_specimen_parts(ConfigReader& r, const std::map<std::string, MaterialIndex>& names,
                         const std::string& file, SpecimenCase& c) {
    c.types = read_particle_types(r, names);
    if (c.types.empty()) r.fail("particle_types", "at least one [[particle_types]] table is required");
    const std::string base = std::filesystem::path(file).parent_path().string();
    c.bonds = read_bond_section(r.table("bonds"), c.types, base.empty() ? "." : base);

    ConfigReader s = r.table("specimen");
    SpecimenSpec& sp = c.specimen;
    sp.envelope = read_envelope(s);
    const bool polyhedron = sp.envelope.shape == Envelope::Shape::polyhedron;
    if (!polyhedron)
        for (const char* key : {"faces", "elongation", "flatness", "sieve_fraction_mm"})
            if (s.has(key)) s.fail(key, "only used with shape = \"polyhedron\"");
    for (const BasicType& t : c.types)
        if (t.diameter > sp.envelope.smallest_dimension())
            s.fail("shape", "particle type \"" + t.name + "\" (" + std::to_string(t.diameter * 1e3) +
                                " mm) is larger than the envelope's smallest dimension");
    const bool by_counts = s.has("counts");
    const bool by_fractions = s.has("volume_fractions");
    if (by_counts == by_fractions)
        s.fail("counts", "give either counts = {type = n, ...} or volume_fractions + fill_fraction");
    if (polyhedron) {
        read_polyhedron_counts(s, c, by_counts);
    } else if (by_counts) {
        read_type_counts(s, c);
    } else {
        read_volume_fractions(s, c);
    }
    double solid = 0.0;
    for (std::size_t k = 0; k < c.types.size(); ++k)
        solid += sp.counts[k] * pi / 6.0 * std::pow(c.types[k].diameter, 3);
    if (!polyhedron && solid / sp.envelope.volume() > 0.64)
        s.fail(by_counts ? "counts" : "fill_fraction",
               "the particles fill " + std::to_string(solid / sp.envelope.volume()) +
                   " of the envelope; a random packing cannot exceed about 0.64");
    sp.seed =
        static_cast<std::uint64_t>(s.integer_or("seed", 1, 0, std::numeric_limits<std::int64_t>::max()));
    sp.random_rotation = s.boolean_or("random_rotation", false);
    if (s.has("particle_density_kg_m3") && s.has("ore_density_kg_m3"))
        s.fail("ore_density_kg_m3", "give particle_density_kg_m3 or ore_density_kg_m3, not both");
    sp.particle_density = s.optional_number("particle_density_kg_m3", Range::positive());
    sp.ore_density = s.optional_number("ore_density_kg_m3", Range::positive());
    sp.max_overlap_ratio = s.number_or("max_overlap_ratio", 0.02, Range::open_closed(0.0, 0.5));
    sp.mean_overlap_ratio = s.number_or("mean_overlap_ratio", 0.005, Range::open_closed(0.0, 0.5));
    read_packing_settings(s, sp);
    s.finish();
}

}  // namespace ob
