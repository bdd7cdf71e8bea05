#pragma once
// A case run into its output directory, for every scenario: what `orebreak run` does and what the Python
// module's `run` calls. It claims the directory (io/run_directory.hpp), runs the scenario, writes its
// outputs and the console report to `out` / `err`, and marks the directory complete, failed or
// interrupted. Errors are thrown as the core/error.hpp types; the caller maps them to exit codes.
#include "runner/drop_weight_run.hpp"
#include "scenario/case_spec.hpp"
#include "scenario/impact.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace ob {

/// A case as loaded from its file: the validated spec with the file's text and the overrides behind it
/// (a drop_weight run records both in its checkpoints).
struct LoadedCase {
    std::string file;                    ///< the case file as given
    std::string text;                    ///< its contents when it was loaded
    std::vector<std::string> overrides;  ///< "key.path=value"
    CaseSpec spec;
};

/// Reads, overrides and validates a case file (io/case_config.hpp's load_case) and keeps its text.
LoadedCase load_case_file(const std::string& file, const std::vector<std::string>& overrides);

/// Reads the files a case refers to that are cheap to read (the measured PSD, and the paper's PSD scored
/// against it), so that their errors show before an output directory is claimed.
void check_referenced_files(const CaseSpec& spec);

/// The case's step from its stable-step report (impact, wall_press and the platen tests; the drop weight
/// test chooses one per test): the requested one if it is stable (or forced), else InputError at time.dt;
/// the stable one if none was requested.
double case_time_step(const CaseSpec& spec, const TimeStepReport& report);

/// `orebreak check`'s list of a step's criteria: each criterion's value and detail, the stable step with its
/// safety factor and governing criterion, and the step `dt` chosen.
void write_time_step_criteria(std::ostream& out, const TimeStepReport& report, double dt);

struct RunOptions {
    std::string out_dir;                            ///< default: out/<case name>
    bool overwrite = false;                         ///< replace a previous run's outputs
    int threads = 1;                                ///< OpenMP threads (results do not depend on it)
    std::optional<std::uint64_t> stop_after_steps;  ///< drop_weight: stop with a checkpoint after N steps
    /// drop_weight: draw the lumps' progress on stderr when it is a terminal.
    bool display_progress = true;
    /// drop_weight: told of each lump's progress with the test's index.
    std::function<void(std::size_t, const LumpProgress&)> progress;
};

/// What a finished run leaves besides its files: the scenario's results as the library computed them.
struct RunOutcome {
    int exit_code = 0;
    std::filesystem::path dir;
    Scenario scenario = Scenario::impact;
    std::vector<DropWeightResult> drop_weight;  ///< per test (scenario drop_weight)
    std::optional<ImpactResult> impact;         ///< scenario impact
};

/// Runs `c` into its directory. SIGINT / SIGTERM stop a drop_weight run at the end of the step with a
/// checkpoint (an InterruptGuard is installed for the run; Interrupted is thrown).
RunOutcome run_case(const LoadedCase& c, const RunOptions& options, std::ostream& out, std::ostream& err);

/// Continues the interrupted drop_weight run in `dir` from its checkpoint (the case and its overrides
/// come from the checkpoint; out_dir and overwrite of `options` are not used).
RunOutcome resume_run(const std::filesystem::path& dir, const RunOptions& options, std::ostream& out,
                      std::ostream& err);

}  // namespace ob
