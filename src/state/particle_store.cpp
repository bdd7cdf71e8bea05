#include "state/particle_store.hpp"

#include <stdexcept>

namespace ob {

ParticleId ParticleStore::add(const ParticleInit& init) {
    const auto new_id = static_cast<ParticleId>(id.size());
    const double r = init.radius;
    const double m = init.mass > 0.0 ? init.mass : init.density * 4.0 / 3.0 * pi * r * r * r;
    const double inertia_value = 0.4 * m * r * r;
    id.push_back(new_id);
    position.push_back(init.position);
    velocity.push_back(init.velocity);
    angular_velocity.push_back(init.angular_velocity);
    orientation.push_back(Quat::Identity());
    force.push_back(Vec3::Zero());
    torque.push_back(Vec3::Zero());
    radius.push_back(r);
    mass.push_back(m);
    inertia.push_back(inertia_value);
    inv_mass.push_back(m > 0.0 ? 1.0 / m : 0.0);
    inv_inertia.push_back(inertia_value > 0.0 ? 1.0 / inertia_value : 0.0);
    material.push_back(init.material);
    dof_lock.push_back(init.dof_lock);
    type.push_back(init.type);
    m_index_of_id.push_back(id.size() - 1);
    return new_id;
}

void ParticleStore::reserve(std::size_t n) {
    id.reserve(n);
    position.reserve(n);
    velocity.reserve(n);
    angular_velocity.reserve(n);
    orientation.reserve(n);
    force.reserve(n);
    torque.reserve(n);
    radius.reserve(n);
    mass.reserve(n);
    inertia.reserve(n);
    inv_mass.reserve(n);
    inv_inertia.reserve(n);
    material.reserve(n);
    dof_lock.reserve(n);
    type.reserve(n);
    m_index_of_id.reserve(n);
}

namespace {
template <class T>
void permute(std::vector<T>& v, std::span<const std::size_t> order) {
    std::vector<T> out;
    out.reserve(v.size());
    for (std::size_t k : order) out.push_back(v[k]);
    v.swap(out);
}
}  // namespace

void ParticleStore::reorder(std::span<const std::size_t> order) {
    if (order.size() != size()) throw std::logic_error("ParticleStore::reorder: wrong permutation size");
    permute(id, order);
    permute(position, order);
    permute(velocity, order);
    permute(angular_velocity, order);
    permute(orientation, order);
    permute(force, order);
    permute(torque, order);
    permute(radius, order);
    permute(mass, order);
    permute(inertia, order);
    permute(inv_mass, order);
    permute(inv_inertia, order);
    permute(material, order);
    permute(dof_lock, order);
    permute(type, order);
    for (std::size_t k = 0; k < id.size(); ++k) m_index_of_id[id[k]] = k;
}

void ParticleStore::reindex() {
    const std::size_t n = id.size();
    const bool sizes = position.size() == n && velocity.size() == n && angular_velocity.size() == n &&
                       orientation.size() == n && force.size() == n && torque.size() == n &&
                       radius.size() == n && mass.size() == n && inertia.size() == n &&
                       inv_mass.size() == n && inv_inertia.size() == n && material.size() == n &&
                       dof_lock.size() == n && type.size() == n;
    if (!sizes) throw std::invalid_argument("particle store: arrays of different lengths");
    m_index_of_id.assign(n, n);
    for (std::size_t k = 0; k < n; ++k) {
        if (id[k] >= n || m_index_of_id[id[k]] != n)
            throw std::invalid_argument("particle store: the ids are not a permutation of 0 .. n-1");
        m_index_of_id[id[k]] = k;
    }
}

}  // namespace ob
