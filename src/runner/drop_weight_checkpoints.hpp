#pragma once
// The checkpoints of one drop weight run (docs/checkpoints.md), in one place: reading back the finished
// impacts of the checkpoint a run resumes from, the step hook that writes a checkpoint on the [checkpoint]
// triggers and stops the run with one on SIGINT / SIGTERM or --stop-after-steps, and the clean-up once
// the run is complete. The encoding is io/checkpoint.hpp's.
#include "io/checkpoint.hpp"
#include "scenario/case_spec.hpp"
#include "scenario/drop_weight.hpp"

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace ob {

struct DropWeightRunControl;

class DropWeightCheckpoints {
public:
    /// For a run of `spec` into `dir` under `control` (its source, resume point and stop triggers); both
    /// must outlive this.
    DropWeightCheckpoints(const CaseSpec& spec, std::filesystem::path dir,
                          const DropWeightRunControl& control);

    /// Per test, what the run continues from: the finished impacts of the resumed checkpoint (read back,
    /// checked against their checksums and analysed again) and the impact in progress; empty ones without
    /// a resume. InputError naming the directory or file when the checkpoint does not fit the case or its
    /// record files. Call once, before the first step.
    std::vector<DropWeightResume> resume_points();

    /// The step hook for run_drop_weight. `done` holds the tests finished so far: their impacts are in
    /// every checkpoint. Throws Interrupted (a checkpoint written) on a signal or at --stop-after-steps.
    StepHook hook(const std::vector<DropWeightResult>& done);

    /// The run is complete: removes the checkpoint files and their directory of finished impacts. Returns
    /// the console's closing line ("checkpoints: N written ...") or "" when this process wrote none.
    std::string finish();

private:
    void on_step(const DropWeightPoint& pt, const std::vector<DropWeightResult>& done);
    bool due() const;
    void write(const DropWeightPoint& pt, const std::vector<DropWeightResult>& done);
    /// The record of finished impact (test, replicate), written on its first checkpoint.
    const FinishedImpactRef& persist(std::size_t test, std::size_t replicate, const DropWeightRun& run);
    [[noreturn]] void stop(const DropWeightPoint& pt, int sig) const;

    const DropWeightCase& m_case;
    std::filesystem::path m_dir;
    const DropWeightRunControl& m_control;
    std::map<std::pair<std::uint32_t, std::uint32_t>, FinishedImpactRef> m_persisted;
    std::uint64_t m_total_steps = 0;       ///< over all impacts, the resumed run's included
    std::uint64_t m_checkpoint_steps = 0;  ///< m_total_steps at the last checkpoint
    std::chrono::steady_clock::time_point m_checkpoint_clock = std::chrono::steady_clock::now();
    std::size_t m_written = 0;  ///< by this process, for the closing line: count, bytes, seconds
    std::size_t m_last_bytes = 0;
    double m_seconds = 0.0;
};

}  // namespace ob
