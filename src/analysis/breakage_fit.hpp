#pragma once
// The JKTech breakage parameters A and b: t10 = A (1 − exp(−b · Ecs)), fitted by least squares with
// 0 <= A <= A_max (100 %: t10 is a percentage) and b > 0; docs/models/breakage_parameters.md.
//
// Units: Ecs in kWh/t and t10 in % (the units in which A, b [t/kWh] and A·b are quoted everywhere;
// 1 kWh/t = 3600 J/kg). t10 is the % passing one tenth of the original size (analysis/psd.hpp, t_n).
//
// Fit: minimise S(A, b) = Σ_i (t10_i − A f_i(b))², f_i = 1 − exp(−b E_i).
//   1. Variable projection: for fixed b the best A is linear, A(b) = clamp(Σ t_i f_i / Σ f_i², 0, A_max)
//      (S is a parabola in A, so clamping gives the constrained optimum); S(b, A(b)) is scanned on a
//      logarithmic grid of b and its minimum refined by golden-section search on ln b. This finds the
//      global constrained optimum without a starting guess.
//   2. Polish: with A inside the bound, Levenberg–Marquardt on (A, b); with A on the bound, Gauss–Newton
//      on b alone (A = A_max fixed).
// Uncertainty (linearised at the optimum): J_i = (∂/∂A, ∂/∂b) of the model = (f_i, A E_i exp(−b E_i)),
//   s² = S / (n − p), Cov = s² (JᵀJ)⁻¹, p = 2 free parameters (p = 1, the b column only, when A sits on
//   its bound: A is then reported without a standard error). A·b by the delta method:
//   Var(A·b) = b² Var A + A² Var b + 2 A b Cov(A, b).
// With three energies there is one degree of freedom: the standard errors are themselves very uncertain
// (a 95 % interval is ±12.7 standard errors with Student's t at 1 dof).
// Pure functions; bad input throws std::invalid_argument, data no sensible curve fits std::domain_error.
#include "analysis/psd.hpp"
#include "analysis/score.hpp"

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace ob {

struct T10Point {
    double ecs = 0.0;  ///< kWh/t, specific comminution energy
    double t10 = 0.0;  ///< %, passing one tenth of the original size
};

/// The model t10 = A (1 − exp(−b·ecs)); A in %, b in t/kWh, ecs in kWh/t.
double t10_model(double A, double b, double ecs);

struct AbFit {
    double A = 0.0;                ///< %
    double b = 0.0;                ///< t/kWh
    double Ab = 0.0;               ///< % t/kWh, the slope of t10 at Ecs = 0
    bool A_at_bound = false;       ///< the unconstrained optimum has A > A_max; A = A_max
    std::optional<double> se_A;    ///< %, standard error (none when A is on its bound)
    double se_b = 0.0;             ///< t/kWh
    double se_Ab = 0.0;            ///< % t/kWh (delta method)
    double correlation_Ab = 0.0;   ///< correlation of the A and b estimates (0 when A is on its bound)
    int dof = 0;                   ///< n − p
    double rss = 0.0;              ///< %², residual sum of squares
    double residual_sd = 0.0;      ///< %, s = sqrt(rss / dof)
    std::vector<double> fitted;    ///< %, A f_i per point
    std::vector<double> residual;  ///< %, t10_i − fitted_i
};

/// Fits A and b to `points` (at least 3 distinct energies > 0, t10 in [0, 100] with one > 0).
AbFit fit_ab(std::span<const T10Point> points, double A_max = 100.0);

/// t10 of every series of `table` (relative to `original_size`, m) at its energy (kWh/t); a series whose
/// curve does not reach original_size / 10 is left out.
std::vector<T10Point> table_t10_points(const PsdTable& table, double original_size);

/// One t10-Ecs response and its fit: `fit` when the points allow one (at least 3 distinct energies and a
/// curve fit_ab accepts), else `note` says why not.
struct BreakageResponse {
    std::vector<T10Point> points;
    std::optional<AbFit> fit;
    std::string note;
};

/// Fits `points` as fit_ab does (A <= 100 %), catching what it refuses into `note`.
BreakageResponse breakage_response(std::vector<T10Point> points);

/// A model's breakage response beside a measured one, both relative to the same original size.
struct BreakageComparison {
    double original_size = 0.0;  ///< m
    BreakageResponse simulated;
    BreakageResponse measured;
};

/// A Psd (analysis/psd.hpp) from series `s` of a size-distribution table (percent as mass basis; the
/// largest fragment is taken as the top sieve, so the curve is 100 % above it).
Psd psd_from_table(const PsdTable& table, std::size_t s);

}  // namespace ob
