#pragma once
// Dense random packing of given spheres inside an envelope (collective rearrangement with growth):
//   1. random sequential insertion, largest first, at radii scaled so the fill fraction is
//      `initial_fill` (no lattice: positions are uniform random where the sphere fits);
//   2. radii grow by `growth_step` per stage up to their targets; after each growth, Jacobi sweeps push
//      every overlapping pair apart along its line of centres (each sphere takes the share m_j/(m_i+m_j)
//      of the overlap, scaled by `relaxation`) and push protruding spheres back inside the envelope,
//      until the largest overlap is below `stage_tolerance` of the smaller radius;
//   3. at full size the sweeps continue until the largest overlap is below `final_max_overlap`.
// Sweeps are gathered per sphere in a fixed order, so the result is identical for any thread count.
// Below jamming (fill fractions up to about 0.62 for the mixes tested, see docs) overlaps vanish; the
// spheres end at rest, touching or nearly touching their neighbours, and bonds form without stored stress.
#include "core/types.hpp"
#include "scenario/envelope.hpp"

#include <cstdint>
#include <vector>

namespace ob {

struct PackingSettings {
    double initial_fill = 0.25;
    double growth_step = 0.02;         ///< relative radius increase per stage
    double relaxation = 1.0;           ///< fraction of each overlap removed per sweep
    double stage_tolerance = 2e-3;     ///< overlap / smaller radius allowed before growing again
    double final_max_overlap = 5e-4;   ///< overlap / smaller radius at the end
    std::int64_t max_sweeps = 200000;  ///< over all stages
    int threads = 1;
    std::size_t parallel_threshold = 4096;  ///< fewer spheres run serially (identical result, less overhead)
    bool operator==(const PackingSettings&) const = default;
};

struct PackingResult {
    std::vector<Vec3> positions;
    std::int64_t sweeps = 0;
    int stages = 0;
    bool converged = false;
    double max_overlap_ratio = 0.0;  ///< largest overlap / smaller radius
    double max_protrusion = 0.0;     ///< m, largest distance a surface sticks out (<= 0 inside)
};

/// Packs spheres of the given radii (m) into the envelope. Throws std::invalid_argument if a sphere is
/// larger than the envelope.
PackingResult pack_spheres(const Envelope& envelope, const std::vector<double>& radii, std::uint64_t seed,
                           const PackingSettings& settings);

}  // namespace ob
