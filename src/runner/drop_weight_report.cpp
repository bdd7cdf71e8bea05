#include "runner/drop_weight_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace ob {

namespace {

/// The scored tests, in test order.
std::vector<const DropWeightTestSummary*> scored_tests(const DropWeightSummary& summary) {
    std::vector<const DropWeightTestSummary*> out;
    for (const DropWeightTestSummary& t : summary.tests)
        if (t.score) out.push_back(&t);
    return out;
}

/// The score in `paper` at the energy of `score`, if it has one.
std::optional<double> paper_score_at(std::span<const EnergyScore> paper, const EnergyScore& score) {
    for (const EnergyScore& p : paper)
        if (std::abs(p.energy - score.energy) <= 1e-6 * score.energy) return p.paper_score;
    return std::nullopt;
}

/// Per class: the measured and simulated %, and the replicates' sd when there is more than one.
void print_class_rows(std::ostream& out, const std::vector<const DropWeightTestSummary*>& scored,
                      bool spread) {
    out << fmt::format("  {:<10}", "sieve mm");
    for (const DropWeightTestSummary* t : scored)
        out << fmt::format(" {:>10} {:>10}{}", "meas E" + t->score->label, "sim",
                           spread ? fmt::format(" {:>6}", "+-sd") : "");
    out << "\n";
    const std::vector<ClassComparison>& first = scored.front()->score->paper_classes;
    for (std::size_t c = 0; c < first.size(); ++c) {
        const double a = first[c].aperture;
        out << fmt::format("  {:<10}", a > 0 ? fmt::format("{:.2f}", a * 1e3) : std::string("< 4.75"));
        for (const DropWeightTestSummary* t : scored) {
            out << fmt::format(" {:>10.2f} {:>10.2f}", t->score->paper_classes[c].measured,
                               t->score->paper_classes[c].simulated);
            if (spread) out << fmt::format(" {:>6.2f}", t->score_spread->paper_classes_pct.sd[c]);
        }
        out << "\n";
    }
}

/// The verdict in words.
std::string verdict_words(const ScoreBand& b) {
    switch (b.verdict) {
        case FloorVerdict::below_floor:
            return "lies below it: closer to the test than two tests of the model are to each other";
        case FloorVerdict::within_floor:
            return fmt::format(
                "lies within it: indistinguishable from the test at the test's own sample size "
                "({} lumps)",
                b.lumps_per_test);
        case FloorVerdict::above_floor:
            return fmt::format(
                "lies above it: distinguishable from the test at the test's own sample size "
                "({} lumps)",
                b.lumps_per_test);
    }
    return "";
}

/// "1.62 (90 %: 1.10-2.30)".
std::string band_text(const ScoreQuantiles& q) {
    return fmt::format("{:.2f} (90 %: {:.2f}-{:.2f})", q.median, q.p05, q.p95);
}

struct LumpTotals {
    std::size_t ended = 0, broken = 0, formed = 0;
    double delivered_min = 1e300;  ///< fraction of the input, the smallest
    double closure_worst = 0.0;    ///< fraction of the input, the largest in magnitude
    double fastest = 0.0;          ///< m/s
    double wall = 0.0;             ///< s
    double ecs_net = 0.0;          ///< kWh/t, mean
    double hammer_final = 0.0;     ///< mm, mean
    std::uint64_t steps = 0;
};

LumpTotals lump_totals(const DropWeightResult& res) {
    LumpTotals s;
    const auto n = static_cast<double>(res.runs.size());
    for (const DropWeightRun& r : res.runs) {
        s.ended += r.end_criterion_met() ? 1 : 0;
        s.broken += r.bonds_broken;
        s.formed += r.bonds_formed;
        s.delivered_min = std::min(s.delivered_min, r.energy.delivered / r.energy.input);
        if (std::abs(r.energy.closure) > std::abs(s.closure_worst)) s.closure_worst = r.energy.closure;
        s.fastest = std::max(s.fastest, r.max_particle_speed);
        s.wall += r.wall_seconds;
        s.steps += r.steps;
        s.ecs_net += r.net_specific_energy(res.test.hammer_mass) / 3600.0 / n;
        s.hammer_final += r.hammer_final_height() * 1e3 / n;
    }
    return s;
}

}  // namespace

std::string drop_weight_report_header(const DropWeightSummary& summary, int replicates) {
    return fmt::format("drop weight test {}: {} test(s), {} replicate(s) each\n", summary.case_file,
                       summary.tests.size(), replicates);
}

void print_breakage_line(std::ostream& out, const BreakageComparison& breakage) {
    auto side = [](const BreakageResponse& r) {
        if (!r.fit) return r.note;
        return fmt::format("A·b = {:.1f} (A = {:.1f} %, b = {:.3f} t/kWh)", r.fit->Ab, r.fit->A, r.fit->b);
    };
    if (breakage.simulated.points.empty()) return;
    out << "  breakage parameters (t10 at " << fmt::format("{:.4g}", breakage.original_size * 1e3)
        << " mm / 10): simulated " << side(breakage.simulated) << "; measured " << side(breakage.measured)
        << "\n";
}

void print_score_table(std::ostream& out, const DropWeightSummary& summary,
                       std::span<const EnergyScore> paper) {
    const std::vector<const DropWeightTestSummary*> scored = scored_tests(summary);
    if (scored.empty()) return;
    const bool spread = scored.front()->score_spread.has_value();
    print_class_rows(out, scored, spread);
    for (const DropWeightTestSummary* t : scored) {
        const EnergyScore& s = *t->score;
        out << fmt::format("  score E = {} kWh/t: {:.2f} percentage points (8 classes)", s.label,
                           s.paper_score);
        if (s.all_classes_score)
            out << fmt::format(", {:.2f} over all {} classes", *s.all_classes_score, s.measured_classes);
        if (spread)
            out << fmt::format(", replicates {:.2f} +- {:.2f}", t->score_spread->paper_score.mean,
                               t->score_spread->paper_score.sd);
        if (const ScoreBand* b = t->score_band ? &*t->score_band : nullptr)
            out << fmt::format(", {}-lump tests {}", b->lumps_per_test, band_text(b->score));
        if (const std::optional<double> p = paper_score_at(paper, s))
            out << fmt::format("   [paper: {:.2f}]", *p);
        out << "\n";
        if (const ScoreBand* b = t->score_band ? &*t->score_band : nullptr)
            out << fmt::format(
                "    floor (two {}-lump tests of the model, {} resamples): {}; the tests' "
                "median score {}\n",
                b->lumps_per_test, b->resamples, band_text(b->floor), verdict_words(*b));
    }
}

void print_lump_lines(std::ostream& out, std::ostream& err, const DropWeightSummary& summary) {
    std::size_t failed_ends = 0;
    for (const DropWeightTestSummary& t : summary.tests) {
        const DropWeightResult& res = *t.result;
        const DropWeightRun& r0 = res.runs.front();
        const LumpTotals s = lump_totals(res);
        failed_ends += res.runs.size() - s.ended;
        out << fmt::format(
            "  E{}: {} lump(s), h = {:.1f} cm, v = {:.2f} m/s, {} / {} bonds broken, largest {:.1f} mm, "
            "t10 = {}; end criterion met {} / {}, delivered >= {:.1f}% of input, net Ecs {:.3f} kWh/t, "
            "hammer at {:.1f} mm, ledger closure within {:+.2f}%, fastest particle {:.1f} m/s; "
            "{} steps, {:.1f} s of lump time\n",
            res.test.label, res.runs.size(), r0.drop_height * 100, r0.impact_speed, s.broken, s.formed,
            res.pooled.largest_size * 1e3,
            res.t.t10 ? fmt::format("{:.1f}%", *res.t.t10) : std::string("n/a"), s.ended, res.runs.size(),
            100 * s.delivered_min, s.ecs_net, s.hammer_final, 100 * s.closure_worst, s.fastest, s.steps,
            s.wall);
    }
    if (failed_ends > 0)
        err << fmt::format(
            "warning: {} lump(s) did not meet the end criterion (the hammer at rest or rebounding "
            "with breakage stopped): they reached drop_weight.max_time_s or failed numerically "
            "(failed_lumps = \"keep\"); their fragments are pooled as they were then, see each "
            "lump's end_reason and failure in summary.json\n",
            failed_ends);
}

}  // namespace ob
