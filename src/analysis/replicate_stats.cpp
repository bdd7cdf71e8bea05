#include "analysis/replicate_stats.hpp"

#include <cmath>
#include <stdexcept>

namespace ob {

ValueSpread value_spread(std::span<const double> values) {
    if (values.empty()) throw std::invalid_argument("value_spread: no values");
    ValueSpread out;
    for (double v : values) out.mean += v;
    const double n = static_cast<double>(values.size());
    out.mean /= n;
    if (values.size() > 1) {
        for (double v : values) out.sd += (v - out.mean) * (v - out.mean);
        out.sd = std::sqrt(out.sd / (n - 1.0));
    }
    return out;
}

ReplicateSpread replicate_spread(std::span<const Psd> per_replicate, double original_size) {
    ReplicateSpread out;
    std::vector<std::vector<double>> rows;
    std::vector<double> largest_mm;
    for (const Psd& p : per_replicate) {
        rows.push_back(p.retained_pct);
        largest_mm.push_back(p.largest_size * 1e3);
        out.t10_pct.push_back(t_n(p, original_size, 10.0));
    }
    out.replicates = rows.size();
    out.retained_pct = class_spread(rows);
    out.largest_fragment_mm = value_spread(largest_mm);
    return out;
}

ReplicateScoreSpread replicate_score_spread(const PsdTable& measured, const PsdTable& simulated,
                                            std::size_t series, std::span<const Psd> per_replicate) {
    std::vector<std::vector<double>> classes;  // [replicate][paper class]
    std::vector<double> scores;
    PsdTable one = simulated;
    one.series = {simulated.series.at(series)};
    for (const Psd& p : per_replicate) {
        one.series[0].retained_pct = p.retained_pct;
        const EnergyScore sc = score_psd(measured, one).front();
        std::vector<double> cls;
        for (const ClassComparison& c : sc.paper_classes) cls.push_back(c.simulated);
        classes.push_back(std::move(cls));
        scores.push_back(sc.paper_score);
    }
    if (classes.empty()) throw std::invalid_argument("replicate_score_spread: no replicates");
    return {class_spread(classes), value_spread(scores)};
}

}  // namespace ob
