#pragma once
// The bonded network's highest natural frequency: the spectral bond criterion (time.bond_step =
// "spectral"; docs/models/parallel_bond.md, "Time step").
//
// Linearised about the present configuration, an intact parallel bond between spheres i and j stores
//   E = 1/2 delta . D delta + 1/2 theta . G theta,
//   delta = (u_i + t_i x l_i) - (u_j + t_j x l_j)    the contact point's relative displacement,
//   theta = t_i - t_j                                  the relative rotation,
//   D = S_n A n n^T + S_t A (1 - n n^T),   G = S_t J n n^T + S_n I (1 - n n^T),
// with u, t each sphere's displacement and rotation, n and the levers l as in bond_motion
// (parallel_bond.hpp): exactly the first step of the incremental law from a bond at rest. The network's
// stiffness K sums these 12 x 12 blocks over the spheres' six degrees of freedom. Velocity Verlet on M q'' =
// -K q is stable for
//   dt < 2 / omega_max,   omega_max^2 = the largest eigenvalue of M^-1/2 K M^-1/2.
// Gershgorin's row bound (time_step.hpp) replaces omega_max^2 by a row sum: where a small sphere is bonded
// to heavy neighbours, which hardly move, that sum counts every bond twice. Lanczos' recurrence (no
// reorthogonalisation: only the extreme Ritz value is wanted, and its convergence is what ends the loss of
// orthogonality) gives omega_max^2 from below; the returned value adds the Ritz pair's residual, which
// bounds the distance to the eigenvalue it converges to.
//
// As bonds break omega_max can only fall (removing a bond subtracts a positive semi-definite block, and by
// Weyl's inequality no eigenvalue rises), so the value at set-up bounds the network for the whole run as long
// as the geometry stays close to the set-up one (bond strains below 1e-2 change the levers by as much).
// Locked degrees of freedom are treated as free: constraining a system lowers its eigenvalues (Cauchy's
// interlacing), so the bound holds.
#include <cstddef>
#include <vector>

namespace ob {

class ParticleStore;
class BondStore;

/// y = K q over the intact bonds, K the linearised bond stiffness above. q and y hold six values per
/// sphere in storage order: the displacement (m) then the rotation (rad); y the force (N) then the torque
/// (N m) that the displacement needs (the bonds push back with -y). y is resized and overwritten.
void bond_stiffness_times(const ParticleStore& particles, const BondStore& bonds,
                          const std::vector<double>& q, std::vector<double>& y);

struct BondSpectrumSettings {
    int max_iterations = 300;         ///< Lanczos steps at most
    double relative_residual = 1e-6;  ///< converged when the top Ritz pair's residual is below this x value
};

struct BondSpectrum {
    double omega_max_squared = 0.0;  ///< rad^2/s^2, the top Ritz value plus its residual; 0 without bonds
    double ritz_value = 0.0;         ///< rad^2/s^2, the top Ritz value (a lower bound)
    int iterations = 0;
    bool converged = false;  ///< the residual met the tolerance (else the value is the looser bound)
    /// The critical step 2 / omega_max (s); infinite without bonds.
    double critical_step() const;
};

/// The largest eigenvalue of M^-1/2 K M^-1/2 over the intact bonds. Deterministic (a fixed start vector,
/// one thread): the same value on any thread count.
BondSpectrum bond_network_spectrum(const ParticleStore& particles, const BondStore& bonds,
                                   const BondSpectrumSettings& settings = {});

}  // namespace ob
