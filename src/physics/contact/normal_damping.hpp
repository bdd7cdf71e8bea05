#pragma once
// How the Hertz normal damping is mapped from the coefficient of restitution e.
//
// The damped Hertz impact is self-similar: with x = d/d0, s = t v0/d0, d0 = (m* v0^2 / K)^{2/5},
// K = 4/3 E* sqrt(R*), the EDEM damping F_d = 2 sqrt(5/6) beta sqrt(S_n m*) v_n becomes
//     x'' = -(x^{3/2} + sqrt(5) beta x^{1/4} x'),   x(0) = 0, x'(0) = 1,
// so the restitution depends on beta (and on whether the force may turn attractive) only.
//
//   edem          beta = ln e / sqrt(ln^2 e + pi^2) (EDEM); the total normal force may become slightly
//                 attractive before separation and the contact ends at d = 0. Restitution equals e.
//   edem_clipped  the same beta with the total normal force clipped at 0 (EDEM-like "no tension");
//                 the measured restitution is then higher than e (e.g. 0.325 for e = 0.2).
//   no_tension    (default) the normal force is clipped at 0 and beta is solved numerically from the
//                 ODE above so that the restitution equals e exactly (the correction Thornton et al.
//                 2013 made with a polynomial fit). No tension and an exact e, so the sliding impulse
//                 is exactly mu (1 + e) m* v_n.
namespace ob {

enum class NormalDamping { no_tension, edem, edem_clipped };

/// |beta| used by the law for restitution e in (0, 1] under the given convention.
double hertz_damping_ratio(double restitution, NormalDamping convention);

/// Restitution of the self-similar damped Hertz impact for |beta|, integrated with RK4 at
/// `steps` steps per unit nondimensional time (the elastic contact lasts about 3.2 units).
double hertz_restitution(double damping_ratio, bool clip_attractive, double steps_per_unit = 20000.0);

}  // namespace ob
