#pragma once
// Size measures of a fragment, the fragment being the union of its spheres (centres x_i, radii r_i).
// docs/models/fragments_and_sieving.md has the definitions, the search and its measured accuracy.
//
// Extent (width) of the sphere union along a unit vector u:
//     E(u) = max_i (x_i·u + r_i) - min_i (x_i·u - r_i).
//
// (a) sieve size (SizeMeasure::sieve, the default): the side of the smallest square hole the fragment
//     passes through by translation along some direction d. The projection of the fragment on the plane
//     normal to d fits a square of side a whose sides lie along the in-plane axes e1, e2 (d = e1 × e2)
//     exactly when E(e1) <= a and E(e2) <= a, so
//         sieve size = min over orthonormal frames (e1, e2, d) of max(E(e1), E(e2)).
//     It is found numerically (sieve_fit): a global grid of directions d (the principal and coordinate
//     axes plus a Fibonacci spiral on the hemisphere) times in-plane angles φ in [0, 90°), then a pattern
//     search on the rotation group from the best grid frames. The value returned is always E evaluated
//     at an actual frame, so it is an upper bound of the true minimum; a single sphere gives exactly its
//     diameter. Zhou & Ling 2021 ("grading size"), reference/models.md §3.
// (b) intermediate extent of the oriented bounding box: E along the three principal axes of the particle
//     centres (unweighted PCA), radii included; the middle of the three. Cheap; not the minimal box.
// (c) equivalent-volume diameter d = (6 V / π)^(1/3), V = Σ (4/3) π r_i^3: bond volumes are ignored and
//     sphere overlaps are counted twice (MUSEN's CalculateAgglomDiameter adds bond volumes).
// (d) maximum Feret diameter = max over pairs i, j (i = j included) of |x_i - x_j| + r_i + r_j, exact for
//     a union of spheres; all pairs, pruned exactly by the distance from the centroid.
//
// Lengths are in metres. Every function is pure and deterministic.
#include "analysis/fragments.hpp"
#include "core/types.hpp"
#include "state/particle_store.hpp"

#include <span>
#include <vector>

namespace ob {

enum class SizeMeasure { sieve, obb_intermediate, equivalent_volume, feret_max };

/// Resolution of the sieve-size search. The defaults reach the accuracy stated in
/// docs/models/fragments_and_sieving.md; cost is proportional to the particle count of the fragment.
struct SieveSearch {
    int directions = 256;         ///< Fibonacci directions on the hemisphere (global phase)
    int angle_steps = 24;         ///< in-plane angles per direction over [0, 90°) (global phase)
    int refine_starts = 4;        ///< best global frames (distinct directions) refined by pattern search
    int polls_per_step = 2;       ///< rotated 14-direction stencils tried before the step is halved
    double tolerance_rad = 1e-9;  ///< the pattern search stops when its rotation step falls below this (rad)
};

struct SieveFit {
    double size = 0.0;               ///< m, max(extent1, extent2)
    Vec3 direction = Vec3::UnitZ();  ///< passing direction d = axis1 × axis2
    Vec3 axis1 = Vec3::UnitX();      ///< in-plane axes of the square hole
    Vec3 axis2 = Vec3::UnitY();
    double extent1 = 0.0;  ///< m, E(axis1)
    double extent2 = 0.0;  ///< m, E(axis2)
    int evaluations = 0;   ///< frames evaluated (cost diagnostic)
};

/// E(u) for a unit vector u (m).
double extent_along(std::span<const Vec3> centres, std::span<const double> radii, const Vec3& u);

/// The sieve-size search; see the header comment. Throws std::invalid_argument on empty or mismatched
/// input or a non-positive resolution.
SieveFit sieve_fit(std::span<const Vec3> centres, std::span<const double> radii,
                   const SieveSearch& search = {});
double sieve_size(std::span<const Vec3> centres, std::span<const double> radii,
                  const SieveSearch& search = {});

/// Principal axes of the centres as the columns of a rotation matrix, major axis first (deterministic
/// signs). For one particle, or isotropic scatter, the axes are whatever the eigen-solver returns.
Eigen::Matrix3d principal_axes(std::span<const Vec3> centres);

double obb_intermediate_size(std::span<const Vec3> centres, std::span<const double> radii);
double equivalent_volume_diameter(std::span<const double> radii);
double feret_max_diameter(std::span<const Vec3> centres, std::span<const double> radii);

double fragment_size(SizeMeasure measure, std::span<const Vec3> centres, std::span<const double> radii,
                     const SieveSearch& search = {});

/// The size of every fragment of `fragments` (particles of `particles`), in fragment order. Fragments
/// are independent, so they are sized in parallel on `threads` threads (0: OpenMP's default) with the
/// same result for any thread count.
std::vector<double> fragment_sizes(const ParticleStore& particles, const FragmentSet& fragments,
                                   SizeMeasure measure, const SieveSearch& search = {}, int threads = 0);

}  // namespace ob
