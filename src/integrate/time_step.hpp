#pragma once
// Stable time-step criteria (verification.md §5).
//
//   Rayleigh:   T_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766)      (smallest particle governs)
//   Hertz:      t_c = 2.87 (m*^2 / (R* E*^2 v))^{1/5} at the highest expected impact speed v
//   Bond/spring (Gershgorin): min_i sqrt(2 m_i / sum_j K_ij), and the rotational analogue
// The stable step is  safety * min(rayleigh_fraction * T_R, t_c / steps_per_contact, bond criteria).
// Rayleigh and the Hertz t_c are Hertz-Mindlin's; which contact criterion a contact law takes (the linear
// spring's t_c = pi sqrt(m*/k_n), no Rayleigh) is chosen per law in engine/stable_step.hpp.
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace ob {

double rayleigh_time_step(double radius, double density, double shear_modulus, double poisson_ratio);
double hertz_contact_duration(double effective_mass, double effective_radius, double effective_youngs,
                              double impact_speed);

/// How the bonds' limit on the step is found: Gershgorin's row sums per sphere (an estimate), or the bonded
/// network's highest frequency (integrate/bond_spectrum.hpp), that of the linearised network, usually the
/// longer step.
enum class BondStepMethod { gershgorin, spectral };

struct TimeStepSettings {
    double safety_factor = 0.8;       ///< applied to the smallest criterion
    double rayleigh_fraction = 0.2;   ///< fraction of T_R allowed (EDEM: 0.1-0.4)
    double steps_per_contact = 50.0;  ///< resolution of the fastest Hertz contact
    double max_impact_speed = 0.0;    ///< m/s; 0 = derive from the scenario
    BondStepMethod bond_step = BondStepMethod::gershgorin;
};

struct TimeStepCriterion {
    std::string name;
    double value = std::numeric_limits<double>::infinity();  ///< s (already divided / scaled)
    std::string detail;
};

struct TimeStepReport {
    std::vector<TimeStepCriterion> criteria;  ///< each limit on dt, before the safety factor
    double safety_factor = 1.0;
    double stable = std::numeric_limits<double>::infinity();  ///< safety * min(criteria)
    std::string governing;                                    ///< name of the smallest criterion
    /// The spectral bond criterion's omega_max^2 (rad^2/s^2), divided by f(zeta)^2 when the bonds are damped,
    /// so that its critical step is 2 / sqrt(value); 0 with Gershgorin's.
    double bond_omega_squared = 0.0;
};

class ParticleStore;
class BondStore;

/// Gershgorin bounds of the bonded network (verification.md §5), over intact bonds:
///   translational  min_i sqrt(2 m_i / sum_b max(S_n, S_t) A) f(zeta_i)
///   rotational     min_i sqrt(2 I_i / sum_b [max(S_n I_b, S_t J_b) + S_t A r_i^2]) f(zeta_i),  r_i = lever
/// With viscous bond damping (coefficients c summed the same way, C_i) the explicit damped step is stable
/// up to (2 / w)(sqrt(1 + zeta^2) - zeta) for a mode of frequency w and damping ratio zeta; per particle
/// w_i = sqrt(2 K_i / m_i) and zeta_i = C_i / sqrt(2 K_i m_i), so f(zeta) = sqrt(1 + zeta^2) - zeta (exact
/// for a pair; 1 without damping). Infinite when no particle has a bond.
struct BondStepLimits {
    double translational = std::numeric_limits<double>::infinity();
    double rotational = std::numeric_limits<double>::infinity();
};
BondStepLimits bond_time_step_limits(const ParticleStore& particles, const BondStore& bonds);
/// Per particle (by storage index): the stiffness sums of the Gershgorin rows (N/m, N m/rad) and the
/// viscous coefficients summed the same way (N s/m, N m s/rad; zero without damping).
struct GershgorinSums {
    std::vector<double> k_trans, k_rot, c_trans, c_rot;
    explicit GershgorinSums(std::size_t n) : k_trans(n, 0.0), k_rot(n, 0.0), c_trans(n, 0.0), c_rot(n, 0.0) {}
};
/// Adds each intact bond's stiffness to its two particles' sums: max(k_n, k_t) A-weighted to k_trans, the
/// larger moment stiffness plus k_t times the lever (radius + half the gap) squared to k_rot; a damped bond
/// adds its coefficients 2 beta_b sqrt(m* k) (I* for the moments) in the same way to c_trans and c_rot.
void add_bond_stiffness(const ParticleStore& particles, const BondStore& bonds, GershgorinSums& sums);
/// min_i sqrt(2 m_i / k_trans_i) f(zeta_i) and min_i sqrt(2 I_i / k_rot_i) f(zeta_i) over the particles with
/// a non-zero sum (f as above).
BondStepLimits gershgorin_step_limits(const ParticleStore& particles, const GershgorinSums& sums);
/// The largest damping ratio zeta_i = C_i / sqrt(2 K_i m_i) over the rows (translational and rotational) of
/// the sums; 0 without damping.
double largest_damping_ratio(const ParticleStore& particles, const GershgorinSums& sums);
/// sqrt(1 + zeta^2) - zeta: the damped explicit step's fraction of the undamped one at damping ratio zeta.
double damped_step_factor(double zeta);
/// Adds the bond criteria to a report (no-op without intact bonds): Gershgorin's translational and
/// rotational ones, or the spectral one ("bond_spectral", 2 / omega_max, times f(zeta) with damped bonds,
/// zeta the largest bond damping ratio or row zeta, integrate/bond_spectrum.hpp), which also sets
/// report.bond_omega_squared.
void add_bond_criteria(TimeStepReport& report, const ParticleStore& particles, const BondStore& bonds,
                       BondStepMethod method = BondStepMethod::gershgorin);

/// The step a run uses: the requested one if given (refused with std::domain_error when above the
/// stable step, unless forced), else the stable one.
double choose_time_step(std::optional<double> requested, bool force, const TimeStepReport& report);

/// Fills `stable` and `governing` from the criteria.
void finalise(TimeStepReport& r);

}  // namespace ob
