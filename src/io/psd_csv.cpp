#include "io/psd_csv.hpp"

#include "core/error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace ob {

namespace {

const std::string pct_prefix = "pct_E";
const std::string mass_prefix = "mass_g_E";

bool starts_with(const std::string& s, const std::string& prefix) {
    return s.compare(0, prefix.size(), prefix) == 0;
}

/// The energy (kWh/t) written after `prefix` in a column name.
double column_energy(const CsvTable& t, const std::string& column, const std::string& prefix) {
    const std::string text = column.substr(prefix.size());
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(v) ||
        !(v > 0.0))
        throw InputError(
            t.file(), t.header_line(), column,
            "the energy after \"" + prefix + "\" must be a positive number (kWh/t), got \"" + text + "\"");
    return v;
}

bool same_energy(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(a, b); }

std::string energy_label(double kwh_per_t) {
    std::string label = fmt::format("{:.2f}", kwh_per_t);
    double back = 0.0;
    std::from_chars(label.data(), label.data() + label.size(), back);
    if (!same_energy(back, kwh_per_t)) label = fmt::format("{}", kwh_per_t);
    return label;
}

void check_sieve_column(const CsvTable& t) {
    if (t.has_column("sieve_mm")) return;
    std::string cols;
    for (const std::string& c : t.header()) cols += (cols.empty() ? "" : ", ") + c;
    throw InputError(t.file(), t.header_line(), "sieve_mm", "missing column; the columns are: " + cols);
}

/// Reads the header: sieve_mm once, pct_E<e> once per energy (a series of `out` each), mass_g_E<e> at
/// most once per energy. Returns each series' mass column ("" for none).
std::vector<std::string> read_columns(const CsvTable& t, PsdTable& out) {
    const int hl = t.header_line();
    std::vector<std::string> mass_columns;
    std::vector<double> mass_energies;
    int sieve_columns = 0;
    for (const std::string& c : t.header()) {
        if (c == "sieve_mm") {
            if (++sieve_columns > 1) throw InputError(t.file(), hl, c, "duplicate column");
        } else if (starts_with(c, pct_prefix)) {
            const double e = column_energy(t, c, pct_prefix);
            for (const PsdSeries& s : out.series)
                if (same_energy(s.energy, e * joule_per_kg_per_kwh_per_t))
                    throw InputError(t.file(), hl, c, "duplicate energy (also in column " + s.column + ")");
            PsdSeries s;
            s.energy = e * joule_per_kg_per_kwh_per_t;
            s.label = c.substr(pct_prefix.size());
            s.column = c;
            out.series.push_back(std::move(s));
        } else if (starts_with(c, mass_prefix)) {
            const double e = column_energy(t, c, mass_prefix);
            for (std::size_t k = 0; k < mass_energies.size(); ++k)
                if (same_energy(mass_energies[k], e))
                    throw InputError(t.file(), hl, c,
                                     "duplicate energy (also in column " + mass_columns[k] + ")");
            mass_columns.push_back(c);
            mass_energies.push_back(e);
        } else {
            throw InputError(t.file(), hl, c,
                             "unknown column; expected sieve_mm, pct_E<energy kWh/t> and optionally "
                             "mass_g_E<energy kWh/t>");
        }
    }
    if (out.series.empty())
        throw InputError(t.file(), hl, "", "no pct_E<energy> column (retained mass % per specific energy)");
    // Each mass column belongs to a percentage column of the same energy.
    std::vector<std::string> mass_of(out.series.size());
    for (std::size_t k = 0; k < mass_columns.size(); ++k) {
        std::size_t s = 0;
        while (s < out.series.size() &&
               !same_energy(out.series[s].energy, mass_energies[k] * joule_per_kg_per_kwh_per_t))
            ++s;
        if (s == out.series.size())
            throw InputError(t.file(), hl, mass_columns[k], "a mass column without its pct_E column");
        mass_of[s] = mass_columns[k];
    }
    return mass_of;
}

/// Rows: sieves strictly descending, then exactly one pan row (sieve_mm = 0), last.
void read_sieve_rows(const CsvTable& t, PsdTable& out) {
    if (t.rows() < 2)
        throw InputError(t.file(), t.header_line(), "sieve_mm",
                         "needs at least one sieve row and the pan row (0)");
    for (std::size_t r = 0; r < t.rows(); ++r) {
        const double mm = t.number(r, "sieve_mm");
        const bool last = r + 1 == t.rows();
        if (last) {
            if (mm != 0.0)
                throw InputError(t.file(), t.line(r), "sieve_mm",
                                 "the last row must be the pan (sieve_mm = 0), got " + t.text(r, "sieve_mm"));
        } else {
            if (!(mm > 0.0))
                throw InputError(t.file(), t.line(r), "sieve_mm",
                                 mm == 0.0
                                     ? "the pan row (sieve_mm = 0) must be the last row"
                                     : "a sieve aperture must be positive, got " + t.text(r, "sieve_mm"));
            if (!out.aperture.empty() && !(mm * 1e-3 < out.aperture.back()))
                throw InputError(t.file(), t.line(r), "sieve_mm", "sieves must be strictly descending");
            out.aperture.push_back(mm * 1e-3);
        }
        out.class_line.push_back(t.line(r));
    }
}

/// The retained percentages of `series`, each in [0, 100], summing to 100 +- 0.5.
void read_percentages(const CsvTable& t, PsdSeries& series) {
    double sum = 0.0;
    for (std::size_t r = 0; r < t.rows(); ++r) {
        const double p = t.number(r, series.column);
        if (p < 0.0 || p > 100.0)
            throw InputError(t.file(), t.line(r), series.column,
                             "a percentage must be in [0, 100], got " + t.text(r, series.column));
        series.retained_pct.push_back(p);
        sum += p;
    }
    if (std::abs(sum - 100.0) > 0.5)
        throw InputError(t.file(), t.header_line(), series.column,
                         fmt::format("the retained percentages sum to {:.4g}, not 100 (+-0.5)", sum));
}

/// The retained masses of `series` from column `mass` (g in the file, kg here), each >= 0, not all 0,
/// whose shares agree with the percentages to 0.1 %.
void read_masses(const CsvTable& t, const std::string& mass, PsdSeries& series) {
    double total = 0.0;
    for (std::size_t r = 0; r < t.rows(); ++r) {
        const double g = t.number(r, mass);
        if (g < 0.0)
            throw InputError(t.file(), t.line(r), mass, "a mass must be >= 0, got " + t.text(r, mass));
        series.retained_mass.push_back(g * 1e-3);
        total += g;
    }
    if (!(total > 0.0)) throw InputError(t.file(), t.header_line(), mass, "the masses sum to zero");
    for (std::size_t r = 0; r < t.rows(); ++r) {
        const double from_mass = 100.0 * series.retained_mass[r] * 1e3 / total;
        if (std::abs(from_mass - series.retained_pct[r]) > 0.1)
            throw InputError(t.file(), t.line(r), series.column,
                             fmt::format("{} % disagrees with the mass column {} ({:.3f} % of its total)",
                                         t.text(r, series.column), mass, from_mass));
    }
}

}  // namespace

PsdTable parse_psd_csv(const CsvTable& t) {
    PsdTable out;
    out.source = t.file();
    out.header_line = t.header_line();
    check_sieve_column(t);
    const std::vector<std::string> mass_of = read_columns(t, out);
    read_sieve_rows(t, out);
    for (std::size_t s = 0; s < out.series.size(); ++s) {
        read_percentages(t, out.series[s]);
        if (!mass_of[s].empty()) read_masses(t, mass_of[s], out.series[s]);
    }
    return out;
}

PsdTable read_psd_csv(const std::string& file) { return parse_psd_csv(CsvTable::read(file)); }

std::string psd_csv(std::span<const PsdAtEnergy> psds, const std::vector<std::string>& comment) {
    if (psds.empty()) throw std::invalid_argument("psd_csv: nothing to write");
    const std::vector<double>& sieves = psds.front().psd.aperture;
    for (const PsdAtEnergy& p : psds)
        if (p.psd.aperture != sieves || p.psd.retained_pct.size() != sieves.size() + 1)
            throw std::invalid_argument("psd_csv: the distributions must share one sieve series");
    std::string out;
    for (const std::string& line : comment) out += "# " + line + "\n";
    out += "sieve_mm";
    for (const PsdAtEnergy& p : psds) {
        const std::string e = energy_label(p.energy / joule_per_kg_per_kwh_per_t);
        out += ",mass_g_E" + e + ",pct_E" + e;
    }
    out += "\n";
    for (std::size_t k = 0; k <= sieves.size(); ++k) {
        out += k < sieves.size() ? fmt::format("{:.6g}", sieves[k] * 1e3) : std::string("0");
        for (const PsdAtEnergy& p : psds)
            out += fmt::format(",{:.9g},{:.6f}", p.psd.retained_mass[k] * 1e3, p.psd.retained_pct[k]);
        out += "\n";
    }
    return out;
}

}  // namespace ob
