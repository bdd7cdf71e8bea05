// PSD scoring (analysis/score.hpp), the PSD CSV reader/writer (io/psd_csv.hpp) and `orebreak score`.
// Reference: the seed paper's Table 6 scored against its Table 2 gives 1.96, 3.31 and 1.66 percentage
// points (shared/data/README.md); the exact means are 15.71/8, 26.50/8 and 13.31/8 (hand sums of the
// eight |Δ| values, printed below by the CLI). Bad CSV files must give InputError naming file, line and
// column, and exit code 2 from the CLI.
#include "analysis/score.hpp"
#include "cli/cli.hpp"
#include "core/error.hpp"
#include "io/psd_csv.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "support/cli_runner.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace ob;
using namespace ob::test;

namespace {

const std::string measured_csv = OREBREAK_SHARED_DIR "/data/dwt_gold_ore_table2.csv";
const std::string simulated_csv = OREBREAK_SHARED_DIR "/data/paper_simulated_psd_table6.csv";

PsdTable parse(const std::string& text, const std::string& name) {
    return parse_psd_csv(CsvTable::parse(text, name));
}

std::string temp_file(const std::string& name, const std::string& text) {
    const auto dir = ob::test::temp_dir("orebreak_test_score");
    std::filesystem::create_directories(dir);
    const auto path = dir / name;
    std::ofstream(path) << text;
    return path.string();
}

}  // namespace

// The headline check: 1.96 / 3.31 / 1.66 from the shared tables, to the 2 decimals the paper prints, and
// the exact means; the "< 4.75 mm" class lumps the nine finer measured classes (5.62, 12.77, 44.00 %).
TEST(Score, PaperTable6AgainstTable2) {
    const PsdTable measured = read_psd_csv(measured_csv);
    const PsdTable simulated = read_psd_csv(simulated_csv);
    EXPECT_EQ(measured.aperture.size(), 15u);
    EXPECT_EQ(simulated.aperture.size(), 7u);
    const std::vector<EnergyScore> s = score_psd(measured, simulated);
    ASSERT_EQ(s.size(), 3u);
    const char* printed[] = {"1.96", "3.31", "1.66"};
    const double exact[] = {15.71 / 8, 26.50 / 8, 13.31 / 8};
    const double finer[] = {5.62, 12.77, 44.00};
    const char* labels[] = {"0.10", "0.25", "1.00"};
    for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(s[k].label, labels[k]);
        EXPECT_NEAR(s[k].energy, std::stod(labels[k]) * 3600.0, 1e-9);
        EXPECT_EQ(fmt::format("{:.2f}", s[k].paper_score), printed[k]);
        EXPECT_NEAR(s[k].paper_score, exact[k], 1e-12);  // inputs have 2 decimals: rounding only
        ASSERT_EQ(s[k].paper_classes.size(), 8u);
        EXPECT_NEAR(s[k].paper_classes[7].measured, finer[k], 1e-12);
        EXPECT_EQ(s[k].paper_classes[7].aperture, 0.0);
        EXPECT_FALSE(s[k].all_classes_score);  // Table 6 has only the 8 classes
        EXPECT_FALSE(s[k].passing_score);
        EXPECT_EQ(s[k].measured_classes, 16u);
        EXPECT_EQ(s[k].simulated_lacks.size(), 8u);
    }
    EXPECT_NEAR(s[0].paper_classes[0].abs_diff, 18.87 - 14.75, 1e-12);
}

// A table scored against itself scores 0 on both measures; the all-classes score covers 16 classes.
TEST(Score, AgainstItself) {
    const PsdTable measured = read_psd_csv(measured_csv);
    for (const EnergyScore& e : score_psd(measured, measured)) {
        EXPECT_EQ(e.paper_score, 0.0);
        ASSERT_TRUE(e.all_classes_score);
        EXPECT_EQ(*e.all_classes_score, 0.0);
        ASSERT_TRUE(e.passing_score);
        EXPECT_EQ(*e.passing_score, 0.0);
    }
}

// All-classes score when the simulated table has every measured sieve: moving 0.5 percentage points from
// the pan to the 3.35 mm class changes 2 of 16 classes by 0.5 (mean 1/16) and none of the 8 paper
// classes (both are inside "< 4.75 mm").
TEST(Score, AllClassesWhenAvailable) {
    const PsdTable measured = read_psd_csv(measured_csv);
    PsdTable sim = measured;
    sim.source = "sim";
    for (PsdSeries& s : sim.series) {
        s.retained_pct[7] += 0.5;   // 3.35 mm
        s.retained_pct[15] -= 0.5;  // pan
    }
    for (const EnergyScore& e : score_psd(measured, sim)) {
        EXPECT_NEAR(e.paper_score, 0.0, 1e-12);
        ASSERT_TRUE(e.all_classes_score);
        EXPECT_NEAR(*e.all_classes_score, 1.0 / 16, 1e-12);
    }
}

// Passing score by hand: moving 0.5 percentage points from the pan to the 3.35 mm class (retained on 3.35,
// i.e. 3.35-4.75 mm) lowers the % passing 3.35, 2.36, ..., 0.30 mm (8 sieves) by 0.5 and leaves the 7
// coarser ones: 8 * 0.5 / 15. Moving them to the 37.5 mm class lowers the % passing every sieve:
// 15 * 0.5 / 15, while the class differences are the same 1/16 both times. Reference: the definition
// (score.hpp); exact up to rounding.
TEST(Score, PassingScoreByHand) {
    const PsdTable measured = read_psd_csv(measured_csv);
    PsdTable near = measured, far = measured;
    for (PsdSeries& s : near.series) {
        s.retained_pct[7] += 0.5;   // 3.35 mm
        s.retained_pct[15] -= 0.5;  // pan
    }
    for (PsdSeries& s : far.series) {
        s.retained_pct[0] += 0.5;   // 37.5 mm
        s.retained_pct[15] -= 0.5;  // pan
    }
    for (const EnergyScore& e : score_psd(measured, near)) {
        ASSERT_TRUE(e.passing_score);
        EXPECT_NEAR(*e.passing_score, 8 * 0.5 / 15, 1e-12);
    }
    for (const EnergyScore& e : score_psd(measured, far)) {
        ASSERT_TRUE(e.passing_score);
        EXPECT_NEAR(*e.passing_score, 15 * 0.5 / 15, 1e-12);
        ASSERT_TRUE(e.all_classes_score);
        EXPECT_NEAR(*e.all_classes_score, 1.0 / 16, 1e-12);
    }
}

// Lumping a finer series: 45 and 37.5 mm go to the "37.5" class, 31.5 and 26.5 to "26.5", 2 mm and the pan
// to "< 4.75".
TEST(Score, LumpingExtraSieves) {
    const std::string text =
        "sieve_mm,pct_E1.00\n45,1\n37.5,2\n31.5,4\n26.5,8\n19,10\n13.2,10\n9.5,10\n6.7,10\n4.75,10\n2,20\n0,"
        "15\n";
    const PsdTable t = parse(text, "fine.csv");
    const std::vector<double> l = lump_classes(t, 0, paper_score_sieves());
    EXPECT_EQ(l, (std::vector<double>{3, 12, 10, 10, 10, 10, 10, 35}));
}

// Writer and reader agree: two PSDs on the Table 2 series written as CSV and read back.
TEST(Score, CsvRoundTrip) {
    const std::vector<SizedMass> a{{30e-3, 0.05}, {10e-3, 0.03}, {4e-3, 0.008}, {2e-3, 0.012}};
    const std::vector<SizedMass> b{{15e-3, 0.02}, {5e-3, 0.05}, {0.1e-3, 0.03}};
    const std::vector<PsdAtEnergy> psds{{0.1 * 3600, sieve_fragments(a, dwt_sieve_series())},
                                        {1.0 * 3600, sieve_fragments(b, dwt_sieve_series())}};
    const std::string text = psd_csv(psds, {"simulated", "bond group 2"});
    EXPECT_EQ(text.rfind(
                  "# simulated\n# bond group 2\nsieve_mm,mass_g_E0.10,pct_E0.10,mass_g_E1.00,pct_E1.00\n", 0),
              0u);
    const PsdTable t = parse(text, "written.csv");
    ASSERT_EQ(t.series.size(), 2u);
    ASSERT_EQ(t.aperture.size(), 15u);
    for (std::size_t k = 0; k < 15; ++k) EXPECT_TRUE(same_sieve(t.aperture[k], dwt_sieve_series()[k])) << k;
    for (std::size_t s = 0; s < 2; ++s) {
        EXPECT_NEAR(t.series[s].energy, psds[s].energy, 1e-9);
        for (std::size_t k = 0; k < 16; ++k) {
            EXPECT_NEAR(t.series[s].retained_pct[k], psds[s].psd.retained_pct[k], 1e-6);
            EXPECT_NEAR(t.series[s].retained_mass[k], psds[s].psd.retained_mass[k], 1e-12);
        }
    }
    EXPECT_EQ(t.series[0].label, "0.10");
    EXPECT_EQ(t.series[1].label, "1.00");
    // Our own PSD has every measured sieve, so both scores are available.
    const std::vector<EnergyScore> s = score_psd(read_psd_csv(measured_csv), t);
    ASSERT_EQ(s.size(), 2u);
    EXPECT_TRUE(s[1].all_classes_score);
    EXPECT_EQ(s[1].label, "1.00");
}

struct BadCsv {
    const char* what;
    const char* from;
    const char* to;
    int line;
    const char* key;
    const char* message;  // a fragment of the message
};

// Malformed measured tables (Table 2 with one edit; its header is line 4, the 37.5 mm row line 5).
TEST(Score, MalformedCsvNamesFileLineAndColumn) {
    const BadCsv cases[] = {
        {"no sieve column", "sieve_mm,mass", "size_mm,mass", 4, "sieve_mm", "missing column"},
        {"energy not a number", "pct_E0.10", "pct_Ex", 4, "pct_Ex", "positive number"},
        {"duplicate energy", "pct_E0.25", "pct_E0.100", 4, "pct_E0.100", "duplicate energy"},
        {"duplicate column", "pct_E0.25", "pct_E0.10", 4, "pct_E0.10", "duplicate column"},
        {"unknown column", "mass_g_E0.10", "weight_E0.10", 4, "weight_E0.10", "unknown column"},
        {"mass without percentages", "pct_E1.00", "pct_E2.00", 4, "mass_g_E1.00", "without its pct_E"},
        {"mass not a number", "742.20", "74x2.20", 6, "mass_g_E0.10", "finite number"},
        {"percentage not a number", "39.41", "39.4l", 6, "pct_E0.10", "finite number"},
        {"percentage above 100", "39.41", "139.41", 6, "pct_E0.10", "[0, 100]"},
        {"percentages do not sum to 100", "39.41", "38.41", 4, "pct_E0.10", "sum to"},
        {"percentages disagree with masses", "742.20", "642.20", 5, "pct_E0.10", "disagrees"},
        {"sieves not descending", "19.00,", "29.00,", 7, "sieve_mm", "descending"},
        {"negative sieve", "26.50,", "-26.50,", 6, "sieve_mm", "positive"},
        {"no pan row", "0,18.20", "0.2,18.20", 20, "sieve_mm", "pan"},
        {"missing field", "0,18.20,0.97,", "0,18.20,", 20, "", "fields"},
    };
    for (const BadCsv& c : cases) {
        SCOPED_TRACE(c.what);
        const std::string text = edited(measured_csv, c.from, c.to);
        try {
            parse(text, "bad.csv");
            ADD_FAILURE() << "no error";
        } catch (const InputError& e) {
            EXPECT_EQ(e.file(), "bad.csv");
            EXPECT_EQ(e.line(), c.line) << e.what();
            EXPECT_EQ(e.key(), c.key) << e.what();
            EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
        }
    }
}

// Tables that are well formed but cannot be scored together: a simulated energy with no measured series,
// and a simulated table without one of the paper's sieves (6.7 mm merged into 4.75 mm). Table 6's
// header is its line 3.
TEST(Score, MismatchedTables) {
    const PsdTable measured = read_psd_csv(measured_csv);
    try {
        score_psd(measured, parse(edited(simulated_csv, "pct_E0.25", "pct_E0.50"), "sim.csv"));
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(e.file(), "sim.csv");
        EXPECT_EQ(e.line(), 3);
        EXPECT_EQ(e.key(), "pct_E0.50");
        EXPECT_NE(std::string(e.what()).find("0.10, 0.25, 1.00"), std::string::npos) << e.what();
    }
    std::string text = edited(simulated_csv, "6.70,2.08,4.59,19.34\n", "");
    const auto pos = text.find("4.75,1.78,3.32,11.85");
    ASSERT_NE(pos, std::string::npos);
    text.replace(pos, 20, "4.75,3.86,7.91,31.19");
    try {
        score_psd(measured, parse(text, "sim.csv"));
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(e.file(), "sim.csv");
        EXPECT_EQ(e.key(), "sieve_mm");
        EXPECT_NE(std::string(e.what()).find("missing 6.7 mm"), std::string::npos) << e.what();
    }
}

// The subcommand prints the three scores to the paper's 2 decimals, and the 8-class table.
TEST(ScoreCli, SharedTables) {
    const CliResult r = cli({"score", "--measured", measured_csv, "--simulated", simulated_csv});
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("0.10 kWh/t: 1.96  0.25 kWh/t: 3.31  1.00 kWh/t: 1.66"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("paper score (8 classes):            1.96"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("< 4.75 mm           5.62         6.69     1.07"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("not available"), std::string::npos) << r.out;
}

// Bad input is exit code 2 with the file:line: column message; so are a missing file and a missing option.
TEST(ScoreCli, BadInputExitCode2) {
    const std::string bad = temp_file("bad_table2.csv", edited(measured_csv, "39.41", "39.4l"));
    CliResult r = cli({"score", "--measured", bad, "--simulated", simulated_csv});
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("error: " + bad + ":6: pct_E0.10: expected a finite number"), std::string::npos)
        << r.err;

    r = cli({"score", "--measured", "/nonexistent/table.csv", "--simulated", simulated_csv});
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("/nonexistent/table.csv"), std::string::npos) << r.err;

    r = cli({"score", "--measured", measured_csv});
    EXPECT_EQ(r.code, 2);
}
