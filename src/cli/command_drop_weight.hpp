#pragma once
// `orebreak run CASE.toml` for scenario drop_weight: runs every test of the case, writes the outputs and
// prints a Table 6 style comparison with the measured distribution. Writes checkpoints (every
// [checkpoint] interval, and on SIGINT / SIGTERM) and resumes from one (docs/checkpoints.md).
#include "io/checkpoint.hpp"
#include "scenario/case_spec.hpp"

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace ob {

/// How a drop weight run checkpoints, and where it resumes.
struct DropWeightRunControl {
    CheckpointCase source;                           ///< recorded in every checkpoint
    std::optional<DropWeightCheckpoint> resume;      ///< continue from it (its finished impacts are read back)
    std::optional<std::uint64_t> stop_after_steps;   ///< stop as on a signal once this many steps are taken in all
    bool handle_signals = false;                     ///< poll interrupt_requested() (an InterruptGuard is installed)
};

/// The record of the case a run starts from: its text, overrides, resolved table and fingerprint.
CheckpointCase checkpoint_case(const CaseSpec& spec, const std::string& case_file, const std::string& case_text,
                               const std::vector<std::string>& overrides);
/// Fingerprint of the resolved case and the data files it reads (measured PSD, prebuilt specimen): a
/// resumed run must see the same.
std::uint64_t case_fingerprint(const CaseSpec& spec, const std::string& resolved);
std::string resolved_drop_weight_case(const CaseSpec& spec);

int run_drop_weight_case(const CaseSpec& spec, const std::string& case_file, const std::string& out_dir, int threads,
                         std::ostream& out, std::ostream& err, const DropWeightRunControl& control = {});

}  // namespace ob
