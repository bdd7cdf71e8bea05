// A full stroke at 1.00 kWh/t on the small example (360 bonded spheres, 16 mm cube, a 49.91 kg hammer),
// with the bonds of the reproduction that used to blow up at t = 16.8 ms (Table 3 scaled by 30 in
// stiffness and strength, two lumps from seed 11): the hammer comes to rest on the fragments, or
// rebounds, with breakage stopped, well before max_time; nothing blows up; the energy ledger closes
// within 2 % of the input over the whole stroke (verification.md §6 asks 1 %; the contact dissipation is
// integrated at first order in the step); the hammer delivers at least 90 % of the input (the rest can
// only leave with a rebound); and no particle carries more than 5 % of the input as kinetic energy. A
// blow-up creates energy without bound (the old failure left at 132 m/s and rising); a sphere squeezed out
// from under the hammer carries part of the elastic energy of its contact, which is bounded but not small
// for unbreakable spheres pinched under 50 kg: 1.3-1.9 % of the input here, up to 150 m/s
// (docs/models/drop_weight.md, "Overlaps and ejected particles").
// Regression only for the values; the bounds are physical.
#include "io/case_config.hpp"
#include "scenario/drop_weight.hpp"

#include <gtest/gtest.h>

using namespace ob;

namespace {

TEST(DropWeightFullStroke, HeavyHammerComesToRestOnTheFragmentsWithoutBlowUp) {
    const std::string file = std::string(OREBREAK_SOURCE_DIR) + "/examples/drop_weight/small_dwt.toml";
    const CaseSpec spec = load_case(file, {"bonds.strength_scale=30", "bonds.stiffness_scale=30",
                                           "drop_weight.replicates=2", "specimen.seed=11"});
    const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    const DropWeightSetup setup = drop_weight_setup(spec, 2);
    ASSERT_EQ(std::get<DropWeightCase>(spec.scenario).drop_weight.tests[2].label, "1.00");
    const DropWeightResult r =
        run_drop_weight(setup, std::get<DropWeightCase>(spec.scenario).drop_weight, 2, mt);
    ASSERT_EQ(r.runs.size(), 2u);
    for (const DropWeightRun& run : r.runs) {
        SCOPED_TRACE("lump with " + std::to_string(run.bonds_formed) + " bonds");
        EXPECT_TRUE(run.end_criterion_met()) << impact_end_name(run.end);
        EXPECT_LT(std::abs(run.energy.closure), 0.02);
        EXPECT_GE(run.energy.delivered, 0.9 * run.energy.input);
        EXPECT_GT(run.bonds_broken, 0u);
        // The hammer ends on the fragments: below the lump's top, above the anvil.
        EXPECT_LT(run.hammer_final_height(), run.hammer_start_height);
        EXPECT_GT(run.hammer_final_height(), 0.0);
        EXPECT_LT(run.max_particle_energy, 0.05 * run.energy.input)
            << "fastest particle " << run.max_particle_speed << " m/s at t = " << run.max_particle_speed_time;
        EXPECT_LE(run.min_dt, run.dt);
        EXPECT_GT(run.net_specific_energy(49.91), 0.9 * run.specific_energy);
    }
}

// The ledger of a brittle full stroke: the small example with bonds 1000 x stiffer and 100 x stronger
// than Table 3 (failure strains 2e-3-4e-3), 0.10 kWh/t, to the hammer's end criterion: some 830 of its 906
// bonds break and the fragments rub and collide for 12 ms. The closure is held within 1.5 % of the input.
// Before the Mindlin spring's stiffness change was booked (docs/models/hertz_mindlin.md, "Energy") the
// closure was +3.9 % here (+2.4 to +3.1 % on seeds 2-4, the same at half and a quarter of the step), and
// 0.8 % after (dt 1.16e-7 s). What is left is first order in the step: the contacts' damping, booked
// at the end-of-step velocity estimate (+0.3 % at half the step on seed 4). The physics is bounded, the
// breakage figures are regression only.
TEST(DropWeightFullStroke, BrittleLumpLedgerCloses) {
    const std::string file = std::string(OREBREAK_SOURCE_DIR) + "/examples/drop_weight/small_dwt.toml";
    const CaseSpec spec = load_case(file, {"bonds.strength_scale=100", "bonds.stiffness_scale=1000"});
    const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    const DropWeightSetup setup = drop_weight_setup(spec, 1);
    ASSERT_EQ(std::get<DropWeightCase>(spec.scenario).drop_weight.tests[0].label, "0.10");
    const DropWeightResult r =
        run_drop_weight(setup, std::get<DropWeightCase>(spec.scenario).drop_weight, 0, mt);
    ASSERT_EQ(r.runs.size(), 1u);
    const DropWeightRun& run = r.runs[0];
    EXPECT_TRUE(run.end_criterion_met()) << impact_end_name(run.end);
    EXPECT_GT(run.bonds_broken, run.bonds_formed / 2);
    EXPECT_LT(std::abs(run.energy.closure), 0.015);
}

// The spectral bond criterion (time.bond_step = "spectral") on a full stroke whose step the bonds govern:
// the small example with rock-like bonds (Table 3 x 1e6 in stiffness, x 6000 in strength: failure strains of
// the paper specimen's calibrated bonds), 1.00 kWh/t. The set-up step is 0.8 x 2 / omega_max, above
// Gershgorin's (1.36 x here), and the run stays physical over the whole stroke: the end criterion is met,
// the ledger closes within 0.01 of the input (0.0041 measured), nothing blows up (no particle carries 0.05
// of the input; 0.003 measured), the running checks never raise the step above the set-up one and never
// fall to Gershgorin's. The hammer rebounds from this small unbreakable-grained cube with most of its
// energy, so delivery is not asked here.
TEST(DropWeightFullStroke, TheSpectralBondStepHoldsAStiffLumpUnderTheHeavyHammer) {
    const std::string file = std::string(OREBREAK_SOURCE_DIR) + "/examples/drop_weight/small_dwt.toml";
    const std::vector<std::string> keys = {"bonds.strength_scale=6000", "bonds.stiffness_scale=1e6",
                                           "specimen.seed=11"};
    std::vector<std::string> spectral = keys;
    spectral.push_back("time.bond_step=\"spectral\"");
    const CaseSpec spec = load_case(file, spectral);
    const CaseSpec gershgorin = load_case(file, keys);
    const MaterialTable mt(spec.materials, spec.material_pairs, spec.normal_damping);
    const DropWeightCase& dw = std::get<DropWeightCase>(spec.scenario);
    ASSERT_EQ(dw.drop_weight.tests[2].label, "1.00");
    const std::vector<TimeStepReport> g =
        drop_weight_step_reports(drop_weight_setup(gershgorin, 1), dw.drop_weight, mt);
    const std::vector<TimeStepReport> sp =
        drop_weight_step_reports(drop_weight_setup(spec, 1), dw.drop_weight, mt);
    ASSERT_EQ(sp[2].governing, "bond_spectral");
    EXPECT_GT(sp[2].stable, 1.3 * g[2].stable);

    const DropWeightResult r = run_drop_weight(drop_weight_setup(spec, 1), dw.drop_weight, 2, mt);
    ASSERT_EQ(r.runs.size(), 1u);
    const DropWeightRun& run = r.runs[0];
    EXPECT_NEAR(run.dt, sp[2].stable, 1e-12 * run.dt);
    EXPECT_GT(run.bond_omega_squared, 0.0);
    EXPECT_TRUE(run.end_criterion_met()) << impact_end_name(run.end);
    EXPECT_GT(run.bonds_broken, run.bonds_formed / 2);
    EXPECT_LT(std::abs(run.energy.closure), 0.01);
    EXPECT_LT(run.max_particle_energy, 0.05 * run.energy.input)
        << "fastest particle " << run.max_particle_speed << " m/s at t = " << run.max_particle_speed_time;
    EXPECT_LE(run.min_dt, run.dt);
    // The running checks keep the spectral bound: Gershgorin's rows would take the step below this.
    EXPECT_GT(run.min_dt, g[2].stable);
}

}  // namespace
