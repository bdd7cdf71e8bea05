#include "analysis/specimen_stats.hpp"

#include "neighbor/verlet_list.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>

namespace ob {

SpecimenStats specimen_stats(const ParticleStore& p, const BondStore& b, int threads) {
    SpecimenStats s;
    s.particles = p.size();
    for (std::size_t k = 0; k < p.size(); ++k) {
        s.solid_volume += 4.0 / 3.0 * pi * std::pow(p.radius[k], 3);
        s.mass += p.mass[k];
        ++s.count_by_diameter[2.0 * p.radius[k]];
    }
    s.bonds = b.size();
    s.coordination_number =
        p.size() ? 2.0 * static_cast<double>(b.size()) / static_cast<double>(p.size()) : 0.0;
    Eigen::Matrix3d fabric = Eigen::Matrix3d::Zero();
    for (std::size_t k = 0; k < b.size(); ++k) {
        const std::size_t i = p.index_of(b.id_a[k]), j = p.index_of(b.id_b[k]);
        const std::uint16_t ta = p.type[i], tb = p.type[j];
        ++s.bonds_by_type_pair[{std::min(ta, tb), std::max(ta, tb)}];
        const Vec3 n = (p.position[i] - p.position[j]).normalized();
        fabric += n * n.transpose();
    }
    if (b.size() > 0) {
        fabric /= static_cast<double>(b.size());
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(fabric);
        const Vec3 ev = es.eigenvalues();
        s.fabric_eigenvalues = {ev[2], ev[1], ev[0]};
    }
    VerletList nl(NeighborSettings{1e-12, threads});
    nl.build(p);
    double sum = 0.0;
    for (std::size_t k = 0; k < nl.size(); ++k) {
        const std::size_t i = nl.pair_i[k], j = nl.pair_j[k];
        const double ov = p.radius[i] + p.radius[j] - (p.position[i] - p.position[j]).norm();
        if (ov <= 0.0) continue;
        const double ratio = ov / std::min(p.radius[i], p.radius[j]);
        ++s.contacts;
        sum += ratio;
        s.max_overlap_ratio = std::max(s.max_overlap_ratio, ratio);
    }
    s.mean_overlap_ratio = s.contacts ? sum / static_cast<double>(s.contacts) : 0.0;
    return s;
}

}  // namespace ob
