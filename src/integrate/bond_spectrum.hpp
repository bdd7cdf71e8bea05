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
// Gershgorin's row sums of time_step.hpp estimate omega_max^2 per sphere: where a small sphere is bonded to
// heavy neighbours, which hardly move, they count every bond twice; they also leave out the coupling of a
// sphere's translation and rotation through the shear spring at its lever, so they are not a bound.
// Lanczos' recurrence (no reorthogonalisation: only the extreme Ritz value is wanted; orthogonality is lost
// once a Ritz value has converged, and the copies it then makes are of converged values) gives omega_max^2
// from below; the value returned adds the top Ritz pair's residual, which bounds its distance to an
// eigenvalue. It is capped by a rigorous bound, the largest absolute row sum of M^-1/2 K M^-1/2 summed
// bond by bond, which is also the value when Lanczos has not converged.
//
// As bonds break omega_max can only fall (removing a bond subtracts a positive semi-definite block, and by
// Weyl's inequality no eigenvalue rises), so the value at set-up bounds the network for the whole run as long
// as the geometry stays close to the set-up one: the bond strains, below 1e-2 before a bond breaks, move the
// levers and normals by as much, and a loaded bond's geometric stiffness, of order F / L, is that strain
// times S A. Locked degrees of freedom are treated as free: constraining a system lowers its eigenvalues
// (Cauchy's interlacing), so the bound holds.
//
// Damped bonds (c = 2 beta sqrt(m* k) per component, parallel_bond.hpp) give each component's two-body
// mode the damping ratio beta; a network mode mixes them. The criterion takes the larger of the largest beta
// and the most damped Gershgorin row's zeta (time_step.hpp) for the top mode: an estimate, as the rows are.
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

/// The largest absolute row sum of M^-1/2 K M^-1/2, each bond's 12 x 12 block's rows summed into its
/// spheres' rows (rad^2/s^2): a rigorous upper bound on omega_max^2 (Gershgorin's theorem), looser than
/// Lanczos' value; 0 without bonds.
double bond_row_bound(const ParticleStore& particles, const BondStore& bonds);

struct BondSpectrumSettings {
    int max_iterations = 300;         ///< Lanczos steps at most
    double relative_residual = 1e-6;  ///< converged when the top Ritz pair's residual is below this x value
};

struct BondSpectrum {
    /// rad^2/s^2: the top Ritz value plus its residual, capped by row_bound (row_bound itself when Lanczos
    /// did not converge); 0 without bonds
    double omega_max_squared = 0.0;
    double ritz_value = 0.0;  ///< rad^2/s^2, the top Ritz value (a lower bound)
    double row_bound = 0.0;   ///< rad^2/s^2, bond_row_bound()
    int iterations = 0;
    bool converged = false;  ///< the residual met the tolerance
    /// The critical step 2 / omega_max (s); infinite without bonds.
    double critical_step() const;
};

/// The largest eigenvalue of M^-1/2 K M^-1/2 over the intact bonds. Deterministic (a fixed start vector,
/// one thread): the same value on any thread count. Throws NumericalError when the stiffness is not finite.
BondSpectrum bond_network_spectrum(const ParticleStore& particles, const BondStore& bonds,
                                   const BondSpectrumSettings& settings = {});

}  // namespace ob
