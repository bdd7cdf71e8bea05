// The A·b fit (analysis/breakage_fit.hpp), the drop-weight summary reader (io/drop_weight_summary.hpp)
// and `orebreak fit-ab`.
// References: exact synthetic data from t10 = A (1 − exp(−b Ecs)) (recovered to 1e-6 relative: the fit
// polishes to rounding, so any looser agreement would be a bug); noisy synthetic data with a fixed seed
// (estimates within 3 reported standard errors, and interval coverage over many draws); an independent
// brute-force scan of b on the seed paper's Table 2 t10 values (the least-squares optimum to the scan's
// 1e-5 t/kWh step); t10 of Table 2 by hand (semi-log between the 4.75 and 3.35 mm sieves at 4.108 mm).
#include "analysis/breakage_fit.hpp"
#include "core/error.hpp"
#include "io/breakage_json.hpp"
#include "io/drop_weight_summary.hpp"
#include "io/psd_csv.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/cli_runner.hpp"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <unistd.h>
#include <fstream>
#include <random>
#include <stdexcept>

using namespace ob;
using namespace ob::test;

namespace {

const std::string measured_csv = OREBREAK_SHARED_DIR "/data/dwt_gold_ore_table2.csv";

std::vector<T10Point> exact(double A, double b, std::initializer_list<double> energies) {
    std::vector<T10Point> p;
    for (const double e : energies) p.push_back({e, A * (1.0 - std::exp(-b * e))});
    return p;
}

/// Standard normal deviates from a fixed-seed engine by Box–Muller (portable, unlike
/// std::normal_distribution).
class Normal {
public:
    explicit Normal(std::uint64_t seed) : m_engine(seed) {}
    double operator()() {
        const double u1 = (static_cast<double>(m_engine() >> 11) + 0.5) * 0x1.0p-53;
        const double u2 = static_cast<double>(m_engine() >> 11) * 0x1.0p-53;
        return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
    }

private:
    std::mt19937_64 m_engine;
};

std::string temp_file(const std::string& name, const std::string& text) {
    const auto dir =
        std::filesystem::temp_directory_path() / ("orebreak_test_breakage_fit_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto path = dir / name;
    std::ofstream(path) << text;
    return path.string();
}

/// Table 2's t10 values (hand calculation): % passing 4.75 mm and 3.35 mm are the sums of the finer
/// retained percentages (5.62 / 4.45, 12.77 / 10.21, 44.00 / 35.37, each / the column total), and
/// t10 = P(3.35) + (P(4.75) − P(3.35)) ln(4.108/3.35) / ln(4.75/3.35).
double hand_t10(double p475, double p335, double total) {
    const double x = std::log(std::sqrt(45.0 * 37.5) / 10.0 / 3.35) / std::log(4.75 / 3.35);
    return 100.0 / total * (p335 + x * (p475 - p335));
}

}  // namespace

// Exact data with A inside the bound: A, b and A·b back to 1e-6 relative (here to ~1e-12), zero residuals.
TEST(BreakageFit, ExactSyntheticRecovered) {
    for (const auto& [A, b] :
         std::vector<std::pair<double, double>>{{60.0, 1.5}, {45.0, 0.8}, {72.0, 3.0}, {30.0, 0.2}}) {
        const std::vector<T10Point> p = exact(A, b, {0.1, 0.25, 1.0});
        const AbFit f = fit_ab(p);
        EXPECT_FALSE(f.A_at_bound);
        EXPECT_NEAR(f.A, A, 1e-6 * A);
        EXPECT_NEAR(f.b, b, 1e-6 * b);
        EXPECT_NEAR(f.Ab, A * b, 1e-6 * A * b);
        ASSERT_TRUE(f.se_A);
        EXPECT_LT(*f.se_A, 1e-6 * A);
        EXPECT_EQ(f.dof, 1);
        for (const double r : f.residual) EXPECT_LT(std::abs(r), 1e-8);
    }
}

// Exact data that want A > 100: the constrained optimum has A on the bound and b at the stationary point
// of S(100, b) (its derivative in b vanishes); A carries no standard error and dof = n − 1.
TEST(BreakageFit, BoundIsActive) {
    const std::vector<T10Point> p = exact(130.0, 0.3, {0.1, 0.25, 0.5, 1.0});
    const AbFit f = fit_ab(p);
    EXPECT_TRUE(f.A_at_bound);
    EXPECT_EQ(f.A, 100.0);
    EXPECT_FALSE(f.se_A);
    EXPECT_EQ(f.dof, 3);
    double grad = 0.0;
    for (const T10Point& q : p)
        grad += (q.t10 - t10_model(f.A, f.b, q.ecs)) * f.A * q.ecs * std::exp(-f.b * q.ecs);
    EXPECT_LT(std::abs(grad), 1e-9);
    // And it is the best A = 100 curve: nudging b either way raises S.
    double s0 = 0.0, s1 = 0.0, s2 = 0.0;
    for (const T10Point& q : p) {
        s0 += std::pow(q.t10 - t10_model(100, f.b, q.ecs), 2);
        s1 += std::pow(q.t10 - t10_model(100, f.b * (1 + 1e-4), q.ecs), 2);
        s2 += std::pow(q.t10 - t10_model(100, f.b * (1 - 1e-4), q.ecs), 2);
    }
    EXPECT_LT(s0, s1);
    EXPECT_LT(s0, s2);
    // A lower bound moves with --a-max.
    EXPECT_EQ(fit_ab(p, 80.0).A, 80.0);
}

// Noisy data (σ = 0.5 % on 8 energies, fixed seed): each estimate within 3 of its reported standard
// errors of the truth; over 400 draws the ±t(0.975, 6 dof) = ±2.447 SE intervals of A, b and A·b cover the
// truth in about 95 % of draws (accepted 90-99 %: binomial sd ~1.1 % plus the linearisation's bias).
TEST(BreakageFit, NoisyWithinReportedUncertainty) {
    const double A = 60.0, b = 1.2, sigma = 0.5;
    const std::vector<double> energies{0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0, 2.0};
    Normal noise(20240611);
    int cover_A = 0, cover_b = 0, cover_Ab = 0;
    const int draws = 400;
    for (int d = 0; d < draws; ++d) {
        std::vector<T10Point> p;
        for (const double e : energies) p.push_back({e, A * (1.0 - std::exp(-b * e)) + sigma * noise()});
        const AbFit f = fit_ab(p);
        ASSERT_TRUE(f.se_A);
        EXPECT_EQ(f.dof, 6);
        if (d == 0) {
            EXPECT_LT(std::abs(f.A - A), 3 * *f.se_A) << f.A << " +- " << *f.se_A;
            EXPECT_LT(std::abs(f.b - b), 3 * f.se_b) << f.b << " +- " << f.se_b;
            EXPECT_LT(std::abs(f.Ab - A * b), 3 * f.se_Ab) << f.Ab << " +- " << f.se_Ab;
            EXPECT_GT(f.residual_sd, 0.2);
            EXPECT_LT(f.residual_sd, 1.0);
        }
        cover_A += std::abs(f.A - A) < 2.447 * *f.se_A;
        cover_b += std::abs(f.b - b) < 2.447 * f.se_b;
        cover_Ab += std::abs(f.Ab - A * b) < 2.447 * f.se_Ab;
    }
    for (const int c : {cover_A, cover_b, cover_Ab}) {
        EXPECT_GE(c, 0.90 * draws) << c;
        EXPECT_LE(c, 0.99 * draws) << c;
    }
}

// Bad or uninformative data.
TEST(BreakageFit, RejectsBadData) {
    EXPECT_THROW(fit_ab(exact(60, 1, {0.1, 0.25})), std::invalid_argument);        // 2 energies
    EXPECT_THROW(fit_ab(exact(60, 1, {0.1, 0.25, 0.25})), std::invalid_argument);  // 2 distinct
    EXPECT_THROW(fit_ab(std::vector<T10Point>{{0.1, 5}, {0.2, 101}, {1, 40}}), std::invalid_argument);
    EXPECT_THROW(fit_ab(std::vector<T10Point>{{-0.1, 5}, {0.2, 10}, {1, 40}}), std::invalid_argument);
    EXPECT_THROW(fit_ab(std::vector<T10Point>{{0.1, 0}, {0.2, 0}, {1, 0}}), std::invalid_argument);
    // t10 falling with energy: the best curve is the constant (b -> infinity), reported as such.
    EXPECT_THROW(fit_ab(std::vector<T10Point>{{0.1, 30}, {0.25, 20}, {1, 10}}), std::domain_error);
}

// Table 2: t10 from the sieve curve (hand values) and the fit. The data want A slightly above 100 (the
// unconstrained optimum is A ≈ 113, b ≈ 0.44 by the same brute-force scan), so A sits on the bound; b is
// checked against the brute-force scan, and the fitted curve reproduces the three t10 values within 0.5 %
// (residuals ~0.2-0.3 %).
TEST(BreakageFit, Table2) {
    const PsdTable t = read_psd_csv(measured_csv);
    ASSERT_EQ(t.series.size(), 3u);
    std::vector<double> pct_sum;
    for (const PsdSeries& s : t.series) {
        double sum = 0.0;
        for (const double x : s.retained_pct) sum += x;
        pct_sum.push_back(sum);
    }
    const double t10_hand[] = {hand_t10(5.62, 4.45, pct_sum[0]), hand_t10(12.77, 10.21, pct_sum[1]),
                               hand_t10(44.00, 35.37, pct_sum[2])};
    std::vector<T10Point> p;
    for (std::size_t s = 0; s < 3; ++s) {
        const TFamily tf = t_family(psd_from_table(t, s), fraction_original_size(45e-3, 37.5e-3));
        ASSERT_TRUE(tf.t10 && tf.t2 && tf.t75);
        EXPECT_NEAR(*tf.t10, t10_hand[s], 1e-9) << s;
        EXPECT_LT(*tf.t2, 100.0);
        EXPECT_GT(*tf.t2, *tf.t4);
        EXPECT_GT(*tf.t10, *tf.t25);
        EXPECT_GT(*tf.t50, *tf.t75);
        p.push_back({t.series[s].energy / 3600.0, *tf.t10});
    }
    EXPECT_NEAR(p[0].t10, 5.13, 0.01);
    EXPECT_NEAR(p[1].t10, 11.71, 0.01);
    EXPECT_NEAR(p[2].t10, 40.41, 0.01);

    const AbFit f = fit_ab(p);
    EXPECT_LE(f.A, 100.0);
    EXPECT_TRUE(f.A_at_bound);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(f.fitted[i], p[i].t10, 0.5) << i;
    // Brute force: b on a 1e-5 grid with A(b) = min(100, Σ t f / Σ f²).
    double best_s = 1e300, best_b = 0.0;
    for (int i = 1; i < 200000; ++i) {
        const double b = i * 1e-5;
        double tf = 0, ff = 0;
        for (const T10Point& q : p) {
            const double fq = 1 - std::exp(-b * q.ecs);
            tf += q.t10 * fq;
            ff += fq * fq;
        }
        const double A = std::min(100.0, tf / ff);
        double s = 0;
        for (const T10Point& q : p) s += std::pow(q.t10 - A * (1 - std::exp(-b * q.ecs)), 2);
        if (s < best_s) {
            best_s = s;
            best_b = b;
        }
    }
    EXPECT_NEAR(f.b, best_b, 1e-5);
    EXPECT_LE(f.rss, best_s * (1 + 1e-12));
    EXPECT_NEAR(f.Ab, 100.0 * best_b, 1e-3);
    EXPECT_GT(f.se_b, 0.0);
    EXPECT_LT(f.se_b, 0.05);
}

// A table's t10 points are its series' t10 at their energies (the hand values above), and a breakage
// response fits them as fit_ab does; with fewer than three energies, or data fit_ab refuses, it has no fit
// and says why. The JSON carries the points either way.
TEST(BreakageFit, TablePointsAndResponse) {
    const PsdTable t = read_psd_csv(measured_csv);
    const std::vector<T10Point> p = table_t10_points(t, fraction_original_size(45e-3, 37.5e-3));
    ASSERT_EQ(p.size(), 3u);
    EXPECT_NEAR(p[0].ecs, 0.10, 1e-12);
    EXPECT_NEAR(p[2].ecs, 1.00, 1e-12);
    EXPECT_NEAR(p[0].t10, 5.13, 0.01);
    EXPECT_NEAR(p[1].t10, 11.71, 0.01);
    EXPECT_NEAR(p[2].t10, 40.41, 0.01);
    // A size below the finest sieve (t10 at 0.1 mm) is not read from the curve: no points.
    EXPECT_TRUE(table_t10_points(t, 1e-3).empty());

    const BreakageResponse r = breakage_response(p);
    ASSERT_TRUE(r.fit.has_value()) << r.note;
    const AbFit direct = fit_ab(p);
    EXPECT_EQ(r.fit->b, direct.b);
    EXPECT_EQ(r.fit->Ab, direct.Ab);
    EXPECT_TRUE(r.note.empty());

    const BreakageResponse two = breakage_response({p[0], p[1], {p[1].ecs, p[1].t10 + 1.0}});
    EXPECT_FALSE(two.fit.has_value());
    EXPECT_NE(two.note.find("has 2"), std::string::npos) << two.note;
    const BreakageResponse flat = breakage_response({{0.1, 0.0}, {0.25, 0.0}, {1.0, 0.0}});
    EXPECT_FALSE(flat.fit.has_value());
    EXPECT_EQ(flat.note.rfind("no fit: ", 0), 0u) << flat.note;

    BreakageComparison c;
    c.original_size = 41.08e-3;
    c.simulated = r;
    c.measured = two;
    const nlohmann::json j = breakage_comparison_json(c);
    EXPECT_NEAR(j["original_size_mm"].get<double>(), 41.08, 1e-12);
    EXPECT_EQ(j["simulated"]["Ab"].get<double>(), direct.Ab);
    EXPECT_EQ(j["simulated"]["points"].size(), 3u);
    EXPECT_EQ(j["measured"]["points"].size(), 3u);
    EXPECT_FALSE(j["measured"].contains("Ab"));
    EXPECT_EQ(j["measured"]["note"], two.note);
}

// The summary.json reader: per test the mean Ecs of the replicates and the t-family; a missing key is an
// InputError naming it.
TEST(DropWeightSummary, ReadsTestsAndNamesMissingKeys) {
    const std::string good = R"({"scenario": "drop_weight", "tests": [
      {"label": "0.10", "t10": 5.0, "original_size_mm": 41.08,
       "t_family": {"t2": 40, "t4": 20, "t10": 5.0, "t25": 2, "t50": 1, "t75": null},
       "replicates": [{"specific_energy_kwh_t": 0.09}, {"specific_energy_kwh_t": 0.11}]}]})";
    const std::vector<SimulatedBreakage> s = parse_drop_weight_summary(good, "summary.json");
    ASSERT_EQ(s.size(), 1u);
    EXPECT_EQ(s[0].label, "0.10");
    EXPECT_NEAR(s[0].ecs_kwh_t, 0.10, 1e-12);
    EXPECT_EQ(s[0].replicates, 2u);
    EXPECT_EQ(*s[0].t.t10, 5.0);
    EXPECT_FALSE(s[0].t.t75);
    std::string bad = good;
    bad.replace(bad.find("specific_energy_kwh_t"), 21, "energy");
    try {
        parse_drop_weight_summary(bad, "summary.json");
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(e.key(), "tests[0].replicates[0].specific_energy_kwh_t");
        EXPECT_EQ(e.file(), "summary.json");
    }
    EXPECT_THROW(parse_drop_weight_summary("{not json", "x.json"), InputError);
    EXPECT_THROW(parse_drop_weight_summary(R"({"scenario": "impact"})", "x.json"), InputError);
}

// The command on Table 2, on --points and on a run summary.
TEST(FitAbCli, MeasuredPointsAndSimulated) {
    const std::string json = temp_file("fit.json", "");
    const CliResult r = cli({"fit-ab", "--measured", measured_csv, "--json", json});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("A   = 100.000 (on its bound"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("original size 41.08 mm"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("t-family"), std::string::npos) << r.out;
    const nlohmann::json j = nlohmann::json::parse(read_text(json));
    EXPECT_EQ(j["A"].get<double>(), 100.0);
    EXPECT_TRUE(j["A_at_bound"].get<bool>());
    EXPECT_EQ(j["points"].size(), 3u);
    EXPECT_TRUE(j["points"][0].contains("t_family"));

    const CliResult pts =
        cli({"fit-ab", "--points", "0.1:8.3575,0.25:18.7626,1:46.6122"});  // A = 60, b = 1.5 (4 decimals)
    ASSERT_EQ(pts.code, 0) << pts.err;
    EXPECT_NE(pts.out.find("A   = 60.0"), std::string::npos) << pts.out;

    std::string summary = R"({"scenario": "drop_weight", "tests": [)";
    const double e[] = {0.1, 0.25, 1.0};
    for (int i = 0; i < 3; ++i) {
        const double t10 = 60 * (1 - std::exp(-1.5 * e[i]));
        summary +=
            fmt::format(R"({}{{"label": "{}", "t10": {}, "original_size_mm": 41.08, "t_family": {{"t2": null,
            "t4": null, "t10": {}, "t25": null, "t50": null, "t75": null}}, "replicates": [{{"specific_energy_kwh_t": {}}}]}})",
                        i ? "," : "", e[i], t10, t10, e[i]);
    }
    summary += "]}";
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("orebreak_test_breakage_fit_" + std::to_string(::getpid())) / "run";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "summary.json") << summary;
    const CliResult sim = cli({"fit-ab", "--simulated", dir.string()});
    ASSERT_EQ(sim.code, 0) << sim.err << sim.out;
    EXPECT_NE(sim.out.find("A   = 60.000"), std::string::npos) << sim.out;
    EXPECT_NE(sim.out.find("b   = 1.5000"), std::string::npos) << sim.out;
}

// Bad input: exit 2 with the file or option named.
TEST(FitAbCli, BadInputExitsTwo) {
    const std::string summary = temp_file("bad_summary.json", R"({"scenario": "drop_weight", "tests": []})");
    const std::vector<std::vector<std::string>> cases{
        {"fit-ab", "--measured", "no_such_file.csv"},
        {"fit-ab", "--points", "0.1:5,0.25:11"},      // fewer than 3 energies
        {"fit-ab", "--points", "0.1:5,0.1:6,0.1:7"},  // 3 points, 1 energy
        {"fit-ab", "--points", "0.1:5,abc,1:40"},
        {"fit-ab", "--points", "0.1:5,0.25:150,1:40"},
        {"fit-ab", "--simulated", "no_such_dir"},
        {"fit-ab", "--simulated", summary},
        {"fit-ab", "--measured", measured_csv, "--fraction-mm", "37.5,45"},
        {"fit-ab", "--measured", measured_csv, "--original-size-mm", "-1"},
        {"fit-ab"},
    };
    for (const auto& args : cases) {
        const CliResult r = cli(args);
        EXPECT_EQ(r.code, 2) << args.back() << "\n" << r.out << r.err;
        EXPECT_FALSE(r.err.empty()) << args.back();
    }
    const CliResult few = cli({"fit-ab", "--points", "0.1:5,0.25:11"});
    EXPECT_NE(few.err.find("3 or more distinct energies"), std::string::npos) << few.err;
}
