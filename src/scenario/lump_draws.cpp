#include "scenario/lump_draws.hpp"

#include "core/rng.hpp"
#include "scenario/heterogeneity.hpp"
#include "scenario/polyhedron.hpp"

#include <algorithm>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

namespace ob {

namespace {

/// The rotation that lays face `face` of the envelope on the anvil (0: -z as built, 1: +z, 2: -x, 3: +x,
/// 4: -y, 5: +y), the face's outward normal turned to -z.
Quat face_down(int face) {
    static const Vec3 normals[6] = {-Vec3::UnitZ(), Vec3::UnitZ(),  -Vec3::UnitX(),
                                    Vec3::UnitX(),  -Vec3::UnitY(), Vec3::UnitY()};
    if (face == 1) return Quat(Eigen::AngleAxisd(pi, Vec3::UnitX()));
    return Quat::FromTwoVectors(normals[face], -Vec3::UnitZ());
}

/// The streams of a lump's seed for its strength factor, its pose and its crushing forces (apart from the
/// packing's, the rotation's and the bond scatter's).
constexpr std::uint64_t lump_strength_stream = 0x3C6EF372FE94F82Bull;
constexpr std::uint64_t lump_pose_stream = 0x9B05688C2B3E6C1Full;
constexpr std::uint64_t lump_crushing_stream = 0x510E527FADE682D1ull;

}  // namespace

LumpPoseDraw draw_lump_pose(LumpPose pose, std::uint64_t lump_seed) {
    LumpPoseDraw d;
    if (pose == LumpPose::as_built) return d;
    Rng rng(lump_seed ^ lump_pose_stream);
    if (pose == LumpPose::random_3d) {
        // A uniform rotation: a normalised 4-vector of standard normals (one draw per declarator, in order).
        const double qw = rng.normal(), qx = rng.normal(), qy = rng.normal(), qz = rng.normal();
        d.rotation = Quat(qw, qx, qy, qz);
        d.rotation.normalize();
        d.face = -1;
        return d;
    }
    const double u_face = rng.uniform();
    const double u_turn = rng.uniform();
    d.face = std::min(5, static_cast<int>(6.0 * u_face));
    d.turn = 2.0 * pi * u_turn;
    d.rotation = Quat(Eigen::AngleAxisd(d.turn, Vec3::UnitZ())) * face_down(d.face);
    return d;
}

LumpPoseDraw draw_lump_pose(LumpPose pose, std::uint64_t lump_seed, const Envelope& envelope,
                            const Quat& built) {
    if (pose != LumpPose::random_face || envelope.shape != Envelope::Shape::polyhedron ||
        !envelope.polyhedron)
        return draw_lump_pose(pose, lump_seed);
    const ConvexPolyhedron& shape = envelope.polyhedron->shape;
    const std::vector<std::size_t> stable = shape.stable_facets();
    if (stable.empty()) throw std::logic_error("a polyhedron without a stable facet");
    Rng rng(lump_seed ^ lump_pose_stream);
    const double u_face = rng.uniform();
    const double u_turn = rng.uniform();
    LumpPoseDraw d;
    d.stable_facets = static_cast<int>(stable.size());
    const std::size_t pick =
        std::min(stable.size() - 1, static_cast<std::size_t>(u_face * static_cast<double>(stable.size())));
    d.face = static_cast<int>(stable[pick]);
    d.turn = 2.0 * pi * u_turn;
    const Vec3 down = built * shape.normals()[shape.facets()[stable[pick]].plane];
    d.rotation = Quat(Eigen::AngleAxisd(d.turn, Vec3::UnitZ())) * Quat::FromTwoVectors(down, -Vec3::UnitZ());
    return d;
}

double draw_lump_strength_factor(double cov, std::uint64_t lump_seed) {
    if (!(cov > 0.0)) return 1.0;
    Rng rng(lump_seed ^ lump_strength_stream);
    return unit_mean_lognormal(rng, cov);
}

CrushingDraw draw_crushing(const ParticleStore& particles, const MaterialTable& materials,
                           std::uint64_t lump_seed) {
    bool any = false;
    for (std::size_t k = 0; k < particles.size(); ++k)
        any = any || materials.material(particles.material[k]).crushing;
    if (!any) return {};
    Rng rng(lump_seed ^ lump_crushing_stream);
    CrushingDraw d;
    d.force.assign(particles.size(), std::numeric_limits<double>::infinity());
    d.remnant_ratio.assign(particles.size(), 1.0);
    for (std::size_t k = 0; k < particles.size(); ++k) {
        const std::optional<ParticleCrushing>& c = materials.material(particles.material[k]).crushing;
        if (!c) continue;
        d.force[k] = c->crushing_force(2.0 * particles.radius[k], rng.uniform());
        d.remnant_ratio[k] = c->remnant_ratio;
    }
    return d;
}

}  // namespace ob
