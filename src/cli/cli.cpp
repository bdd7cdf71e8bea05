#include "cli/cli.hpp"

#include "cli/command_calibrate.hpp"
#include "cli/command_fit_ab.hpp"
#include "cli/command_score.hpp"
#include "cli/command_select_sizes.hpp"
#include "cli/command_specimen.hpp"
#include "core/error.hpp"
#include "io/case_config.hpp"
#include "io/specimen_io.hpp"
#include "runner/run_case.hpp"
#include "runner/platen_test_run.hpp"
#include "runner/wall_press_run.hpp"
#include "scenario/impact.hpp"

#include <CLI/CLI.hpp>
#include <omp.h>

#include <limits>
#include <optional>
#include <ostream>
#include <sstream>

namespace ob {

namespace {

struct CaseOptions {
    std::string case_file;
    std::vector<std::string> overrides;
};

/// `run`'s checkpoint options.
struct ResumeOptions {
    std::string dir;                                ///< --resume DIR
    std::optional<std::uint64_t> stop_after_steps;  ///< --stop-after-steps N
};

/// `run`'s options besides the case.
struct RunCommandOptions {
    std::string out_dir;
    bool overwrite = false;
    int threads = omp_get_max_threads();  // OMP_NUM_THREADS if set, else the number of processors
    ResumeOptions resume;
};

int command_check(const CaseOptions& o, std::ostream& out) {
    const CaseSpec spec = load_case(o.case_file, o.overrides);
    if (std::holds_alternative<WallPressCase>(spec.scenario))
        return check_wall_press_case(spec, o.case_file, out);
    if (std::holds_alternative<PlatenCase>(spec.scenario))
        return check_platen_test_case(spec, o.case_file, out);
    check_referenced_files(spec);
    if (const auto* dw = std::get_if<DropWeightCase>(&spec.scenario)) {
        out << "# " << o.case_file << ": valid (drop_weight: " << dw->drop_weight.tests.size()
            << " tests); the set-up step of each test for lump 0 (built now), which the run lowers where the "
               "contacts and bonds need it (time.recheck_every_steps)\n";
        const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
        DropWeightSetup setup = drop_weight_setup(spec, 1);
        if (!dw->specimen_dir.empty()) setup.prebuilt = read_prebuilt_specimen(dw->specimen_dir, mt);
        const std::vector<TimeStepReport> reports = drop_weight_step_reports(setup, dw->drop_weight, mt);
        for (std::size_t k = 0; k < reports.size(); ++k) {
            out << "\n## test E" << dw->drop_weight.tests[k].label << "\n";
            write_time_step_criteria(out, reports[k],
                                     choose_time_step(setup.requested_dt, setup.force_dt, reports[k]));
        }
        return 0;
    }
    const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    const TimeStepReport report = impact_time_step(spec, mt);
    const double dt = case_time_step(spec, report);
    out << "# " << o.case_file << ": valid\n";
    out << resolved_case_table(spec, report, dt) << "\n\n";
    write_time_step_criteria(out, report, dt);
    return 0;
}

/// `run --resume DIR`: the case, its overrides and where the run stands all come from DIR's checkpoint.
int command_resume(const ResumeOptions& r, int threads, std::ostream& out, std::ostream& err) {
    RunOptions options;
    options.threads = threads;
    options.stop_after_steps = r.stop_after_steps;
    return resume_run(r.dir, options, out, err).exit_code;
}

int command_run(const CaseOptions& o, const RunCommandOptions& r, std::ostream& out, std::ostream& err) {
    if (!r.resume.dir.empty()) {
        if (!o.case_file.empty() || !o.overrides.empty() || !r.out_dir.empty() || r.overwrite)
            throw InputError(
                "", 0, "--resume",
                "takes the case, its --set overrides and the output directory from the checkpoint; "
                "give only --resume DIR (and --threads, --stop-after-steps)");
        return command_resume(r.resume, r.threads, out, err);
    }
    if (o.case_file.empty()) throw InputError("", 0, "case", "a case file (or --resume DIR) is required");
    RunOptions options;
    options.out_dir = r.out_dir;
    options.overwrite = r.overwrite;
    options.threads = r.threads;
    options.stop_after_steps = r.resume.stop_after_steps;
    return run_case(load_case_file(o.case_file, o.overrides), options, out, err).exit_code;
}

/// `orebreak run`: its case (in `opts`, shared with check) and options.
CLI::App* add_run_command(CLI::App& app, CaseOptions& opts, RunCommandOptions& r) {
    CLI::App* run = app.add_subcommand(
        "run",
        "Run the scenario a case file describes and write its outputs. A drop_weight run writes checkpoints "
        "([checkpoint] every_steps / every_wall_s) and, on Ctrl-C or SIGTERM, stops at the end of the step "
        "with a checkpoint (exit code 130 / 143); continue it with --resume DIR, bit for bit");
    run->add_option("case", opts.case_file, "Case file (TOML); not with --resume");
    run->add_option(
           "--out", r.out_dir,
           "Output directory (default: out/<case name>); refused if it holds a previous run's outputs")
        ->type_name("DIR");
    run->add_flag("--overwrite", r.overwrite, "Replace a previous run's outputs in the output directory");
    run->add_option("--threads", r.threads,
                    "OpenMP threads (default: OMP_NUM_THREADS, else all processors; results are identical "
                    "for any count)")
        ->check(CLI::Range(1, 1024));
    run->add_option("--set", opts.overrides, "Override a case-file value: key.path=value (repeatable)");
    run->add_option(
           "--resume", r.resume.dir,
           "Continue the interrupted drop_weight run in DIR from its checkpoint (the case and its --set "
           "values come from the checkpoint; the result equals an uninterrupted run's)")
        ->type_name("DIR");
    run->add_option("--stop-after-steps", r.resume.stop_after_steps,
                    "drop_weight only: stop as on Ctrl-C once N steps are taken over all impacts "
                    "(checkpoint, status \"interrupted\", exit code 75), for testing resume")
        ->type_name("N")
        ->check(CLI::Range(std::uint64_t{1}, std::numeric_limits<std::uint64_t>::max()).description(">= 1"));
    return run;
}

/// `orebreak check`.
CLI::App* add_check_command(CLI::App& app, CaseOptions& opts) {
    CLI::App* check =
        app.add_subcommand("check", "Validate a case file; print the resolved values and time step");
    check->add_option("case", opts.case_file, "Case file (TOML)")->required();
    check->add_option("--set", opts.overrides, "Override a case-file value: key.path=value (repeatable)");
    return check;
}

}  // namespace

int run_cli(int argc, char** argv, std::ostream& out, std::ostream& err) {
    CLI::App app{
        "orebreak: bonded-particle DEM for ore breakage (drop weight test simulation and calibration)"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "orebreak 0.1.0");

    CaseOptions opts;
    RunCommandOptions run_opts;
    CLI::App* run = add_run_command(app, opts, run_opts);
    CLI::App* check = add_check_command(app, opts);

    SpecimenOptions specimen_opts;
    CLI::App* specimen = add_specimen_command(app, specimen_opts);

    ScoreOptions score_opts;
    CLI::App* score = add_score_command(app, score_opts);

    SelectSizesOptions select_sizes_opts;
    CLI::App* select_sizes = add_select_sizes_command(app, select_sizes_opts);

    FitAbOptions fit_ab_opts;
    CLI::App* fit_ab = add_fit_ab_command(app, fit_ab_opts);

    CalibrateOptions calibrate_opts;
    CLI::App* calibrate = add_calibrate_command(app, calibrate_opts);

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        std::ostringstream o, er;
        const int code = app.exit(e, o, er);
        out << o.str();
        err << er.str();
        return code == 0 ? 0 : static_cast<int>(ExitCode::bad_input);
    }

    try {
        if (*run) return command_run(opts, run_opts, out, err);
        if (*check) return command_check(opts, out);
        if (*specimen) return run_specimen_command(specimen_opts, out);
        if (*score) return run_score_command(score_opts, out);
        if (*select_sizes) return run_select_sizes_command(select_sizes_opts, out, err);
        if (*fit_ab) return run_fit_ab_command(fit_ab_opts, out);
        if (*calibrate) return run_calibrate_command(calibrate_opts, out, err);
    } catch (...) {
        const Failure f = current_failure();
        err << (f.internal ? "internal error: " : f.interrupted ? "" : "error: ") << f.reason << "\n";
        return f.exit_code;
    }
    return 0;
}

}  // namespace ob
