#pragma once
// ParticleStore: the state of all spheres, one contiguous array per field (structure of arrays).
//
// Storage index i addresses every array; the stable id of the particle at index i is id[i]. Ids are
// assigned at insertion and never change; storage order may be permuted (reorder()) for locality.
#include "core/types.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace ob {

/// Degrees of freedom that the integrator leaves untouched for a particle.
enum DofLock : std::uint8_t {
    dof_free = 0,
    dof_lock_translation = 1,  ///< velocity held at its prescribed value (zero: the particle is clamped)
    dof_lock_rotation = 2,     ///< angular velocity held at its prescribed value
};

struct ParticleInit {
    Vec3 position = Vec3::Zero();          ///< m
    Vec3 velocity = Vec3::Zero();          ///< m/s
    Vec3 angular_velocity = Vec3::Zero();  ///< rad/s
    double radius = 0.0;                   ///< m
    double density = 0.0;                  ///< kg/m^3 (mass = density x sphere volume ...)
    double mass = 0.0;  ///< kg; ... unless a positive mass is given (exact file round trips)
    MaterialIndex material = 0;
    std::uint8_t dof_lock = dof_free;
    std::uint16_t type = 0;  ///< basic-particle type (e.g. size class), used by bond size-pair rules
};

class ParticleStore {
public:
    /// Appends a solid sphere; mass and moment of inertia follow from radius and density.
    ParticleId add(const ParticleInit& init);

    std::size_t size() const { return id.size(); }
    bool empty() const { return id.empty(); }
    void reserve(std::size_t n);

    /// Storage index of a particle id (ids are dense: 0 .. size-1).
    std::size_t index_of(ParticleId id) const { return m_index_of_id[id]; }

    /// Permutes storage so that new index k holds the particle previously at order[k].
    void reorder(std::span<const std::size_t> order);

    /// Rebuilds the id -> index map after the arrays were filled directly (a checkpoint read back).
    /// Throws std::invalid_argument unless every array has size() entries and the ids are a permutation
    /// of 0 .. size-1.
    void reindex();

    // Fields, one array each. Public vectors keep the hot loops simple and contiguous.
    std::vector<ParticleId> id;
    std::vector<Vec3> position;
    std::vector<Vec3> velocity;
    std::vector<Vec3> angular_velocity;
    std::vector<Quat> orientation;
    std::vector<Vec3> force;
    std::vector<Vec3> torque;
    std::vector<double> radius;
    std::vector<double> mass;
    std::vector<double> inertia;  ///< moment of inertia of a solid sphere, 2/5 m r^2 (kg m^2)
    std::vector<double> inv_mass;
    std::vector<double> inv_inertia;
    std::vector<MaterialIndex> material;
    std::vector<std::uint8_t> dof_lock;
    std::vector<std::uint16_t> type;

private:
    std::vector<std::size_t> m_index_of_id;
};

}  // namespace ob
