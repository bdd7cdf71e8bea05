#include "io/platen_test_output.hpp"

#include <fmt/format.h>

#include <cmath>

namespace ob {

std::string platen_curve_csv(const PlatenTestResult& r) {
    std::string out =
        "time_s,travel_m,platen_strain,force_moving_n,force_fixed_n,stress_pa,axial_strain_mid,"
        "lateral_strain_mid,volumetric_strain,bonds_broken_tension,bonds_broken_shear\n";
    for (const PlatenCurvePoint& c : r.curve)
        out += fmt::format("{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{},{}\n", c.time,
                           c.travel, c.strain, c.force_top, c.force_bottom, c.stress, c.axial_strain_mid,
                           c.lateral_strain_mid, c.volumetric_strain, c.broken_tension, c.broken_shear);
    return out;
}

std::string platen_curve_plot_script(const PlatenTestResult& r, PlatenTest test, const std::string& title,
                                     const std::string& png_name) {
    const bool ucs = test == PlatenTest::uniaxial_compression;
    std::string out;
    out += fmt::format("# orebreak: {} curve. Run: gnuplot {}\n", ucs ? "stress-strain" : "load-displacement",
                       png_name.substr(0, png_name.size() - 4) + ".gp");
    out += "set terminal pngcairo size 960,640 font ',11'\n";
    out += fmt::format("if (!exists('outname')) outname = '{}'\nset output outname\n", png_name);
    out += fmt::format("set title \"{}\" noenhanced\n", title);
    out += "set grid\nset key left top\n$d << EOD\n";
    for (const PlatenCurvePoint& c : r.curve) {
        if (ucs)
            out +=
                fmt::format("{:.6g} {:.6g} {:.6g} {:.6g} {:.6g}\n", c.strain * 1e3, c.stress * 1e-6,
                            c.axial_strain_mid * 1e3, c.lateral_strain_mid * 1e3, c.volumetric_strain * 1e3);
        else
            out += fmt::format("{:.6g} {:.6g} {:.6g}\n", c.travel * 1e3,
                               0.5 * (c.force_top + c.force_bottom) * 1e-3, c.stress * 1e-6);
    }
    out += "EOD\n";
    // Without a peak (the run ended before failing) the label gives the largest stress, not a strength.
    const std::string no_peak =
        fmt::format("set label 1 \"no peak by the end ({}): largest {:.4g} MPa\" at graph 0.45, graph 0.1\n",
                    r.end_reason, r.peak_stress * 1e-6);
    if (ucs) {
        out += "set xlabel 'strain (1e-3; > 0 shortening / widening)'\nset ylabel 'axial stress (MPa)'\n";
        out += r.reached_stop
                   ? fmt::format(
                         "set label 1 \"UCS {:.4g} MPa, E {:.4g} GPa, nu {:.3f}\" at graph 0.55, graph 0.1\n",
                         r.peak_stress * 1e-6, r.youngs_modulus * 1e-9, r.poisson_ratio)
                   : no_peak;
        out +=
            "plot $d using 1:2 with lines lw 2 lc rgb '#1f77b4' title 'platen strain', \\\n"
            "     $d using 3:2 with lines lw 2 lc rgb '#2ca02c' title 'axial (middle third)', \\\n"
            "     $d using (-$4):2 with lines lw 2 lc rgb '#d62728' title 'lateral (middle third), negated', "
            "\\\n"
            "     $d using 5:2 with lines lw 1 dt 2 lc rgb '#9467bd' title 'volumetric'\n";
    } else {
        out +=
            "set xlabel 'platen travel (mm)'\nset ylabel 'load (kN)'\nset y2label 'indirect tensile stress "
            "(MPa)'\n";
        // The right axis is the left one in MPa: sigma_t = 2 F / (pi D t).
        const double k = 2.0e3 / (pi * r.geometry.diameter * r.geometry.thickness) * 1e-6;
        out += fmt::format(
            "set ytics nomirror\nset y2tics format '%.3g'\nset link y2 via y*{0:.9g} inverse y/{0:.9g}\n", k);
        out += r.reached_stop ? fmt::format("set label 1 \"BTS {:.4g} MPa\" at graph 0.6, graph 0.1\n",
                                            r.peak_stress * 1e-6)
                              : no_peak;
        out +=
            "plot $d using 1:2 with lines lw 2 lc rgb '#1f77b4' title 'load (right axis: 2F / (pi D t))'\n";
    }
    return out;
}

nlohmann::json platen_test_json(const PlatenTestResult& r, PlatenTest test,
                                const std::optional<PlatenTestResult>& half) {
    const bool ucs = test == PlatenTest::uniaxial_compression;
    nlohmann::json j;
    const PlatenGeometry& g = r.geometry;
    j["platen_gap_m"] = g.gap;
    if (ucs)
        j["cross_section_m2"] = g.area;
    else
        j["disc"] = {{"diameter_m", g.diameter},
                     {"thickness_m", g.thickness},
                     {"thickness_to_diameter", g.thickness / g.diameter}};
    j["dt_s"] = r.dt;
    j["steps"] = r.steps;
    j["platen_speed_m_s"] = r.platen_speed;
    j["strain_rate_per_s"] = r.platen_speed / g.gap;
    j["end_reason"] = r.end_reason;
    j["bulk_density_kg_m3"] = r.bulk_density;
    j["peak_force_n"] = r.peak_force;
    j["strain_at_peak"] = r.strain_at_peak;
    // The strength and the moduli at half of it exist only once the load has fallen after a peak; a run
    // that ended on max_strain or max_time still rising gives its largest stress, not a strength.
    j["peak_reached"] = r.reached_stop;
    j["largest_stress_pa"] = r.peak_stress;
    auto peak_value = [&](double x) { return r.reached_stop ? nlohmann::json(x) : nlohmann::json(nullptr); };
    if (ucs) {
        j["ucs_pa"] = peak_value(r.peak_stress);
        j["youngs_modulus_pa"] = peak_value(r.youngs_modulus);
        j["youngs_modulus_mid_pa"] = peak_value(r.youngs_modulus_mid);
        j["poisson_ratio"] = peak_value(r.poisson_ratio);
        j["wave_speed_m_s"] = r.wave_speed;
        j["platen_speed_to_wave_speed"] = r.speed_ratio;
    } else {
        j["bts_pa"] = peak_value(r.peak_stress);
    }
    j["bonds"] = r.bonds;
    j["bonds_broken"] = {{"tension", r.broken_tension}, {"shear", r.broken_shear}};
    j["state_hash"] = fmt::format("{:016x}", r.state_hash);
    if (half) {
        const double change = r.peak_stress > 0.0 ? (half->peak_stress - r.peak_stress) / r.peak_stress : 0.0;
        nlohmann::json h{{"strain_rate_per_s", half->platen_speed / g.gap},
                         {"peak_stress_pa", half->peak_stress},
                         {"peak_change", change},
                         {"steps", half->steps}};
        if (ucs) h["youngs_modulus_pa"] = half->youngs_modulus;
        j["rate_check"] = h;
    }
    return j;
}

}  // namespace ob
