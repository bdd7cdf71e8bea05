#include "state/rigid_bodies.hpp"

#include <algorithm>
#include <cmath>

namespace ob {

std::vector<PlaneWall> box_walls(const std::string& name, const Vec3& lo, const Vec3& hi,
                                 MaterialIndex material) {
    std::vector<PlaneWall> w;
    const char* faces[6] = {"x-", "x+", "y-", "y+", "z-", "z+"};
    for (int axis = 0; axis < 3; ++axis) {
        PlaneWall a;
        a.name = name + ":" + faces[2 * axis];
        a.point = lo;
        a.normal = Vec3::Zero();
        a.normal[axis] = 1.0;
        a.material = material;
        PlaneWall b = a;
        b.name = name + ":" + faces[2 * axis + 1];
        b.point = hi;
        b.normal[axis] = -1.0;
        w.push_back(a);
        w.push_back(b);
    }
    return w;
}

std::optional<Vec3> closest_point_on_cylinder(const GuidedCylinder& c, const Vec3& x) {
    const Vec3 rel = x - c.base_centre;
    const double s = rel.dot(c.axis);
    const Vec3 radial = rel - s * c.axis;
    const double rho = radial.norm();
    const bool inside_axially = s >= 0.0 && s <= c.height;
    const bool inside_radially = rho <= c.radius;
    if (inside_axially && inside_radially) return std::nullopt;
    const double s_clamped = std::clamp(s, 0.0, c.height);
    Vec3 radial_clamped = radial;
    if (!inside_radially) radial_clamped *= c.radius / rho;
    return Vec3(c.base_centre + s_clamped * c.axis + radial_clamped);
}

}  // namespace ob
