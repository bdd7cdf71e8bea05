#include "io/psd_plot.hpp"

#include <fmt/format.h>

#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <filesystem>

extern char** environ;

namespace ob {

namespace {

/// gnuplot's plot command over `items`, one per continued line.
std::string plot_command(const std::vector<std::string>& items) {
    std::string out = "plot ";
    for (std::size_t k = 0; k < items.size(); ++k)
        out += items[k] + (k + 1 < items.size() ? ", \\\n     " : "\n");
    return out;
}

}  // namespace

std::vector<PlotSeries> plot_series(const PsdTable& table, bool measured, const std::string& prefix) {
    std::vector<PlotSeries> out;
    for (std::size_t s = 0; s < table.series.size(); ++s) {
        const PsdSeries& ps = table.series[s];
        PlotSeries p;
        p.label = fmt::format("{} {} kWh/t", prefix, ps.label);
        p.measured = measured;
        p.colour = static_cast<int>(s);
        double retained = 0.0;
        for (std::size_t c = 0; c < table.aperture.size() && c < ps.retained_pct.size(); ++c) {
            retained += ps.retained_pct[c];
            p.size_mm.push_back(table.aperture[c] * 1e3);
            p.passing_pct.push_back(std::clamp(100.0 - retained, 0.0, 100.0));
        }
        out.push_back(std::move(p));
    }
    return out;
}

std::string psd_plot_script(const std::vector<PlotSeries>& series, const std::string& title,
                            const std::string& png_name) {
    static const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
    std::string out;
    out += "# orebreak: simulated vs measured size distribution. Run: gnuplot psd_plot.gp\n";
    out += "set terminal pngcairo size 960,640 font ',11'\n";
    out += fmt::format("if (!exists('outname')) outname = '{}'\nset output outname\n", png_name);
    out += fmt::format("set title \"{}\" noenhanced\n", title);
    out += "set logscale x\nset xlabel 'sieve size (mm)'\nset ylabel 'cumulative passing (%)'\n";
    out += "set yrange [0:100]\nset xrange [0.2:50]\nset grid xtics ytics mxtics\nset key left top\n";
    for (std::size_t k = 0; k < series.size(); ++k) {
        out += fmt::format("$d{} << EOD\n", k);
        for (std::size_t i = 0; i < series[k].size_mm.size(); ++i)
            out += fmt::format("{:.6g} {:.6g}\n", series[k].size_mm[i], series[k].passing_pct[i]);
        out += "EOD\n";
    }
    std::vector<std::string> items;
    // Bands first, under the lines and points.
    for (std::size_t k = 0; k < series.size(); ++k) {
        const PlotSeries& s = series[k];
        if (s.band_low_pct.empty() || s.band_low_pct.size() != s.size_mm.size() ||
            s.band_high_pct.size() != s.size_mm.size())
            continue;
        out += fmt::format("$b{} << EOD\n", k);
        for (std::size_t i = 0; i < s.size_mm.size(); ++i)
            out += fmt::format("{:.6g} {:.6g} {:.6g}\n", s.size_mm[i], s.band_low_pct[i], s.band_high_pct[i]);
        out += "EOD\n";
        // One legend entry for all the bands: the shade's colour says whose it is.
        const std::string title = items.empty() ? "title \"90 % band of resampled tests\"" : "notitle";
        items.push_back(fmt::format(
            "$b{} using 1:2:3 with filledcurves lc rgb '{}' fs transparent solid 0.18 noborder {}", k,
            colours[static_cast<std::size_t>(s.colour) % 6], title));
    }
    for (std::size_t k = 0; k < series.size(); ++k) {
        const PlotSeries& s = series[k];
        const char* c = colours[static_cast<std::size_t>(s.colour) % 6];
        items.push_back(fmt::format("$d{} using 1:2 with {} lc rgb '{}' {} title \"{}\" noenhanced", k,
                                    s.measured ? "points" : "linespoints", c,
                                    s.measured ? "pt 7 ps 1.3" : "lw 2 pt 6 ps 0.8", s.label));
    }
    return out + plot_command(items);
}

std::string t10_plot_script(const BreakageComparison& c, const std::string& title,
                            const std::string& png_name) {
    struct Side {
        const BreakageResponse* r;
        const char* name;
        const char* colour;
    };
    const Side sides[] = {{&c.simulated, "simulated", "#1f77b4"}, {&c.measured, "measured", "#d62728"}};
    double e_max = 0.0;
    for (const Side& s : sides)
        for (const T10Point& p : s.r->points) e_max = std::max(e_max, p.ecs);
    std::string out;
    out += "# orebreak: t10 against the specific comminution energy. Run: gnuplot t10_plot.gp\n";
    out += "set terminal pngcairo size 800,560 font ',11'\n";
    out += fmt::format("if (!exists('outname')) outname = '{}'\nset output outname\n", png_name);
    out += fmt::format("set title \"{}\" noenhanced\n", title);
    out += fmt::format("set xlabel 'Ecs (kWh/t)'\nset ylabel 't10 (%, original size {:.4g} mm)'\n",
                       c.original_size * 1e3);
    out += fmt::format("set xrange [0:{:.6g}]\nset yrange [0:100]\nset grid\nset key left top\n",
                       e_max > 0.0 ? 1.2 * e_max : 1.0);
    out += "set samples 200\n";
    std::vector<std::string> items;
    for (std::size_t k = 0; k < 2; ++k) {
        const Side& s = sides[k];
        if (s.r->points.empty()) continue;
        out += fmt::format("$t{} << EOD\n", k);
        for (const T10Point& p : s.r->points) out += fmt::format("{:.6g} {:.6g}\n", p.ecs, p.t10);
        out += "EOD\n";
        items.push_back(fmt::format("$t{} using 1:2 with points pt 7 ps 1.4 lc rgb '{}' title \"{}\"", k,
                                    s.colour, s.name));
        if (s.r->fit) {
            const AbFit& f = *s.r->fit;
            items.push_back(
                fmt::format("{:.9g} * (1 - exp(-{:.9g} * x)) with lines lw 2 lc rgb '{}' title \"{} fit: A = "
                            "{:.1f} %, b = "
                            "{:.3f} t/kWh, A·b = {:.1f}\"",
                            f.A, f.b, s.colour, s.name, f.A, f.b, f.Ab));
        }
    }
    if (items.empty()) return out;
    return out + plot_command(items);
}

std::string run_gnuplot(const std::string& script_path, const std::string& png_name) {
    const std::filesystem::path script = std::filesystem::absolute(script_path);
    // gnuplot writes a temporary file that is renamed once complete (atomic output).
    const std::filesystem::path png = script.parent_path() / png_name;
    const std::string cd = "cd '" + script.parent_path().string() + "'; outname = '" + png_name + ".tmp'";
    const std::string file = script.string();
    char* argv[] = {const_cast<char*>("gnuplot"), const_cast<char*>("-e"), const_cast<char*>(cd.c_str()),
                    const_cast<char*>(file.c_str()), nullptr};
    pid_t pid = 0;
    if (posix_spawnp(&pid, "gnuplot", nullptr, nullptr, argv, environ) != 0)
        return "gnuplot was not found on PATH (install it with tools/setup.sh); the script is kept";
    int status = 0;
    if (waitpid(pid, &status, 0) < 0) return "waiting for gnuplot failed";
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return "gnuplot failed on " + file;
    std::error_code ec;
    std::filesystem::rename(png.string() + ".tmp", png, ec);
    if (ec) return "could not rename the plot to " + png.string() + ": " + ec.message();
    return {};
}

}  // namespace ob
