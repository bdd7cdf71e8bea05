#pragma once
// Plain-text packings and bond lists as other DEM codes write them (Yade, LAMMPS scripts, ...):
//   spheres: one sphere per line, `x y z r` in metres;
//   bonds:   one bond per line, `i j`, 0-based indices of the spheres in the sphere file (comment and
//            blank lines do not count).
// Fields are separated by blanks, tabs or commas; `#` starts a comment; blank lines are skipped.
// Every malformed line is an InputError naming the file and line (exit code 2).
#include "core/types.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace ob {

struct SphereLine {
    Vec3 position = Vec3::Zero();  ///< m
    double radius = 0.0;           ///< m, > 0
    int line = 0;                  ///< 1-based line of the file, for messages
};

struct BondLine {
    std::uint32_t i = 0;  ///< index into the sphere list
    std::uint32_t j = 0;
    int line = 0;
};

/// Reads `x y z r` lines. At least one sphere is required; numbers must be finite, r > 0.
std::vector<SphereLine> read_sphere_text(const std::string& file);

/// Reads `i j` lines; indices must be < `spheres`, distinct, and no pair may appear twice.
std::vector<BondLine> read_bond_text(const std::string& file, std::size_t spheres);

}  // namespace ob
