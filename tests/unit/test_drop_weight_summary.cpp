// summary.json of a drop weight run (io/drop_weight_summary.hpp): the writer's keys and values from a
// hand-built DropWeightSummary, and the round trip through the reader (label, Ecs as the mean of the
// replicates' specific energies, the t-family, the original size). Reference: the struct's own values
// (the writer only formats: mm = 1e3 m, kWh/t = J/kg / 3600); tolerances are that one scaling's rounding.
#include "io/drop_weight_summary.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <vector>

using namespace ob;

namespace {

/// One test of two lumps at 0.10 kWh/t with a t-family that stops short of t50 and t75.
DropWeightResult two_lump_test() {
    DropWeightResult res;
    res.test.label = "0.10";
    res.test.specific_energy = 360.0;
    res.test.hammer_mass = 4.76;
    for (int r = 0; r < 2; ++r) {
        DropWeightRun run;
        run.specimen_mass = 0.1 + 0.01 * r;
        run.specific_energy = 360.0 + 36.0 * r;  // 0.10 and 0.11 kWh/t: the mean is 0.105
        run.energy.input = 36.0;
        run.energy.delivered = 35.0;
        run.pose_face = r;  // -z, then +z
        run.bonds_broken = 10 + r;
        run.broken_by_pair[{0, 1}] = {3, 4};
        run.end = ImpactEnd::hammer_at_rest;
        run.steps = 1000;
        res.runs.push_back(std::move(run));
        Psd p;
        p.aperture = {0.010, 0.005};
        p.retained_pct = {40.0 + r, 30.0, 30.0 - r};
        p.passing_pct = {60.0 - r, 30.0 - r};
        p.largest_size = 0.012 - 0.001 * r;
        res.per_replicate.push_back(p);
    }
    res.pooled = res.per_replicate[0];
    res.t = {10.0, 20.0, 30.0, 40.0, std::nullopt, std::nullopt};
    return res;
}

DropWeightSummary summary_of(const DropWeightResult& res, bool scored) {
    DropWeightSummary s;
    s.case_file = "case.toml";
    s.threads = 2;
    s.original_size = 0.04108;
    s.type_names = {"d1", "d2"};
    DropWeightTestSummary t;
    t.result = &res;
    t.final_state_hashes = {"0123456789abcdef", "fedcba9876543210"};
    t.spread = replicate_spread(res.per_replicate, s.original_size);
    if (scored) {
        EnergyScore e;
        e.paper_score = 1.5;
        e.all_classes_score = 2.5;
        t.score = e;
        ReplicateScoreSpread rs;
        rs.paper_classes_pct.sd = std::vector<double>(8, 0.5);
        rs.paper_score = {1.6, 0.2};
        t.score_spread = rs;
        ScoreBand band;
        band.resamples = 2000;
        band.lumps_per_test = 10;
        band.score = {1.7, 1.1, 2.4};
        band.floor = {0.9, 0.4, 1.6};
        band.verdict = FloorVerdict::above_floor;
        t.score_band = band;
    }
    s.tests.push_back(t);
    return s;
}

// What the reader takes back is what was written: label, the mean Ecs over the replicates, their count,
// the original size and the t-family with its undefined members as null.
TEST(DropWeightSummaryJson, RoundTripsThroughTheReader) {
    const DropWeightResult res = two_lump_test();
    const std::string text = drop_weight_summary_json(summary_of(res, false));
    const std::vector<SimulatedBreakage> back = parse_drop_weight_summary(text, "summary.json");
    ASSERT_EQ(back.size(), 1u);
    EXPECT_EQ(back[0].label, "0.10");
    EXPECT_EQ(back[0].replicates, 2u);
    EXPECT_NEAR(back[0].ecs_kwh_t, 0.105, 1e-15);
    EXPECT_NEAR(back[0].original_size_mm, 41.08, 1e-12);
    EXPECT_EQ(back[0].t.t2, 10.0);
    EXPECT_EQ(back[0].t.t4, 20.0);
    EXPECT_EQ(back[0].t.t10, 30.0);
    EXPECT_EQ(back[0].t.t25, 40.0);
    EXPECT_FALSE(back[0].t.t50.has_value());
    EXPECT_FALSE(back[0].t.t75.has_value());
    EXPECT_EQ(text.back(), '\n');
}

// The keys of a lump and of the replicate spread; the score keys only on a scored test.
TEST(DropWeightSummaryJson, WritesTheLumpsTheSpreadAndTheScores) {
    const DropWeightResult res = two_lump_test();
    const nlohmann::json plain = nlohmann::json::parse(drop_weight_summary_json(summary_of(res, false)));
    EXPECT_EQ(plain["scenario"], "drop_weight");
    EXPECT_EQ(plain["case_file"], "case.toml");
    EXPECT_EQ(plain["threads"], 2);
    const nlohmann::json& t = plain["tests"][0];
    EXPECT_EQ(t["hammer_mass_kg"], 4.76);
    EXPECT_EQ(t["t10"], 30.0);
    EXPECT_NEAR(t["largest_fragment_mm"].get<double>(), 12.0, 1e-12);
    EXPECT_FALSE(t.contains("score_paper_classes"));
    const nlohmann::json& r1 = t["replicates"][1];
    EXPECT_EQ(r1["replicate"], 1);
    EXPECT_EQ(r1["pose"]["face_down"], "+z");
    EXPECT_EQ(r1["bonds_broken"]["total"], 11);
    EXPECT_EQ(r1["bonds_broken"]["by_pair"]["d1-d2"]["shear"], 4);
    EXPECT_EQ(r1["final_state_hash"], "fedcba9876543210");
    EXPECT_EQ(r1["end_criterion_met"], true);
    EXPECT_TRUE(r1["failure"].is_null());
    EXPECT_FALSE(r1.contains("shape"));
    EXPECT_NEAR(r1["largest_fragment_mm"].get<double>(), 11.0, 1e-12);
    const nlohmann::json& sp = t["replicate_spread"];
    EXPECT_EQ(sp["replicates"], 2);
    EXPECT_EQ(sp["mean_retained_pct"].size(), 3u);
    EXPECT_EQ(sp["t10_per_replicate"].size(), 2u);
    EXPECT_FALSE(sp.contains("score_paper_classes_mean"));

    const nlohmann::json scored = nlohmann::json::parse(drop_weight_summary_json(summary_of(res, true)));
    const nlohmann::json& st = scored["tests"][0];
    EXPECT_EQ(st["score_paper_classes"], 1.5);
    EXPECT_EQ(st["score_all_classes"], 2.5);
    EXPECT_EQ(st["replicate_spread"]["score_paper_classes_mean"], 1.6);
    EXPECT_EQ(st["replicate_spread"]["score_paper_classes_sd"], 0.2);
    EXPECT_EQ(st["replicate_spread"]["paper_classes_sd_pct"].size(), 8u);
    EXPECT_FALSE(t.contains("score_band"));
    EXPECT_FALSE(t.contains("floor"));
    EXPECT_FALSE(t.contains("floor_verdict"));
}

// The band and the floor of a scored test (analysis/score_band.hpp) as written, and a summary that holds
// them still reads back as one without them.
TEST(DropWeightSummaryJson, WritesTheScoreBandAndTheFloorAndReadsBack) {
    const DropWeightResult res = two_lump_test();
    const std::string text = drop_weight_summary_json(summary_of(res, true));
    const nlohmann::json j = nlohmann::json::parse(text);
    const nlohmann::json& t = j["tests"][0];
    EXPECT_EQ(t["score_band"]["median"], 1.7);
    EXPECT_EQ(t["score_band"]["p05"], 1.1);
    EXPECT_EQ(t["score_band"]["p95"], 2.4);
    EXPECT_EQ(t["score_band"]["samples"], 2000);
    EXPECT_EQ(t["score_band"]["lumps_per_test"], 10);
    EXPECT_EQ(t["floor"]["median"], 0.9);
    EXPECT_EQ(t["floor"]["p05"], 0.4);
    EXPECT_EQ(t["floor"]["p95"], 1.6);
    EXPECT_EQ(t["floor_verdict"], "above_floor");
    EXPECT_EQ(std::string(floor_verdict_name(FloorVerdict::within_floor)), "within_floor");
    EXPECT_EQ(std::string(floor_verdict_name(FloorVerdict::below_floor)), "below_floor");
    const std::vector<SimulatedBreakage> back = parse_drop_weight_summary(text, "summary.json");
    const std::vector<SimulatedBreakage> plain =
        parse_drop_weight_summary(drop_weight_summary_json(summary_of(res, false)), "summary.json");
    ASSERT_EQ(back.size(), 1u);
    ASSERT_EQ(plain.size(), 1u);
    EXPECT_EQ(back[0].label, plain[0].label);
    EXPECT_EQ(back[0].ecs_kwh_t, plain[0].ecs_kwh_t);
    EXPECT_EQ(back[0].t.t10, plain[0].t.t10);
}

}  // namespace
