#include "io/drop_weight_summary.hpp"

#include "core/error.hpp"
#include "core/types.hpp"
#include "io/breakage_json.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace ob {

namespace {

const nlohmann::json& member(const nlohmann::json& j, const std::string& key, const std::string& path,
                             const std::string& file) {
    if (!j.is_object() || !j.contains(key)) throw InputError(file, 0, path + key, "missing");
    return j.at(key);
}

double number(const nlohmann::json& j, const std::string& key, const std::string& path,
              const std::string& file) {
    const nlohmann::json& v = member(j, key, path, file);
    if (!v.is_number()) throw InputError(file, 0, path + key, "must be a number, got " + v.dump());
    return v.get<double>();
}

std::optional<double> optional_number(const nlohmann::json& j, const std::string& key,
                                      const std::string& path, const std::string& file) {
    const nlohmann::json& v = member(j, key, path, file);
    if (v.is_null()) return std::nullopt;
    if (!v.is_number()) throw InputError(file, 0, path + key, "must be a number or null, got " + v.dump());
    return v.get<double>();
}

nlohmann::json opt(const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

nlohmann::json psd_json(const Psd& p) {
    nlohmann::json j;
    std::vector<double> mm;
    for (double a : p.aperture) mm.push_back(a * 1e3);
    j["sieve_mm"] = mm;
    j["retained_pct"] = p.retained_pct;  // sieves, then the pan
    j["passing_pct"] = p.passing_pct;
    j["total_mass_kg"] = p.total_mass;
    j["largest_fragment_mm"] = p.largest_size * 1e3;
    j["fragments"] = p.fragment_count;
    return j;
}

nlohmann::json t_family_json(const TFamily& t) {
    return {{"t2", opt(t.t2)},   {"t4", opt(t.t4)},   {"t10", opt(t.t10)},
            {"t25", opt(t.t25)}, {"t50", opt(t.t50)}, {"t75", opt(t.t75)}};
}

/// The face (or a polyhedron's facet) on the anvil and the turn about the vertical.
nlohmann::json pose_json(const DropWeightRun& run) {
    static const char* const faces[6] = {"-z", "+z", "-x", "+x", "-y", "+y"};
    if (run.pose_face < 0) return {{"random_3d", true}};
    if (run.shape.polyhedron)
        return {{"facet_down", run.pose_face}, {"turn_deg", run.pose_turn * 180.0 / pi}};
    return {{"face_down", faces[run.pose_face]}, {"turn_deg", run.pose_turn * 180.0 / pi}};
}

nlohmann::json shape_json(const LumpShape& sh) {
    return {{"envelope", "polyhedron"},
            {"faces", sh.faces},
            {"stable_facets", sh.stable_facets},
            {"elongation", sh.elongation},
            {"flatness", sh.flatness},
            {"semi_axes_mm", {sh.semi_axis_a * 1e3, sh.semi_axis_b * 1e3, sh.semi_axis_c * 1e3}},
            {"envelope_sieve_size_mm", sh.sieve_size * 1e3},
            {"envelope_volume_m3", sh.volume}};
}

nlohmann::json ledger_json(const EnergyAccount& e) {
    return {{"bond_strain_energy_released_j", e.bond_released},
            {"contact_dissipation_j", e.contact_dissipated},
            {"bond_damping_j", e.bond_dissipated},
            {"kinetic_left_j", e.kinetic_left},
            {"elastic_left_j", e.elastic_left},
            {"crushed_particles_j", e.crushed},
            {"closure_fraction_of_input", e.closure}};
}

nlohmann::json bonds_broken_json(const DropWeightRun& run, const std::vector<std::string>& type_names) {
    nlohmann::json by_pair = nlohmann::json::object();
    for (const auto& [k, c] : run.broken_by_pair)
        by_pair[type_names.at(k.first) + "-" + type_names.at(k.second)] = {{"tension", c.first},
                                                                           {"shear", c.second}};
    return {{"total", run.bonds_broken},
            {"tension", run.broken_tension},
            {"shear", run.broken_shear},
            {"with_a_crushed_particle", run.bonds_broken - run.broken_tension - run.broken_shear},
            {"by_pair", by_pair}};
}

/// tests[i].replicates[r].crushing: the particles that crushed (sieved as their fines).
nlohmann::json crushing_json(const DropWeightRun& run) {
    std::set<ParticleId> grains;
    for (const CrushEvent& c : run.crushes) grains.insert(c.id);
    double mass = 0.0;
    for (ParticleId id : grains) mass += run.particles.mass[run.particles.index_of(id)];
    return {{"crushable", run.crushable},
            {"particles_crushed", grains.size()},
            {"crushes", run.crushes.size()},
            {"crushed_mass_kg", mass},
            {"crushed_fraction_of_mass", run.specimen_mass > 0.0 ? mass / run.specimen_mass : 0.0}};
}

/// tests[i].replicates[r]: one lump.
nlohmann::json replicate_json(const DropWeightResult& res, std::size_t r, const std::string& state_hash,
                              const std::vector<std::string>& type_names) {
    const DropWeightRun& run = res.runs[r];
    nlohmann::json j = {
        {"replicate", r},
        {"specimen_mass_kg", run.specimen_mass},
        {"lump_size_mm", run.lump_size * 1e3},
        {"pose", pose_json(run)},
        {"strength_factor", run.strength_factor},
        {"drop_height_m", run.drop_height},
        {"impact_speed_m_s", run.impact_speed},
        {"input_energy_j", run.energy.input},
        {"specific_energy_kwh_t", run.specific_energy / 3600.0},
        {"delivered_energy_j", run.energy.delivered},
        {"delivered_fraction_of_input", run.energy.delivered / run.energy.input},
        {"net_specific_energy_kwh_t", run.net_specific_energy(res.test.hammer_mass) / 3600.0},
        {"hammer_start_height_mm", run.hammer_start_height * 1e3},
        {"hammer_final_height_mm", run.hammer_final_height() * 1e3},
        {"hammer_final_velocity_m_s", run.series.empty() ? 0.0 : run.series.back().velocity},
        {"energy_ledger", ledger_json(run.energy)},
        {"bonds_formed", run.bonds_formed},
        {"flaws", run.prebuilt
                      ? nlohmann::json(nullptr)
                      : nlohmann::json{{"planes", run.flaw_planes}, {"bonds_weakened", run.flaw_bonds}}},
        {"bonds_broken", bonds_broken_json(run, type_names)},
        {"crushing", crushing_json(run)},
        {"fragments", run.fragments.fragments.size()},
        {"largest_fragment_mm", res.per_replicate[r].largest_size * 1e3},
        {"dt_s", run.dt},
        {"min_dt_s", run.min_dt},
        {"neighbor_list_builds", run.neighbor_list_builds},
        {"max_particle_speed_m_s", run.max_particle_speed},
        {"max_particle_speed_time_s", run.max_particle_speed_time},
        {"max_particle_kinetic_energy_j", run.max_particle_energy},
        {"deepest_overlap_ratio", run.deepest_overlap_ratio},
        {"steps", run.steps},
        {"simulated_time_s", run.simulated_time},
        {"end_reason", impact_end_name(run.end)},
        {"end_criterion_met", run.end_criterion_met()},
        {"failure", run.failure.empty() ? nlohmann::json(nullptr) : nlohmann::json(run.failure)},
        {"final_state_hash", state_hash},
        {"wall_time_s", run.wall_seconds}};
    if (run.shape.polyhedron) j["shape"] = shape_json(run.shape);
    return j;
}

/// tests[i].replicate_spread.
nlohmann::json spread_json(const DropWeightTestSummary& t) {
    nlohmann::json t10s = nlohmann::json::array();
    for (const std::optional<double>& v : t.spread.t10_pct) t10s.push_back(opt(v));
    nlohmann::json j = {{"replicates", t.spread.replicates},
                        {"mean_retained_pct", t.spread.retained_pct.mean},
                        {"sd_retained_pct", t.spread.retained_pct.sd},
                        {"largest_fragment_mm_mean", t.spread.largest_fragment_mm.mean},
                        {"largest_fragment_mm_sd", t.spread.largest_fragment_mm.sd},
                        {"t10_per_replicate", t10s}};
    if (t.score_spread) {
        j["paper_classes_sd_pct"] = t.score_spread->paper_classes_pct.sd;
        j["score_paper_classes_mean"] = t.score_spread->paper_score.mean;
        j["score_paper_classes_sd"] = t.score_spread->paper_score.sd;
    }
    return j;
}

nlohmann::json quantiles_json(const ScoreQuantiles& q) {
    return {{"median", q.median}, {"p05", q.p05}, {"p95", q.p95}};
}

nlohmann::json test_json(const DropWeightSummary& s, const DropWeightTestSummary& t) {
    const DropWeightResult& res = *t.result;
    nlohmann::json j;
    j["label"] = res.test.label;
    j["hammer_mass_kg"] = res.test.hammer_mass;
    j["psd"] = psd_json(res.pooled);
    j["t10"] = opt(res.t.t10);
    j["t_family"] = t_family_json(res.t);
    j["original_size_mm"] = s.original_size * 1e3;
    j["largest_fragment_mm"] = res.pooled.largest_size * 1e3;
    nlohmann::json runs = nlohmann::json::array();
    for (std::size_t r = 0; r < res.runs.size(); ++r)
        runs.push_back(replicate_json(res, r, t.final_state_hashes.at(r), s.type_names));
    j["replicates"] = runs;
    j["replicate_spread"] = spread_json(t);
    if (t.score) {
        j["score_paper_classes"] = t.score->paper_score;
        j["score_all_classes"] = opt(t.score->all_classes_score);
    }
    if (t.score_band) {
        nlohmann::json band = quantiles_json(t.score_band->score);
        band["samples"] = t.score_band->resamples;
        band["lumps_per_test"] = t.score_band->lumps_per_test;
        j["score_band"] = band;
        j["floor"] = quantiles_json(t.score_band->floor);
        j["floor_verdict"] = floor_verdict_name(t.score_band->verdict);
    }
    return j;
}

}  // namespace

const char* floor_verdict_name(FloorVerdict v) {
    switch (v) {
        case FloorVerdict::below_floor:
            return "below_floor";
        case FloorVerdict::within_floor:
            return "within_floor";
        case FloorVerdict::above_floor:
            return "above_floor";
    }
    return "within_floor";
}

BreakageComparison drop_weight_breakage(const DropWeightSummary& summary, const PsdTable* measured) {
    BreakageComparison c;
    c.original_size = summary.original_size;
    std::vector<T10Point> sim;
    for (const DropWeightTestSummary& t : summary.tests) {
        const DropWeightResult& res = *t.result;
        if (!res.t.t10 || res.runs.empty()) continue;
        double ecs = 0.0;
        for (const DropWeightRun& r : res.runs) ecs += r.specific_energy / joule_per_kg_per_kwh_per_t;
        sim.push_back({ecs / static_cast<double>(res.runs.size()), *res.t.t10});
    }
    c.simulated = breakage_response(std::move(sim));
    if (measured)
        c.measured = breakage_response(table_t10_points(*measured, c.original_size));
    else
        c.measured.note = "no measured table (drop_weight.measured_psd_csv)";
    return c;
}

std::string drop_weight_summary_json(const DropWeightSummary& summary) {
    nlohmann::json j;
    j["breakage_parameters"] = breakage_comparison_json(summary.breakage);
    j["scenario"] = "drop_weight";
    j["case_file"] = summary.case_file;
    j["threads"] = summary.threads;
    for (const DropWeightTestSummary& t : summary.tests) j["tests"].push_back(test_json(summary, t));
    return j.dump(2) + "\n";
}

std::vector<SimulatedBreakage> parse_drop_weight_summary(const std::string& text, const std::string& file) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        throw InputError(file, 0, "", std::string("not valid JSON: ") + e.what());
    }
    if (!j.is_object() || j.value("scenario", std::string()) != "drop_weight")
        throw InputError(file, 0, "scenario",
                         "not the summary of a drop_weight run (scenario = \"drop_weight\")");
    const nlohmann::json& tests = member(j, "tests", "", file);
    if (!tests.is_array() || tests.empty()) throw InputError(file, 0, "tests", "must be a non-empty array");
    std::vector<SimulatedBreakage> out;
    for (std::size_t i = 0; i < tests.size(); ++i) {
        const std::string at = "tests[" + std::to_string(i) + "].";
        const nlohmann::json& t = tests[i];
        SimulatedBreakage s;
        const nlohmann::json& label = member(t, "label", at, file);
        s.label = label.is_string() ? label.get<std::string>() : label.dump();
        s.original_size_mm = number(t, "original_size_mm", at, file);
        const nlohmann::json& family = member(t, "t_family", at, file);
        const std::string fam = at + "t_family.";
        s.t.t2 = optional_number(family, "t2", fam, file);
        s.t.t4 = optional_number(family, "t4", fam, file);
        s.t.t10 = optional_number(t, "t10", at, file);
        s.t.t25 = optional_number(family, "t25", fam, file);
        s.t.t50 = optional_number(family, "t50", fam, file);
        s.t.t75 = optional_number(family, "t75", fam, file);
        const nlohmann::json& reps = member(t, "replicates", at, file);
        if (!reps.is_array() || reps.empty())
            throw InputError(file, 0, at + "replicates", "must be a non-empty array");
        for (std::size_t r = 0; r < reps.size(); ++r)
            s.ecs_kwh_t +=
                number(reps[r], "specific_energy_kwh_t", at + "replicates[" + std::to_string(r) + "].", file);
        s.replicates = reps.size();
        s.ecs_kwh_t /= static_cast<double>(reps.size());
        out.push_back(std::move(s));
    }
    return out;
}

std::vector<SimulatedBreakage> read_drop_weight_summary(const std::string& path) {
    std::filesystem::path p(path);
    std::error_code ec;
    if (std::filesystem::is_directory(p, ec)) p /= "summary.json";
    std::ifstream in(p);
    if (!in) throw InputError(p.string(), 0, "", "cannot read the file");
    std::stringstream s;
    s << in.rdbuf();
    return parse_drop_weight_summary(s.str(), p.string());
}

}  // namespace ob
