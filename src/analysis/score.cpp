#include "analysis/score.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace ob {

namespace {

std::string mm_list(std::span<const double> apertures) {
    std::ostringstream s;
    for (std::size_t k = 0; k < apertures.size(); ++k) s << (k ? ", " : "") << apertures[k] * 1e3;
    return s.str() + " mm";
}

bool same_energy(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)); }

void require_paper_sieves(const PsdTable& t) {
    const std::vector<double> sieves = paper_score_sieves();
    const std::vector<double> missing = missing_sieves(t, sieves);
    if (!missing.empty())
        throw InputError(
            t.source, t.header_line, "sieve_mm",
            "the paper's score needs the sieves " + mm_list(sieves) + "; missing " + mm_list(missing));
}

double mean_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
    double sum = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) sum += std::abs(b[k] - a[k]);
    return sum / static_cast<double>(a.size());
}

/// Mean over the sieves of |P_b - P_a|, P the cumulative % passing each sieve of `aperture_count` sieves
/// (classes 0 .. aperture_count - 1, then the pan): P(D_m) = sum of the classes m + 1 .. aperture_count.
double mean_abs_passing_diff(const std::vector<double>& a, const std::vector<double>& b,
                             std::size_t aperture_count) {
    double pa = 0.0, pb = 0.0, sum = 0.0;
    for (std::size_t m = aperture_count; m-- > 0;) {
        pa += a[m + 1];
        pb += b[m + 1];
        sum += std::abs(pb - pa);
    }
    return sum / static_cast<double>(aperture_count);
}

}  // namespace

std::vector<double> paper_score_sieves() {
    const double mm[] = {37.5, 26.5, 19.0, 13.2, 9.5, 6.7, 4.75};
    std::vector<double> out;
    for (const double d : mm) out.push_back(d * 1e-3);
    return out;
}

bool same_sieve(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)); }

std::vector<double> missing_sieves(const PsdTable& table, std::span<const double> sieves) {
    std::vector<double> missing;
    for (const double s : sieves) {
        bool found = false;
        for (const double a : table.aperture) found = found || same_sieve(a, s);
        if (!found) missing.push_back(s);
    }
    return missing;
}

std::vector<double> lump_classes(const PsdTable& table, std::size_t s, std::span<const double> sieves) {
    if (s >= table.series.size()) throw std::invalid_argument("lump_classes: no such series");
    if (!missing_sieves(table, sieves).empty())
        throw std::invalid_argument("lump_classes: the target sieves must be sieves of the table");
    const std::vector<double>& pct = table.series[s].retained_pct;
    const std::size_t k_count = sieves.size();
    std::vector<double> out(k_count + 1, 0.0);
    for (std::size_t j = 0; j < pct.size(); ++j) {
        // The pan (j = aperture.size()) and every sieve finer than the last target go to the last class.
        std::size_t k = k_count;
        if (j < table.aperture.size()) {
            const double a = table.aperture[j];
            for (std::size_t t = 0; t < k_count; ++t)
                if (a >= sieves[t] || same_sieve(a, sieves[t])) {
                    k = t;
                    break;
                }
        }
        out[k] += pct[j];
    }
    return out;
}

std::vector<EnergyScore> score_psd(const PsdTable& measured, const PsdTable& simulated) {
    require_paper_sieves(measured);
    require_paper_sieves(simulated);
    const std::vector<double> paper = paper_score_sieves();
    const std::vector<double> lacks = missing_sieves(simulated, measured.aperture);
    std::vector<EnergyScore> out;
    for (std::size_t s = 0; s < simulated.series.size(); ++s) {
        const PsdSeries& sim = simulated.series[s];
        std::size_t m = measured.series.size();
        for (std::size_t k = 0; k < measured.series.size(); ++k)
            if (same_energy(measured.series[k].energy, sim.energy)) {
                m = k;
                break;
            }
        if (m == measured.series.size()) {
            std::string have;
            for (const PsdSeries& e : measured.series) have += (have.empty() ? "" : ", ") + e.label;
            throw InputError(simulated.source, simulated.header_line, sim.column,
                             "no measured series at " + sim.label + " kWh/t in " + measured.source +
                                 " (its energies: " + have + " kWh/t)");
        }
        EnergyScore e;
        e.energy = sim.energy;
        e.label = measured.series[m].label;
        const std::vector<double> meas8 = lump_classes(measured, m, paper);
        const std::vector<double> sim8 = lump_classes(simulated, s, paper);
        for (std::size_t k = 0; k < meas8.size(); ++k)
            e.paper_classes.push_back(
                {k < paper.size() ? paper[k] : 0.0, meas8[k], sim8[k], std::abs(sim8[k] - meas8[k])});
        e.paper_score = mean_abs_diff(meas8, sim8);
        e.measured_classes = measured.aperture.size() + 1;
        e.simulated_lacks = lacks;
        if (lacks.empty()) {
            const std::vector<double> sim_all = lump_classes(simulated, s, measured.aperture);
            e.all_classes_score = mean_abs_diff(measured.series[m].retained_pct, sim_all);
            e.passing_score =
                mean_abs_passing_diff(measured.series[m].retained_pct, sim_all, measured.aperture.size());
        }
        out.push_back(std::move(e));
    }
    return out;
}

}  // namespace ob
