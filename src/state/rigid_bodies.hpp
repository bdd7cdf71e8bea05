#pragma once
// Boundary bodies: infinite planes (walls, boxes as six planes) and the guided flat-ended cylinder
// (the drop weight test's hammer), with the closest-point geometry used by the contact loop.
#include "core/types.hpp"

#include <optional>
#include <string>
#include <vector>

namespace ob {

/// Infinite plane through `point` with unit `normal` pointing into the region the particles occupy.
/// The plane may translate at constant `velocity` (m/s).
struct PlaneWall {
    std::string name;
    Vec3 point = Vec3::Zero();     ///< m
    Vec3 normal = Vec3::UnitZ();   ///< unit, towards the particles
    Vec3 velocity = Vec3::Zero();  ///< m/s
    MaterialIndex material = 0;

    /// Moves the plane by its velocity over dt.
    void drift(double dt) { point += dt * velocity; }
};

/// The six inward-facing planes of an axis-aligned box [lo, hi].
std::vector<PlaneWall> box_walls(const std::string& name, const Vec3& lo, const Vec3& hi,
                                 MaterialIndex material);

/// A rigid flat-ended solid cylinder that moves only along its (unit) axis, under gravity and the
/// contact forces of the particles it touches: flat faces, rims and mantle.
/// The body occupies base_centre + s * axis + radial offset, s in [0, height], |radial| <= radius. For a
/// hammer falling in -z, axis = +z and the base face is the striking face.
struct GuidedCylinder {
    Vec3 base_centre = Vec3::Zero();  ///< centre of the face at s = 0 (m)
    Vec3 axis = Vec3::UnitZ();        ///< unit; the body extends from the base along +axis
    double radius = 0.0;              ///< m
    double height = 0.0;              ///< m
    double mass = 0.0;                ///< kg
    double velocity = 0.0;            ///< speed along axis (m/s), signed
    MaterialIndex material = 0;

    /// A half kick by the axial acceleration a (m/s^2) over dt/2 = h, and a drift over dt: velocity Verlet
    /// for the body, which the engine moves through these two alone.
    void kick(double h, double a) { velocity += h * a; }
    void drift(double dt) { base_centre += (dt * velocity) * axis; }
};

/// Closest point of the solid cylinder to point x; nullopt if x is inside the cylinder.
std::optional<Vec3> closest_point_on_cylinder(const GuidedCylinder& c, const Vec3& x);

}  // namespace ob
