// Sieving and the t-family (analysis/psd.hpp): class boundaries, mass conservation, cumulative passing,
// and t10 by semi-log interpolation against hand-computed values; the end-to-end chain bonds -> fragments
// -> sizes -> PSD conserves the specimen mass. References: the definitions in psd.hpp and
// reference/models.md §3 (t10 = % passing 1/10 of the original size √(45 · 37.5) mm).
#include "analysis/fragment_size.hpp"
#include "analysis/fragments.hpp"
#include "analysis/psd.hpp"
#include "io/csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

using namespace ob;

namespace {

constexpr double mm = 1e-3;

}  // namespace

// The default series is the measured table's sieve column, value for value.
TEST(Psd, SeriesIsTable2) {
    const CsvTable t = CsvTable::read(OREBREAK_SHARED_DIR "/data/dwt_gold_ore_table2.csv");
    const std::vector<double> s = dwt_sieve_series();
    ASSERT_EQ(s.size() + 1, t.rows());  // + the pan row
    for (std::size_t k = 0; k < s.size(); ++k) EXPECT_EQ(s[k], t.number(k, "sieve_mm") * 1e-3) << k;
    EXPECT_EQ(t.number(s.size(), "sieve_mm"), 0.0);
}

// A fragment is retained on D_m when D_m <= size < D_{m-1}: a size equal to an aperture stays on that sieve,
// the next double below passes it; oversize stays on the top sieve; below the finest sieve is the pan.
TEST(Psd, ClassBoundaries) {
    const std::vector<double> sieves{10 * mm, 5 * mm, 2 * mm};
    const std::vector<SizedMass> f{{50 * mm, 1.0}, {10 * mm, 2.0}, {std::nextafter(10 * mm, 0.0), 4.0},
                                   {5 * mm, 8.0},  {2 * mm, 16.0}, {std::nextafter(2 * mm, 0.0), 32.0},
                                   {0.0, 64.0}};
    const Psd p = sieve_fragments(f, sieves);
    EXPECT_EQ(p.retained_mass, (std::vector<double>{3.0, 12.0, 16.0, 96.0}));
    EXPECT_EQ(p.total_mass, 127.0);
    EXPECT_EQ(p.largest_size, 50 * mm);
    EXPECT_EQ(p.fragment_count, 7u);
    EXPECT_EQ(p.passing_pct[0], 100.0 * 124.0 / 127.0);
    EXPECT_EQ(p.passing_pct[2], 100.0 * 96.0 / 127.0);
}

// Mass conservation: the retained masses sum to the input total, exactly with dyadic masses (every
// partial sum exact), and the retained percentages to 100 (to rounding, 1e-12); passing + retained above
// = 100 at every sieve.
TEST(Psd, MassConservation) {
    std::vector<SizedMass> f;
    double input = 0.0;
    for (int k = 0; k < 500; ++k) {
        const double size = 0.1 * mm * (1 + (k * 7919) % 450);  // 0.1 .. 45 mm
        const double mass = static_cast<double>(1 + (k * 31) % 97) / 1024.0;
        f.push_back({size, mass});
        input += mass;
    }
    const Psd p = sieve_fragments(f, dwt_sieve_series());
    double sum = 0.0, pct = 0.0;
    for (std::size_t k = 0; k < p.retained_mass.size(); ++k) {
        sum += p.retained_mass[k];
        pct += p.retained_pct[k];
    }
    EXPECT_EQ(sum, input);
    EXPECT_EQ(p.total_mass, input);
    EXPECT_NEAR(pct, 100.0, 1e-12);
    double above = 0.0;
    for (std::size_t m = 0; m < p.aperture.size(); ++m) {
        above += p.retained_pct[m];
        EXPECT_NEAR(p.passing_pct[m] + above, 100.0, 1e-12) << m;
    }
}

// t10 of a hand-made distribution on the Table 2 series: 50 % at 30 mm, 30 % at 10 mm, 8 % at 4 mm (on
// 3.35) and 12 % at 2 mm (on 1.7): passing 4.75 mm = 20 %, passing 3.35 mm = 12 %. Original size
// √(45 · 37.5) = 41.0792 mm, so t10 is P(4.10792 mm) = 12 + 8 ln(4.10792/3.35) / ln(4.75/3.35) = 16.6727 %
// (hand-computed). t2 = P(20.54 mm) = 50 (flat between 19 and 26.5); t4 = P(10.27 mm) between 9.5 mm (20 %)
// and 13.2 mm (50 %); t25 = P(1.643 mm) = 0 (between 1.18 and 1.7, both 0); t75 = P(0.548 mm) = 0.
TEST(Psd, T10HandComputed) {
    const std::vector<SizedMass> f{{30 * mm, 50.0}, {10 * mm, 30.0}, {4 * mm, 8.0}, {2 * mm, 12.0}};
    const Psd p = sieve_fragments(f, dwt_sieve_series());
    const double d0 = fraction_original_size(45 * mm, 37.5 * mm);
    EXPECT_NEAR(d0, 41.0792 * mm, 1e-4 * mm);
    const auto t10 = t_n(p, d0, 10);
    ASSERT_TRUE(t10);
    EXPECT_NEAR(*t10, 12 + 8 * std::log(d0 / 10 / (3.35 * mm)) / std::log(4.75 / 3.35), 1e-12);
    EXPECT_NEAR(*t10, 16.6727, 1e-4);
    const TFamily t = t_family(p, d0);
    EXPECT_NEAR(*t.t2, 50.0, 1e-12);
    EXPECT_NEAR(*t.t4, 20 + 30 * std::log(d0 / 4 / (9.5 * mm)) / std::log(13.2 / 9.5), 1e-12);
    EXPECT_EQ(*t.t10, *t10);
    EXPECT_EQ(*t.t25, 0.0);
    EXPECT_EQ(*t.t50, 0.0);
    EXPECT_EQ(*t.t75, 0.0);
}

// The curve at the sieves is the sieve value; above the top sieve it runs (semi-log) to 100 % at the
// largest fragment; below the finest sieve it is not defined; a smaller original size that puts t75 below
// 0.3 mm gives no t75.
TEST(Psd, CurveEnds) {
    const std::vector<SizedMass> f{{60 * mm, 20.0}, {30 * mm, 60.0}, {0.1 * mm, 20.0}};
    const Psd p = sieve_fragments(f, dwt_sieve_series());
    EXPECT_EQ(*percent_passing(p, 37.5 * mm), 80.0);
    EXPECT_EQ(*percent_passing(p, 26.5 * mm), 20.0);
    EXPECT_NEAR(*percent_passing(p, 45 * mm), 80 + 20 * std::log(45 / 37.5) / std::log(60 / 37.5), 1e-12);
    EXPECT_EQ(*percent_passing(p, 70 * mm), 100.0);
    EXPECT_EQ(*percent_passing(p, 0.3 * mm), 20.0);
    EXPECT_FALSE(percent_passing(p, 0.29 * mm));
    EXPECT_FALSE(t_family(p, 20 * mm).t75);
}

TEST(Psd, BadInput) {
    const std::vector<SizedMass> f{{1 * mm, 1.0}};
    EXPECT_THROW(sieve_fragments(f, std::vector<double>{}), std::invalid_argument);
    EXPECT_THROW(sieve_fragments(f, std::vector<double>{2 * mm, 3 * mm}), std::invalid_argument);
    EXPECT_THROW(sieve_fragments(f, std::vector<double>{2 * mm, -1 * mm}), std::invalid_argument);
    EXPECT_THROW(sieve_fragments(std::vector<SizedMass>{{1 * mm, -1.0}}, dwt_sieve_series()),
                 std::invalid_argument);
    EXPECT_THROW(sieve_fragments(std::vector<SizedMass>{{NAN, 1.0}}, dwt_sieve_series()),
                 std::invalid_argument);
    EXPECT_THROW(sieve_fragments(std::vector<SizedMass>{}, dwt_sieve_series()), std::invalid_argument);
}

// End to end: a 6 x 6 x 6 lattice (2 mm spacing, radii alternating 1 and 0.5 mm) bonded to its lattice
// neighbours, some bonds broken, sized and sieved: the PSD's total equals the specimen mass (dyadic
// masses: exact) and every fragment is counted once.
TEST(Psd, FragmentsToPsdConservesSpecimenMass) {
    ParticleStore p;
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j)
            for (int k = 0; k < 6; ++k)
                p.add({.position = Vec3(2 * mm * i, 2 * mm * j, 2 * mm * k),
                       .radius = ((i + j + k) % 2 ? 1.0 : 0.5) * mm,
                       .density = 2700.0});
    double specimen = 0.0;
    for (std::size_t n = 0; n < p.size(); ++n) {
        p.mass[n] = static_cast<double>(1 + n % 13) / 4096.0;
        specimen += p.mass[n];
    }
    BondStore b;
    auto id = [](int i, int j, int k) { return static_cast<ParticleId>((i * 6 + j) * 6 + k); };
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j)
            for (int k = 0; k < 6; ++k) {
                if (i + 1 < 6) b.add(id(i, j, k), id(i + 1, j, k), BondParameters{});
                if (j + 1 < 6) b.add(id(i, j, k), id(i, j + 1, k), BondParameters{});
                if (k + 1 < 6) b.add(id(i, j, k), id(i, j, k + 1), BondParameters{});
            }
    // Break every bond crossing the planes x = 5 mm and y = 7 mm, and one bond in three elsewhere.
    for (std::size_t n = 0; n < b.size(); ++n) {
        const Vec3 a = p.position[b.id_a[n]], c = p.position[b.id_b[n]];
        const bool cuts = (a.x() < 5 * mm) != (c.x() < 5 * mm) || (a.y() < 7 * mm) != (c.y() < 7 * mm);
        if (cuts || n % 3 == 0) b.intact[n] = 0;
    }
    const FragmentSet frags = find_fragments(p, b);
    const std::vector<double> sizes = fragment_sizes(p, frags, SizeMeasure::sieve);
    std::vector<SizedMass> sm;
    for (std::size_t k = 0; k < sizes.size(); ++k) sm.push_back({sizes[k], frags.fragments[k].mass});
    const Psd psd = sieve_fragments(sm, dwt_sieve_series());
    EXPECT_EQ(psd.total_mass, specimen);
    EXPECT_EQ(psd.fragment_count, frags.fragments.size());
    EXPECT_GT(frags.fragments.size(), 4u);
}

// Replicate spread: mean and sample standard deviation (n - 1) per class, by hand:
// rows (10, 90), (20, 80), (30, 70): means 20 and 80, sd = sqrt(((-10)^2 + 0 + 10^2) / 2) = 10 for both.
TEST(ClassSpread, MeanAndSampleStandardDeviationPerClass) {
    const std::vector<std::vector<double>> rows = {{10.0, 90.0}, {20.0, 80.0}, {30.0, 70.0}};
    const ClassSpread s = class_spread(rows);
    ASSERT_EQ(s.mean.size(), 2u);
    EXPECT_DOUBLE_EQ(s.mean[0], 20.0);
    EXPECT_DOUBLE_EQ(s.mean[1], 80.0);
    EXPECT_NEAR(s.sd[0], 10.0, 1e-12);
    EXPECT_NEAR(s.sd[1], 10.0, 1e-12);
    // One replicate: no spread.
    const ClassSpread one = class_spread(std::vector<std::vector<double>>{{5.0, 95.0}});
    EXPECT_EQ(one.sd[0], 0.0);
    EXPECT_THROW(class_spread(std::vector<std::vector<double>>{}), std::invalid_argument);
    EXPECT_THROW(class_spread(std::vector<std::vector<double>>{{1.0}, {1.0, 2.0}}), std::invalid_argument);
}
