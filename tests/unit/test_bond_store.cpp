// BondStore keeps the bond histories in groups of four (one lane per bond) for the force pass; state(k) and
// set_state(k) must give back exactly what was put, for every lane, and a new bond starts from zero.
// Reference: the definition of the layout (state/bond_store.hpp); exact equality (the values are only moved).
#include "state/bond_store.hpp"

#include <gtest/gtest.h>

using namespace ob;

namespace {

BondState distinct_state(double s) {
    return {s, Vec3(s + 1, s + 2, s + 3), s + 4, Vec3(s + 5, s + 6, s + 7), Vec3(s + 8, s + 9, s + 10)};
}

void expect_equal(const BondState& a, const BondState& b) {
    EXPECT_EQ(a.normal_force, b.normal_force);
    EXPECT_EQ(a.shear_force, b.shear_force);
    EXPECT_EQ(a.twisting_moment, b.twisting_moment);
    EXPECT_EQ(a.bending_moment, b.bending_moment);
    EXPECT_EQ(a.normal, b.normal);
}

TEST(BondStore, HistoriesGoInGroupsOfFourAndComeBackExactly) {
    BondStore b;
    for (ParticleId i = 0; i < 9; ++i) b.add(i, i + 1, BondParameters{});
    ASSERT_EQ(b.size(), 9u);
    EXPECT_EQ(b.state_groups.size(), 3u);  // 4 + 4 + 1
    for (std::size_t k = 0; k < b.size(); ++k) expect_equal(b.state(k), BondState{});
    for (std::size_t k = 0; k < b.size(); ++k) b.set_state(k, distinct_state(100.0 * static_cast<double>(k)));
    for (std::size_t k = 0; k < b.size(); ++k)
        expect_equal(b.state(k), distinct_state(100.0 * static_cast<double>(k)));
    // Bond 5 is lane 1 of group 1; the lanes past the last bond stay zero.
    EXPECT_EQ(b.state_groups[1].twisting_moment[1], 504.0);
    EXPECT_EQ(b.state_groups[2].normal_force[1], 0.0);
    EXPECT_EQ(b.state_groups[2].normal.z[3], 0.0);
    b.add(20, 21, BondParameters{});  // fills lane 1 of the last group
    EXPECT_EQ(b.state_groups.size(), 3u);
    expect_equal(b.state(9), BondState{});
    expect_equal(b.state(8), distinct_state(800.0));
}

}  // namespace
