// Basic-particle size selection (analysis/size_selection.hpp) and `orebreak select-sizes`.
// References: the seed paper §4.1.2 (sieves 6.7 .. 37.5 mm above the 4.75 mm cut, tolerance 1 mm, basic
// diameters below 4.75 mm, the choice d = (1, 2, 3) mm and its Eq. 8 k matrix), as transcribed in
// shared/data/paper_model.toml [size_selection]; the k search is checked against brute-force enumeration.
// Sizes are integers of 1 µm inside, so the comparisons below are exact to that resolution (1e-9 m).
#include "analysis/size_selection.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "support/cli_runner.hpp"

#include <cmath>
#include <filesystem>
#include <unistd.h>
#include <fstream>
#include <stdexcept>

using namespace ob;
using namespace ob::test;

namespace {

constexpr double mm = 1e-3;
const std::string measured_csv = OREBREAK_SHARED_DIR "/data/dwt_gold_ore_table2.csv";

std::vector<double> to_m(std::initializer_list<double> v) {
    std::vector<double> out;
    for (const double x : v) out.push_back(x * mm);
    return out;
}

const std::vector<double> paper_sieves = to_m({37.5, 26.5, 19.0, 13.2, 9.5, 6.7});

SizeSelectionSpec paper_spec() {
    SizeSelectionSpec s;
    s.sieves = paper_sieves;
    s.candidates = diameter_grid(0.5 * mm, 5.0 * mm, 0.5 * mm, 4.75 * mm);
    s.tolerance = 1.0 * mm;
    s.min_sizes = 1;
    s.max_sizes = 4;
    return s;
}

bool same_sizes(const std::vector<double>& a, const std::vector<double>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (std::abs(a[i] - b[i]) > 1e-9) return false;
    return true;
}

const SizeSet* find_set(const SizeSelection& r, const std::vector<double>& d) {
    for (const SizeSet& s : r.valid) {
        if (s.diameters.size() != d.size()) continue;
        bool same = true;
        for (std::size_t i = 0; i < d.size(); ++i) same = same && std::abs(s.diameters[i] - d[i]) < 1e-9;
        if (same) return &s;
    }
    return nullptr;
}

std::string temp_path(const std::string& name) {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("orebreak_test_size_selection_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    return (dir / name).string();
}

}  // namespace

// The grid and the cut: 0.5:5:0.5 mm below 4.75 mm is 0.5 .. 4.5 mm; Table 2's sieves above the 4.75 mm
// cut are the paper's six, 37.5 .. 6.7 mm (the cut sieve itself and the pan drop out).
TEST(SizeSelection, GridAndCut) {
    const std::vector<double> g = diameter_grid(0.5 * mm, 5.0 * mm, 0.5 * mm, 4.75 * mm);
    ASSERT_EQ(g.size(), 9u);
    for (std::size_t i = 0; i < g.size(); ++i) EXPECT_NEAR(g[i], 0.5 * mm * (i + 1), 1e-12);
    const std::vector<double> table2 = to_m({37.5, 26.5, 19, 13.2, 9.5, 6.7, 4.75, 3.35, 2.36, 0.3, 0.0});
    const std::vector<double> kept = sieves_above(table2, 4.75 * mm);
    ASSERT_EQ(kept.size(), paper_sieves.size());
    for (std::size_t i = 0; i < kept.size(); ++i) EXPECT_NEAR(kept[i], paper_sieves[i], 1e-12);
    EXPECT_THROW(diameter_grid(0.5 * mm, 0.1 * mm, 0.5 * mm, 1.0), std::invalid_argument);
    EXPECT_THROW(diameter_grid(0.5 * mm, 5 * mm, 0.0, 1.0), std::invalid_argument);
}

// The paper's Eq. 8 matrix (paper_model.toml) is a valid solution for d = (1, 2, 3) mm at 1 mm: its rows
// sum to 6, 9, 13, 19, 26, 37 mm (hand sums), every |error| < 1 mm and every k >= 1.
TEST(SizeSelection, PaperEq8MatrixIsValid) {
    const toml::table t = toml::parse_file(OREBREAK_SHARED_DIR "/data/paper_model.toml");
    const toml::table& s = *t["size_selection"].as_table();
    std::vector<double> sieves, d;
    for (const auto& x : *s["sieves_mm"].as_array()) sieves.push_back(x.value<double>().value() * mm);
    for (const auto& x : *s["diameters_mm"].as_array()) d.push_back(x.value<double>().value() * mm);
    std::vector<std::vector<int>> k;
    for (const auto& row : *s["k"].as_array()) {
        k.emplace_back();
        for (const auto& x : *row.as_array())
            k.back().push_back(static_cast<int>(x.value<int64_t>().value()));
    }
    const double tol = s["tolerance_mm"].value<double>().value() * mm;
    const KMatrixCheck c = check_k_matrix(d, sieves, k, tol, true);
    EXPECT_TRUE(c.valid);
    const double sums[] = {6, 9, 13, 19, 26, 37};
    ASSERT_EQ(c.rows.size(), 6u);
    for (std::size_t m = 0; m < 6; ++m) EXPECT_NEAR(c.rows[m].sum, sums[m] * mm, 1e-9) << m;
    // A row that misses by 1 mm or more is rejected: 37.5 mm as 1 + 3·2 + 9·3 = 34 mm.
    k[5] = {1, 3, 9};
    EXPECT_FALSE(check_k_matrix(d, sieves, k, tol, true).valid);
}

// The search finds d = (1, 2, 3) mm among the valid sets for the paper's sieves and tolerance, every row
// within 1 mm with every k >= 1. Its rows are the nearest sums with the fewest particles: 6.7 -> 7
// (k = 2, 1, 1), 9.5 -> 9 (9 and 10 tie at 0.5 mm; 9 needs 4 particles, 10 needs 5), 13.2 -> 13,
// 19 -> 19, 26.5 -> 26 (26 and 27 tie; both need 10 particles, the smaller sum wins), 37.5 -> 37.
TEST(SizeSelection, PaperSieveSetHasOneTwoThree) {
    const SizeSelection r = select_sizes(paper_spec());
    EXPECT_EQ(r.sets_tried, 9u + 36u + 84u + 126u);  // C(9,1..4)
    const SizeSet* s = find_set(r, to_m({1, 2, 3}));
    ASSERT_NE(s, nullptr);
    const double sums[] = {37, 26, 19, 13, 9, 7};  // mm, for 37.5, 26.5, 19, 13.2, 9.5, 6.7
    ASSERT_EQ(s->rows.size(), 6u);
    for (std::size_t m = 0; m < 6; ++m) {
        const SieveCombination& c = s->rows[m];
        EXPECT_NEAR(c.sieve, paper_sieves[m], 1e-12);
        EXPECT_LT(std::abs(c.error), 1.0 * mm);
        double sum = 0.0;
        for (std::size_t i = 0; i < 3; ++i) {
            EXPECT_GE(c.k[i], 1);
            sum += c.k[i] * s->diameters[i];
        }
        EXPECT_NEAR(sum, c.sum, 1e-9);
        EXPECT_NEAR(c.sum - c.sieve, c.error, 1e-9);
        EXPECT_NEAR(c.sum, sums[m] * mm, 1e-9) << m;
    }
    EXPECT_EQ(s->rows[5].k, (std::vector<int>{2, 1, 1}));
    EXPECT_EQ(s->rows[4].particles, 4);
}

// Ranking: fewest sizes first; among the one-size sets 0.5, 1 and 1.5 mm are valid (2 mm is not: 19 mm
// lies exactly 1 mm from 18 and 20), and 1.5 mm needs the fewest particles. Every listed set really is
// valid, and the order respects (sizes, N).
TEST(SizeSelection, RankingAndValidity) {
    const SizeSelectionSpec spec = paper_spec();
    const SizeSelection r = select_sizes(spec);
    ASSERT_GE(r.valid.size(), 3u);
    EXPECT_TRUE(same_sizes(r.valid[0].diameters, to_m({1.5})));
    EXPECT_TRUE(same_sizes(r.valid[1].diameters, to_m({1.0})));
    EXPECT_TRUE(same_sizes(r.valid[2].diameters, to_m({0.5})));
    EXPECT_EQ(r.valid[3].diameters.size(), 2u);
    EXPECT_EQ(find_set(r, to_m({2.0})), nullptr);
    // N for 1.5 mm: 0.574 · 40·40·39 mm³ / (π 1.5³/6 mm³) = 20,269 (hand calculation).
    EXPECT_NEAR(r.valid[0].particles_for_specimen, 0.574 * 40 * 40 * 39 / (M_PI * 1.5 * 1.5 * 1.5 / 6), 1e-6);
    for (std::size_t i = 0; i < r.valid.size(); ++i) {
        const SizeSet& s = r.valid[i];
        for (const SieveCombination& c : s.rows) {
            EXPECT_LT(std::abs(c.error), spec.tolerance);
            for (const int k : c.k) EXPECT_GE(k, 1);
        }
        if (i > 0) {
            const SizeSet& p = r.valid[i - 1];
            EXPECT_TRUE(p.diameters.size() < s.diameters.size() ||
                        (p.diameters.size() == s.diameters.size() &&
                         p.particles_for_specimen <= s.particles_for_specimen));
        }
    }
}

// k >= 1 everywhere (the paper's Eq. 8) versus k >= 0: (2, 3, 4) mm cannot make 6.7 mm with every size
// (the smallest such sum is 9 mm) but can with zeros allowed (7 = 3 + 4).
TEST(SizeSelection, EverySizeOption) {
    const std::vector<double> d = to_m({2, 3, 4});
    EXPECT_FALSE(best_combination(d, 6.7 * mm, 1.0 * mm, true));
    const auto c = best_combination(d, 6.7 * mm, 1.0 * mm, false);
    ASSERT_TRUE(c);
    EXPECT_NEAR(c->sum, 7.0 * mm, 1e-9);  // 3 + 4, 0.3 mm off (6 = 2 + 4 is 0.7 mm off)
    EXPECT_EQ(c->particles, 2);
    EXPECT_NEAR(closest_approach(d, 6.7 * mm, true), 2.3 * mm, 1e-9);
}

// The dynamic programme against brute force: for sets of two or three diameters on a 0.1 mm grid and
// sieves up to 20 mm, the best |error| and the fewest particles at it agree with exhaustive enumeration
// of every k vector (k_i <= (D + tol) / d_i).
TEST(SizeSelection, KSearchMatchesBruteForce) {
    const std::vector<std::vector<double>> sets{to_m({0.7, 1.9}), to_m({1.1, 2.3, 3.4}),
                                                to_m({0.4, 2.5, 4.1}), to_m({1.3, 1.7, 4.6})};
    const std::vector<double> sieves = to_m({5.3, 6.7, 9.5, 13.2, 19.0});
    for (const bool every : {true, false})
        for (const double tol : {0.05 * mm, 0.3 * mm, 1.0 * mm})
            for (const auto& d : sets)
                for (const double D : sieves) {
                    long best_err = -1;
                    int best_count = 0;
                    const int lo = every ? 1 : 0;
                    const int hi0 = static_cast<int>((D + tol) / d[0]) + 1,
                              hi1 = static_cast<int>((D + tol) / d[1]) + 1;
                    const int hi2 = d.size() > 2 ? static_cast<int>((D + tol) / d[2]) + 1 : lo;
                    for (int a = lo; a <= hi0; ++a)
                        for (int b = lo; b <= hi1; ++b)
                            for (int c = lo; c <= hi2; ++c) {
                                const long sum = std::lround(
                                    (a * d[0] + b * d[1] + (d.size() > 2 ? c * d[2] : 0.0)) * 1e6);
                                const long err = std::labs(sum - std::lround(D * 1e6));
                                if (err >= std::lround(tol * 1e6)) continue;
                                const int count = a + b + (d.size() > 2 ? c : 0);
                                if (best_err < 0 || err < best_err ||
                                    (err == best_err && count < best_count)) {
                                    best_err = err;
                                    best_count = count;
                                }
                            }
                    const auto r = best_combination(d, D, tol, every);
                    ASSERT_EQ(r.has_value(), best_err >= 0) << D << " " << tol << " " << every;
                    if (!r) continue;
                    EXPECT_NEAR(std::abs(r->error), best_err * 1e-6, 1e-9) << D;
                    EXPECT_EQ(r->particles, best_count) << D;
                }
}

// An infeasible tolerance: on the 0.5 mm grid every sum is a multiple of 0.5 mm, so 6.7 and 13.2 mm miss
// by at least 0.2 mm and 0.01 mm cannot be met; the result names those two sieves as failed by every set
// with the closest approach 0.2 mm, while 9.5, 19, 26.5 and 37.5 mm are met by some sets.
TEST(SizeSelection, InfeasibleToleranceIsExplained) {
    SizeSelectionSpec spec = paper_spec();
    spec.tolerance = 0.01 * mm;
    const SizeSelection r = select_sizes(spec);
    EXPECT_TRUE(r.valid.empty());
    ASSERT_EQ(r.sieves.size(), 6u);
    for (const SieveBlock& b : r.sieves) {
        const bool blocked = std::abs(b.sieve - 6.7 * mm) < 1e-9 || std::abs(b.sieve - 13.2 * mm) < 1e-9;
        if (blocked) {
            EXPECT_EQ(b.sets_failing, r.sets_tried) << b.sieve;
            EXPECT_NEAR(b.closest_abs_error, 0.2 * mm, 1e-9) << b.sieve;
        } else {
            EXPECT_LT(b.sets_failing, r.sets_tried) << b.sieve;
        }
    }
}

TEST(SizeSelection, BadArguments) {
    SizeSelectionSpec spec = paper_spec();
    spec.candidates = to_m({1, 7});  // 7 mm is not below the 6.7 mm sieve
    EXPECT_THROW(select_sizes(spec), std::invalid_argument);
    spec = paper_spec();
    spec.tolerance = 0.0;
    EXPECT_THROW(select_sizes(spec), std::invalid_argument);
    spec = paper_spec();
    spec.min_sizes = 3;
    spec.max_sizes = 2;
    EXPECT_THROW(select_sizes(spec), std::invalid_argument);
    spec = paper_spec();
    spec.sieves.clear();
    EXPECT_THROW(select_sizes(spec), std::invalid_argument);
}

// The command on Table 2: the default cut keeps the paper's six sieves; the one set (1, 2, 3) is valid;
// --json is machine-readable with the k rows.
TEST(SelectSizesCli, PaperSievesFromTable2) {
    const std::string json = temp_path("select.json");
    const CliResult r = cli({"select-sizes", "--measured", measured_csv, "--top", "3", "--json", json});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("6 sieves 37.5, 26.5, 19, 13.2, 9.5, 6.7 mm"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("#1  d = (1.5) mm"), std::string::npos) << r.out;
    const nlohmann::json j = nlohmann::json::parse(read_text(json));
    EXPECT_EQ(j["sets"].size(), 3u);
    EXPECT_EQ(j["sieves_mm"].size(), 6u);
    EXPECT_EQ(j["sets"][0]["rows"].size(), 6u);

    const CliResult one =
        cli({"select-sizes", "--sieves", "6.7,9.5,13.2,19,26.5,37.5", "--diameters", "1,2,3"});
    ASSERT_EQ(one.code, 0) << one.err;
    EXPECT_NE(one.out.find("#1  d = (1, 2, 3) mm"), std::string::npos) << one.out;
}

// No solution: exit 2, and the explanation names the sieves that cannot be met.
TEST(SelectSizesCli, InfeasibleExplained) {
    const CliResult r = cli({"select-sizes", "--measured", measured_csv, "--tolerance", "0.01"});
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.out.find("sieve 6.7 mm: cannot be met by any set"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("sieve 13.2 mm: cannot be met by any set"), std::string::npos) << r.out;
    EXPECT_NE(r.err.find("no set of basic diameters"), std::string::npos) << r.err;
}

// Bad input: exit 2 with a message naming the file or the option.
TEST(SelectSizesCli, BadInputExitsTwo) {
    const std::vector<std::vector<std::string>> cases{
        {"select-sizes", "--measured", "no_such_file.csv"},
        {"select-sizes", "--sieves", "6.7,abc"},
        {"select-sizes", "--sieves", ""},
        {"select-sizes", "--sieves", "6.7,-9.5"},
        {"select-sizes", "--sieves", "6.7,6.7"},
        {"select-sizes", "--sieves", "3,4"},
        {"select-sizes", "--sieves", "6.7,9.5", "--grid", "1:0.5:0.5"},
        {"select-sizes", "--sieves", "6.7,9.5", "--tolerance", "0"},
        {"select-sizes", "--sieves", "6.7,9.5", "--diameters", "1,8"},
        {"select-sizes"},
    };
    for (const auto& args : cases) {
        const CliResult r = cli(args);
        EXPECT_EQ(r.code, 2) << args.back() << "\n" << r.out << r.err;
        EXPECT_FALSE(r.err.empty()) << args.back();
    }
    const CliResult r = cli({"select-sizes", "--sieves", "6.7,abc"});
    EXPECT_NE(r.err.find("--sieves"), std::string::npos) << r.err;
    const CliResult f = cli({"select-sizes", "--measured", "no_such_file.csv"});
    EXPECT_NE(f.err.find("no_such_file.csv"), std::string::npos) << f.err;
}
