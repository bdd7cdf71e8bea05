#include "analysis/psd.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ob {

std::vector<double> dwt_sieve_series() {
    // The CSV's own values (Table 2), mm -> m.
    const double mm[] = {37.5, 26.5, 19.0, 13.2, 9.5, 6.7, 4.75, 3.35, 2.36, 1.7, 1.18, 0.85, 0.6, 0.43, 0.3};
    std::vector<double> out;
    for (const double d : mm) out.push_back(d * 1e-3);
    return out;
}

double fraction_original_size(double upper, double lower) {
    if (!(upper > 0.0) || !(lower > 0.0))
        throw std::invalid_argument("fraction_original_size: sizes must be > 0");
    return std::sqrt(upper * lower);
}

Psd sieve_fragments(std::span<const SizedMass> fragments, std::span<const double> apertures) {
    if (apertures.empty()) throw std::invalid_argument("sieve_fragments: no sieves");
    for (std::size_t m = 0; m < apertures.size(); ++m) {
        if (!std::isfinite(apertures[m]) || !(apertures[m] > 0.0))
            throw std::invalid_argument("sieve_fragments: apertures must be positive and finite");
        if (m > 0 && !(apertures[m] < apertures[m - 1]))
            throw std::invalid_argument("sieve_fragments: apertures must be strictly descending");
    }
    const std::size_t n_sieves = apertures.size();
    Psd psd;
    psd.aperture.assign(apertures.begin(), apertures.end());
    psd.retained_mass.assign(n_sieves + 1, 0.0);
    for (const SizedMass& f : fragments) {
        if (!std::isfinite(f.size) || f.size < 0.0 || !std::isfinite(f.mass) || f.mass < 0.0)
            throw std::invalid_argument("sieve_fragments: sizes and masses must be finite and non-negative");
        // The first sieve (largest first) whose aperture the fragment does not pass: size >= aperture.
        std::size_t cls = n_sieves;  // pan
        for (std::size_t m = 0; m < n_sieves; ++m)
            if (f.size >= apertures[m]) {
                cls = m;
                break;
            }
        psd.retained_mass[cls] += f.mass;
        psd.largest_size = std::max(psd.largest_size, f.size);
        ++psd.fragment_count;
    }
    for (const double m : psd.retained_mass) psd.total_mass += m;
    if (!(psd.total_mass > 0.0)) throw std::invalid_argument("sieve_fragments: the fragments have no mass");
    psd.retained_pct.resize(n_sieves + 1);
    for (std::size_t k = 0; k <= n_sieves; ++k)
        psd.retained_pct[k] = 100.0 * psd.retained_mass[k] / psd.total_mass;
    // Passing D_m = everything retained below it (finer sieves and the pan), summed from the pan upwards.
    psd.passing_pct.assign(n_sieves, 0.0);
    double finer = psd.retained_mass[n_sieves];
    for (std::size_t m = n_sieves; m-- > 0;) {
        psd.passing_pct[m] = 100.0 * finer / psd.total_mass;
        finer += psd.retained_mass[m];
    }
    return psd;
}

std::optional<double> percent_passing(const Psd& psd, double size) {
    if (psd.aperture.empty()) throw std::invalid_argument("percent_passing: empty distribution");
    const std::vector<double>& d = psd.aperture;
    const std::vector<double>& p = psd.passing_pct;
    auto semilog = [](double x, double x0, double p0, double x1, double p1) {
        return p0 + (p1 - p0) * std::log(x / x0) / std::log(x1 / x0);
    };
    if (size < d.back()) return std::nullopt;
    if (size >= d.front()) {
        if (size == d.front()) return p.front();
        if (psd.largest_size > d.front() && size < psd.largest_size)
            return semilog(size, d.front(), p.front(), psd.largest_size, 100.0);
        return 100.0;
    }
    // d[m] > size >= d[m + 1]
    std::size_t m = 0;
    while (!(size >= d[m + 1])) ++m;
    if (size == d[m + 1]) return p[m + 1];
    return semilog(size, d[m + 1], p[m + 1], d[m], p[m]);
}

std::optional<double> t_n(const Psd& psd, double original_size, double n) {
    if (!(original_size > 0.0) || !(n > 0.0)) throw std::invalid_argument("t_n: size and n must be > 0");
    return percent_passing(psd, original_size / n);
}

TFamily t_family(const Psd& psd, double original_size) {
    TFamily t;
    t.t2 = t_n(psd, original_size, 2.0);
    t.t4 = t_n(psd, original_size, 4.0);
    t.t10 = t_n(psd, original_size, 10.0);
    t.t25 = t_n(psd, original_size, 25.0);
    t.t50 = t_n(psd, original_size, 50.0);
    t.t75 = t_n(psd, original_size, 75.0);
    return t;
}

ClassSpread class_spread(std::span<const std::vector<double>> rows) {
    if (rows.empty()) throw std::invalid_argument("class_spread: no rows");
    const std::size_t m = rows.front().size();
    ClassSpread out{std::vector<double>(m, 0.0), std::vector<double>(m, 0.0)};
    for (const auto& r : rows) {
        if (r.size() != m) throw std::invalid_argument("class_spread: rows of unequal length");
        for (std::size_t c = 0; c < m; ++c) out.mean[c] += r[c];
    }
    const double n = static_cast<double>(rows.size());
    for (double& v : out.mean) v /= n;
    if (rows.size() > 1) {
        for (const auto& r : rows)
            for (std::size_t c = 0; c < m; ++c) out.sd[c] += (r[c] - out.mean[c]) * (r[c] - out.mean[c]);
        for (double& v : out.sd) v = std::sqrt(v / (n - 1.0));
    }
    return out;
}

void add_crushed_fines(std::vector<SizedMass>& items, double diameter, double mass,
                       const ParticleCrushing& crushing, std::span<const double> apertures) {
    const std::size_t m = apertures.size();
    if (m == 0) {  // the pan only
        items.push_back({0.0, mass});
        return;
    }
    double above = 1.0;  // the fraction passing the class's upper aperture
    for (std::size_t c = 0; c <= m; ++c) {
        const double lower = c < m ? crushing.passing_fraction(apertures[c], diameter) : 0.0;
        const double fraction = above - lower;
        if (fraction > 0.0) items.push_back({c < m ? apertures[c] : 0.5 * apertures[m - 1], mass * fraction});
        above = lower;
    }
}

}  // namespace ob
