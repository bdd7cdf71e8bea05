#include "integrate/bond_spectrum.hpp"

#include "core/types.hpp"
#include "state/bond_store.hpp"
#include "state/particle_store.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdint>
#include <limits>

namespace ob {

namespace {

Vec3 at(const std::vector<double>& v, std::size_t k) { return {v[k], v[k + 1], v[k + 2]}; }

void add_at(std::vector<double>& v, std::size_t k, const Vec3& a) {
    v[k] += a.x();
    v[k + 1] += a.y();
    v[k + 2] += a.z();
}

/// A fixed start vector in (-1, 1): splitmix64 of the index, so the estimate is the same on every run.
double start_component(std::uint64_t k) {
    std::uint64_t z = k + 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return 2.0 * (static_cast<double>(z >> 11) * 0x1.0p-53) - 1.0;
}

double dot(const std::vector<double>& a, const std::vector<double>& b) {
    double s = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) s += a[k] * b[k];
    return s;
}

}  // namespace

void bond_stiffness_times(const ParticleStore& p, const BondStore& b, const std::vector<double>& q,
                          std::vector<double>& y) {
    y.assign(6 * p.size(), 0.0);
    for (std::size_t k = 0; k < b.size(); ++k) {
        if (!b.intact[k]) continue;
        const BondParameters& bp = b.params[k];
        const std::size_t i = p.index_of(b.id_a[k]);
        const std::size_t j = p.index_of(b.id_b[k]);
        const Vec3 d = p.position[i] - p.position[j];
        const double dist = d.norm();
        const Vec3 n = d / dist;
        const double gap = dist - p.radius[i] - p.radius[j];
        const Vec3 li = -(p.radius[i] + 0.5 * gap) * n;
        const Vec3 lj = (p.radius[j] + 0.5 * gap) * n;
        const std::size_t oi = 6 * i, oj = 6 * j;
        const Vec3 delta = (at(q, oi) + at(q, oi + 3).cross(li)) - (at(q, oj) + at(q, oj + 3).cross(lj));
        const Vec3 theta = at(q, oi + 3) - at(q, oj + 3);
        const double dn = delta.dot(n);
        const double tn = theta.dot(n);
        const Vec3 f =
            bp.normal_stiffness * bp.area() * dn * n + bp.shear_stiffness * bp.area() * (delta - dn * n);
        const Vec3 g = bp.shear_stiffness * bp.polar_inertia() * tn * n +
                       bp.normal_stiffness * bp.bending_inertia() * (theta - tn * n);
        add_at(y, oi, f);
        add_at(y, oi + 3, li.cross(f) + g);
        add_at(y, oj, -f);
        add_at(y, oj + 3, -lj.cross(f) - g);
    }
}

double BondSpectrum::critical_step() const {
    return omega_max_squared > 0.0 ? 2.0 / std::sqrt(omega_max_squared)
                                   : std::numeric_limits<double>::infinity();
}

BondSpectrum bond_network_spectrum(const ParticleStore& p, const BondStore& b,
                                   const BondSpectrumSettings& s) {
    BondSpectrum out;
    const std::size_t n = 6 * p.size();
    std::vector<char> bonded(p.size(), 0);
    for (std::size_t k = 0; k < b.size(); ++k) {
        if (!b.intact[k]) continue;
        bonded[p.index_of(b.id_a[k])] = 1;
        bonded[p.index_of(b.id_b[k])] = 1;
    }
    // M^-1/2 per degree of freedom.
    std::vector<double> scale(n, 0.0);
    for (std::size_t i = 0; i < p.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            scale[6 * i + c] = 1.0 / std::sqrt(p.mass[i]);
            scale[6 * i + 3 + c] = 1.0 / std::sqrt(p.inertia[i]);
        }

    std::vector<double> v(n, 0.0), v_prev(n, 0.0), w(n), q(n), kq;
    for (std::size_t k = 0; k < n; ++k)
        if (bonded[k / 6]) v[k] = start_component(k);
    const double norm0 = std::sqrt(dot(v, v));
    if (!(norm0 > 0.0)) return out;
    for (double& x : v) x /= norm0;

    std::vector<double> alpha, beta;  // the tridiagonal T: diagonal alpha, off-diagonal beta
    double beta_prev = 0.0;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> tri;
    for (int it = 0; it < s.max_iterations; ++it) {
        for (std::size_t k = 0; k < n; ++k) q[k] = scale[k] * v[k];
        bond_stiffness_times(p, b, q, kq);
        for (std::size_t k = 0; k < n; ++k) w[k] = scale[k] * kq[k];
        const double a = dot(v, w);
        for (std::size_t k = 0; k < n; ++k) w[k] -= a * v[k] + beta_prev * v_prev[k];
        const double bt = std::sqrt(dot(w, w));
        alpha.push_back(a);
        out.iterations = it + 1;

        const Eigen::Index m = static_cast<Eigen::Index>(alpha.size());
        Eigen::VectorXd diag = Eigen::Map<const Eigen::VectorXd>(alpha.data(), m);
        Eigen::VectorXd sub = m > 1 ? Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(beta.data(), m - 1))
                                    : Eigen::VectorXd(0);
        tri.computeFromTridiagonal(diag, sub, Eigen::ComputeEigenvectors);
        const double theta = tri.eigenvalues()(m - 1);
        const double residual = bt * std::abs(tri.eigenvectors()(m - 1, m - 1));
        out.ritz_value = theta;
        out.omega_max_squared = theta + residual;
        // An invariant subspace (bt ~ 0) makes the Ritz values exact.
        if (residual <= s.relative_residual * theta || !(bt > 1e-14 * std::abs(theta))) {
            out.converged = true;
            break;
        }
        beta.push_back(bt);
        beta_prev = bt;
        v_prev.swap(v);
        for (std::size_t k = 0; k < n; ++k) v[k] = w[k] / bt;
    }
    return out;
}

}  // namespace ob
