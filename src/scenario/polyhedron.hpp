#pragma once
// Convex polyhedra for specimen envelopes, and the random rock-like polyhedra of
// specimen.shape = "polyhedron" (docs/models/drop_weight.md, "Irregular lumps").
//
// A ConvexPolyhedron is the intersection of half-spaces n_k·x <= d_k (|n_k| = 1, d_k > 0: the origin is
// inside). Its vertices are found by enumerating plane triples (each triple's intersection point, kept
// when it satisfies every half-space); each plane's facet is the loop of the vertices on it, ordered
// counter-clockwise seen from outside. Volume and centroid are exact sums over the tetrahedra (origin,
// facet triangle fan), so they are exact up to rounding.
//
// The rock polyhedron: N planes tangent to the ellipsoid x²/a² + y²/b² + z²/c² = 1 with uniformly random
// unit outward normals n (the tangent plane's offset is the ellipsoid's support function
// h(n) = sqrt(a² n_x² + b² n_y² + c² n_z²)). Every plane touches the ellipsoid at a point that lies inside
// all the others, so every plane gives a facet: the polyhedron has exactly N facets and contains the
// ellipsoid. Axis ratios follow Zingg: elongation = b/a, flatness = c/b. A draw whose normals leave a
// direction uncovered (unbounded), or whose vertices reach beyond `max_vertex_reach` in the ellipsoid's
// norm sqrt(x²/a² + y²/b² + z²/c²) (a long spike, unlike a crushed rock), is drawn again. The polyhedron
// is then scaled so that its sieve size (analysis/fragment_size.hpp: the smallest square aperture it
// passes through by translation) equals a size drawn uniformly in the sieve fraction.
#include "core/types.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace ob {

struct PolyhedronFacet {
    std::size_t plane = 0;              ///< index of its half-space
    std::vector<std::size_t> vertices;  ///< counter-clockwise seen from outside (about the plane's normal)
    double area = 0.0;                  ///< m^2
};

class ConvexPolyhedron {
public:
    ConvexPolyhedron() = default;
    /// The intersection of n_k·x <= d_k. Throws std::invalid_argument if a normal is not a unit vector,
    /// an offset is not positive (the origin must be inside) or the intersection is unbounded.
    static ConvexPolyhedron from_planes(std::vector<Vec3> normals, std::vector<double> offsets);

    const std::vector<Vec3>& normals() const { return m_normals; }
    const std::vector<double>& offsets() const { return m_offsets; }
    const std::vector<Vec3>& vertices() const { return m_vertices; }
    const std::vector<PolyhedronFacet>& facets() const { return m_facets; }
    double volume() const { return m_volume; }  ///< m^3
    Vec3 centroid() const { return m_centroid; }
    /// The smallest plane offset: the largest sphere about the origin that fits has this radius (m).
    double inner_radius() const { return m_inner; }
    /// Edge lengths of the axis-aligned bounding box (m).
    Vec3 extents() const { return m_hi - m_lo; }

    /// How far a sphere of radius r at x sticks out: max_k (n_k·x + r - d_k) (<= 0 exactly when inside).
    double protrusion(const Vec3& x, double r) const;
    /// A displacement that brings such a sphere inside (zero if it is inside): projections onto the
    /// violated planes in turn, then, if one is still violated, a shrink towards the origin onto it.
    Vec3 push_inside(const Vec3& x, double r) const;
    /// A point from u in [0,1)^3, uniform in the polyhedron shrunk about the origin by 1 - r / inner_radius
    /// (the largest such shrink in which a sphere of radius r fits everywhere).
    Vec3 sample(const Vec3& u, double r) const;
    /// The same polyhedron scaled by s > 0 about the origin.
    ConvexPolyhedron scaled(double s) const;

    /// The signed distance (m) from the centroid's projection on facet f's plane to the nearest edge of
    /// the facet, positive inside it: positive means the polyhedron rests stably on that facet.
    double stability_margin(std::size_t f) const;
    /// The facets with a positive stability margin, in facet order (never empty for a solid polyhedron:
    /// the facet whose plane is nearest the centroid is stable).
    std::vector<std::size_t> stable_facets() const;

private:
    void build();

    std::vector<Vec3> m_normals;
    std::vector<double> m_offsets;
    std::vector<Vec3> m_vertices;
    std::vector<PolyhedronFacet> m_facets;
    std::vector<std::array<Vec3, 3>> m_tets;  ///< (a, b, c) of each tetrahedron (origin, a, b, c)
    std::vector<double> m_tet_cumulative;     ///< running sum of the tetrahedra's volumes (m^3)
    double m_volume = 0.0;
    Vec3 m_centroid = Vec3::Zero();
    double m_inner = 0.0;
    Vec3 m_lo = Vec3::Zero(), m_hi = Vec3::Zero();
};

/// The ranges a rock polyhedron is drawn from (each uniform; min == max fixes the value).
struct RockPolyhedronSpec {
    int faces_min = 12, faces_max = 20;
    double elongation_min = 0.6, elongation_max = 0.9;  ///< b/a
    double flatness_min = 0.6, flatness_max = 0.9;      ///< c/b
    double sieve_min = 0.0375, sieve_max = 0.045;       ///< m, the sieve fraction
    double max_vertex_reach = 2.0;                      ///< vertices beyond this ellipsoidal norm are redrawn
    bool operator==(const RockPolyhedronSpec&) const = default;
};

/// One drawn rock polyhedron: centred on its ellipsoid's centre (the origin), the axes a >= b >= c along
/// x, y, z.
struct RockPolyhedron {
    ConvexPolyhedron shape;
    int faces = 0;
    double elongation = 0.0;        ///< b/a
    double flatness = 0.0;          ///< c/b
    Vec3 semi_axes = Vec3::Zero();  ///< m, (a, b, c) of the ellipsoid after scaling
    double sieve_size = 0.0;        ///< m, of the polyhedron (the search of analysis/fragment_size.hpp)
    int normal_draws = 0;           ///< sets of normals drawn until one was accepted
};

/// Draws a rock polyhedron from `seed` (the same seed gives the same shape). Throws std::runtime_error if
/// no acceptable set of normals is found in 100000 draws (only for a very small face count).
RockPolyhedron draw_rock_polyhedron(const RockPolyhedronSpec& spec, std::uint64_t seed);

}  // namespace ob
