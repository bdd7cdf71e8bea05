#include "cli/command_fit_ab.hpp"

#include "analysis/breakage_fit.hpp"
#include "analysis/psd.hpp"
#include "cli/option_parsing.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/drop_weight_summary.hpp"
#include "io/psd_csv.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <ostream>
#include <utility>

namespace ob {

namespace {

struct Row {
    std::string label;
    T10Point point;
    std::optional<TFamily> t;  ///< when a PSD (or a run's t-family) is at hand
};

nlohmann::json opt(const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}
std::string cell(const std::optional<double>& v) {
    return v ? fmt::format("{:.2f}", *v) : std::string("n/a");
}

/// The t10 data, where they come from and the original size t10 refers to (when known).
struct FitInput {
    std::vector<Row> rows;
    std::string source;
    std::string basis;
    std::optional<double> original_mm;
};

/// The original size for --measured: --original-size-mm, or sqrt(upper x lower) of --fraction-mm.
void measured_original_size(const FitAbOptions& o, FitInput& in) {
    if (o.original_size_mm) {
        if (!(*o.original_size_mm > 0.0) || !std::isfinite(*o.original_size_mm))
            throw InputError("", 0, "--original-size-mm", "must be > 0 (mm)");
        in.original_mm = *o.original_size_mm;
        in.basis = fmt::format("original size {:.4g} mm (--original-size-mm)", *in.original_mm);
        return;
    }
    const std::vector<double> f = parse_number_list(o.fraction_mm, "--fraction-mm");
    if (f.size() != 2 || !(f[0] > 0.0) || !(f[1] > 0.0) || !(f[0] > f[1]))
        throw InputError(
            "", 0, "--fraction-mm",
            fmt::format("\"{}\": expected UPPER,LOWER with UPPER > LOWER > 0 (mm)", o.fraction_mm));
    in.original_mm = fraction_original_size(f[0], f[1]);
    in.basis = fmt::format("original size {:.4g} mm = sqrt({:g} x {:g}) (--fraction-mm)", *in.original_mm,
                           f[0], f[1]);
}

/// --measured: t10 and the t-family of every series of the table.
void measured_rows(const FitAbOptions& o, FitInput& in) {
    const PsdTable t = read_psd_csv(o.measured);
    in.source = o.measured;
    for (std::size_t s = 0; s < t.series.size(); ++s) {
        const Psd psd = psd_from_table(t, s);
        const TFamily tf = t_family(psd, *in.original_mm * 1e-3);
        if (!tf.t10)
            throw InputError(
                t.source, t.header_line, t.series[s].column,
                fmt::format("t10 is not defined: {:.4g} mm is below the finest sieve", *in.original_mm / 10));
        in.rows.push_back(
            {t.series[s].label, {t.series[s].energy / joule_per_kg_per_kwh_per_t, *tf.t10}, tf});
    }
}

/// --points: Ecs:t10 pairs, Ecs > 0 and t10 in [0, 100] %.
void listed_rows(const FitAbOptions& o, FitInput& in) {
    in.source = "--points";
    for (const auto& [e, t10] : parse_pairs(o.points, "--points")) {
        if (!(e > 0.0))
            throw InputError("", 0, "--points", fmt::format("\"{}\": Ecs must be > 0 (kWh/t)", o.points));
        if (t10 < 0.0 || t10 > 100.0)
            throw InputError("", 0, "--points", fmt::format("\"{}\": t10 must be in [0, 100] %", o.points));
        in.rows.push_back({fmt::format("{:g}", e), {e, t10}, std::nullopt});
    }
}

/// --simulated: the tests of a drop weight run's summary, at the run's own original size.
void simulated_rows(const FitAbOptions& o, FitInput& in) {
    if (o.original_size_mm)
        throw InputError("", 0, "--original-size-mm",
                         "not with --simulated: the run's t10 refers to its own original size "
                         "(tests[i].original_size_mm)");
    const std::vector<SimulatedBreakage> sim = read_drop_weight_summary(o.simulated);
    in.source = o.simulated;
    for (std::size_t i = 0; i < sim.size(); ++i) {
        if (!sim[i].t.t10)
            throw InputError(o.simulated, 0, fmt::format("tests[{}].t10", i),
                             "is null (the simulated PSD does not reach one tenth of the original size)");
        in.rows.push_back({sim[i].label, {sim[i].ecs_kwh_t, *sim[i].t.t10}, sim[i].t});
    }
    in.original_mm = sim.front().original_size_mm;
    in.basis = fmt::format("original size {:.4g} mm (from the run)", *in.original_mm);
}

FitInput read_input(const FitAbOptions& o) {
    if (!(o.a_max > 0.0) || !(o.a_max <= 100.0)) throw InputError("", 0, "--a-max", "must be in (0, 100] %");
    if (!o.points.empty() && o.original_size_mm)
        throw InputError("", 0, "--original-size-mm", "not with --points: the points are t10 values already");
    FitInput in;
    if (!o.measured.empty()) {
        measured_original_size(o, in);
        measured_rows(o, in);
    } else if (!o.points.empty()) {
        listed_rows(o, in);
    } else if (!o.simulated.empty()) {
        simulated_rows(o, in);
    } else {
        throw InputError("", 0, "--measured",
                         "give the t10 data: --measured FILE.csv, --points or --simulated");
    }
    return in;
}

/// The fit, a fit error reported at the data's source; with A on its bound also the unconstrained fit,
/// which shows how hard the data push against the bound.
std::pair<AbFit, std::optional<AbFit>> fit_points(const FitInput& in, double a_max) {
    std::vector<T10Point> points;
    for (const Row& r : in.rows) points.push_back(r.point);
    AbFit fit;
    try {
        fit = fit_ab(points, a_max);
    } catch (const std::invalid_argument& e) {
        throw InputError(in.source == "--points" ? "" : in.source, 0,
                         in.source == "--points" ? "--points" : "", e.what());
    } catch (const std::domain_error& e) {
        throw InputError(in.source == "--points" ? "" : in.source, 0,
                         in.source == "--points" ? "--points" : "", e.what());
    }
    std::optional<AbFit> free;
    if (fit.A_at_bound) {
        try {
            free = fit_ab(points, 1e6);
        } catch (const std::exception&) {
            // no finite unconstrained optimum (A -> infinity, b -> 0): nothing to add
        }
    }
    return {fit, free};
}

void print_fit(const FitAbOptions& o, const FitInput& in, const AbFit& fit, const std::optional<AbFit>& free,
               std::ostream& out) {
    const std::vector<Row>& rows = in.rows;
    out << fmt::format(
        "fit-ab: t10 = A (1 - exp(-b Ecs)), 0 <= A <= {:g} %, b > 0; least squares on {} points from "
        "{}\n",
        o.a_max, rows.size(), in.source);
    if (!in.basis.empty()) out << fmt::format("  t10 = % passing one tenth of the {}\n", in.basis);
    out << fmt::format("  {:<8} {:>10} {:>9} {:>9} {:>9}\n", "test", "Ecs kWh/t", "t10 %", "fitted %",
                       "resid");
    for (std::size_t i = 0; i < rows.size(); ++i)
        out << fmt::format("  {:<8} {:>10.4g} {:>9.3f} {:>9.3f} {:>+9.3f}\n", rows[i].label,
                           rows[i].point.ecs, rows[i].point.t10, fit.fitted[i], fit.residual[i]);
    out << fmt::format("  A   = {:.3f}{} %\n", fit.A,
                       fit.se_A ? fmt::format(" +- {:.3f}", *fit.se_A)
                                : std::string(" (on its bound A <= ") + fmt::format("{:g}", o.a_max) + ")");
    out << fmt::format("  b   = {:.4f} +- {:.4f} t/kWh\n", fit.b, fit.se_b);
    out << fmt::format("  A*b = {:.2f} +- {:.2f}\n", fit.Ab, fit.se_Ab);
    out << fmt::format(
        "  residual sd {:.3f} % on {} degree(s) of freedom (standard errors: linearised covariance{})\n",
        fit.residual_sd, fit.dof, fit.se_A ? ", A*b by the delta method" : ", A fixed on its bound");
    if (free && free->se_A)
        out << fmt::format(
            "  without the bound: A = {:.2f} +- {:.2f} %, b = {:.4f} +- {:.4f} t/kWh, A*b = {:.2f} +- {:.2f} "
            "({} dof)\n",
            free->A, *free->se_A, free->b, free->se_b, free->Ab, free->se_Ab, free->dof);
    if (fit.dof == 1) out << "  (1 degree of freedom: a 95 % interval is +-12.7 standard errors)\n";
}

/// The t-family table of the rows that have one (none for --points).
void print_t_family(const std::vector<Row>& rows, std::ostream& out) {
    bool any_t = false;
    for (const Row& r : rows) any_t = any_t || r.t.has_value();
    if (!any_t) return;
    out << "  t-family (% passing original size / n):\n";
    out << fmt::format("  {:<8} {:>10} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7}\n", "test", "Ecs kWh/t", "t2",
                       "t4", "t10", "t25", "t50", "t75");
    for (const Row& r : rows) {
        if (!r.t) continue;
        out << fmt::format("  {:<8} {:>10.4g} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7}\n", r.label, r.point.ecs,
                           cell(r.t->t2), cell(r.t->t4), cell(r.t->t10), cell(r.t->t25), cell(r.t->t50),
                           cell(r.t->t75));
    }
}

nlohmann::json points_json(const std::vector<Row>& rows, const AbFit& fit) {
    nlohmann::json pts = nlohmann::json::array();
    for (std::size_t i = 0; i < rows.size(); ++i) {
        nlohmann::json p = {{"label", rows[i].label},
                            {"ecs_kwh_t", rows[i].point.ecs},
                            {"t10_pct", rows[i].point.t10},
                            {"fitted_pct", fit.fitted[i]},
                            {"residual_pct", fit.residual[i]}};
        if (rows[i].t) {
            const TFamily& t = *rows[i].t;
            p["t_family"] = {{"t2", opt(t.t2)},   {"t4", opt(t.t4)},   {"t10", opt(t.t10)},
                             {"t25", opt(t.t25)}, {"t50", opt(t.t50)}, {"t75", opt(t.t75)}};
        }
        pts.push_back(p);
    }
    return pts;
}

nlohmann::json fit_json(const FitAbOptions& o, const FitInput& in, const AbFit& fit,
                        const std::optional<AbFit>& free) {
    nlohmann::json j = {{"model", "t10 = A (1 - exp(-b Ecs)), Ecs in kWh/t, t10 in %"},
                        {"source", in.source},
                        {"original_size_mm", opt(in.original_mm)},
                        {"A_max", o.a_max},
                        {"A", fit.A},
                        {"A_at_bound", fit.A_at_bound},
                        {"se_A", opt(fit.se_A)},
                        {"b", fit.b},
                        {"se_b", fit.se_b},
                        {"Ab", fit.Ab},
                        {"se_Ab", fit.se_Ab},
                        {"correlation_A_b", fit.correlation_Ab},
                        {"dof", fit.dof},
                        {"rss", fit.rss},
                        {"residual_sd", fit.residual_sd},
                        {"points", points_json(in.rows, fit)}};
    if (free && free->se_A)
        j["unconstrained"] = {{"A", free->A},       {"se_A", *free->se_A}, {"b", free->b},
                              {"se_b", free->se_b}, {"Ab", free->Ab},      {"se_Ab", free->se_Ab},
                              {"dof", free->dof}};
    return j;
}

}  // namespace

CLI::App* add_fit_ab_command(CLI::App& app, FitAbOptions& o) {
    CLI::App* c = app.add_subcommand(
        "fit-ab",
        "Fit the breakage parameters A, b (t10 = A (1 - exp(-b Ecs)), A <= 100) to t10 at >= 3 energies");
    auto* m = c->add_option("--measured", o.measured,
                            "Measured PSD CSV (Table 2 layout); t10 from its sieve curve");
    auto* p = c->add_option("--points", o.points,
                            "t10 points Ecs:t10,... (kWh/t : %), e.g. 0.1:5.1,0.25:11.7,1:40.4");
    auto* s = c->add_option("--simulated", o.simulated,
                            "summary.json of an `orebreak run` drop weight case (or its dir)");
    m->excludes(p)->excludes(s);
    p->excludes(s);
    auto* os =
        c->add_option("--original-size-mm", o.original_size_mm,
                      "Original particle size, mm (t10 = % passing it / 10); default sqrt(upper*lower)");
    auto* fr = c->add_option("--fraction-mm", o.fraction_mm, "The test's size fraction UPPER,LOWER, mm")
                   ->capture_default_str();
    os->excludes(fr);
    c->add_option("--a-max", o.a_max, "Upper bound on A, %")->capture_default_str();
    c->add_option("--json", o.json, "Write the result as JSON to this file");
    return c;
}

int run_fit_ab_command(const FitAbOptions& o, std::ostream& out) {
    const FitInput in = read_input(o);
    const auto [ab, free] = fit_points(in, o.a_max);
    print_fit(o, in, ab, free, out);
    print_t_family(in.rows, out);
    if (!o.json.empty()) {
        write_file_atomic(o.json, fit_json(o, in, ab, free).dump(2) + "\n");
        out << fmt::format("  wrote {}\n", o.json);
    }
    return 0;
}

}  // namespace ob
