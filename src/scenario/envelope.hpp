#pragma once
// The outer shape of a specimen (the "ore lump"), centred at the origin: a rectangular prism, a sphere
// or a cylinder with its axis along z.
#include "core/types.hpp"

#include <string>

namespace ob {

struct Envelope {
    enum class Shape { prism, sphere, cylinder };
    Shape shape = Shape::prism;
    Vec3 size = Vec3::Zero();  ///< prism: edge lengths; sphere: (d, d, d); cylinder: (d, d, height)  (m)

    double volume() const;
    /// Largest sphere diameter that fits (the smallest dimension).
    double smallest_dimension() const { return size.minCoeff(); }
    /// How far a sphere of radius r at x sticks out of the envelope (<= 0 when inside).
    double protrusion(const Vec3& x, double r) const;
    /// The displacement that brings such a sphere just inside (zero if it is inside).
    Vec3 push_inside(const Vec3& x, double r) const;
    /// A uniformly random point where a sphere of radius r fits, from two uniform [0,1)^3 draws.
    Vec3 sample(const Vec3& u, double r) const;
    std::string name() const;
};

}  // namespace ob
