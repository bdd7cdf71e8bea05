#pragma once
// An output directory owned by one run. A run claims its directory before it writes anything: it
// refuses a directory that already holds another run's outputs (a status.json, or the command's result
// files such as summary.json) unless asked to overwrite, and writes status.json = {"status": "running"}.
// The run ends it as "complete" (after its last output), "failed" (with the exit code and the reason) or
// "interrupted" (stopped on request with a checkpoint to resume from, docs/checkpoints.md), so partial
// outputs are never mistaken for a finished run. `run --resume` re-claims an unfinished directory. Readers of
// a directory (a specimen read back by `run`) check that its status is "complete".
//
// status.json (format "orebreak run status 1"):
//   status        "running" | "complete" | "failed" | "interrupted"
//   command       "run" | "specimen"
//   input         the case or specimen file
//   pid           the process that claimed the directory
//   started_utc, finished_utc   ISO 8601
//   exit_code, reason           for "failed" and "interrupted"
//   resumed       how many times the run was resumed (absent if never)
#include "core/error.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace ob {

/// The status recorded in DIR/status.json, or nullopt if there is none (InputError if it is unreadable).
std::optional<std::string> read_run_status(const std::filesystem::path& dir);

class RunDirectory {
public:
    /// Creates `dir` if needed and claims it. `result_files` are the files whose presence shows a previous
    /// run of this command (checked besides status.json). A previous run's directory is InputError unless
    /// `overwrite`; then its status.json and result files are removed first, so that a failed rerun
    /// cannot leave the old results looking current. Directory errors are IoError.
    RunDirectory(std::filesystem::path dir, std::string command, std::string input, bool overwrite,
                 std::vector<std::string> result_files);

    /// Re-claims the directory of an unfinished run to continue it: it must hold a status.json whose
    /// status is not "complete", and no other live process may hold it ("running" with the pid of a
    /// process that still exists). InputError otherwise. An empty `input` keeps the one recorded.
    static RunDirectory resume(std::filesystem::path dir, std::string command, std::string input);

    const std::filesystem::path& path() const { return m_dir; }

    /// Runs `body` (returning the exit code) in this directory: marks it complete when `body` returns,
    /// failed with the exit code and reason when it throws, and rethrows.
    template <class Body>
    int run(Body&& body) {
        try {
            const int code = body();
            complete();
            return code;
        } catch (...) {
            const Failure f = current_failure();
            if (f.interrupted)
                interrupted(f.exit_code, f.reason);
            else
                fail(f.exit_code, f.reason);
            throw;
        }
    }

    /// Marks the run complete (call after its last output file is written).
    void complete();
    /// Marks the run failed with the process's exit code (core/error.hpp; 1 for an internal error). Never
    /// throws: a failure to record the failure must not hide the original error.
    void fail(int exit_code, const std::string& reason) noexcept;
    /// Marks the run interrupted (resumable); never throws, like fail().
    void interrupted(int exit_code, const std::string& reason) noexcept;

private:
    RunDirectory() = default;
    void write_status(const std::string& status, const std::optional<int>& exit_code,
                      const std::string& reason);

    std::filesystem::path m_dir;
    std::string m_command;
    std::string m_input;
    std::string m_started;
    int m_resumed = 0;
};

}  // namespace ob
