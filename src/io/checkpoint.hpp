#pragma once
// Checkpoints of `orebreak run` (docs/checkpoints.md): everything needed to continue a drop weight run
// bit for bit, in a versioned binary format.
//
// File layout (all integers and doubles in the machine's byte order, little-endian on every supported
// platform; a checkpoint is for resuming on the same kind of machine, not for archiving):
//   magic    8 bytes  "OBCKPT\r\n" (the CR LF catches text-mode transfers)
//   version  u32      checkpoint_format_version
//   kind     u32      1 = run checkpoint (checkpoint.bin), 2 = one finished impact (checkpoint_runs/*.bin)
//   size     u64      payload bytes
//   checksum u64      FNV-1a 64 of the payload
//   payload
// A file that is truncated, has another magic, version or kind, a wrong size or checksum, or a payload
// that does not parse is InputError naming the file and what is wrong (exit code 2), never a crash.
//
// A run directory holds checkpoint.bin (the newest), checkpoint.prev.bin (the one before: a crash while
// the newest is written leaves it) and checkpoint_runs/t<test>_r<replicate>.bin, one per finished impact,
// written once and referenced with its checksum by the checkpoints (so a checkpoint does not grow with
// the number of finished impacts).
#include "scenario/drop_weight.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ob {

inline constexpr std::uint32_t checkpoint_format_version = 6;

/// The case a checkpointed run was started from, as needed to rebuild its CaseSpec exactly.
struct CheckpointCase {
    std::string case_file;               ///< as given on the command line (the outputs quote it)
    std::string case_path;               ///< absolute, so that its relative paths resolve from anywhere
    std::string case_text;               ///< the file's text when the run started
    std::vector<std::string> overrides;  ///< --set, in order
    std::string resolved;                ///< config.resolved.toml's text, for the record
    std::uint64_t fingerprint = 0;       ///< of the resolved case and the data files it reads
};

/// A finished impact's record file, as a checkpoint refers to it.
struct FinishedImpactRef {
    std::uint32_t test = 0;
    std::uint32_t replicate = 0;
    std::string file;            ///< relative to the run directory
    std::uint64_t checksum = 0;  ///< FNV-1a 64 of the whole file
};

/// Where a drop weight run stands.
struct DropWeightCheckpoint {
    CheckpointCase source;
    std::uint64_t total_steps = 0;            ///< steps taken over all impacts so far
    std::uint32_t test = 0;                   ///< the test in progress
    std::uint32_t replicate = 0;              ///< its replicate in progress, or the next to start
    std::vector<FinishedImpactRef> finished;  ///< every finished impact, in run order
    std::optional<DropWeightImpactState>
        current;  ///< the impact in progress (none: `replicate` starts afresh)
};

std::uint64_t fnv1a64(std::string_view bytes);

/// The bytes of a checkpoint file, and back (InputError naming `file` for anything wrong).
std::string encode_checkpoint(const DropWeightCheckpoint& c);
DropWeightCheckpoint decode_checkpoint(std::string_view bytes, const std::string& file);

/// A finished impact: its set-up values, energy account, frames and final particles and bonds (the
/// analysis is not stored: analyse_drop_weight_run recomputes it from the state).
std::string encode_finished_impact(const DropWeightRun& run);
DropWeightRun decode_finished_impact(std::string_view bytes, const std::string& file);

inline const char* const checkpoint_file = "checkpoint.bin";
inline const char* const checkpoint_prev_file = "checkpoint.prev.bin";
inline const char* const checkpoint_runs_dir = "checkpoint_runs";

/// Writes DIR/checkpoint.bin (temporary file, fsync, rename), first renaming the previous one to
/// checkpoint.prev.bin; then syncs the directory. IoError on failure.
void write_checkpoint_file(const std::filesystem::path& dir, const std::string& bytes);

/// Reads DIR/checkpoint.bin, or checkpoint.prev.bin when the newest is missing or unusable (`note` then
/// says why). InputError (naming both files' problems) when neither is usable.
DropWeightCheckpoint read_checkpoint(const std::filesystem::path& dir, std::string& note);

/// A file's bytes (InputError if it cannot be read).
std::string read_binary_file(const std::filesystem::path& path);

}  // namespace ob
