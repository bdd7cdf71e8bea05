#pragma once
// A drop_weight case run into its output directory (`orebreak run CASE.toml` and the Python module's
// `run`): runs every test of the case, writes the outputs (per test its lumps' files, psd.csv, the plot,
// summary.json through io/drop_weight_summary.hpp) and prints a Table 6 style comparison with the
// measured distribution (runner/drop_weight_report.hpp). Writes checkpoints (every [checkpoint] interval,
// and on SIGINT / SIGTERM) and resumes from one (runner/drop_weight_checkpoints.hpp, docs/checkpoints.md).
#include "io/checkpoint.hpp"
#include "scenario/case_spec.hpp"
#include "scenario/drop_weight.hpp"

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace ob {

/// How a drop weight run checkpoints, and where it resumes.
struct DropWeightRunControl {
    CheckpointCase source;                       ///< recorded in every checkpoint
    std::optional<DropWeightCheckpoint> resume;  ///< continue from it (its finished impacts are read back)
    std::optional<std::uint64_t>
        stop_after_steps;         ///< stop as on a signal once this many steps are taken in all
    bool handle_signals = false;  ///< poll interrupt_requested() (an InterruptGuard is installed)
    /// Redraw the lumps' progress on stderr when it is a terminal (off: only `observer` sees it).
    bool display_progress = true;
    /// Also told of each lump's progress, with the test's index (called as run_drop_weight's Progress is).
    std::function<void(std::size_t, const LumpProgress&)> observer;
};

/// The record of the case a run starts from: its text, overrides, resolved table and fingerprint.
CheckpointCase checkpoint_case(const CaseSpec& spec, const std::string& case_file,
                               const std::string& case_text, const std::vector<std::string>& overrides);
/// Fingerprint of the resolved case and the data files it reads (measured PSD, paper PSD, prebuilt
/// specimen): a resumed run must see the same.
std::uint64_t case_fingerprint(const CaseSpec& spec, const std::string& resolved);
std::string resolved_drop_weight_case(const CaseSpec& spec);

/// FNV-1a 64 of the bits of every final position, velocity and angular velocity in id order, as 16 hex
/// digits (equal hashes: bit-identical final states); summary.json's final_state_hash.
std::string state_hash(const ParticleStore& p);

/// Runs every test and writes the outputs into `out_dir` (default out/<case name>); the tests' results
/// are moved into `results` when it is given. Returns the exit code (0).
int run_drop_weight_case(const CaseSpec& spec, const std::string& case_file, const std::string& out_dir,
                         int threads, std::ostream& out, std::ostream& err,
                         const DropWeightRunControl& control = {},
                         std::vector<DropWeightResult>* results = nullptr);

}  // namespace ob
