#pragma once
// The outer shape of a specimen (the "ore lump"), centred at the origin: a rectangular prism, a sphere,
// a cylinder with its axis along z, or a random convex polyhedron (scenario/polyhedron.hpp) drawn per
// specimen seed.
#include "core/types.hpp"
#include "scenario/polyhedron.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace ob {

struct Envelope {
    enum class Shape { prism, sphere, cylinder, polyhedron };
    Envelope() = default;
    Envelope(Shape s, const Vec3& dimensions) : shape(s), size(dimensions) {}

    Shape shape = Shape::prism;
    /// prism: edge lengths; sphere: (d, d, d); cylinder: (d, d, height); polyhedron: the drawn shape's
    /// bounding box, or (s, s, s) with s the sieve fraction's upper size before it is drawn  (m)
    Vec3 size = Vec3::Zero();
    RockPolyhedronSpec polyhedron_spec;  ///< polyhedron: the ranges each specimen's shape is drawn from
    std::shared_ptr<const RockPolyhedron> polyhedron;  ///< polyhedron: the shape drawn (null before)

    /// The envelope of the specimen built from `seed`: a polyhedron drawn from it, any other shape as it is.
    Envelope drawn_for(std::uint64_t seed) const;

    /// The exact volume (m^3); a polyhedron must have been drawn.
    double volume() const;
    /// Largest sphere diameter that fits (the smallest dimension). Polyhedron: the diameter of the largest
    /// sphere about the ellipsoid's centre, twice the smallest plane offset; before it is drawn, a lower
    /// bound, flatness_min x the fraction's lower size / max_vertex_reach.
    double smallest_dimension() const;
    /// How far a sphere of radius r at x sticks out of the envelope (<= 0 when inside).
    double protrusion(const Vec3& x, double r) const;
    /// The displacement that brings such a sphere just inside (zero if it is inside).
    Vec3 push_inside(const Vec3& x, double r) const;
    /// A random point where a sphere of radius r fits, from one uniform [0,1)^3 draw: uniform over where
    /// it fits (polyhedron: over the envelope shrunk about its centre until the sphere fits everywhere).
    Vec3 sample(const Vec3& u, double r) const;
};

}  // namespace ob
