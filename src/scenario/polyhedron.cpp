#include "scenario/polyhedron.hpp"

#include "analysis/fragment_size.hpp"
#include "core/rng.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ob {

ConvexPolyhedron ConvexPolyhedron::from_planes(std::vector<Vec3> normals, std::vector<double> offsets) {
    if (normals.size() != offsets.size() || normals.size() < 4)
        throw std::invalid_argument("a polyhedron needs at least four planes, one offset per normal");
    for (std::size_t k = 0; k < normals.size(); ++k) {
        if (!(std::abs(normals[k].norm() - 1.0) < 1e-9))
            throw std::invalid_argument("plane normals must be unit vectors");
        if (!(offsets[k] > 0.0))
            throw std::invalid_argument("plane offsets must be positive (the origin inside)");
    }
    ConvexPolyhedron p;
    p.m_normals = std::move(normals);
    p.m_offsets = std::move(offsets);
    p.build();
    return p;
}

namespace {

/// The vertices of the polyhedron bounded by the half-spaces n_k . x <= d_k: every feasible intersection
/// of three planes, duplicates (closer than 10 tol) merged. A far box of planes is added so that an
/// unbounded region shows as a vertex on the box, which throws.
std::vector<Vec3> bounded_vertices(const std::vector<Vec3>& normals, const std::vector<double>& offsets,
                                   double scale, double tol) {
    const std::size_t n = normals.size();
    std::vector<Vec3> nn = normals;
    std::vector<double> dd = offsets;
    const double far = 1e4 * scale;
    for (int c = 0; c < 3; ++c)
        for (double s : {-1.0, 1.0}) {
            nn.push_back(s * Vec3::Unit(c));
            dd.push_back(far);
        }
    const std::size_t m = nn.size();
    auto feasible = [&](const Vec3& x) {
        for (std::size_t q = 0; q < m; ++q)
            if (nn[q].dot(x) > dd[q] + tol) return false;
        return true;
    };
    std::vector<Vec3> vertices;
    for (std::size_t i = 0; i < m; ++i)
        for (std::size_t j = i + 1; j < m; ++j)
            for (std::size_t k = j + 1; k < m; ++k) {
                Eigen::Matrix3d a;
                a.row(0) = nn[i].transpose();
                a.row(1) = nn[j].transpose();
                a.row(2) = nn[k].transpose();
                if (std::abs(a.determinant()) < 1e-12) continue;
                const Vec3 x = a.partialPivLu().solve(Vec3(dd[i], dd[j], dd[k]));
                if (!feasible(x)) continue;
                if (k >= n) throw std::invalid_argument("the half-spaces do not bound a polyhedron");
                bool known = false;
                for (const Vec3& v : vertices)
                    if ((v - x).norm() < 10.0 * tol) {
                        known = true;
                        break;
                    }
                if (!known) vertices.push_back(x);
            }
    if (vertices.size() < 4) throw std::invalid_argument("the half-spaces do not bound a solid polyhedron");
    return vertices;
}

/// The vertices on plane k (within 10 tol), ordered by angle about its normal; fewer than 3 when the
/// plane only touches the polyhedron at a point or an edge.
PolyhedronFacet facet_on_plane(std::size_t k, const Vec3& normal, double offset,
                               const std::vector<Vec3>& vertices, double tol) {
    PolyhedronFacet f;
    f.plane = k;
    Vec3 mid = Vec3::Zero();
    for (std::size_t v = 0; v < vertices.size(); ++v)
        if (std::abs(normal.dot(vertices[v]) - offset) <= 10.0 * tol) {
            f.vertices.push_back(v);
            mid += vertices[v];
        }
    if (f.vertices.size() < 3) return f;
    mid /= static_cast<double>(f.vertices.size());
    const Vec3 e1 = normal.unitOrthogonal();
    const Vec3 e2 = normal.cross(e1);
    std::vector<std::pair<double, std::size_t>> by_angle;
    for (std::size_t v : f.vertices) {
        const Vec3 d = vertices[v] - mid;
        by_angle.emplace_back(std::atan2(d.dot(e2), d.dot(e1)), v);
    }
    std::sort(by_angle.begin(), by_angle.end());
    for (std::size_t q = 0; q < by_angle.size(); ++q) f.vertices[q] = by_angle[q].second;
    return f;
}

}  // namespace

void ConvexPolyhedron::build() {
    const std::size_t n = m_normals.size();
    const double scale = *std::max_element(m_offsets.begin(), m_offsets.end());
    const double tol = 1e-9 * scale;
    m_vertices = bounded_vertices(m_normals, m_offsets, scale, tol);

    // Facets, each fanned into tetrahedra with the origin (inside): area, volume and centroid.
    m_facets.clear();
    m_tets.clear();
    m_tet_cumulative.clear();
    m_volume = 0.0;
    Vec3 moment = Vec3::Zero();
    for (std::size_t k = 0; k < n; ++k) {
        PolyhedronFacet f = facet_on_plane(k, m_normals[k], m_offsets[k], m_vertices, tol);
        if (f.vertices.size() < 3) continue;
        const Vec3& nk = m_normals[k];
        const Vec3& v0 = m_vertices[f.vertices[0]];
        for (std::size_t q = 1; q + 1 < f.vertices.size(); ++q) {
            const Vec3& v1 = m_vertices[f.vertices[q]];
            const Vec3& v2 = m_vertices[f.vertices[q + 1]];
            f.area += 0.5 * (v1 - v0).cross(v2 - v0).dot(nk);
            const double vol = v0.dot(v1.cross(v2)) / 6.0;
            m_volume += vol;
            moment += vol * (v0 + v1 + v2) / 4.0;
            m_tets.push_back({v0, v1, v2});
            m_tet_cumulative.push_back(m_volume);
        }
        m_facets.push_back(std::move(f));
    }
    m_centroid = moment / m_volume;
    m_inner = *std::min_element(m_offsets.begin(), m_offsets.end());
    m_lo = Vec3::Constant(std::numeric_limits<double>::infinity());
    m_hi = -m_lo;
    for (const Vec3& v : m_vertices) {
        m_lo = m_lo.cwiseMin(v);
        m_hi = m_hi.cwiseMax(v);
    }
}

double ConvexPolyhedron::protrusion(const Vec3& x, double r) const {
    double worst = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < m_normals.size(); ++k)
        worst = std::max(worst, m_normals[k].dot(x) + r - m_offsets[k]);
    return worst;
}

Vec3 ConvexPolyhedron::push_inside(const Vec3& x, double r) const {
    Vec3 y = x;
    for (int pass = 0; pass < 64; ++pass) {
        bool moved = false;
        for (std::size_t k = 0; k < m_normals.size(); ++k) {
            const double over = m_normals[k].dot(y) + r - m_offsets[k];
            if (over > 0.0) {
                y -= over * m_normals[k];
                moved = true;
            }
        }
        if (!moved) return y - x;
    }
    // Alternating projections converge slowly into a sharp corner: finish with a shrink towards the origin.
    double lambda = 1.0;
    for (std::size_t k = 0; k < m_normals.size(); ++k) {
        const double a = m_normals[k].dot(y);
        const double limit = m_offsets[k] - r;
        if (a > limit) lambda = std::min(lambda, std::max(0.0, limit) / a);
    }
    return lambda * y - x;
}

Vec3 ConvexPolyhedron::sample(const Vec3& u, double r) const {
    if (m_tets.empty()) return Vec3::Zero();
    // The tetrahedron by volume, and the rest of u.x's interval as a fresh uniform draw within it.
    const double w = u.x() * m_volume;
    const std::size_t k = std::min<std::size_t>(
        m_tets.size() - 1,
        static_cast<std::size_t>(std::upper_bound(m_tet_cumulative.begin(), m_tet_cumulative.end(), w) -
                                 m_tet_cumulative.begin()));
    const double below = k == 0 ? 0.0 : m_tet_cumulative[k - 1];
    const double vk = m_tet_cumulative[k] - below;
    double s = std::clamp(vk > 0.0 ? (w - below) / vk : 0.0, 0.0, 1.0);
    double t = u.y(), v = u.z();
    // The unit cube folded onto the corner simplex s + t + v <= 1, volume-preserving (Rocchini &
    // Cignoni 2000, "Generating random points in a tetrahedron").
    if (s + t > 1.0) {
        s = 1.0 - s;
        t = 1.0 - t;
    }
    if (t + v > 1.0) {
        const double tmp = v;
        v = 1.0 - s - t;
        t = 1.0 - tmp;
    } else if (s + t + v > 1.0) {
        const double tmp = v;
        v = s + t + v - 1.0;
        s = 1.0 - t - tmp;
    }
    const auto& tet = m_tets[k];
    const Vec3 p = s * tet[0] + t * tet[1] + v * tet[2];
    return std::max(0.0, 1.0 - r / m_inner) * p;
}

ConvexPolyhedron ConvexPolyhedron::scaled(double s) const {
    ConvexPolyhedron p = *this;
    for (double& d : p.m_offsets) d *= s;
    for (Vec3& v : p.m_vertices) v *= s;
    for (PolyhedronFacet& f : p.m_facets) f.area *= s * s;
    for (auto& t : p.m_tets)
        for (Vec3& v : t) v *= s;
    for (double& c : p.m_tet_cumulative) c *= s * s * s;
    p.m_volume *= s * s * s;
    p.m_centroid *= s;
    p.m_inner *= s;
    p.m_lo *= s;
    p.m_hi *= s;
    return p;
}

double ConvexPolyhedron::stability_margin(std::size_t f) const {
    const PolyhedronFacet& facet = m_facets.at(f);
    const Vec3& nk = m_normals[facet.plane];
    const Vec3 p = m_centroid - (nk.dot(m_centroid) - m_offsets[facet.plane]) * nk;
    double margin = std::numeric_limits<double>::infinity();
    const std::size_t nv = facet.vertices.size();
    for (std::size_t q = 0; q < nv; ++q) {
        const Vec3& a = m_vertices[facet.vertices[q]];
        const Vec3& b = m_vertices[facet.vertices[(q + 1) % nv]];
        const Vec3 edge = b - a;
        margin = std::min(margin, edge.cross(p - a).dot(nk) / edge.norm());
    }
    return margin;
}

std::vector<std::size_t> ConvexPolyhedron::stable_facets() const {
    std::vector<std::size_t> out;
    for (std::size_t f = 0; f < m_facets.size(); ++f)
        if (stability_margin(f) > 0.0) out.push_back(f);
    return out;
}

namespace {
/// The stream of a specimen seed for its rock polyhedron (apart from the packing's and the others').
constexpr std::uint64_t rock_shape_stream = 0xA54FF53A5F1D36F1ull;
}  // namespace

RockPolyhedron draw_rock_polyhedron(const RockPolyhedronSpec& spec, std::uint64_t seed) {
    Rng rng(seed ^ rock_shape_stream);
    // One draw per declarator (evaluation order of arguments is unspecified).
    const double u_faces = rng.uniform();
    const double u_elongation = rng.uniform();
    const double u_flatness = rng.uniform();
    const double u_sieve = rng.uniform();
    RockPolyhedron out;
    const int span = spec.faces_max - spec.faces_min + 1;
    out.faces = spec.faces_min + std::min(span - 1, static_cast<int>(u_faces * span));
    out.elongation = spec.elongation_min + (spec.elongation_max - spec.elongation_min) * u_elongation;
    out.flatness = spec.flatness_min + (spec.flatness_max - spec.flatness_min) * u_flatness;
    const double target = spec.sieve_min + (spec.sieve_max - spec.sieve_min) * u_sieve;
    const Vec3 axes(1.0, out.elongation, out.elongation * out.flatness);

    const auto nf = static_cast<std::size_t>(out.faces);
    bool accepted = false;
    ConvexPolyhedron unit;
    while (!accepted) {
        if (++out.normal_draws > 100000)
            throw std::runtime_error("no bounded rock polyhedron of " + std::to_string(out.faces) +
                                     " faces within the vertex reach limit in 100000 draws");
        std::vector<Vec3> normals;
        std::vector<double> offsets;
        for (std::size_t k = 0; k < nf; ++k) {
            const double nx = rng.normal();
            const double ny = rng.normal();
            const double nz = rng.normal();
            Vec3 nv(nx, ny, nz);
            const double len = nv.norm();
            nv = len > 0.0 ? Vec3(nv / len) : Vec3(Vec3::UnitZ());
            normals.push_back(nv);
            offsets.push_back(axes.cwiseProduct(nv).norm());  // the support function h(n)
        }
        try {
            unit = ConvexPolyhedron::from_planes(std::move(normals), std::move(offsets));
        } catch (const std::invalid_argument&) {
            continue;  // unbounded: some direction has no plane facing it
        }
        double reach = 0.0;
        for (const Vec3& v : unit.vertices()) reach = std::max(reach, v.cwiseQuotient(axes).norm());
        accepted = reach <= spec.max_vertex_reach;
    }
    const std::vector<double> zero(unit.vertices().size(), 0.0);
    const double unit_sieve = sieve_size(unit.vertices(), zero);
    const double s = target / unit_sieve;
    out.shape = unit.scaled(s);
    out.semi_axes = s * axes;
    out.sieve_size = sieve_size(out.shape.vertices(), zero);
    return out;
}

}  // namespace ob
