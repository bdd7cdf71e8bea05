#include "scenario/envelope.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ob {

namespace {
const ConvexPolyhedron& drawn(const Envelope& e) {
    if (!e.polyhedron)
        throw std::logic_error("the polyhedron envelope has not been drawn (Envelope::drawn_for)");
    return e.polyhedron->shape;
}
}  // namespace

Envelope Envelope::drawn_for(std::uint64_t seed) const {
    if (shape != Shape::polyhedron) return *this;
    Envelope e = *this;
    e.polyhedron = std::make_shared<const RockPolyhedron>(draw_rock_polyhedron(polyhedron_spec, seed));
    e.size = e.polyhedron->shape.extents();
    return e;
}

double Envelope::smallest_dimension() const {
    if (shape != Shape::polyhedron) return size.minCoeff();
    if (polyhedron) return 2.0 * polyhedron->shape.inner_radius();
    // The vertices lie within max_vertex_reach x the ellipsoid, so the sieve size s <= 2 reach b (the
    // aperture across y and z) and 2 c = 2 flatness b >= flatness s / reach.
    const RockPolyhedronSpec& p = polyhedron_spec;
    return p.flatness_min * p.sieve_min / p.max_vertex_reach;
}

double Envelope::volume() const {
    switch (shape) {
        case Shape::prism:
            return size.x() * size.y() * size.z();
        case Shape::sphere:
            return pi / 6.0 * size.x() * size.x() * size.x();
        case Shape::cylinder:
            return pi / 4.0 * size.x() * size.x() * size.z();
        case Shape::polyhedron:
            return drawn(*this).volume();
    }
    return 0.0;
}

double Envelope::protrusion(const Vec3& x, double r) const {
    switch (shape) {
        case Shape::prism:
            return ((x.cwiseAbs() + Vec3::Constant(r)) - 0.5 * size).maxCoeff();
        case Shape::sphere:
            return x.norm() + r - 0.5 * size.x();
        case Shape::cylinder: {
            const double radial = std::hypot(x.x(), x.y()) + r - 0.5 * size.x();
            const double axial = std::abs(x.z()) + r - 0.5 * size.z();
            return std::max(radial, axial);
        }
        case Shape::polyhedron:
            return drawn(*this).protrusion(x, r);
    }
    return 0.0;
}

Vec3 Envelope::push_inside(const Vec3& x, double r) const {
    Vec3 d = Vec3::Zero();
    switch (shape) {
        case Shape::prism:
            for (int c = 0; c < 3; ++c) {
                const double over = std::abs(x[c]) + r - 0.5 * size[c];
                if (over > 0.0) d[c] = -std::copysign(over, x[c]);
            }
            break;
        case Shape::sphere: {
            const double n = x.norm();
            const double over = n + r - 0.5 * size.x();
            if (over > 0.0 && n > 0.0) d = -over * x / n;
            break;
        }
        case Shape::cylinder: {
            const double rho = std::hypot(x.x(), x.y());
            const double over = rho + r - 0.5 * size.x();
            if (over > 0.0 && rho > 0.0) {
                d.x() = -over * x.x() / rho;
                d.y() = -over * x.y() / rho;
            }
            const double ax = std::abs(x.z()) + r - 0.5 * size.z();
            if (ax > 0.0) d.z() = -std::copysign(ax, x.z());
            break;
        }
        case Shape::polyhedron:
            d = drawn(*this).push_inside(x, r);
            break;
    }
    return d;
}

Vec3 Envelope::sample(const Vec3& u, double r) const {
    switch (shape) {
        case Shape::prism: {
            const Vec3 half = (0.5 * size - Vec3::Constant(r)).cwiseMax(0.0);
            return Vec3((2 * u.x() - 1) * half.x(), (2 * u.y() - 1) * half.y(), (2 * u.z() - 1) * half.z());
        }
        case Shape::sphere: {
            const double rad = std::max(0.0, 0.5 * size.x() - r) * std::cbrt(u.x());
            const double cz = 2 * u.y() - 1;
            const double phi = 2 * pi * u.z();
            const double s = std::sqrt(std::max(0.0, 1 - cz * cz));
            return rad * Vec3(s * std::cos(phi), s * std::sin(phi), cz);
        }
        case Shape::cylinder: {
            const double rad = std::max(0.0, 0.5 * size.x() - r) * std::sqrt(u.x());
            const double phi = 2 * pi * u.y();
            const double hz = std::max(0.0, 0.5 * size.z() - r);
            return Vec3(rad * std::cos(phi), rad * std::sin(phi), (2 * u.z() - 1) * hz);
        }
        case Shape::polyhedron:
            return drawn(*this).sample(u, r);
    }
    return Vec3::Zero();
}

}  // namespace ob
