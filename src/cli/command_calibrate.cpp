#include "cli/command_calibrate.hpp"

#include "calibration/calibrate.hpp"
#include "calibration/executor.hpp"
#include "core/error.hpp"
#include "core/interrupt.hpp"
#include "io/atomic_file.hpp"
#include "io/calibration_config.hpp"
#include "io/calibration_output.hpp"
#include "io/case_config.hpp"
#include "io/config_names.hpp"
#include "io/specimen_io.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>

namespace ob {

namespace {

/// Thrown by the stop-file check between evaluations; becomes an Interrupted with ExitCode::stopped.
struct StopRequested {};

/// The calibration file with the command line's overrides of the evaluation budgets.
CalibrationInput load_with_overrides(const CalibrateOptions& o) {
    CalibrationInput in = load_calibration(o.file);
    if (o.max_evaluations) in.spec.optimise.max_evaluations = *o.max_evaluations;
    if (o.polish_max_evaluations) {
        if (!in.spec.optimise.polish)
            throw InputError(o.file, 0, "optimise.polish",
                             "--polish-max-evaluations needs [optimise] polish = \"LN_...\"");
        in.spec.optimise.polish_max_evaluations = *o.polish_max_evaluations;
    }
    return in;
}

/// MPI ranks under mpirun (when built with MPI), each running its jobs one at a time with `threads`
/// threads; else one process running up to --at-once jobs side by side (default: `threads`), which share
/// its threads. Returns the executor and the threads of a rank.
std::pair<std::unique_ptr<Executor>, int> make_executor(const CalibrateOptions& o) {
    if (!launched_by_mpi()) {
        const int threads = o.threads.value_or(std::max(1, omp_get_num_procs()));
        const int at_once = o.at_once.value_or(threads);
        if (at_once > threads)
            throw InputError(
                "", 0, "--at-once",
                fmt::format("{} jobs side by side need as many threads at least (--threads is {})", at_once,
                            threads));
        return {std::make_unique<LocalExecutor>(at_once), threads};
    }
    if (!mpi_built())
        throw InputError(
            "", 0, "mpirun",
            "this orebreak was built without MPI (CMake option OREBREAK_MPI); run it without mpirun");
    if (o.at_once)
        throw InputError("", 0, "--at-once",
                         "under mpirun each rank runs its jobs one at a time: start one rank per job slot");
    std::unique_ptr<Executor> exec = make_mpi_executor();
    const int threads = o.threads.value_or(std::max(1, omp_get_num_procs() / exec->size()));
    return {std::move(exec), threads};
}

/// Resume: rank 0 reads the history; every rank parses the same text.
History read_history(Executor& exec, const std::filesystem::path& dir, const CalibrationSpec& spec,
                     const CalibrationPlan& plan) {
    std::string text;
    if (exec.is_root()) {
        ensure_directory(dir);
        if (std::ifstream f(dir / "history.csv"); f) {
            std::ostringstream s;
            s << f.rdbuf();
            text = s.str();
        }
    }
    text = exec.broadcast(text);
    History history;
    if (!text.empty()) history = parse_history_csv(text, (dir / "history.csv").string(), spec, plan);
    return history;
}

/// The best point, its fit and hold-out scores, why the stages stopped and where the outputs are.
void print_outcome(const CalibrationSpec& spec, const CalibrationPlan& plan, const CalibrationOutcome& res,
                   const std::filesystem::path& dir, std::ostream& out) {
    const EvaluationRecord& f = res.final_record;
    out << fmt::format("best (evaluation {}{}): objective {:.4f}", res.best.evaluation,
                       res.best.candidate.empty() ? "" : ", " + res.best.candidate, res.best.objective);
    for (std::size_t k = 0; k < res.best.parameters.size(); ++k)
        out << fmt::format(", {} = {:.6g}", spec.parameters[k].key, res.best.parameters[k]);
    out << "\n";
    auto line = [&](const char* what, const std::vector<std::size_t>& idx) {
        for (std::size_t k : idx)
            out << fmt::format(
                "  {} score at {:.2f} kWh/t: {}{}\n", what, plan.energies[k] / 3600.0,
                f.score[k] ? fmt::format("{:.3f} percentage points", *f.score[k]) : std::string("n/a"),
                k < f.passing.size() && f.passing[k] ? fmt::format(" (passing score {:.3f})", *f.passing[k])
                                                     : std::string());
    };
    line("fit", plan.fit);
    line("hold-out", plan.holdout);
    for (const RockTarget& t : spec.rock_targets) {
        const double unit = rock_quantity_unit(t.quantity);
        const std::optional<double> x = rock_target_value(t, f.rock);
        out << fmt::format("  rock target {} of {}: simulated {}, measured {:.4g} (term {:.4f})\n",
                           name_of(rock_quantity_names, t.quantity),
                           std::filesystem::path(spec.rock_cases[t.rock_case].file).filename().string(),
                           x ? fmt::format("{:.4g}", *x / unit) : std::string("n/a"), t.measured / unit,
                           rock_target_term(t, f.rock, spec.failure_penalty));
    }
    if (res.gp)
        out << fmt::format("  GP posterior at the best point: {:.4f} +- {:.4f} (noise sd {:.4f})\n",
                           res.gp->mean, res.gp->sd, std::sqrt(res.gp->hyper.noise_var));
    if (!res.stop_reason.empty()) out << "  stage 2 stopped: " << res.stop_reason << "\n";
    if (!res.polish_stop_reason.empty()) out << "  polish stopped: " << res.polish_stop_reason << "\n";
    out << "  outputs: " << dir.string()
        << (spec.base_case.empty() ? "/{history.csv,summary.json}\n"
                                   : "/{history.csv,summary.json,best_case.toml}\n");
}

}  // namespace

CLI::App* add_calibrate_command(CLI::App& app, CalibrateOptions& o) {
    CLI::App* c = app.add_subcommand(
        "calibrate",
        "Calibrate a drop weight case against a measured PSD and/or rock test targets (E, nu, UCS, BTS): "
        "screening of parameter groups, then a sweep, one of NLopt's optimisers or Bayesian optimisation "
        "(GP_EI). Resumable: rerun with the same --out and the finished evaluations in history.csv are "
        "replayed. Ctrl-C / SIGTERM abandons the evaluation in progress (exit code 130 / 143). A file named "
        "stop in the --out directory ends the run after the evaluation in progress; the file is then "
        "removed and the exit code is 75. Under mpirun the jobs are spread over the ranks");
    c->add_option("calibration", o.file, "Calibration file (TOML, docs/calibration.md)")->required();
    c->add_option("--out", o.out_dir, "Output directory (history.csv, summary.json, best_case.toml)")
        ->required()
        ->type_name("DIR");
    c->add_option("--threads", o.threads, "OpenMP threads per rank (default: processors / ranks)")
        ->check(CLI::Range(1, 1024));
    c->add_option("--at-once", o.at_once,
                  "Without mpirun: up to N jobs (lumps, rock tests) run side by side, sharing --threads "
                  "(default: as many as --threads, one thread each; at most --threads)")
        ->check(CLI::Range(1, 1024));
    c->add_option("--max-evaluations", o.max_evaluations, "Override optimise.max_evaluations")
        ->check(CLI::Range(1, 100000));
    c->add_option("--polish-max-evaluations", o.polish_max_evaluations,
                  "Override optimise.polish_max_evaluations (the local optimiser after the first one; "
                  "needs optimise.polish)")
        ->check(CLI::Range(1, 100000));
    return c;
}

int run_calibrate_command(const CalibrateOptions& o, std::ostream& out, std::ostream& err) {
    CalibrationInput in = load_with_overrides(o);
    // Not a structured binding: the lambdas below capture `exec`, which clang 14 refuses for bindings.
    auto made = make_executor(o);
    const std::unique_ptr<Executor> exec = std::move(made.first);
    const int threads = made.second;
    const std::filesystem::path dir = o.out_dir;
    const CalibrationPlan plan = plan_calibration(in.spec);
    History history = read_history(*exec, dir, in.spec, plan);

    if (exec->is_root()) {
        const auto* local = dynamic_cast<const LocalExecutor*>(exec.get());
        const std::string layout = local ? fmt::format("one process, up to {} job(s) at once on {} thread(s)",
                                                       local->at_once(), threads)
                                         : fmt::format("{} rank(s) x {} thread(s)", exec->size(), threads);
        if (in.spec.base_case.empty())
            out << fmt::format(
                "calibrate {}: {} rock target(s) of {} rock test case(s), no drop weight case, {}\n", o.file,
                in.spec.rock_targets.size(), in.spec.rock_cases.size(), layout);
        else
            out << fmt::format(
                "calibrate {}: base case {}, {} replicate(s) per evaluation, {} rock target(s), {}\n", o.file,
                in.spec.base_case, in.spec.replicates, in.spec.rock_targets.size(), layout);
        if (!history.records().empty())
            out << fmt::format("  resuming: {} evaluation(s) in {}\n", history.records().size(),
                               (dir / "history.csv").string());
    }

    CaseSource source;
    source.load = [&](const std::vector<std::string>& overrides) {
        return load_case(in.spec.base_case, overrides);
    };
    source.load_file = [](const std::string& file, const std::vector<std::string>& overrides) {
        return load_case(file, overrides);
    };
    source.prebuilt = [](const CaseSpec& spec, const MaterialTable& mt) {
        return read_prebuilt_specimen(std::get<DropWeightCase>(spec.scenario).specimen_dir, mt);
    };
    CalibrationHooks hooks;
    hooks.recorded = [&](const History& h) {
        if (exec->is_root()) write_file_atomic(dir / "history.csv", history_csv(in.spec, plan, h));
    };
    hooks.log = [&](const std::string& line) { out << line << "\n" << std::flush; };
    // Ctrl-C / SIGTERM: the evaluation in progress is abandoned at the end of its current step; history.csv
    // (rewritten atomically after every finished evaluation) stays valid and a rerun replays it.
    const InterruptGuard guard;
    hooks.poll = [] {
        if (const int sig = interrupt_requested())
            throw Interrupted(interrupt_exit_code(sig), signal_name(sig));
    };

    // A stop file, DIR/stop: the calibration ends after the evaluation in progress, which is recorded, and
    // removes the file so that the rerun goes on. Rank 0 looks for it; every rank gets its answer.
    const std::filesystem::path stop_file = dir / "stop";
    std::string stop_not_removed;  // why the file could not be removed (rank 0)
    auto take_stop_file = [&] {
        std::error_code ec;
        if (!std::filesystem::exists(stop_file, ec)) return false;
        if (!std::filesystem::remove(stop_file, ec) && ec) stop_not_removed = ec.message();
        return true;
    };
    hooks.may_stop = [&] {
        const bool asked = exec->is_root() && take_stop_file();
        if (exec->broadcast(asked ? "1" : "0") == "1") throw StopRequested();
    };

    CalibrationOutcome res;
    try {
        res = run_calibration(in.spec, source, in.measured, threads, *exec, history, hooks);
    } catch (const StopRequested&) {
        const auto& rs = history.records();
        throw Interrupted(
            static_cast<int>(ExitCode::stopped),
            fmt::format("calibration stopped by {} after evaluation {}: {} finished evaluation(s) are in {} "
                        "({}). Resume with the same command (orebreak calibrate {} --out {}): they are "
                        "replayed, not recomputed",
                        stop_file.string(), rs.empty() ? 0 : rs.back().evaluation, rs.size(),
                        (dir / "history.csv").string(),
                        stop_not_removed.empty()
                            ? std::string("the stop file was removed")
                            : "the stop file could not be removed (" + stop_not_removed +
                                  "): remove it before resuming, or the rerun stops after one evaluation",
                        o.file, o.out_dir));
    } catch (const Interrupted& e) {
        throw Interrupted(
            e.exit_code(),
            fmt::format("calibration interrupted by {}: the evaluation in progress was abandoned; {} "
                        "finished evaluation(s) are in {}. Resume with the same command (orebreak "
                        "calibrate {} --out {}): they are replayed, not recomputed",
                        e.what(), history.records().size(), (dir / "history.csv").string(), o.file,
                        o.out_dir));
    }

    if (exec->is_root()) {
        // A stop file that arrived after the last check would stop the next calibration in this directory.
        if (take_stop_file())
            out << fmt::format("  {} removed: the calibration had finished\n", stop_file.string());
        write_file_atomic(dir / "history.csv", history_csv(in.spec, plan, history));
        if (!in.spec.base_case.empty())
            write_file_atomic(dir / "best_case.toml", best_case_toml(in, res.best_overrides));
        const nlohmann::json summary = calibration_summary(in, res, history);
        write_file_atomic(dir / "summary.json", summary.dump(2) + "\n");
        print_outcome(in.spec, plan, res, dir, out);
    }
    (void)err;
    return 0;
}

}  // namespace ob
