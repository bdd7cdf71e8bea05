#include "analysis/score_band.hpp"

#include "core/rng.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ob {

namespace {

/// Checks the lumps' masses and returns each lump's total mass (kg).
std::vector<double> lump_totals(std::span<const Psd> lumps, std::size_t classes) {
    if (lumps.empty()) throw std::invalid_argument("score_band: no lumps");
    std::vector<double> totals;
    for (const Psd& p : lumps) {
        if (p.retained_mass.size() != classes)
            throw std::invalid_argument(
                "score_band: every lump needs its retained mass on the simulated sieves");
        double m = 0.0;
        for (const double c : p.retained_mass) m += c;
        if (!(m > 0.0)) throw std::invalid_argument("score_band: a lump has no mass");
        totals.push_back(m);
    }
    return totals;
}

/// Draws `n` lumps with replacement and pools them by mass into `pct` (% per class).
void draw_pool(Rng& rng, std::span<const Psd> lumps, std::span<const double> totals, std::size_t n,
               std::vector<double>& mass, std::vector<double>& pct) {
    std::fill(mass.begin(), mass.end(), 0.0);
    double total = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
        // Uniform over the lumps; the modulo's bias is below lumps.size() / 2^64.
        const std::size_t r = static_cast<std::size_t>(rng.next() % lumps.size());
        for (std::size_t c = 0; c < mass.size(); ++c) mass[c] += lumps[r].retained_mass[c];
        total += totals[r];
    }
    for (std::size_t c = 0; c < mass.size(); ++c) pct[c] = 100.0 * mass[c] / total;
}

ScoreQuantiles quantiles(const std::vector<double>& v) {
    return {quantile(v, 0.50), quantile(v, 0.05), quantile(v, 0.95)};
}

}  // namespace

double quantile(std::vector<double> values, double p) {
    if (values.empty()) throw std::invalid_argument("quantile: no values");
    if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument("quantile: p must lie in [0, 1]");
    std::sort(values.begin(), values.end());
    const double h = p * static_cast<double>(values.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(h));
    const std::size_t hi = std::min(lo + 1, values.size() - 1);
    const double f = h - static_cast<double>(lo);
    return f == 0.0 ? values[lo] : values[lo] + f * (values[hi] - values[lo]);
}

FloorVerdict floor_verdict(double score, const ScoreQuantiles& floor) {
    if (score < floor.p05) return FloorVerdict::below_floor;
    if (score > floor.p95) return FloorVerdict::above_floor;
    return FloorVerdict::within_floor;
}

ScoreBand score_band(const PsdTable& measured, const PsdTable& simulated, std::size_t series,
                     std::span<const Psd> lumps, const BootstrapSettings& settings) {
    if (settings.resamples == 0) throw std::invalid_argument("score_band: no resamples");
    if (settings.lumps_per_test == 0) throw std::invalid_argument("score_band: no lumps per test");
    const std::size_t classes = simulated.aperture.size() + 1;
    const std::vector<double> totals = lump_totals(lumps, classes);

    // One series each: the first pool in the simulated table, the second in the place of the measured one
    // (the simulated sieves, the same energy, so score_psd pairs them).
    PsdTable first = simulated;
    first.series = {simulated.series.at(series)};
    first.series[0].retained_mass.clear();
    PsdTable second = first;
    second.source = "the second resampled pool";

    Rng rng(settings.seed);
    std::vector<double> mass(classes);
    std::vector<double> scores, floors;
    scores.reserve(settings.resamples);
    floors.reserve(settings.resamples);
    for (std::size_t b = 0; b < settings.resamples; ++b) {
        draw_pool(rng, lumps, totals, settings.lumps_per_test, mass, first.series[0].retained_pct);
        draw_pool(rng, lumps, totals, settings.lumps_per_test, mass, second.series[0].retained_pct);
        scores.push_back(score_psd(measured, first).front().paper_score);
        floors.push_back(score_psd(second, first).front().paper_score);
    }
    ScoreBand out;
    out.resamples = settings.resamples;
    out.lumps_per_test = settings.lumps_per_test;
    out.score = quantiles(scores);
    out.floor = quantiles(floors);
    out.verdict = floor_verdict(out.score.median, out.floor);
    return out;
}

PassingBand passing_band(std::span<const Psd> lumps, std::size_t sieves, const BootstrapSettings& settings) {
    if (settings.resamples == 0) throw std::invalid_argument("passing_band: no resamples");
    if (settings.lumps_per_test == 0) throw std::invalid_argument("passing_band: no lumps per test");
    const std::size_t classes = sieves + 1;
    const std::vector<double> totals = lump_totals(lumps, classes);
    Rng rng(settings.seed);
    std::vector<double> mass(classes), pct(classes);
    std::vector<std::vector<double>> passing(sieves, std::vector<double>(settings.resamples));
    for (std::size_t b = 0; b < settings.resamples; ++b) {
        draw_pool(rng, lumps, totals, settings.lumps_per_test, mass, pct);
        double retained = 0.0;
        for (std::size_t c = 0; c < sieves; ++c) {
            retained += pct[c];
            passing[c][b] = std::clamp(100.0 - retained, 0.0, 100.0);
        }
    }
    PassingBand out;
    for (const std::vector<double>& v : passing) {
        out.p05.push_back(quantile(v, 0.05));
        out.p95.push_back(quantile(v, 0.95));
    }
    return out;
}

}  // namespace ob
