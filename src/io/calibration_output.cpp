#include "io/calibration_output.hpp"

#include "analysis/breakage_fit.hpp"
#include "calibration/optimiser.hpp"
#include "io/breakage_json.hpp"
#include "io/config_names.hpp"
#include "io/config_reader.hpp"
#include "io/csv.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <sstream>

namespace ob {

namespace {

std::string label(double e) { return fmt::format("{:.2f}", e / joule_per_kg_per_kwh_per_t); }

std::string escape(const std::string& s) {
    std::string o;
    for (char c : s) {
        if (c == '%')
            o += "%25";
        else if (c == ',')
            o += "%2C";
        else if (c == '\n')
            o += "%0A";
        else
            o += c;
    }
    return o;
}

std::string unescape(const std::string& s) {
    std::string o;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '%' && i + 2 < s.size()) {
            const std::string h = s.substr(i + 1, 2);
            if (h == "25") {
                o += '%';
                i += 2;
                continue;
            }
            if (h == "2C") {
                o += ',';
                i += 2;
                continue;
            }
            if (h == "0A") {
                o += '\n';
                i += 2;
                continue;
            }
        }
        o += s[i];
    }
    return o;
}

std::string num(double v) { return fmt::format("{:.17g}", v); }

/// The metres whose value in mm is exactly `mm` (m * 1e3 == mm), so that a replayed row is written back
/// unchanged: mm * 1e-3 alone can miss by an ulp. The largest such m is kept; none exists only for
/// values the history cannot have written (non-finite), which are converted as they are.
double metres_of_mm(double mm) {
    double m = mm * 1e-3;
    for (int step = 0; step < 8 && std::isfinite(m) && m * 1e3 != mm; ++step)
        m = std::nextafter(m, m * 1e3 < mm ? INFINITY : -INFINITY);
    return m * 1e3 == mm ? m : mm * 1e-3;
}
std::string num(const std::optional<double>& v) { return v ? num(*v) : std::string(); }

/// A rock case's history columns (rock<k>_..., k from 1; SI values) and the result's fields they hold.
struct RockColumn {
    std::string name;
    std::optional<double> RockResult::*field;
};
std::vector<RockColumn> rock_columns(const RockCase& c, std::size_t k) {
    const std::string p = fmt::format("rock{}_", k + 1);
    if (!c.uniaxial) return {{p + "bts_pa", &RockResult::bts}};
    return {{p + "youngs_modulus_pa", &RockResult::youngs_modulus},
            {p + "youngs_modulus_mid_pa", &RockResult::youngs_modulus_mid},
            {p + "poisson_ratio", &RockResult::poisson_ratio},
            {p + "ucs_pa", &RockResult::ucs}};
}

std::vector<std::string> columns(const CalibrationSpec& spec, const CalibrationPlan& plan) {
    std::vector<std::string> c{"evaluation", "stage", "candidate"};
    for (const auto& p : spec.parameters) c.push_back(p.key);
    for (double e : plan.energies) c.push_back("score_E" + label(e));
    if (spec.objective == ObjectiveScore::passing_score)
        for (double e : plan.energies) c.push_back("passing_E" + label(e));
    c.push_back("objective");
    for (double e : plan.energies) c.push_back("largest_mm_E" + label(e));
    for (double e : plan.energies) c.push_back("t10_E" + label(e));
    for (std::size_t k = 0; k < spec.rock_cases.size(); ++k)
        for (const RockColumn& rc : rock_columns(spec.rock_cases[k], k)) c.push_back(rc.name);
    for (const char* s : {"wall_time_s", "status", "overrides"}) c.push_back(s);
    return c;
}

nlohmann::json opt(const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

/// Per rock target of a record: its case, quantity, measured and simulated values (in the quantity's unit),
/// the relative error and the objective term.
nlohmann::json rock_targets_json(const CalibrationSpec& spec, const EvaluationRecord& r) {
    nlohmann::json a = nlohmann::json::array();
    for (const RockTarget& t : spec.rock_targets) {
        const double unit = rock_quantity_unit(t.quantity);
        const std::optional<double> x = rock_target_value(t, r.rock);
        const RockCase& c = spec.rock_cases[t.rock_case];
        a.push_back(
            {{"case", c.file},
             {"set", c.overrides},
             {"quantity", std::string(name_of(rock_quantity_names, t.quantity))},
             {"measured", t.measured / unit},
             {"simulated", x ? nlohmann::json(*x / unit) : nlohmann::json(nullptr)},
             {"relative_error", x ? nlohmann::json((*x - t.measured) / t.measured) : nlohmann::json(nullptr)},
             {"weight", t.weight},
             {"term", rock_target_term(t, r.rock, spec.failure_penalty)}});
    }
    return a;
}

nlohmann::json record_json(const CalibrationSpec& spec, const CalibrationPlan& plan,
                           const EvaluationRecord& r) {
    nlohmann::json j;
    j["evaluation"] = r.evaluation;
    j["stage"] = r.stage;
    if (!r.candidate.empty()) j["candidate"] = r.candidate;
    nlohmann::json p = nlohmann::json::object();
    for (std::size_t k = 0; k < r.parameters.size(); ++k) p[spec.parameters[k].key] = r.parameters[k];
    j["parameters"] = p;
    nlohmann::json s = nlohmann::json::object(), l = nlohmann::json::object(), t = nlohmann::json::object();
    for (std::size_t e = 0; e < plan.energies.size(); ++e) {
        if (r.score[e]) s[label(plan.energies[e])] = *r.score[e];
        if (r.largest[e]) l[label(plan.energies[e])] = *r.largest[e] * 1e3;
        if (r.t10[e]) t[label(plan.energies[e])] = *r.t10[e];
    }
    j["score_by_energy_kwh_t"] = s;
    if (!r.passing.empty()) {
        nlohmann::json ps = nlohmann::json::object();
        for (std::size_t e = 0; e < plan.energies.size(); ++e)
            if (r.passing[e]) ps[label(plan.energies[e])] = *r.passing[e];
        j["passing_score_by_energy_kwh_t"] = ps;
    }
    j["largest_fragment_mm_by_energy_kwh_t"] = l;
    j["t10_pct_by_energy_kwh_t"] = t;
    if (!spec.rock_targets.empty()) j["rock_targets"] = rock_targets_json(spec, r);
    j["objective"] = r.objective;
    j["status"] = r.status;
    return j;
}

nlohmann::json energies_json(const CalibrationPlan& plan, const std::vector<std::size_t>& idx) {
    nlohmann::json a = nlohmann::json::array();
    for (std::size_t k : idx) a.push_back(plan.energies[k] / joule_per_kg_per_kwh_per_t);
    return a;
}

/// Stage 1: the screening's energy and class, every candidate's record and which was chosen.
nlohmann::json screening_json(const CalibrationSpec& spec, const CalibrationOutcome& out) {
    const CalibrationPlan& plan = out.plan;
    nlohmann::json s;
    s["energy_kwh_t"] = spec.screening.energy / joule_per_kg_per_kwh_per_t;
    s["top_class_mm"] = {spec.screening.class_lo * 1e3, std::isinf(spec.screening.class_hi)
                                                            ? nlohmann::json(nullptr)
                                                            : nlohmann::json(spec.screening.class_hi * 1e3)};
    s["top_class_from_measured"] = spec.screening.class_from_measured;
    nlohmann::json c = nlohmann::json::array();
    for (std::size_t i = 0; i < out.screening.size(); ++i) {
        nlohmann::json r = record_json(spec, plan, out.screening[i]);
        r["kept"] = static_cast<bool>(out.kept[i]);
        c.push_back(r);
    }
    s["candidates"] = c;
    s["chosen"] =
        out.chosen ? nlohmann::json(spec.screening.candidates[*out.chosen].name) : nlohmann::json(nullptr);
    s["none_kept"] = out.none_kept;
    return s;
}

nlohmann::json parameter_space_json(const CalibrationSpec& spec) {
    nlohmann::json p = nlohmann::json::array();
    for (const auto& q : spec.parameters)
        p.push_back({{"key", q.key}, {"min", q.lo}, {"max", q.hi}, {"log", q.log}, {"start", q.start}});
    return p;
}

/// Stage 2: mode, algorithm, why it stopped and, with a polish, the polish's.
nlohmann::json stage2_json(const CalibrationSpec& spec, const CalibrationOutcome& out) {
    const bool sweep = spec.mode == CalibrationMode::sweep;
    nlohmann::json j = {{"mode", std::string(name_of(calibration_mode_names, spec.mode))},
                        {"algorithm", sweep ? "sweep" : optimiser_name(spec.optimise.algorithm)},
                        {"stop_reason", out.stop_reason},
                        {"optimiser_calls", out.optimiser_calls}};
    if (spec.mode == CalibrationMode::optimise && spec.optimise.polish) {
        const std::string why = out.polish_stop_reason.empty() ? "not run (budget)" : out.polish_stop_reason;
        j["polish"] = {{"algorithm", optimiser_name(*spec.optimise.polish)},
                       {"stop_reason", why},
                       {"optimiser_calls", out.polish_calls}};
    }
    if (out.gp) {
        const GpHyper& h = out.gp->hyper;
        j["gp"] = {{"best_posterior_mean", out.gp->mean},
                   {"best_posterior_sd", out.gp->sd},
                   {"signal_variance", h.signal_var},
                   {"length_scales_unit_box", h.length},
                   {"noise_variance", h.noise_var},
                   {"noise_sd", std::sqrt(h.noise_var)},
                   {"max_expected_improvement_per_round", out.gp->max_ei}};
    }
    return j;
}

/// The final record's scores at the fit and the hold-out energies, and the hold-out mean (null unless
/// every hold-out energy has a score).
void final_scores_json(const CalibrationPlan& plan, const EvaluationRecord& f, nlohmann::json& j) {
    nlohmann::json best_scores = nlohmann::json::object(), holdout = nlohmann::json::object();
    for (std::size_t k : plan.fit) best_scores[label(plan.energies[k])] = opt(f.score[k]);
    double hsum = 0.0;
    bool hall = !plan.holdout.empty();
    for (std::size_t k : plan.holdout) {
        holdout[label(plan.energies[k])] = opt(f.score[k]);
        if (f.score[k])
            hsum += *f.score[k];
        else
            hall = false;
    }
    j["best_score_by_fit_energy_kwh_t"] = best_scores;
    j["best_objective"] = f.objective;
    j["holdout_score_by_energy_kwh_t"] = holdout;
    j["holdout_score_mean"] =
        hall ? nlohmann::json(hsum / static_cast<double>(plan.holdout.size())) : nlohmann::json(nullptr);
}

/// A, b, A·b: simulated (the final record's t10 at every energy it was run at) next to the measured.
nlohmann::json breakage_parameters_json(const CalibrationInput& in, const CalibrationPlan& plan,
                                        const EvaluationRecord& f) {
    std::vector<T10Point> sim;
    for (std::size_t k = 0; k < plan.energies.size(); ++k)
        if (f.t10[k]) sim.push_back({plan.energies[k] / joule_per_kg_per_kwh_per_t, *f.t10[k]});
    BreakageComparison c;
    c.original_size =
        in.spec.original_size.value_or(std::get<DropWeightCase>(in.base.scenario).drop_weight.original_size);
    c.simulated = breakage_response(std::move(sim));
    c.measured = breakage_response(table_t10_points(in.measured, c.original_size));
    return breakage_comparison_json(c);
}

}  // namespace

std::string history_csv(const CalibrationSpec& spec, const CalibrationPlan& plan, const History& history) {
    std::string out = "# orebreak calibrate: every evaluation of " + escape(spec.file) +
                      " (rerunning with the same --out replays these rows instead of recomputing them)\n";
    const auto cols = columns(spec, plan);
    for (std::size_t k = 0; k < cols.size(); ++k) {
        if (k) out += ',';
        out += escape(cols[k]);
    }
    out += "\n";
    for (const EvaluationRecord& r : history.records()) {
        std::vector<std::string> f{std::to_string(r.evaluation), r.stage, escape(r.candidate)};
        for (std::size_t k = 0; k < spec.parameters.size(); ++k)
            f.push_back(k < r.parameters.size() ? num(r.parameters[k]) : std::string());
        for (const auto& v : r.score) f.push_back(num(v));
        if (spec.objective == ObjectiveScore::passing_score)
            for (std::size_t e = 0; e < plan.energies.size(); ++e)
                f.push_back(e < r.passing.size() ? num(r.passing[e]) : std::string());
        f.push_back(num(r.objective));
        for (const auto& v : r.largest) f.push_back(v ? num(*v * 1e3) : std::string());
        for (const auto& v : r.t10) f.push_back(num(v));
        for (std::size_t k = 0; k < spec.rock_cases.size(); ++k)
            for (const RockColumn& rc : rock_columns(spec.rock_cases[k], k))
                f.push_back(k < r.rock.size() ? num(r.rock[k].*rc.field) : std::string());
        f.push_back(fmt::format("{:.3f}", r.wall_seconds));
        f.push_back(escape(r.status));
        f.push_back(escape(r.key));
        for (std::size_t k = 0; k < f.size(); ++k) out += (k ? "," : "") + f[k];
        out += "\n";
    }
    return out;
}

History parse_history_csv(const std::string& text, const std::string& file, const CalibrationSpec& spec,
                          const CalibrationPlan& plan) {
    const CsvTable t = CsvTable::parse(text, file);
    const auto cols = columns(spec, plan);
    std::vector<std::string> expected;
    for (const auto& c : cols) expected.push_back(escape(c));
    if (t.header() != expected)
        throw InputError(
            file, t.header_line(), "",
            "written by a different calibration (its columns differ from this file's parameters and "
            "energies); use another --out directory or remove it");
    const std::size_t n = plan.energies.size();
    History h;
    for (std::size_t row = 0; row < t.rows(); ++row) {
        auto opt_num = [&](const std::string& col) -> std::optional<double> {
            if (t.text(row, col).empty()) return std::nullopt;
            return t.number(row, col);
        };
        EvaluationRecord r;
        r.evaluation = static_cast<int>(t.number(row, "evaluation"));
        r.stage = t.text(row, "stage");
        r.candidate = unescape(t.text(row, "candidate"));
        if (r.stage != "screening")
            for (const auto& p : spec.parameters) r.parameters.push_back(t.number(row, escape(p.key)));
        for (std::size_t e = 0; e < n; ++e) {
            const std::string l = label(plan.energies[e]);
            r.score.push_back(opt_num("score_E" + l));
            const auto L = opt_num("largest_mm_E" + l);
            r.largest.push_back(L ? std::optional<double>(metres_of_mm(*L)) : std::nullopt);
            r.t10.push_back(opt_num("t10_E" + l));
            if (spec.objective == ObjectiveScore::passing_score)
                r.passing.push_back(opt_num("passing_E" + l));
        }
        // A failed point has no rock results (its columns are empty): as computed, `rock` stays empty.
        if (unescape(t.text(row, "status")) == "ok")
            for (std::size_t k = 0; k < spec.rock_cases.size(); ++k) {
                RockResult v;
                for (const RockColumn& rc : rock_columns(spec.rock_cases[k], k))
                    v.*rc.field = opt_num(rc.name);
                r.rock.push_back(v);
            }
        r.objective = t.number(row, "objective");
        r.wall_seconds = t.number(row, "wall_time_s");
        r.status = unescape(t.text(row, "status"));
        r.key = unescape(t.text(row, "overrides"));
        h.add(std::move(r));
    }
    return h;
}

std::string best_case_toml(const CalibrationInput& in, const std::vector<std::string>& overrides) {
    toml::table root = parse_toml_file(in.spec.base_case);
    for (const std::string& o : overrides) apply_override(root, o);
    if (in.spec.replicates > 1 || in.spec.seed) {
        apply_override(root, fmt::format("drop_weight.replicates={}", in.spec.replicates));
        if (in.spec.seed && root.contains("specimen"))
            apply_override(root, fmt::format("specimen.seed={}", *in.spec.seed));
    }
    // File paths in a case are relative to the case file: make them absolute, so the file runs from anywhere.
    const std::filesystem::path dir = std::filesystem::absolute(in.spec.base_case).parent_path();
    auto absolute = [&](const char* table, const char* key) {
        if (auto t = root[table].as_table())
            if (auto v = t->get_as<std::string>(key)) {
                const std::filesystem::path p = v->get();
                if (!p.is_absolute()) t->insert_or_assign(key, (dir / p).lexically_normal().string());
            }
    };
    absolute("bonds", "table_csv");
    absolute("drop_weight", "measured_psd_csv");
    absolute("drop_weight", "paper_psd_csv");
    absolute("drop_weight", "specimen_dir");
    std::ostringstream s;
    s << "# orebreak calibrate: the best point of " << in.spec.file << "\n# base case " << in.spec.base_case
      << " with\n";
    for (const std::string& o : overrides) s << "#   " << o << "\n";
    s << "\n" << root << "\n";
    return s.str();
}

nlohmann::json calibration_summary(const CalibrationInput& in, const CalibrationOutcome& out,
                                   const History& history) {
    const CalibrationSpec& spec = in.spec;
    const CalibrationPlan& plan = out.plan;
    nlohmann::json j;
    j["calibration_file"] = spec.file;
    const bool psd = !spec.base_case.empty();
    j["base_case"] = psd ? nlohmann::json(spec.base_case) : nlohmann::json(nullptr);
    j["measured_psd_csv"] = psd ? nlohmann::json(spec.measured_psd_csv) : nlohmann::json(nullptr);
    j["replicates_per_evaluation"] = spec.replicates;
    j["objective"] = psd ? nlohmann::json(std::string(name_of(objective_score_names, spec.objective)))
                         : nlohmann::json(nullptr);  // the PSD score's name; rock targets: rock_targets
    j["evaluations"] = history.records().size();
    j["fit_energies_kwh_t"] = energies_json(plan, plan.fit);
    j["holdout_energies_kwh_t"] = energies_json(plan, plan.holdout);
    j["weights"] = spec.weights;
    if (!out.screening.empty()) j["screening"] = screening_json(spec, out);
    if (!spec.parameters.empty()) {
        j["parameter_space"] = parameter_space_json(spec);
        j["stage2"] = stage2_json(spec, out);
    }
    j["best"] = record_json(spec, plan, out.best);
    j["best_overrides"] = out.best_overrides;
    j["final"] = record_json(spec, plan, out.final_record);
    final_scores_json(plan, out.final_record, j);
    if (!spec.base_case.empty())
        j["breakage_parameters"] = breakage_parameters_json(in, plan, out.final_record);
    return j;
}

}  // namespace ob
