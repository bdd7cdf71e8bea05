#include "runner/run_case.hpp"

#include "analysis/score.hpp"
#include "core/error.hpp"
#include "core/interrupt.hpp"
#include "io/atomic_file.hpp"
#include "io/case_config.hpp"
#include "io/checkpoint.hpp"
#include "io/impact_output.hpp"
#include "io/psd_csv.hpp"
#include "io/run_directory.hpp"
#include "runner/platen_test_run.hpp"
#include "runner/wall_press_run.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <fstream>
#include <ostream>
#include <sstream>

namespace ob {

namespace {

/// Files whose presence shows that a directory holds a previous `run`'s results.
const std::vector<std::string> run_result_files{"summary.json"};

std::string rel_diff(double sim, double theory) {
    if (theory == 0.0) return "";
    return fmt::format("{:+.3f}%", 100.0 * (sim - theory) / theory);
}

void print_impact(std::ostream& out, const std::string& case_file, double dt, const TimeStepReport& report,
                  const ImpactResult& r, double wall, const std::filesystem::path& dir, bool time_series) {
    out << fmt::format("impact {}: dt = {:.4g} s ({}), {} steps, {:.3f} s wall\n", case_file, dt,
                       report.governing, r.steps, wall);
    if (!r.elastic)
        out << "  (the Hertz columns are the elastic e = 1 reference of Hertz's law; this impact is damped "
               "or "
               "under another law)\n";
    out << fmt::format("  {:<22} {:>14} {:>14} {:>10}\n", "", "simulated", "Hertz elastic", "diff");
    out << fmt::format("  {:<22} {:>14.6e} {:>14.6e} {:>10}\n", "max overlap [m]", r.max_overlap,
                       r.hertz.max_overlap, rel_diff(r.max_overlap, r.hertz.max_overlap));
    out << fmt::format("  {:<22} {:>14.6e} {:>14.6e} {:>10}\n", "max normal force [N]", r.max_normal_force,
                       r.hertz.max_normal_force, rel_diff(r.max_normal_force, r.hertz.max_normal_force));
    out << fmt::format("  {:<22} {:>14.6e} {:>14.6e} {:>10}\n", "contact duration [s]", r.contact_duration,
                       r.hertz.contact_duration, rel_diff(r.contact_duration, r.hertz.contact_duration));
    out << fmt::format("  {:<22} {:>14.6f}\n", "restitution (normal)", r.restitution_normal);
    out << fmt::format("  {:<22} [{:.6g}, {:.6g}, {:.6g}] m/s\n", "rebound velocity", r.rebound_velocity.x(),
                       r.rebound_velocity.y(), r.rebound_velocity.z());
    out << fmt::format("  {:<22} [{:.6g}, {:.6g}, {:.6g}] rad/s\n", "rebound spin",
                       r.rebound_angular_velocity.x(), r.rebound_angular_velocity.y(),
                       r.rebound_angular_velocity.z());
    if (!r.separated) out << "  warning: the bodies had not separated by time.max_time_s\n";
    out << "  outputs: " << dir.string() << "/{summary.json,config.resolved.toml"
        << (time_series ? ",impact_series.csv" : "") << "}\n";
}

std::string read_case_text(const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

DropWeightRunControl drop_weight_control(const RunOptions& options) {
    DropWeightRunControl control;
    control.stop_after_steps = options.stop_after_steps;
    control.handle_signals = true;
    control.display_progress = options.display_progress;
    control.observer = options.progress;
    return control;
}

/// run_drop_weight_case with a requested step above the stable one reported at time.dt.
int run_drop_weight_at(const CaseSpec& spec, const std::string& case_file, const std::string& dir,
                       const RunOptions& options, std::ostream& out, std::ostream& err,
                       const DropWeightRunControl& control, RunOutcome& outcome) {
    try {
        return run_drop_weight_case(spec, case_file, dir, options.threads, out, err, control,
                                    &outcome.drop_weight);
    } catch (const std::domain_error& e) {  // a requested step above the stable one
        const SourceRef& s = spec.time.dt_source;
        throw InputError(s.file, s.line, s.key, e.what());
    }
}

}  // namespace

LoadedCase load_case_file(const std::string& file, const std::vector<std::string>& overrides) {
    LoadedCase c;
    c.spec = load_case(file, overrides);
    c.file = file;
    c.text = read_case_text(file);
    c.overrides = overrides;
    return c;
}

void check_referenced_files(const CaseSpec& spec) {
    const auto* dw = std::get_if<DropWeightCase>(&spec.scenario);
    if (!dw || dw->measured_psd_csv.empty()) return;
    const PsdTable measured = read_psd_csv(dw->measured_psd_csv);
    if (!dw->paper_psd_csv.empty()) score_psd(measured, read_psd_csv(dw->paper_psd_csv));
}

double case_time_step(const CaseSpec& spec, const TimeStepReport& report) {
    try {
        return choose_time_step(spec.time.dt, spec.time.force_dt, report);
    } catch (const std::domain_error& e) {
        const SourceRef& s = spec.time.dt_source;
        throw InputError(s.file, s.line, s.key, e.what());
    }
}

void write_time_step_criteria(std::ostream& out, const TimeStepReport& report, double dt) {
    out << "time-step criteria:\n";
    for (const auto& c : report.criteria)
        out << fmt::format("  {:<18} {:>12.5g} s   ({})\n", c.name, c.value, c.detail);
    out << fmt::format("  stable step = {:.3g} x {:.5g} s = {:.5g} s (governing: {})\n", report.safety_factor,
                       report.stable / report.safety_factor, report.stable, report.governing);
    out << fmt::format("  chosen step = {:.5g} s\n", dt);
}

RunOutcome run_case(const LoadedCase& c, const RunOptions& options, std::ostream& out, std::ostream& err) {
    const CaseSpec& spec = c.spec;
    check_referenced_files(spec);
    if (options.stop_after_steps && !std::holds_alternative<DropWeightCase>(spec.scenario))
        throw InputError(c.file, 0, "--stop-after-steps",
                         "checkpoints are supported by scenario drop_weight only");
    RunOutcome outcome;
    outcome.scenario = scenario_of(spec);
    outcome.dir = options.out_dir.empty()
                      ? std::filesystem::path("out") / std::filesystem::path(c.file).stem()
                      : std::filesystem::path(options.out_dir);
    const std::filesystem::path& dir = outcome.dir;
    if (std::holds_alternative<WallPressCase>(spec.scenario)) {
        RunDirectory run_dir(dir, "run", c.file, options.overwrite, run_result_files);
        outcome.exit_code = run_dir.run(
            [&] { return run_wall_press_case(spec, c.file, dir.string(), options.threads, out); });
        return outcome;
    }
    if (std::holds_alternative<PlatenCase>(spec.scenario)) {
        RunDirectory run_dir(dir, "run", c.file, options.overwrite, run_result_files);
        outcome.exit_code = run_dir.run(
            [&] { return run_platen_test_case(spec, c.file, dir.string(), options.threads, out, err); });
        return outcome;
    }
    if (std::holds_alternative<DropWeightCase>(spec.scenario)) {
        DropWeightRunControl control = drop_weight_control(options);
        control.source = checkpoint_case(spec, c.file, c.text, c.overrides);
        const InterruptGuard guard;
        RunDirectory run_dir(dir, "run", c.file, options.overwrite, run_result_files);
        outcome.exit_code = run_dir.run([&] {
            return run_drop_weight_at(spec, c.file, dir.string(), options, out, err, control, outcome);
        });
        return outcome;
    }
    const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    const TimeStepReport report = impact_time_step(spec, mt);
    const double dt = case_time_step(spec, report);
    const bool time_series = std::get<ImpactCase>(spec.scenario).impact.time_series;
    RunDirectory run_dir(dir, "run", c.file, options.overwrite, run_result_files);
    outcome.exit_code = run_dir.run([&] {
        std::ostringstream resolved;
        resolved << resolved_case_table(spec, report, dt) << "\n";
        write_file_atomic(dir / "config.resolved.toml", resolved.str());

        const auto t0 = std::chrono::steady_clock::now();
        const ImpactResult r = run_impact(spec, mt, dt, options.threads);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

        // summary.json last: it is the run's result, written only once everything else is.
        if (time_series) write_file_atomic(dir / "impact_series.csv", impact_series_csv(r));
        nlohmann::json j = impact_summary_json(r);
        j["case_file"] = c.file;
        j["threads"] = options.threads;
        j["wall_time_s"] = wall;
        write_file_atomic(dir / "summary.json", j.dump(2) + "\n");
        print_impact(out, c.file, dt, report, r, wall, dir, time_series);
        outcome.impact = r;
        return 0;
    });
    return outcome;
}

RunOutcome resume_run(const std::filesystem::path& dir, const RunOptions& options, std::ostream& out,
                      std::ostream& err) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec))
        throw InputError(dir.string(), 0, "--resume", "no such directory");
    RunOutcome outcome;
    outcome.scenario = Scenario::drop_weight;
    outcome.dir = dir;
    const InterruptGuard guard;
    RunDirectory run_dir = RunDirectory::resume(dir, "run", "");
    outcome.exit_code = run_dir.run([&] {
        std::string note;
        DropWeightRunControl control = drop_weight_control(options);
        control.resume = read_checkpoint(dir, note);
        if (!note.empty()) err << "note: " << note << "\n";
        const DropWeightCheckpoint& cp = *control.resume;
        const CaseSpec spec = load_case_text(cp.source.case_path, cp.source.case_text, cp.source.overrides);
        check_referenced_files(spec);
        const auto* dw = std::get_if<DropWeightCase>(&spec.scenario);
        if (!dw)
            throw InputError(dir.string(), 0, "--resume", "the checkpoint's case is not a drop_weight case");
        if (case_fingerprint(spec, resolved_drop_weight_case(spec)) != cp.source.fingerprint)
            throw InputError(
                cp.source.case_path, 0, "",
                "the case no longer resolves as it did when the checkpoint was written (a file it reads "
                "changed: bond table, measured or paper PSD, or specimen directory), so the run cannot "
                "continue bit for bit; restore the file or rerun with --overwrite");
        control.source = cp.source;
        out << fmt::format("resuming {} at step {} (test E{}, replicate {}{})\n", dir.string(),
                           cp.total_steps, dw->drop_weight.tests.at(cp.test).label, cp.replicate,
                           cp.current ? "" : ", not started");
        return run_drop_weight_at(spec, cp.source.case_file, dir.string(), options, out, err, control,
                                  outcome);
    });
    return outcome;
}

}  // namespace ob
