#pragma once
// A specimen built and checked as `orebreak specimen` builds it (and the Python module's build_specimen):
// packed and bonded (scenario/specimen.hpp), then refused unless the packing relaxed within the spec's
// overlap limits.
#include "analysis/specimen_stats.hpp"
#include "physics/material.hpp"
#include "scenario/specimen.hpp"

#include <string>
#include <vector>

namespace ob {

struct CheckedSpecimen {
    Specimen specimen;
    SpecimenStats stats;
    double seconds = 0.0;  ///< wall time of the build
};

/// Builds the specimen. An impossible spec or a type pair without a bond rule is InputError at `file`
/// (keys "specimen" / "bonds"); a packing over the overlap limits is NumericalError. `packings`: as
/// build_specimen's.
CheckedSpecimen build_checked_specimen(const std::string& file, const SpecimenSpec& spec,
                                       const std::vector<BasicType>& types, const MaterialTable& materials,
                                       const BondFormationRules& rules, int threads,
                                       PackingCache* packings = nullptr);

}  // namespace ob
