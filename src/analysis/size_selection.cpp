#include "analysis/size_selection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <tuple>

namespace ob {

namespace {

using Micron = std::int64_t;

/// Sizes are compared as integers of 1 µm, so "error < tolerance" and ties are exact.
Micron to_um(double metres) { return static_cast<Micron>(std::llround(metres * 1e6)); }
double to_m(Micron um) { return static_cast<double>(um) * 1e-6; }

/// The most subsets select_sizes will try (a guard against grids that would run for hours).
constexpr double max_subsets = 2e6;

struct DpResult {
    Micron sum = 0;
    std::vector<int> k;
};

/// The reachable sum s in [lo, hi] (µm) nearest `target`, then with the fewest particles, then the
/// smaller sum; k >= 1 for every diameter when `every`, else k >= 0. Unbounded min-count knapsack over
/// multiples of g = gcd(d).
std::optional<DpResult> nearest_sum(std::span<const Micron> d, Micron target, Micron lo, Micron hi,
                                    bool every) {
    const std::size_t n = d.size();
    Micron base = 0;
    if (every)
        for (const Micron x : d) base += x;
    if (hi < base || hi < lo) return std::nullopt;
    Micron g = 0;
    for (const Micron x : d) g = std::gcd(g, x);
    const std::size_t states = static_cast<std::size_t>((hi - base) / g) + 1;
    constexpr int unreachable = std::numeric_limits<int>::max();
    std::vector<int> count(states, unreachable);
    std::vector<int> last(states, -1);  // the diameter added last on the way to this state
    count[0] = 0;
    for (std::size_t j = 1; j < states; ++j)
        for (std::size_t i = n; i-- > 0;) {  // larger diameters first; strict < keeps the first found
            const std::size_t e = static_cast<std::size_t>(d[i] / g);
            if (j < e || count[j - e] == unreachable) continue;
            if (count[j - e] + 1 < count[j]) {
                count[j] = count[j - e] + 1;
                last[j] = static_cast<int>(i);
            }
        }
    std::optional<std::size_t> best;
    Micron best_err = 0;
    for (std::size_t j = 0; j < states; ++j) {
        const Micron s = base + static_cast<Micron>(j) * g;
        if (s < lo || count[j] == unreachable) continue;
        const Micron err = s > target ? s - target : target - s;
        if (!best || err < best_err || (err == best_err && count[j] < count[*best])) {
            best = j;
            best_err = err;
        }
    }
    if (!best) return std::nullopt;
    DpResult r;
    r.sum = base + static_cast<Micron>(*best) * g;
    r.k.assign(n, every ? 1 : 0);
    for (std::size_t j = *best; j > 0;) {
        const std::size_t i = static_cast<std::size_t>(last[j]);
        ++r.k[i];
        j -= static_cast<std::size_t>(d[i] / g);
    }
    return r;
}

std::vector<Micron> diameters_um(std::span<const double> diameters) {
    std::vector<Micron> d;
    for (const double x : diameters) {
        if (!std::isfinite(x) || to_um(x) <= 0)
            throw std::invalid_argument("size selection: basic diameters must be finite and at least 1 um");
        d.push_back(to_um(x));
    }
    if (d.empty()) throw std::invalid_argument("size selection: no basic diameters");
    return d;
}

SieveCombination combination(double sieve, const DpResult& r) {
    SieveCombination c;
    c.sieve = sieve;
    c.k = r.k;
    c.sum = to_m(r.sum);
    c.error = to_m(r.sum - to_um(sieve));
    c.particles = std::accumulate(r.k.begin(), r.k.end(), 0);
    return c;
}

void check_sieve(double sieve) {
    if (!std::isfinite(sieve) || to_um(sieve) <= 0)
        throw std::invalid_argument("size selection: sieve sizes must be finite and at least 1 um");
}

Micron tolerance_um(double tolerance) {
    if (!std::isfinite(tolerance) || to_um(tolerance) <= 0)
        throw std::invalid_argument("size selection: the tolerance must be finite and at least 1 um");
    return to_um(tolerance);
}

}  // namespace

std::vector<double> diameter_grid(double first, double last, double step, double below) {
    if (!std::isfinite(first) || !std::isfinite(last) || !std::isfinite(step) || !(step > 0.0) ||
        !(first > 0.0) || last < first)
        throw std::invalid_argument("diameter grid: needs 0 < first <= last and step > 0");
    const double n = std::floor((last - first) / step + 1e-9);
    if (n > 1e6) throw std::invalid_argument("diameter grid: more than a million points");
    std::vector<double> out;
    for (int j = 0; j <= static_cast<int>(n); ++j) {
        // Snap to 1 µm so 0.1 + 2·0.1 is 0.3 mm exactly as the user wrote it.
        const double d = to_m(to_um(first + j * step));
        if (to_um(d) < to_um(below)) out.push_back(d);
    }
    return out;
}

std::vector<double> sieves_above(std::span<const double> sieves, double cut) {
    std::vector<double> out;
    for (const double s : sieves)
        if (to_um(s) > to_um(cut)) out.push_back(s);
    std::sort(out.begin(), out.end(), std::greater<>());
    return out;
}

std::optional<SieveCombination> best_combination(std::span<const double> diameters, double sieve,
                                                 double tolerance, bool every_size_in_every_sieve) {
    check_sieve(sieve);
    const std::vector<Micron> d = diameters_um(diameters);
    const Micron t = tolerance_um(tolerance), D = to_um(sieve);
    // |s − D| < τ over integers of 1 µm: D − τ < s < D + τ.
    const auto r = nearest_sum(d, D, std::max<Micron>(D - t + 1, 0), D + t - 1, every_size_in_every_sieve);
    if (!r) return std::nullopt;
    return combination(sieve, *r);
}

double closest_approach(std::span<const double> diameters, double sieve, bool every_size_in_every_sieve) {
    check_sieve(sieve);
    const std::vector<Micron> d = diameters_um(diameters);
    const Micron D = to_um(sieve);
    Micron base = 0;
    if (every_size_in_every_sieve)
        for (const Micron x : d) base += x;
    // Beyond max(2D, base) a sum only moves further away, so the search is complete.
    const auto r = nearest_sum(d, D, 0, std::max(2 * D, base), every_size_in_every_sieve);
    return to_m(std::llabs(r->sum - D));
}

KMatrixCheck check_k_matrix(std::span<const double> diameters, std::span<const double> sieves,
                            const std::vector<std::vector<int>>& k, double tolerance,
                            bool every_size_in_every_sieve) {
    const std::vector<Micron> d = diameters_um(diameters);
    const Micron t = tolerance_um(tolerance);
    if (k.size() != sieves.size())
        throw std::invalid_argument("check_k_matrix: one row of k per sieve is needed");
    KMatrixCheck out;
    out.valid = true;
    for (std::size_t m = 0; m < sieves.size(); ++m) {
        check_sieve(sieves[m]);
        if (k[m].size() != d.size())
            throw std::invalid_argument("check_k_matrix: one column of k per diameter is needed");
        DpResult r;
        r.k = k[m];
        for (std::size_t i = 0; i < d.size(); ++i) {
            if (k[m][i] < (every_size_in_every_sieve ? 1 : 0)) out.valid = false;
            r.sum += static_cast<Micron>(k[m][i]) * d[i];
        }
        if (std::llabs(r.sum - to_um(sieves[m])) >= t) out.valid = false;
        out.rows.push_back(combination(sieves[m], r));
    }
    return out;
}

double specimen_particle_count(std::span<const double> diameters, double volume, double fill_fraction) {
    if (diameters.empty()) throw std::invalid_argument("specimen_particle_count: no diameters");
    if (!(volume > 0.0) || !(fill_fraction > 0.0) || !(fill_fraction <= 1.0))
        throw std::invalid_argument("specimen_particle_count: needs volume > 0 and 0 < fill fraction <= 1");
    const double share = fill_fraction * volume / static_cast<double>(diameters.size());
    double n = 0.0;
    for (const double d : diameters) {
        if (!(d > 0.0)) throw std::invalid_argument("specimen_particle_count: diameters must be > 0");
        n += share / (std::numbers::pi * d * d * d / 6.0);
    }
    return n;
}

namespace {

/// Checks the sieves, the tolerance and the set sizes; returns the smallest sieve (µm).
Micron check_spec(const SizeSelectionSpec& spec) {
    if (spec.sieves.empty()) throw std::invalid_argument("size selection: no sieves");
    if (spec.candidates.empty()) throw std::invalid_argument("size selection: no candidate diameters");
    if (spec.min_sizes == 0 || spec.min_sizes > spec.max_sizes)
        throw std::invalid_argument("size selection: needs 1 <= min_sizes <= max_sizes");
    tolerance_um(spec.tolerance);  // validates
    Micron smallest_sieve = std::numeric_limits<Micron>::max();
    for (const double s : spec.sieves) {
        check_sieve(s);
        smallest_sieve = std::min(smallest_sieve, to_um(s));
    }
    return smallest_sieve;
}

/// The candidate diameters ascending, each at least 1 µm, below the smallest sieve and distinct.
std::vector<double> sorted_candidates(std::span<const double> candidates, Micron smallest_sieve) {
    std::vector<double> cand(candidates.begin(), candidates.end());
    std::sort(cand.begin(), cand.end());
    for (std::size_t i = 0; i < cand.size(); ++i) {
        if (!std::isfinite(cand[i]) || to_um(cand[i]) <= 0)
            throw std::invalid_argument(
                "size selection: candidate diameters must be finite and at least 1 um");
        if (to_um(cand[i]) >= smallest_sieve)
            throw std::invalid_argument(
                "size selection: every candidate diameter must be below the smallest sieve");
        if (i > 0 && to_um(cand[i]) == to_um(cand[i - 1]))
            throw std::invalid_argument("size selection: candidate diameters must be distinct");
    }
    return cand;
}

/// Throws when the subsets of min_sizes .. max_n of `candidates` diameters are more than max_subsets.
void check_subset_count(std::size_t candidates, std::size_t min_sizes, std::size_t max_n) {
    double subsets = 0.0;
    for (std::size_t n = min_sizes; n <= max_n; ++n) {
        double c = 1.0;
        for (std::size_t j = 0; j < n; ++j)
            c = c * static_cast<double>(candidates - j) / static_cast<double>(j + 1);
        subsets += c;
    }
    if (subsets > max_subsets)
        throw std::invalid_argument(
            "size selection: more than 2e6 candidate sets; coarsen the grid or lower "
            "the largest set size");
}

/// Tries one set of diameters: a valid set (every sieve met) goes to out.valid with its errors and
/// particle count; otherwise each sieve it fails records the set if it comes closest.
void try_set(const SizeSelectionSpec& spec, const std::vector<double>& set, SizeSelection& out) {
    ++out.sets_tried;
    SizeSet s;
    s.diameters = set;
    bool ok = true;
    for (std::size_t m = 0; m < spec.sieves.size(); ++m) {
        const auto c = best_combination(set, spec.sieves[m], spec.tolerance, spec.every_size_in_every_sieve);
        if (!c) {
            ok = false;
            SieveBlock& b = out.sieves[m];
            ++b.sets_failing;
            const double closest = closest_approach(set, spec.sieves[m], spec.every_size_in_every_sieve);
            if (closest < b.closest_abs_error) {
                b.closest_abs_error = closest;
                b.closest_set = set;
            }
            continue;
        }
        if (ok) s.rows.push_back(*c);
    }
    if (!ok) return;
    for (const SieveCombination& c : s.rows) {
        s.max_abs_error = std::max(s.max_abs_error, std::abs(c.error));
        s.mean_abs_error += std::abs(c.error) / static_cast<double>(s.rows.size());
        s.total_k += c.particles;
    }
    s.particles_for_specimen = specimen_particle_count(set, spec.specimen_volume, spec.fill_fraction);
    out.valid.push_back(std::move(s));
}

/// Tries every subset of n candidates that extends `set` with candidates from `start` on, in
/// lexicographic order of candidate indices.
void try_subsets(const SizeSelectionSpec& spec, const std::vector<double>& cand, std::size_t start,
                 std::size_t n, std::vector<double>& set, SizeSelection& out) {
    if (set.size() == n) {
        try_set(spec, set, out);
        return;
    }
    for (std::size_t i = start; i + (n - set.size()) <= cand.size(); ++i) {
        set.push_back(cand[i]);
        try_subsets(spec, cand, i + 1, n, set, out);
        set.pop_back();
    }
}

/// Fewest sizes, then fewest particles, then largest |error| (to 1 µm), mean |error|, sum k.
void rank_sets(std::vector<SizeSet>& valid) {
    std::stable_sort(valid.begin(), valid.end(), [](const SizeSet& a, const SizeSet& b) {
        const auto err_a = to_um(a.max_abs_error), err_b = to_um(b.max_abs_error);
        return std::make_tuple(a.diameters.size(), a.particles_for_specimen, err_a, a.mean_abs_error,
                               a.total_k) < std::make_tuple(b.diameters.size(), b.particles_for_specimen,
                                                            err_b, b.mean_abs_error, b.total_k);
    });
}

}  // namespace

SizeSelection select_sizes(const SizeSelectionSpec& spec) {
    const Micron smallest_sieve = check_spec(spec);
    const std::vector<double> cand = sorted_candidates(spec.candidates, smallest_sieve);
    const std::size_t max_n = std::min(spec.max_sizes, cand.size());
    check_subset_count(cand.size(), spec.min_sizes, max_n);

    SizeSelection out;
    out.sieves.resize(spec.sieves.size());
    for (std::size_t m = 0; m < spec.sieves.size(); ++m) {
        out.sieves[m].sieve = spec.sieves[m];
        out.sieves[m].closest_abs_error = std::numeric_limits<double>::infinity();
    }
    // Subsets in lexicographic order of candidate indices, sizes min_sizes .. max_n.
    std::vector<double> set;
    for (std::size_t n = spec.min_sizes; n <= max_n; ++n) try_subsets(spec, cand, 0, n, set, out);
    rank_sets(out.valid);
    return out;
}

}  // namespace ob
