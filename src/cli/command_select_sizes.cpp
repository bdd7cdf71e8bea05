#include "cli/command_select_sizes.hpp"

#include "analysis/size_selection.hpp"
#include "cli/option_parsing.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/psd_csv.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <ostream>

namespace ob {

namespace {

std::string mm_list(const std::vector<double>& metres, const std::string& sep = ", ") {
    std::string s;
    for (const double x : metres) s += (s.empty() ? "" : sep) + fmt::format("{:g}", x * 1e3);
    return s;
}

std::vector<double> to_m(const std::vector<double>& mm) {
    std::vector<double> out;
    for (const double x : mm) out.push_back(x * 1e-3);
    return out;
}

nlohmann::json set_json(const SizeSet& s, std::size_t rank) {
    nlohmann::json rows = nlohmann::json::array();
    for (const SieveCombination& c : s.rows)
        rows.push_back(
            {{"sieve_mm", c.sieve * 1e3}, {"k", c.k}, {"sum_mm", c.sum * 1e3}, {"error_mm", c.error * 1e3}});
    std::vector<double> d;
    for (const double x : s.diameters) d.push_back(x * 1e3);
    return {{"rank", rank},
            {"diameters_mm", d},
            {"particles_for_specimen", s.particles_for_specimen},
            {"max_abs_error_mm", s.max_abs_error * 1e3},
            {"mean_abs_error_mm", s.mean_abs_error * 1e3},
            {"total_k", s.total_k},
            {"rows", rows}};
}

/// The sieves (m) and where they come from: the measured table or --sieves.
struct SieveSource {
    std::vector<double> sieves;
    std::string source;
};

SieveSource read_sieves(const SelectSizesOptions& o) {
    if (!o.measured.empty()) return {read_psd_csv(o.measured).aperture, o.measured};
    if (o.sieves.empty())
        throw InputError("", 0, "--sieves",
                         "give the sieve sizes (--sieves 6.7,9.5,...) or --measured FILE.csv");
    const std::vector<double> mm = parse_number_list(o.sieves, "--sieves");
    for (std::size_t i = 0; i < mm.size(); ++i) {
        if (!(mm[i] > 0.0))
            throw InputError("", 0, "--sieves", fmt::format("\"{}\": sieve sizes must be > 0", o.sieves));
        for (std::size_t j = 0; j < i; ++j)
            if (std::abs(mm[i] - mm[j]) < 1e-3)
                throw InputError("", 0, "--sieves",
                                 fmt::format("\"{}\": {:g} mm is listed twice", o.sieves, mm[i]));
    }
    return {to_m(mm), "--sieves"};
}

/// --diameters: the one set to evaluate (sorted, each > 0 and below `below`, distinct). Returns its text.
std::string listed_diameters(const SelectSizesOptions& o, double below, SizeSelectionSpec& spec) {
    std::vector<double> d = to_m(parse_number_list(o.diameters, "--diameters"));
    std::sort(d.begin(), d.end());
    for (std::size_t i = 0; i < d.size(); ++i) {
        if (!(d[i] > 0.0) || !(d[i] < below))
            throw InputError("", 0, "--diameters",
                             fmt::format("\"{}\": every diameter must be > 0 and below {:g} mm", o.diameters,
                                         below * 1e3));
        if (i > 0 && std::abs(d[i] - d[i - 1]) < 1e-6)
            throw InputError("", 0, "--diameters",
                             fmt::format("\"{}\": a diameter is listed twice", o.diameters));
    }
    spec.candidates = d;
    spec.min_sizes = spec.max_sizes = d.size();
    return fmt::format("the one set d = ({}) mm", mm_list(d));
}

/// --grid with --min-sizes and --max-sizes: the candidates below `below`. Returns their text.
std::string grid_diameters(const SelectSizesOptions& o, double below, SizeSelectionSpec& spec) {
    const GridSpec g = parse_grid(o.grid, "--grid");
    if (o.min_sizes < 1 || o.min_sizes > o.max_sizes)
        throw InputError("", 0, "--min-sizes", "needs 1 <= --min-sizes <= --max-sizes");
    try {
        spec.candidates = diameter_grid(g.first * 1e-3, g.last * 1e-3, g.step * 1e-3, below);
    } catch (const std::invalid_argument& e) {
        throw InputError("", 0, "--grid", e.what());
    }
    if (spec.candidates.empty())
        throw InputError("", 0, "--grid",
                         fmt::format("\"{}\" has no diameter below {:g} mm", o.grid, below * 1e3));
    spec.min_sizes = o.min_sizes;
    spec.max_sizes = o.max_sizes;
    return fmt::format("{} diameters {} mm (grid {} mm, below {:g} mm), sets of {}-{} sizes",
                       spec.candidates.size(), mm_list(spec.candidates, " "), o.grid, below * 1e3,
                       o.min_sizes, o.max_sizes);
}

/// --specimen-mm: three sizes > 0 (mm).
std::vector<double> specimen_box(const SelectSizesOptions& o) {
    const std::vector<double> box = parse_number_list(o.specimen_mm, "--specimen-mm");
    if (box.size() != 3 || !(box[0] > 0.0) || !(box[1] > 0.0) || !(box[2] > 0.0))
        throw InputError("", 0, "--specimen-mm",
                         fmt::format("\"{}\": expected three sizes > 0 (mm)", o.specimen_mm));
    return box;
}

/// Everything the report and the JSON file show besides the selection itself.
struct SelectionRun {
    std::vector<double> sieves;   ///< m, those above the cut
    std::vector<double> dropped;  ///< m, those at or below it
    std::string source;
    std::string candidates_text;
    std::vector<double> box;  ///< mm
    SizeSelectionSpec spec;
};

void print_header(const SelectSizesOptions& o, const SelectionRun& run, const SizeSelection& result,
                  std::ostream& out) {
    out << fmt::format("select-sizes: {} sieves {} mm (from {}; sieves above the {:g} mm cut",
                       run.sieves.size(), mm_list(run.sieves), run.source, o.cut_mm);
    out << (run.dropped.empty() ? std::string(")\n")
                                : fmt::format("; dropped {} mm)\n", mm_list(run.dropped)));
    out << fmt::format("  candidates: {}\n", run.candidates_text);
    out << fmt::format("  valid: |sum_i k_mi d_i - D_m| < {:g} mm for every sieve, {}\n", o.tolerance_mm,
                       run.spec.every_size_in_every_sieve ? "every size in every sieve (k_mi >= 1, as Eq. 8)"
                                                          : "k_mi >= 0 (--allow-zero-k)");
    out << fmt::format(
        "  ranking: fewest sizes; then fewest particles N to fill {} x {} x {} mm at fill fraction "
        "{:g} with equal volume shares; then largest |error|, mean |error|, sum k\n",
        run.box[0], run.box[1], run.box[2], o.fill_fraction);
    out << fmt::format("  {} sets tried, {} valid\n", result.sets_tried, result.valid.size());
}

/// Set number `rank` and its table of k per sieve.
void print_set(const SizeSet& s, std::size_t rank, std::ostream& out) {
    out << fmt::format(
        "\n#{}  d = ({}) mm   N = {:.0f}   max |error| {:.2f} mm   mean |error| {:.2f} mm   sum k "
        "= {}\n",
        rank, mm_list(s.diameters), s.particles_for_specimen, s.max_abs_error * 1e3, s.mean_abs_error * 1e3,
        s.total_k);
    out << fmt::format("    {:>9}", "sieve mm");
    for (const double d : s.diameters) out << fmt::format(" {:>6}", fmt::format("k({:g})", d * 1e3));
    out << fmt::format(" {:>8} {:>9}\n", "sum mm", "error mm");
    for (const SieveCombination& c : s.rows) {
        out << fmt::format("    {:>9g}", c.sieve * 1e3);
        for (const int k : c.k) out << fmt::format(" {:>6}", k);
        out << fmt::format(" {:>8g} {:>+9.2f}\n", c.sum * 1e3, c.error * 1e3);
    }
}

/// Why no set is valid: each sieve that some set fails and the set that came closest.
void print_no_valid_set(const SelectSizesOptions& o, const SelectionRun& run, const SizeSelection& result,
                        std::ostream& out) {
    out << fmt::format("\nno valid set: no set of {} meets every sieve within {:g} mm.\n",
                       run.candidates_text, o.tolerance_mm);
    for (const SieveBlock& b : result.sieves) {
        if (b.sets_failing == 0) continue;
        const bool all = b.sets_failing == result.sets_tried;
        out << fmt::format(
            "  sieve {:g} mm: {} ({} of {} sets fail); closest |sum - D| = {:.3g} mm with d = ({}) "
            "mm\n",
            b.sieve * 1e3, all ? "cannot be met by any set" : "fails some sets", b.sets_failing,
            result.sets_tried, b.closest_abs_error * 1e3, mm_list(b.closest_set));
    }
    out << "  (a larger tolerance, a finer grid, more sizes or --allow-zero-k may help)\n";
}

nlohmann::json sieve_failures_json(const SizeSelection& result) {
    nlohmann::json blocking = nlohmann::json::array();
    for (const SieveBlock& b : result.sieves) {
        std::vector<double> cs;
        for (const double x : b.closest_set) cs.push_back(x * 1e3);
        blocking.push_back(
            {{"sieve_mm", b.sieve * 1e3},
             {"sets_failing", b.sets_failing},
             {"closest_abs_error_mm",
              b.sets_failing ? nlohmann::json(b.closest_abs_error * 1e3) : nlohmann::json(nullptr)},
             {"closest_set_mm", cs}});
    }
    return blocking;
}

/// The JSON file: the inputs, the ranking rule, the first `shown` sets and the sieve failures.
nlohmann::json result_json(const SelectSizesOptions& o, const SelectionRun& run, const SizeSelection& result,
                           std::size_t shown) {
    std::vector<double> smm, cmm;
    for (const double x : run.sieves) smm.push_back(x * 1e3);
    for (const double x : run.spec.candidates) cmm.push_back(x * 1e3);
    nlohmann::json sets = nlohmann::json::array();
    for (std::size_t r = 0; r < shown; ++r) sets.push_back(set_json(result.valid[r], r + 1));
    return {{"sieves_mm", smm},
            {"source", run.source},
            {"cut_mm", o.cut_mm},
            {"tolerance_mm", o.tolerance_mm},
            {"candidates_mm", cmm},
            {"min_sizes", run.spec.min_sizes},
            {"max_sizes", run.spec.max_sizes},
            {"every_size_in_every_sieve", run.spec.every_size_in_every_sieve},
            {"ranking",
             {{"particles_for_specimen", "N = sum_i (fill * V / n) / (pi d_i^3 / 6), equal volume shares"},
              {"specimen_mm", run.box},
              {"fill_fraction", o.fill_fraction}}},
            {"sets_tried", result.sets_tried},
            {"valid_sets_total", result.valid.size()},
            {"sets", sets},
            {"sieve_failures", sieve_failures_json(result)}};
}

/// Checks the options and builds the selection's spec, with the text the report shows.
SelectionRun prepare(const SelectSizesOptions& o) {
    SelectionRun run;
    const SieveSource all = read_sieves(o);
    run.source = all.source;
    if (!(o.cut_mm >= 0.0) || !std::isfinite(o.cut_mm)) throw InputError("", 0, "--cut", "must be >= 0 (mm)");
    if (!(o.tolerance_mm > 0.0) || !std::isfinite(o.tolerance_mm))
        throw InputError("", 0, "--tolerance", "must be > 0 (mm)");
    const double cut = o.cut_mm * 1e-3;
    run.sieves = sieves_above(all.sieves, cut);
    for (const double s : all.sieves)
        if (std::find(run.sieves.begin(), run.sieves.end(), s) == run.sieves.end()) run.dropped.push_back(s);
    if (run.sieves.empty())
        throw InputError("", 0, "--cut",
                         fmt::format("no sieve of {} is above the {:g} mm cut", run.source, o.cut_mm));

    SizeSelectionSpec& spec = run.spec;
    spec.sieves = run.sieves;
    spec.tolerance = o.tolerance_mm * 1e-3;
    spec.every_size_in_every_sieve = !o.allow_zero_k;
    const double below = std::min(cut > 0.0 ? cut : run.sieves.back(), run.sieves.back());
    run.candidates_text =
        !o.diameters.empty() ? listed_diameters(o, below, spec) : grid_diameters(o, below, spec);
    run.box = specimen_box(o);
    if (!(o.fill_fraction > 0.0) || !(o.fill_fraction <= 1.0))
        throw InputError("", 0, "--fill-fraction", "must be in (0, 1]");
    spec.specimen_volume = run.box[0] * run.box[1] * run.box[2] * 1e-9;
    spec.fill_fraction = o.fill_fraction;
    return run;
}

}  // namespace

CLI::App* add_select_sizes_command(CLI::App& app, SelectSizesOptions& o) {
    CLI::App* c = app.add_subcommand("select-sizes",
                                     "Find basic-particle diameters whose integer combinations reproduce the "
                                     "sieve sizes (paper Eqs. 5-8)");
    auto* sieves =
        c->add_option("--sieves", o.sieves, "Sieve sizes, mm, comma-separated (e.g. 6.7,9.5,13.2)");
    auto* measured =
        c->add_option("--measured", o.measured, "Measured PSD CSV (Table 2 layout): use its sieves");
    sieves->excludes(measured);
    measured->excludes(sieves);
    c->add_option("--cut", o.cut_mm,
                  "Keep sieves strictly above this size; basic diameters stay below it (mm)")
        ->capture_default_str();
    c->add_option("--tolerance", o.tolerance_mm, "Tolerance, mm: |sum_i k_mi d_i - D_m| < tolerance")
        ->capture_default_str();
    c->add_option("--grid", o.grid, "Candidate diameters FIRST:LAST:STEP, mm")->capture_default_str();
    c->add_option("--diameters", o.diameters, "Evaluate this one set of diameters (mm, comma-separated)");
    c->add_option("--min-sizes", o.min_sizes, "Fewest diameters in a set")->capture_default_str();
    c->add_option("--max-sizes", o.max_sizes, "Most diameters in a set")->capture_default_str();
    c->add_flag("--allow-zero-k", o.allow_zero_k,
                "Allow k_mi = 0 (default: every size appears in every sieve's combination, as in Eq. 8)");
    c->add_option("--specimen-mm", o.specimen_mm, "Specimen box for the particle count N, mm (X,Y,Z)")
        ->capture_default_str();
    c->add_option("--fill-fraction", o.fill_fraction, "Fill fraction for the particle count N")
        ->capture_default_str();
    c->add_option("--top", o.top, "How many ranked sets to print and write")->capture_default_str();
    c->add_option("--json", o.json, "Write the result as JSON to this file");
    return c;
}

int run_select_sizes_command(const SelectSizesOptions& o, std::ostream& out, std::ostream& err) {
    const SelectionRun run = prepare(o);
    SizeSelection result;
    try {
        result = select_sizes(run.spec);
    } catch (const std::invalid_argument& e) {
        throw InputError("", 0, "--grid", e.what());
    }

    print_header(o, run, result, out);
    const std::size_t shown = std::min(o.top, result.valid.size());
    for (std::size_t r = 0; r < shown; ++r) print_set(result.valid[r], r + 1, out);
    if (shown < result.valid.size())
        out << fmt::format("\n({} more valid sets; --top N shows more)\n", result.valid.size() - shown);
    if (result.valid.empty()) print_no_valid_set(o, run, result, out);
    if (!o.json.empty()) {
        write_file_atomic(o.json, result_json(o, run, result, shown).dump(2) + "\n");
        out << fmt::format("\nwrote {}\n", o.json);
    }
    if (result.valid.empty()) {
        err << fmt::format(
            "error: no set of basic diameters meets every sieve within {:g} mm (see the explanation "
            "above)\n",
            o.tolerance_mm);
        return static_cast<int>(ExitCode::bad_input);
    }
    return 0;
}

}  // namespace ob
