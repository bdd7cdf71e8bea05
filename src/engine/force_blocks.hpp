#pragma once
// The fixed blocks the engine's passes work in (engine-internal). Each block's share of a ledger sum is
// formed in index order by the thread that owns the block, and the blocks are then added in block order,
// so the sums do not depend on the thread count.
#include "core/lanes.hpp"

#include <cstddef>

namespace ob::engine_blocks {

/// Pairs and bonds per block.
constexpr std::size_t step_block = 256;
/// Particles per block: the first pass and the gather are split between threads at their boundaries, and at
/// a few thousand particles 256 would move a thread's share in steps of several per cent.
constexpr std::size_t particle_block = 64;

/// The pair and bond batches evaluate this many items at once, one per lane (core/lanes.hpp). Four lanes,
/// not eight: on the AVX-512 Xeon the project measures on, eight lanes made every kernel slower by about
/// the same, as when the core lowers its clock for 512-bit work (docs/performance.md).
using Lanes = F64x4;
constexpr int batch_lanes = lane_count;

inline std::size_t blocks_of(std::size_t n) { return (n + step_block - 1) / step_block; }
inline std::size_t particle_blocks_of(std::size_t n) { return (n + particle_block - 1) / particle_block; }

}  // namespace ob::engine_blocks
