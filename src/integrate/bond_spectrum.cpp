#include "integrate/bond_spectrum.hpp"

#include "core/error.hpp"
#include "core/types.hpp"
#include "physics/bond/parallel_bond.hpp"
#include "state/bond_store.hpp"
#include "state/particle_store.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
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

namespace {

/// One intact bond's geometry and stiffnesses, and its product y = K_b q over its 12 degrees of freedom
/// (q and y: u_i, t_i, u_j, t_j).
struct BondBlock {
    Vec3 n, li, lj;
    double k_normal, k_shear, k_twist, k_bend;  // S_n A, S_t A, S_t J, S_n I

    BondBlock(const ParticleStore& p, std::size_t i, std::size_t j, const BondParameters& bp) {
        // The bond law's own normal and levers (the motion's velocities are not needed here).
        const V3<double> zero = lanes_of<double>(Vec3::Zero());
        const BondMotion<double> m =
            bond_motion<double>(lanes_of<double>(p.position[i]), lanes_of<double>(p.position[j]), p.radius[i],
                                p.radius[j], zero, zero, zero, zero);
        n = vec3_of(m.normal);
        li = vec3_of(m.lever_i);
        lj = vec3_of(m.lever_j);
        k_normal = bp.normal_stiffness * bp.area();
        k_shear = bp.shear_stiffness * bp.area();
        k_twist = bp.shear_stiffness * bp.polar_inertia();
        k_bend = bp.normal_stiffness * bp.bending_inertia();
    }

    void times(const Vec3& ui, const Vec3& ti, const Vec3& uj, const Vec3& tj, Vec3& fi, Vec3& mi, Vec3& fj,
               Vec3& mj) const {
        const Vec3 delta = (ui + ti.cross(li)) - (uj + tj.cross(lj));
        const Vec3 theta = ti - tj;
        const double dn = delta.dot(n);
        const double tn = theta.dot(n);
        const Vec3 f = k_normal * dn * n + k_shear * (delta - dn * n);
        const Vec3 g = k_twist * tn * n + k_bend * (theta - tn * n);
        fi = f;
        mi = li.cross(f) + g;
        fj = -f;
        mj = -lj.cross(f) - g;
    }
};

}  // namespace

void bond_stiffness_times(const ParticleStore& p, const BondStore& b, const std::vector<double>& q,
                          std::vector<double>& y) {
    y.assign(6 * p.size(), 0.0);
    for (std::size_t k = 0; k < b.size(); ++k) {
        if (!b.intact[k]) continue;
        const std::size_t i = p.index_of(b.id_a[k]);
        const std::size_t j = p.index_of(b.id_b[k]);
        const std::size_t oi = 6 * i, oj = 6 * j;
        Vec3 fi, mi, fj, mj;
        BondBlock(p, i, j, b.params[k])
            .times(at(q, oi), at(q, oi + 3), at(q, oj), at(q, oj + 3), fi, mi, fj, mj);
        add_at(y, oi, fi);
        add_at(y, oi + 3, mi);
        add_at(y, oj, fj);
        add_at(y, oj + 3, mj);
    }
}

double bond_row_bound(const ParticleStore& p, const BondStore& b) {
    std::vector<double> rows(6 * p.size(), 0.0);
    for (std::size_t k = 0; k < b.size(); ++k) {
        if (!b.intact[k]) continue;
        const std::size_t i = p.index_of(b.id_a[k]);
        const std::size_t j = p.index_of(b.id_b[k]);
        const BondBlock block(p, i, j, b.params[k]);
        double scale[12];
        for (int c = 0; c < 3; ++c) {
            scale[c] = 1.0 / std::sqrt(p.mass[i]);
            scale[3 + c] = 1.0 / std::sqrt(p.inertia[i]);
            scale[6 + c] = 1.0 / std::sqrt(p.mass[j]);
            scale[9 + c] = 1.0 / std::sqrt(p.inertia[j]);
        }
        // Column c of the scaled block, from the product with the c-th unit vector.
        for (int c = 0; c < 12; ++c) {
            Vec3 q[4] = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
            q[c / 3][c % 3] = scale[c];
            Vec3 y[4];
            block.times(q[0], q[1], q[2], q[3], y[0], y[1], y[2], y[3]);
            for (int r = 0; r < 12; ++r) {
                const std::size_t dof = (r < 6 ? 6 * i : 6 * j) + static_cast<std::size_t>(r % 6);
                rows[dof] += std::abs(scale[r] * y[r / 3][r % 3]);
            }
        }
    }
    double most = 0.0;
    for (double r : rows) most = std::max(most, r);
    return most;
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
        if (!std::isfinite(theta) || !std::isfinite(residual))
            throw NumericalError(
                "the bonded network's stiffness is not finite (a bond between coincident "
                "spheres, or a sphere without mass)");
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
    out.row_bound = bond_row_bound(p, b);
    if (!out.converged || out.omega_max_squared > out.row_bound) out.omega_max_squared = out.row_bound;
    return out;
}

}  // namespace ob
