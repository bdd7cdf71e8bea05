#pragma once
// What a drop weight lump draws from its seed, apart from its packing: the pose it is laid on the anvil in
// its strength factor and its grains' crushing forces. Each draw has its own stream of the seed, so adding
// one never changes another.
#include "core/types.hpp"
#include "physics/material.hpp"
#include "scenario/envelope.hpp"
#include "state/particle_store.hpp"

#include <cstdint>
#include <vector>

namespace ob {

/// How each lump is laid on the anvil.
enum class LumpPose {
    as_built,  ///< as the builder packed it (every lump the same way up)
    /// one of the envelope's six faces down (uniform), then a uniform turn about the vertical; a polyhedron
    /// envelope: one of its stable facets down (uniform among them), then the turn
    random_face,
    /// a uniformly random orientation, lowest point on the anvil: the hammer meets a corner or an edge and
    /// the anvil carries the lump on one, as an irregular lump is loaded at a few points (it would tip
    /// over under gravity in tens of milliseconds; the impact is over in a few)
    random_3d,
};

/// A lump's pose, drawn from its seed (the specimen seed + the replicate): the face laid on the anvil
/// (0 -z as built, 1 +z, 2 -x, 3 +x, 4 -y, 5 +y; -1 for random_3d), the turn about the vertical (rad) and
/// the rotation that does both (about the origin).
struct LumpPoseDraw {
    int face = 0;
    double turn = 0.0;
    Quat rotation = Quat::Identity();
    int stable_facets = 0;  ///< a polyhedron's stable facets (random_face); 0 otherwise
};
LumpPoseDraw draw_lump_pose(LumpPose pose, std::uint64_t lump_seed);
/// The pose of a lump whose envelope is `envelope` turned by `built` (the specimen's rotation): for a
/// drawn polyhedron, random_face lays one of its stable facets (ConvexPolyhedron::stable_facets, uniform
/// among them; `face` is the facet's index) on the anvil and turns it about the vertical, from the same
/// two draws as the six faces of a prism; any other envelope or pose is draw_lump_pose(pose, lump_seed).
LumpPoseDraw draw_lump_pose(LumpPose pose, std::uint64_t lump_seed, const Envelope& envelope,
                            const Quat& built = Quat::Identity());

/// A lump's strength factor, lognormal with mean 1 and coefficient of variation `cov`, drawn from its seed
/// (1 when cov is 0).
double draw_lump_strength_factor(double cov, std::uint64_t lump_seed);

/// Per particle (storage order) of a lump, from its seed's own stream: the crushing force and remnant
/// ratio (Simulation::set_crushing). A particle of a crushable material gets
/// ParticleCrushing::crushing_force(2 r, u) for one uniform draw u (Weibull strength with its size effect,
/// physics/particle_crushing.hpp) and the material's remnant ratio; any other +inf and 1 (and no draw).
/// Both empty when no particle's material is crushable.
struct CrushingDraw {
    std::vector<double> force;
    std::vector<double> remnant_ratio;
};
CrushingDraw draw_crushing(const ParticleStore& particles, const MaterialTable& materials,
                           std::uint64_t lump_seed);

}  // namespace ob
