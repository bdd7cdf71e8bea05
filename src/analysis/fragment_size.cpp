#include "analysis/fragment_size.hpp"

#include <omp.h>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace ob {

namespace {

using Mat3 = Eigen::Matrix3d;

void check_input(std::span<const Vec3> centres, std::span<const double> radii, const char* who) {
    if (centres.empty()) throw std::invalid_argument(std::string(who) + ": a fragment needs a particle");
    if (centres.size() != radii.size())
        throw std::invalid_argument(std::string(who) + ": centres and radii differ in length");
}

/// Spheres in structure-of-arrays form, centred on the mean centre (conditioning: dot products are then
/// of the order of the fragment size, not of its distance from the origin).
struct Spheres {
    std::vector<double> x, y, z, r;
    std::vector<double> reach;  ///< |x_i - c|
    double max_reach = 0.0;     ///< max_i |x_i - c|
    double max_radius = 0.0;

    std::size_t size() const { return r.size(); }
    void push(double px, double py, double pz, double pr) {
        x.push_back(px);
        y.push_back(py);
        z.push_back(pz);
        r.push_back(pr);
    }

    /// E(u) over these spheres.
    double extent(const Vec3& u) const {
        const double ux = u.x(), uy = u.y(), uz = u.z();
        double hi = -std::numeric_limits<double>::infinity();
        double lo = std::numeric_limits<double>::infinity();
        const std::size_t n = r.size();
        for (std::size_t i = 0; i < n; ++i) {
            const double s = x[i] * ux + y[i] * uy + z[i] * uz;
            const double top = s + r[i];
            const double bottom = s - r[i];
            hi = top > hi ? top : hi;
            lo = bottom < lo ? bottom : lo;
        }
        return hi - lo;
    }
};

Spheres centred_spheres(std::span<const Vec3> centres, std::span<const double> radii) {
    Vec3 c = Vec3::Zero();
    for (const Vec3& p : centres) c += p;
    c /= static_cast<double>(centres.size());
    Spheres s;
    for (std::size_t i = 0; i < centres.size(); ++i) {
        const Vec3 d = centres[i] - c;
        s.push(d.x(), d.y(), d.z(), radii[i]);
        s.reach.push_back(d.norm());
        s.max_reach = std::max(s.max_reach, s.reach.back());
        s.max_radius = std::max(s.max_radius, radii[i]);
    }
    return s;
}

/// Makes the columns an exactly-as-possible orthonormal right-handed frame (Gram-Schmidt on the first two).
Mat3 orthonormalise(const Mat3& m) {
    const Vec3 a = m.col(0).normalized();
    const Vec3 b = (m.col(1) - a.dot(m.col(1)) * a).normalized();
    Mat3 out;
    out.col(0) = a;
    out.col(1) = b;
    out.col(2) = a.cross(b);
    return out;
}

/// Evaluates f(R) = max(E(R e1), E(R e2)) for frames near an anchor frame on the spheres that can be
/// extreme there, which is exact: if the hole axes move by at most ε (chord) from the anchor's, a sphere
/// j can reach the support plane along u' only if x_j·u + r_j >= h(u) - (|x_j| + max_k |x_k|) ε for the
/// anchor's axis u (h: the support value, here for ±e1 and ±e2), because x·u' differs from x·u by at most
/// |x| ε. The extent over the kept spheres then equals the extent over all of them, bit for bit (the
/// winning term of each max and min is computed the same way in both).
class FrameObjective {
public:
    explicit FrameObjective(const Spheres& all) : m_all(all) {}

    double operator()(const Mat3& frame) {
        ++m_evaluations;
        if (!m_anchored || chord(frame) > m_radius) anchor(frame, m_default_radius);
        const Spheres& s = m_active_all ? m_all : m_active;
        return std::max(s.extent(frame.col(0)), s.extent(frame.col(1)));
    }

    /// Re-anchors at `frame`, exact for every frame whose axes are within chord `radius` of its axes.
    void anchor(const Mat3& frame, double radius) {
        m_anchor = frame;
        m_radius = radius;
        m_anchored = true;
        const Vec3 axes[2] = {frame.col(0), frame.col(1)};
        double hi[2], lo[2];
        for (int k = 0; k < 2; ++k) {
            hi[k] = -std::numeric_limits<double>::infinity();
            lo[k] = std::numeric_limits<double>::infinity();
            for (std::size_t i = 0; i < m_all.size(); ++i) {
                const double s =
                    m_all.x[i] * axes[k].x() + m_all.y[i] * axes[k].y() + m_all.z[i] * axes[k].z();
                hi[k] = std::max(hi[k], s + m_all.r[i]);
                lo[k] = std::min(lo[k], s - m_all.r[i]);
            }
        }
        // Rounding slack: the kept set must contain every sphere that can win in floating point too.
        const double slack = 1e-12 * (m_all.max_reach + m_all.max_radius);
        m_active = Spheres{};
        for (std::size_t i = 0; i < m_all.size(); ++i) {
            const double margin = (m_all.reach[i] + m_all.max_reach) * radius * (1.0 + 1e-9) + slack;
            bool keep = false;
            for (int k = 0; k < 2 && !keep; ++k) {
                const double s =
                    m_all.x[i] * axes[k].x() + m_all.y[i] * axes[k].y() + m_all.z[i] * axes[k].z();
                keep = s + m_all.r[i] >= hi[k] - margin || s - m_all.r[i] <= lo[k] + margin;
            }
            if (keep) m_active.push(m_all.x[i], m_all.y[i], m_all.z[i], m_all.r[i]);
        }
        m_active_all = m_active.size() == m_all.size();
    }

    /// The radius used when a frame falls outside the current anchor's validity.
    void set_default_radius(double radius) { m_default_radius = radius; }
    double radius() const { return m_radius; }
    int evaluations() const { return m_evaluations; }

private:
    double chord(const Mat3& frame) const {
        return std::max((frame.col(0) - m_anchor.col(0)).norm(), (frame.col(1) - m_anchor.col(1)).norm());
    }
    const Spheres& m_all;
    Spheres m_active;
    bool m_active_all = true;
    bool m_anchored = false;
    Mat3 m_anchor = Mat3::Identity();
    double m_radius = 0.0;
    double m_default_radius = 4.0;  // chord 4 > 2 covers every frame
    int m_evaluations = 0;
};

struct Candidate {
    double value = 0.0;
    Mat3 frame = Mat3::Identity();
};

/// The 14 poll directions of stencil t in the body frame: ±q_k and (±q1 ± q2 ± q3)/√3 for an orthonormal
/// basis q rotated by t golden angles about a fixed irrational axis, so that successive stencils differ.
std::vector<Vec3> stencil(int t) {
    static const Vec3 axis = Vec3(1.0, std::sqrt(2.0), std::sqrt(3.0)).normalized();
    const double golden = pi * (3.0 - std::sqrt(5.0));
    const Mat3 q = Eigen::AngleAxisd(golden * t, axis).toRotationMatrix();
    std::vector<Vec3> dirs;
    dirs.reserve(14);
    for (int k = 0; k < 3; ++k) {
        dirs.push_back(q.col(k));
        dirs.push_back(-q.col(k));
    }
    const double s = 1.0 / std::sqrt(3.0);
    for (int a = -1; a <= 1; a += 2)
        for (int b = -1; b <= 1; b += 2)
            for (int c = -1; c <= 1; c += 2) dirs.push_back(s * (a * q.col(0) + b * q.col(1) + c * q.col(2)));
    return dirs;
}

/// Pattern search on the rotation group: polls R·exp(step [ω]×) over a stencil, moves to the best
/// improving frame, else tries the next stencil, else halves the step, until step < tolerance.
Candidate refine(FrameObjective& f, const Candidate& start, double step, const SieveSearch& s) {
    Candidate cur = start;
    int t = 0;
    constexpr int max_evaluations = 20000;
    const int budget_end = f.evaluations() + max_evaluations;
    while (step >= s.tolerance_rad && f.evaluations() < budget_end) {
        // Anchored frames stay exact for every poll of this step (a rotation by `step` moves an axis by a
        // chord <= step), so the active set shrinks with the step.
        f.set_default_radius(4.0 * step);
        if (f.radius() > 16.0 * step) f.anchor(cur.frame, 4.0 * step);
        bool moved = false;
        for (int p = 0; p < s.polls_per_step && !moved; ++p) {
            Candidate best = cur;
            for (const Vec3& w : stencil(t)) {
                const Mat3 frame = orthonormalise(cur.frame * Eigen::AngleAxisd(step, w).toRotationMatrix());
                const double v = f(frame);
                if (v < best.value) best = {v, frame};
            }
            if (best.value < cur.value) {
                cur = best;
                moved = true;
            } else {
                ++t;
            }
        }
        if (!moved) step *= 0.5;
    }
    return cur;
}

/// A unit vector normal to d built from the frame column least aligned with it (deterministic).
Vec3 normal_to(const Vec3& d, const Mat3& frame) {
    int k = 0;
    for (int j = 1; j < 3; ++j)
        if (std::abs(frame.col(j).dot(d)) < std::abs(frame.col(k).dot(d))) k = j;
    return (frame.col(k) - frame.col(k).dot(d) * d).normalized();
}

void check_search(const SieveSearch& search) {
    if (search.directions < 1 || search.angle_steps < 1 || search.refine_starts < 1 ||
        search.polls_per_step < 1 || !(search.tolerance_rad > 0.0))
        throw std::invalid_argument("sieve_fit: the search resolution must be positive");
}

/// The fit of hole axes frame.col(0), frame.col(1) and passing direction frame.col(2).
SieveFit fit_of_frame(const Spheres& spheres, const Mat3& frame, int evaluations) {
    SieveFit fit;
    fit.axis1 = frame.col(0);
    fit.axis2 = frame.col(1);
    fit.direction = frame.col(2);
    fit.extent1 = spheres.extent(fit.axis1);
    fit.extent2 = spheres.extent(fit.axis2);
    fit.size = std::max(fit.extent1, fit.extent2);
    fit.evaluations = evaluations;
    return fit;
}

/// Whether every centre lies on the line through the mean centre along `axis` (to rounding).
bool centres_on_line(const Spheres& spheres, const Vec3& axis) {
    double off_line = 0.0;
    for (std::size_t i = 0; i < spheres.size(); ++i) {
        const Vec3 x(spheres.x[i], spheres.y[i], spheres.z[i]);
        off_line = std::max(off_line, (x - x.dot(axis) * axis).norm());
    }
    return off_line <= 1e-12 * (spheres.max_reach + spheres.max_radius);
}

/// The frame passing end-on along the principal (first) axis.
Mat3 end_on_frame(const Mat3& pca) {
    Mat3 end_on;
    end_on.col(0) = pca.col(1);
    end_on.col(1) = pca.col(2);
    end_on.col(2) = pca.col(0);
    return end_on;
}

/// The best of the M frames of direction d with in-plane basis (a, d x a), scanned at phi_k = k 90 deg / M:
/// the hole axes are u(phi_k) and u(phi_k + 90 deg), so 2M extents over [0, 180 deg) serve the M frames
/// (E(-u) = E(u)). Its value is the objective's for the orthonormalised frame.
Candidate scan_direction(FrameObjective& f, const Spheres& spheres, const Vec3& d, const Vec3& a, int m) {
    const Vec3 b = d.cross(a);
    std::vector<double> e(2 * m);
    for (int k = 0; k < 2 * m; ++k) {
        const double phi = 0.5 * pi * k / m;
        e[k] = spheres.extent(std::cos(phi) * a + std::sin(phi) * b);
    }
    Candidate best;
    best.value = std::numeric_limits<double>::infinity();
    for (int k = 0; k < m; ++k) {
        const double v = std::max(e[k], e[k + m]);
        if (v < best.value) {
            const double phi = 0.5 * pi * k / m;
            Mat3 frame;
            frame.col(0) = std::cos(phi) * a + std::sin(phi) * b;
            frame.col(1) = d.cross(frame.col(0));
            frame.col(2) = d;
            best = {v, frame};
        }
    }
    best.frame = orthonormalise(best.frame);
    best.value = f(best.frame);
    return best;
}

/// Global phase: the best frame of each direction, in scan order.
std::vector<Candidate> scan_directions(FrameObjective& f, const Spheres& spheres, const Mat3& pca,
                                       const SieveSearch& search) {
    const int m = search.angle_steps;
    std::vector<Candidate> per_direction;
    // Seeds: the principal and the coordinate frames, each axis in turn as d, so that aligned shapes
    // (chains, plates, lattice blocks) are hit exactly.
    for (const Mat3& frame : {pca, Mat3(Mat3::Identity())})
        for (int k = 0; k < 3; ++k)
            per_direction.push_back(scan_direction(f, spheres, frame.col(k), frame.col((k + 1) % 3), m));
    // Fibonacci spiral on the hemisphere z > 0 of the principal frame (d and -d are the same direction).
    const double golden = pi * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < search.directions; ++i) {
        const double z = 1.0 - (i + 0.5) / search.directions;
        const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
        const Vec3 local(rho * std::cos(golden * i), rho * std::sin(golden * i), z);
        const Vec3 d = (pca * local).normalized();
        per_direction.push_back(scan_direction(f, spheres, d, normal_to(d, pca), m));
    }
    return per_direction;
}

/// Local phase: refines the best directions, in order of value then scan order, until `refine_starts`
/// distinct directions were refined or the best reaches `lower_bound`.
Candidate refine_best(FrameObjective& f, const std::vector<Candidate>& per_direction, double lower_bound,
                      const SieveSearch& search) {
    std::vector<std::size_t> order(per_direction.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) {
        return per_direction[i].value < per_direction[j].value;
    });
    // First step: about the grid spacing, the larger of the direction and the angle spacing.
    const double step0 = std::max(std::sqrt(2.0 * pi / search.directions), 0.5 * pi / search.angle_steps);
    // Starts closer than a quarter step to an already refined direction are skipped (the seeds can
    // repeat: principal axes that are coordinate axes), so the starts are distinct directions.
    Candidate best = per_direction[order[0]];
    std::vector<Vec3> started;
    const double same = std::cos(0.25 * step0);
    for (std::size_t s = 0;
         s < order.size() && started.size() < static_cast<std::size_t>(search.refine_starts); ++s) {
        const Candidate& start = per_direction[order[s]];
        const Vec3 d = start.frame.col(2);
        if (std::any_of(started.begin(), started.end(),
                        [&](const Vec3& e) { return std::abs(e.dot(d)) > same; }))
            continue;
        if (best.value <= lower_bound) break;  // cannot improve on the bound
        started.push_back(d);
        const Candidate c = refine(f, start, step0, search);
        if (c.value < best.value) best = c;
    }
    return best;
}

}  // namespace

double extent_along(std::span<const Vec3> centres, std::span<const double> radii, const Vec3& u) {
    check_input(centres, radii, "extent_along");
    double hi = -std::numeric_limits<double>::infinity();
    double lo = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < centres.size(); ++i) {
        const double s = centres[i].dot(u);
        hi = std::max(hi, s + radii[i]);
        lo = std::min(lo, s - radii[i]);
    }
    return hi - lo;
}

Mat3 principal_axes(std::span<const Vec3> centres) {
    if (centres.empty()) throw std::invalid_argument("principal_axes: no centres");
    Vec3 c = Vec3::Zero();
    for (const Vec3& p : centres) c += p;
    c /= static_cast<double>(centres.size());
    Mat3 scatter = Mat3::Zero();
    for (const Vec3& p : centres) scatter += (p - c) * (p - c).transpose();
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(scatter);
    // Eigen sorts eigenvalues ascending: major axis = last column.
    Mat3 axes;
    axes.col(0) = eig.eigenvectors().col(2);
    axes.col(1) = eig.eigenvectors().col(1);
    for (int k = 0; k < 2; ++k) {
        Eigen::Index big = 0;
        axes.col(k).cwiseAbs().maxCoeff(&big);
        if (axes(big, k) < 0.0) axes.col(k) = -axes.col(k);
    }
    return orthonormalise(axes);
}

SieveFit sieve_fit(std::span<const Vec3> centres, std::span<const double> radii, const SieveSearch& search) {
    check_input(centres, radii, "sieve_fit");
    check_search(search);
    if (centres.size() == 1) {
        // Every extent of one sphere is its diameter.
        SieveFit fit;
        fit.size = fit.extent1 = fit.extent2 = 2.0 * radii[0];
        return fit;
    }
    const Spheres spheres = centred_spheres(centres, radii);
    FrameObjective f(spheres);
    const Mat3 pca = principal_axes(centres);
    // No square hole is smaller than the largest sphere's diameter. Centres on a line reach that bound
    // passing end-on along the line (the principal axis), so there is nothing to search.
    if (centres_on_line(spheres, pca.col(0))) {
        const Mat3 end_on = end_on_frame(pca);
        f(end_on);
        return fit_of_frame(spheres, end_on, f.evaluations());
    }
    const std::vector<Candidate> per_direction = scan_directions(f, spheres, pca, search);
    const Candidate best = refine_best(f, per_direction, 2.0 * spheres.max_radius, search);
    return fit_of_frame(spheres, best.frame, f.evaluations());
}

double sieve_size(std::span<const Vec3> centres, std::span<const double> radii, const SieveSearch& search) {
    return sieve_fit(centres, radii, search).size;
}

double obb_intermediate_size(std::span<const Vec3> centres, std::span<const double> radii) {
    check_input(centres, radii, "obb_intermediate_size");
    if (centres.size() == 1) return 2.0 * radii[0];
    const Spheres spheres = centred_spheres(centres, radii);
    const Mat3 axes = principal_axes(centres);
    double e[3] = {spheres.extent(axes.col(0)), spheres.extent(axes.col(1)), spheres.extent(axes.col(2))};
    std::sort(e, e + 3);
    return e[1];
}

double equivalent_volume_diameter(std::span<const double> radii) {
    if (radii.empty()) throw std::invalid_argument("equivalent_volume_diameter: a fragment needs a particle");
    // (6 V / π)^(1/3) with V = Σ (4/3) π r^3 is 2 (Σ r^3)^(1/3).
    double cubes = 0.0;
    for (const double r : radii) cubes += r * r * r;
    return 2.0 * std::cbrt(cubes);
}

double feret_max_diameter(std::span<const Vec3> centres, std::span<const double> radii) {
    check_input(centres, radii, "feret_max_diameter");
    const std::size_t n = centres.size();
    Vec3 c = Vec3::Zero();
    for (const Vec3& p : centres) c += p;
    c /= static_cast<double>(n);
    // |x_i - x_j| + r_i + r_j <= ρ_i + ρ_j with ρ = |x - c| + r: visiting spheres by decreasing ρ, a pair
    // (and every later one) whose bound cannot beat the best so far is skipped. The slack keeps the
    // pruning safe against rounding, so the result is the exact maximum over all pairs.
    std::vector<double> rho(n);
    double best = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        rho[i] = (centres[i] - c).norm() + radii[i];
        best = std::max(best, 2.0 * radii[i]);  // i = j: the sphere's own diameter
    }
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t i, std::size_t j) { return rho[i] > rho[j]; });
    const double slack = 1.0 + 1e-12;
    for (std::size_t a = 0; a + 1 < n; ++a) {
        const std::size_t i = order[a];
        if ((rho[i] + rho[order[a + 1]]) * slack <= best) break;
        for (std::size_t b = a + 1; b < n; ++b) {
            const std::size_t j = order[b];
            if ((rho[i] + rho[j]) * slack <= best) break;
            best = std::max(best, (centres[i] - centres[j]).norm() + radii[i] + radii[j]);
        }
    }
    return best;
}

double fragment_size(SizeMeasure measure, std::span<const Vec3> centres, std::span<const double> radii,
                     const SieveSearch& search) {
    switch (measure) {
        case SizeMeasure::sieve:
            return sieve_size(centres, radii, search);
        case SizeMeasure::obb_intermediate:
            return obb_intermediate_size(centres, radii);
        case SizeMeasure::equivalent_volume:
            check_input(centres, radii, "fragment_size");
            return equivalent_volume_diameter(radii);
        case SizeMeasure::feret_max:
            return feret_max_diameter(centres, radii);
    }
    throw std::invalid_argument("fragment_size: unknown size measure");
}

std::vector<double> fragment_sizes(const ParticleStore& particles, const FragmentSet& fragments,
                                   SizeMeasure measure, const SieveSearch& search, int threads) {
    const std::size_t n = fragments.fragments.size();
    const int team = threads > 0 ? threads : omp_get_max_threads();
    std::vector<double> sizes(n, 0.0);
    // Each fragment is sized on its own, in its own slot: the result is the same for any thread count.
    // Exceptions cannot leave an OpenMP region, so the first one (by fragment) is kept and rethrown.
    std::vector<std::exception_ptr> errors(n);
#pragma omp parallel for schedule(dynamic, 1) num_threads(team)
    for (std::size_t k = 0; k < n; ++k) {
        try {
            const Fragment& frag = fragments.fragments[k];
            std::vector<Vec3> centres;
            std::vector<double> radii;
            centres.reserve(frag.particles.size());
            radii.reserve(frag.particles.size());
            for (const ParticleId id : frag.particles) {
                const std::size_t i = particles.index_of(id);
                centres.push_back(particles.position[i]);
                radii.push_back(particles.radius[i]);
            }
            sizes[k] = fragment_size(measure, centres, radii, search);
        } catch (...) {
            errors[k] = std::current_exception();
        }
    }
    for (const auto& e : errors)
        if (e) std::rethrow_exception(e);
    return sizes;
}

}  // namespace ob
