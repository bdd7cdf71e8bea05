#include "analysis/breakage_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace ob {

namespace {

/// f = 1 − exp(−b E), accurate for small b E.
double saturation(double b, double e) { return -std::expm1(-b * e); }

struct Projected {
    double A = 0.0;       ///< clamped
    double A_free = 0.0;  ///< unclamped linear optimum
    double rss = 0.0;
};

/// The best A for fixed b and the resulting residual sum of squares (variable projection).
Projected project(std::span<const T10Point> p, double b, double A_max) {
    double tf = 0.0, ff = 0.0;
    for (const T10Point& q : p) {
        const double f = saturation(b, q.ecs);
        tf += q.t10 * f;
        ff += f * f;
    }
    Projected r;
    r.A_free = ff > 0.0 ? tf / ff : 0.0;
    r.A = std::clamp(r.A_free, 0.0, A_max);
    for (const T10Point& q : p) {
        const double e = q.t10 - r.A * saturation(b, q.ecs);
        r.rss += e * e;
    }
    return r;
}

double rss_of(std::span<const T10Point> p, double A, double b) {
    double s = 0.0;
    for (const T10Point& q : p) {
        const double e = q.t10 - t10_model(A, b, q.ecs);
        s += e * e;
    }
    return s;
}

/// Levenberg–Marquardt on (A, b) from a start inside the bound; returns false if it left the region
/// A <= A_max, b > 0 (the caller keeps the projected optimum then).
bool levenberg_marquardt(std::span<const T10Point> p, double A_max, double& A, double& b) {
    double lambda = 1e-3;
    double rss = rss_of(p, A, b);
    for (int it = 0; it < 200; ++it) {
        double jaa = 0.0, jab = 0.0, jbb = 0.0, ga = 0.0, gb = 0.0;
        for (const T10Point& q : p) {
            const double f = saturation(b, q.ecs);
            const double da = f, db = A * q.ecs * std::exp(-b * q.ecs);
            const double r = q.t10 - A * f;
            jaa += da * da;
            jab += da * db;
            jbb += db * db;
            ga += da * r;
            gb += db * r;
        }
        bool stepped = false;
        for (int tries = 0; tries < 60 && !stepped; ++tries) {
            const double maa = jaa * (1.0 + lambda), mbb = jbb * (1.0 + lambda);
            const double det = maa * mbb - jab * jab;
            if (!(det > 0.0)) {
                lambda *= 10.0;
                continue;
            }
            const double dA = (mbb * ga - jab * gb) / det;
            const double dB = (maa * gb - jab * ga) / det;
            const double A1 = A + dA, b1 = b + dB;
            const double rss1 = b1 > 0.0 ? rss_of(p, A1, b1) : std::numeric_limits<double>::infinity();
            if (rss1 <= rss) {
                const bool converged = std::abs(dA) <= 1e-15 * std::abs(A1) + 1e-300 &&
                                       std::abs(dB) <= 1e-15 * std::abs(b1) + 1e-300;
                A = A1;
                b = b1;
                rss = rss1;
                lambda = std::max(lambda / 10.0, 1e-12);
                stepped = true;
                if (converged) return A <= A_max;
            } else {
                lambda *= 10.0;
            }
        }
        if (!stepped) break;  // no step reduces S: at the optimum to rounding
    }
    return A <= A_max && b > 0.0;
}

/// Gauss–Newton on b with A fixed (A on its bound).
void gauss_newton_b(std::span<const T10Point> p, double A, double& b) {
    double rss = rss_of(p, A, b);
    for (int it = 0; it < 100; ++it) {
        double jbb = 0.0, gb = 0.0;
        for (const T10Point& q : p) {
            const double db = A * q.ecs * std::exp(-b * q.ecs);
            jbb += db * db;
            gb += db * (q.t10 - t10_model(A, b, q.ecs));
        }
        if (!(jbb > 0.0)) return;
        double step = gb / jbb;
        bool improved = false;
        for (int h = 0; h < 40 && !improved; ++h, step *= 0.5) {
            const double b1 = b + step;
            if (!(b1 > 0.0)) continue;
            const double rss1 = rss_of(p, A, b1);
            if (rss1 <= rss) {
                const bool converged = std::abs(step) <= 1e-15 * b1;
                b = b1;
                rss = rss1;
                improved = true;
                if (converged) return;
            }
        }
        if (!improved) return;
    }
}

/// Checks every point (ecs > 0, t10 in [0, 100] %), at least 3 distinct energies and some t10 > 0;
/// returns the smallest and the largest energy.
std::pair<double, double> check_points(std::span<const T10Point> points) {
    std::vector<double> energies;
    double e_min = std::numeric_limits<double>::infinity(), e_max = 0.0, t_max = 0.0;
    for (const T10Point& q : points) {
        if (!std::isfinite(q.ecs) || !(q.ecs > 0.0))
            throw std::invalid_argument("fit_ab: every specific energy must be a positive number (kWh/t)");
        if (!std::isfinite(q.t10) || q.t10 < 0.0 || q.t10 > 100.0)
            throw std::invalid_argument("fit_ab: every t10 must be in [0, 100] %");
        bool seen = false;
        for (const double e : energies) seen = seen || std::abs(e - q.ecs) <= 1e-12 * std::max(e, q.ecs);
        if (!seen) energies.push_back(q.ecs);
        e_min = std::min(e_min, q.ecs);
        e_max = std::max(e_max, q.ecs);
        t_max = std::max(t_max, q.t10);
    }
    if (energies.size() < 3)
        throw std::invalid_argument("fit_ab: needs t10 at 3 or more distinct energies, got " +
                                    std::to_string(energies.size()));
    if (!(t_max > 0.0)) throw std::invalid_argument("fit_ab: every t10 is 0; there is nothing to fit");
    return {e_min, e_max};
}

/// Global search over b by variable projection: b·E from 1e-6 (at the largest energy) to 1e3 (at the
/// smallest), 60 points per decade, then golden section on ln b around the best grid point.
double search_b(std::span<const T10Point> points, double A_max, double e_min, double e_max) {
    const double u_lo = std::log(1e-6 / e_max), u_hi = std::log(1e3 / e_min);
    const int grid = static_cast<int>(std::ceil((u_hi - u_lo) / std::log(10.0) * 60.0));
    int best = 0;
    double best_rss = std::numeric_limits<double>::infinity();
    for (int j = 0; j <= grid; ++j) {
        const double u = u_lo + (u_hi - u_lo) * j / grid;
        const double s = project(points, std::exp(u), A_max).rss;
        if (s < best_rss) {
            best_rss = s;
            best = j;
        }
    }
    if (best == 0 || best == grid)
        throw std::domain_error(best == grid
                                    ? "fit_ab: the best fit has b -> infinity (t10 does not grow with energy)"
                                    : "fit_ab: the best fit has b -> 0 (t10 grows faster than linearly in "
                                      "energy, or A would exceed its bound)");
    auto g = [&](double u) { return project(points, std::exp(u), A_max).rss; };
    double a = u_lo + (u_hi - u_lo) * (best - 1) / grid, c = u_lo + (u_hi - u_lo) * (best + 1) / grid;
    const double phi = (std::sqrt(5.0) - 1.0) / 2.0;
    double x1 = c - phi * (c - a), x2 = a + phi * (c - a), g1 = g(x1), g2 = g(x2);
    for (int it = 0; it < 200 && c - a > 1e-13; ++it) {
        if (g1 <= g2) {
            c = x2;
            x2 = x1;
            g2 = g1;
            x1 = c - phi * (c - a);
            g1 = g(x1);
        } else {
            a = x1;
            x1 = x2;
            g1 = g2;
            x2 = a + phi * (c - a);
            g2 = g(x2);
        }
    }
    return std::exp(0.5 * (a + c));
}

/// Residuals, standard errors and the A-b correlation of the fit (A, b) from the linearised covariance
/// (A fixed when on its bound; A·b by the delta method otherwise).
void fill_statistics(std::span<const T10Point> points, double A, double b, AbFit& fit) {
    fit.A = A;
    fit.b = b;
    fit.Ab = A * b;
    double jaa = 0.0, jab = 0.0, jbb = 0.0;
    for (const T10Point& q : points) {
        const double f = saturation(b, q.ecs), db = A * q.ecs * std::exp(-b * q.ecs);
        jaa += f * f;
        jab += f * db;
        jbb += db * db;
        fit.fitted.push_back(A * f);
        fit.residual.push_back(q.t10 - A * f);
        fit.rss += fit.residual.back() * fit.residual.back();
    }
    const int n = static_cast<int>(points.size());
    const int p = fit.A_at_bound ? 1 : 2;
    fit.dof = n - p;
    const double s2 = fit.dof > 0 ? fit.rss / fit.dof : 0.0;
    fit.residual_sd = std::sqrt(s2);
    if (fit.A_at_bound) {
        const double var_b = s2 / jbb;
        fit.se_b = std::sqrt(var_b);
        fit.se_Ab = A * fit.se_b;
    } else {
        const double det = jaa * jbb - jab * jab;
        if (!(det > 0.0)) throw std::domain_error("fit_ab: A and b are not identifiable from these points");
        const double var_A = s2 * jbb / det, var_b = s2 * jaa / det, cov = -s2 * jab / det;
        fit.se_A = std::sqrt(var_A);
        fit.se_b = std::sqrt(var_b);
        const double var_Ab = b * b * var_A + A * A * var_b + 2.0 * A * b * cov;
        fit.se_Ab = std::sqrt(std::max(var_Ab, 0.0));
        fit.correlation_Ab = var_A > 0.0 && var_b > 0.0 ? cov / std::sqrt(var_A * var_b) : 0.0;
    }
}

}  // namespace

double t10_model(double A, double b, double ecs) { return A * saturation(b, ecs); }

AbFit fit_ab(std::span<const T10Point> points, double A_max) {
    if (!(A_max > 0.0) || !std::isfinite(A_max)) throw std::invalid_argument("fit_ab: A_max must be > 0");
    const auto [e_min, e_max] = check_points(points);

    // 1. Global search over b, A projected.
    double b = search_b(points, A_max, e_min, e_max);
    const Projected pr = project(points, b, A_max);

    // 2. Polish.
    AbFit fit;
    fit.A_at_bound = pr.A_free >= A_max;
    double A = pr.A;
    if (!fit.A_at_bound) {
        double A1 = A, b1 = b;
        if (levenberg_marquardt(points, A_max, A1, b1) && rss_of(points, A1, b1) <= rss_of(points, A, b)) {
            A = A1;
            b = b1;
        }
    } else {
        gauss_newton_b(points, A, b);
    }
    if (!(A > 0.0)) throw std::domain_error("fit_ab: the best fit has A = 0");

    // 3. Residuals and the linearised covariance.
    fill_statistics(points, A, b, fit);
    return fit;
}

Psd psd_from_table(const PsdTable& table, std::size_t s) {
    if (s >= table.series.size()) throw std::invalid_argument("psd_from_table: no such series");
    const PsdSeries& series = table.series[s];
    const std::size_t m = table.aperture.size();
    if (m == 0 || series.retained_pct.size() != m + 1)
        throw std::invalid_argument("psd_from_table: one percentage per sieve and the pan is needed");
    Psd psd;
    psd.aperture = table.aperture;
    psd.retained_pct = series.retained_pct;
    psd.retained_mass = series.retained_mass.empty() ? series.retained_pct : series.retained_mass;
    for (const double x : psd.retained_mass) psd.total_mass += x;
    // Passing each sieve: the percentages of the finer classes, renormalised so the table sums to 100.
    double pct_total = 0.0;
    for (const double x : series.retained_pct) pct_total += x;
    psd.passing_pct.assign(m, 0.0);
    double finer = series.retained_pct[m];
    for (std::size_t k = m; k-- > 0;) {
        psd.passing_pct[k] = 100.0 * finer / pct_total;
        finer += series.retained_pct[k];
    }
    psd.largest_size = table.aperture.front();
    return psd;
}

std::vector<T10Point> table_t10_points(const PsdTable& table, double original_size) {
    std::vector<T10Point> out;
    for (std::size_t s = 0; s < table.series.size(); ++s)
        if (const std::optional<double> t10 = t_n(psd_from_table(table, s), original_size, 10.0))
            out.push_back({table.series[s].energy / joule_per_kg_per_kwh_per_t, *t10});
    return out;
}

BreakageResponse breakage_response(std::vector<T10Point> points) {
    BreakageResponse r;
    r.points = std::move(points);
    std::vector<double> energies;
    for (const T10Point& p : r.points)
        if (std::find(energies.begin(), energies.end(), p.ecs) == energies.end()) energies.push_back(p.ecs);
    if (energies.size() < 3) {
        r.note = "needs t10 at >= 3 energies, has " + std::to_string(energies.size());
        return r;
    }
    try {
        r.fit = fit_ab(r.points);
    } catch (const std::exception& e) {
        r.note = std::string("no fit: ") + e.what();
    }
    return r;
}

}  // namespace ob
