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
    // Sieves.
    std::vector<double> all_sieves;  // m
    std::string source;
    if (!o.measured.empty()) {
        const PsdTable t = read_psd_csv(o.measured);
        all_sieves = t.aperture;
        source = o.measured;
    } else if (!o.sieves.empty()) {
        const std::vector<double> mm = parse_number_list(o.sieves, "--sieves");
        for (std::size_t i = 0; i < mm.size(); ++i) {
            if (!(mm[i] > 0.0))
                throw InputError("", 0, "--sieves", fmt::format("\"{}\": sieve sizes must be > 0", o.sieves));
            for (std::size_t j = 0; j < i; ++j)
                if (std::abs(mm[i] - mm[j]) < 1e-3)
                    throw InputError("", 0, "--sieves",
                                     fmt::format("\"{}\": {:g} mm is listed twice", o.sieves, mm[i]));
        }
        all_sieves = to_m(mm);
        source = "--sieves";
    } else {
        throw InputError("", 0, "--sieves",
                         "give the sieve sizes (--sieves 6.7,9.5,...) or --measured FILE.csv");
    }
    if (!(o.cut_mm >= 0.0) || !std::isfinite(o.cut_mm)) throw InputError("", 0, "--cut", "must be >= 0 (mm)");
    if (!(o.tolerance_mm > 0.0) || !std::isfinite(o.tolerance_mm))
        throw InputError("", 0, "--tolerance", "must be > 0 (mm)");
    const double cut = o.cut_mm * 1e-3;
    const std::vector<double> sieves = sieves_above(all_sieves, cut);
    std::vector<double> dropped;
    for (const double s : all_sieves)
        if (std::find(sieves.begin(), sieves.end(), s) == sieves.end()) dropped.push_back(s);
    if (sieves.empty())
        throw InputError("", 0, "--cut",
                         fmt::format("no sieve of {} is above the {:g} mm cut", source, o.cut_mm));

    // Candidates.
    SizeSelectionSpec spec;
    spec.sieves = sieves;
    spec.tolerance = o.tolerance_mm * 1e-3;
    spec.every_size_in_every_sieve = !o.allow_zero_k;
    const double below = std::min(cut > 0.0 ? cut : sieves.back(), sieves.back());
    std::string candidates_text;
    if (!o.diameters.empty()) {
        std::vector<double> d = to_m(parse_number_list(o.diameters, "--diameters"));
        std::sort(d.begin(), d.end());
        for (std::size_t i = 0; i < d.size(); ++i) {
            if (!(d[i] > 0.0) || !(d[i] < below))
                throw InputError("", 0, "--diameters",
                                 fmt::format("\"{}\": every diameter must be > 0 and below {:g} mm",
                                             o.diameters, below * 1e3));
            if (i > 0 && std::abs(d[i] - d[i - 1]) < 1e-6)
                throw InputError("", 0, "--diameters",
                                 fmt::format("\"{}\": a diameter is listed twice", o.diameters));
        }
        spec.candidates = d;
        spec.min_sizes = spec.max_sizes = d.size();
        candidates_text = fmt::format("the one set d = ({}) mm", mm_list(d));
    } else {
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
        candidates_text = fmt::format("{} diameters {} mm (grid {} mm, below {:g} mm), sets of {}-{} sizes",
                                      spec.candidates.size(), mm_list(spec.candidates, " "), o.grid,
                                      below * 1e3, o.min_sizes, o.max_sizes);
    }
    const std::vector<double> box = parse_number_list(o.specimen_mm, "--specimen-mm");
    if (box.size() != 3 || !(box[0] > 0.0) || !(box[1] > 0.0) || !(box[2] > 0.0))
        throw InputError("", 0, "--specimen-mm",
                         fmt::format("\"{}\": expected three sizes > 0 (mm)", o.specimen_mm));
    if (!(o.fill_fraction > 0.0) || !(o.fill_fraction <= 1.0))
        throw InputError("", 0, "--fill-fraction", "must be in (0, 1]");
    spec.specimen_volume = box[0] * box[1] * box[2] * 1e-9;
    spec.fill_fraction = o.fill_fraction;

    SizeSelection result;
    try {
        result = select_sizes(spec);
    } catch (const std::invalid_argument& e) {
        throw InputError("", 0, "--grid", e.what());
    }

    // Report.
    out << fmt::format("select-sizes: {} sieves {} mm (from {}; sieves above the {:g} mm cut", sieves.size(),
                       mm_list(sieves), source, o.cut_mm);
    out << (dropped.empty() ? std::string(")\n") : fmt::format("; dropped {} mm)\n", mm_list(dropped)));
    out << fmt::format("  candidates: {}\n", candidates_text);
    out << fmt::format("  valid: |sum_i k_mi d_i - D_m| < {:g} mm for every sieve, {}\n", o.tolerance_mm,
                       spec.every_size_in_every_sieve ? "every size in every sieve (k_mi >= 1, as Eq. 8)"
                                                      : "k_mi >= 0 (--allow-zero-k)");
    out << fmt::format(
        "  ranking: fewest sizes; then fewest particles N to fill {} x {} x {} mm at fill fraction "
        "{:g} with equal volume shares; then largest |error|, mean |error|, sum k\n",
        box[0], box[1], box[2], o.fill_fraction);
    out << fmt::format("  {} sets tried, {} valid\n", result.sets_tried, result.valid.size());

    const std::size_t shown = std::min(o.top, result.valid.size());
    for (std::size_t r = 0; r < shown; ++r) {
        const SizeSet& s = result.valid[r];
        out << fmt::format(
            "\n#{}  d = ({}) mm   N = {:.0f}   max |error| {:.2f} mm   mean |error| {:.2f} mm   sum k "
            "= {}\n",
            r + 1, mm_list(s.diameters), s.particles_for_specimen, s.max_abs_error * 1e3,
            s.mean_abs_error * 1e3, s.total_k);
        out << fmt::format("    {:>9}", "sieve mm");
        for (const double d : s.diameters) out << fmt::format(" {:>6}", fmt::format("k({:g})", d * 1e3));
        out << fmt::format(" {:>8} {:>9}\n", "sum mm", "error mm");
        for (const SieveCombination& c : s.rows) {
            out << fmt::format("    {:>9g}", c.sieve * 1e3);
            for (const int k : c.k) out << fmt::format(" {:>6}", k);
            out << fmt::format(" {:>8g} {:>+9.2f}\n", c.sum * 1e3, c.error * 1e3);
        }
    }
    if (shown < result.valid.size())
        out << fmt::format("\n({} more valid sets; --top N shows more)\n", result.valid.size() - shown);

    nlohmann::json blocking = nlohmann::json::array();
    if (result.valid.empty()) {
        out << fmt::format("\nno valid set: no set of {} meets every sieve within {:g} mm.\n",
                           candidates_text, o.tolerance_mm);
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

    if (!o.json.empty()) {
        std::vector<double> smm, cmm;
        for (const double x : sieves) smm.push_back(x * 1e3);
        for (const double x : spec.candidates) cmm.push_back(x * 1e3);
        nlohmann::json sets = nlohmann::json::array();
        for (std::size_t r = 0; r < shown; ++r) sets.push_back(set_json(result.valid[r], r + 1));
        nlohmann::json j = {
            {"sieves_mm", smm},
            {"source", source},
            {"cut_mm", o.cut_mm},
            {"tolerance_mm", o.tolerance_mm},
            {"candidates_mm", cmm},
            {"min_sizes", spec.min_sizes},
            {"max_sizes", spec.max_sizes},
            {"every_size_in_every_sieve", spec.every_size_in_every_sieve},
            {"ranking",
             {{"particles_for_specimen", "N = sum_i (fill * V / n) / (pi d_i^3 / 6), equal volume shares"},
              {"specimen_mm", box},
              {"fill_fraction", o.fill_fraction}}},
            {"sets_tried", result.sets_tried},
            {"valid_sets_total", result.valid.size()},
            {"sets", sets},
            {"sieve_failures", blocking}};
        write_file_atomic(o.json, j.dump(2) + "\n");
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
