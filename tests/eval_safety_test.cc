// The stranding benchmark's pieces (server/sim/eval/safety*.h, metrics.h's reliability): the
// reliability table and Brier score against hand-computed values, the z-tests against the
// baseline, the censoring of arrivals in the reliability, the controller names, and the safety
// mission draw's promises on the evaluation tests' small ocean.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <vector>

#include "hitchhike/eval/v1/navigation.pb.h"
#include "server/ingest/bathy/distance.h"
#include "server/planning/common/proto_json.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/heading.h"
#include "server/sim/eval/metrics.h"
#include "server/sim/eval/navigation.h"
#include "server/sim/eval/pool.h"
#include "server/sim/eval/safety.h"
#include "server/sim/eval/safety_missions.h"
#include "tests/eval_test_util.h"
#include "tests/temp_dir.h"

namespace hh::eval {
namespace {

namespace pb = ::hitchhike::eval::v1;

// The Wilson interval written out (metrics.h's contract), z = 1.959964.
std::pair<double, double> Wilson(int k, int n) {
  const double z = 1.959964, p = static_cast<double>(k) / n;
  const double c = (p + z * z / (2 * n)) / (1 + z * z / n);
  const double h = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / (1 + z * z / n);
  return {std::max(0.0, c - h), std::min(1.0, c + h)};
}

TEST(ReliabilityTableTest, FiveBinsByHand) {
  const std::vector<ReliabilityPoint> pts = {{0.05, false}, {0.1, true}, {0.3, false}, {0.4, true},
                                             {0.5, false},  {0.9, true}, {1.0, true}};
  auto t = ReliabilityTable(pts, 5);
  ASSERT_TRUE(t.ok()) << t.status();
  ASSERT_EQ(t->size(), 5u);
  EXPECT_DOUBLE_EQ((*t)[0].lo, 0.0);
  EXPECT_DOUBLE_EQ((*t)[4].hi, 1.0);
  // [0, 0.2): 0.05 and 0.1, one stranded.
  EXPECT_EQ((*t)[0].count, 2);
  EXPECT_DOUBLE_EQ((*t)[0].mean_predicted, 0.075);
  EXPECT_EQ((*t)[0].observed, 1);
  EXPECT_DOUBLE_EQ((*t)[0].observed_frequency, 0.5);
  EXPECT_NEAR((*t)[0].observed_ci95_lo, Wilson(1, 2).first, 1e-9);
  EXPECT_NEAR((*t)[0].observed_ci95_hi, Wilson(1, 2).second, 1e-9);
  // [0.2, 0.4): 0.3 only; 0.4 opens the next bin.
  EXPECT_EQ((*t)[1].count, 1);
  EXPECT_DOUBLE_EQ((*t)[1].observed_frequency, 0.0);
  EXPECT_EQ((*t)[2].count, 2);
  EXPECT_DOUBLE_EQ((*t)[2].mean_predicted, 0.45);
  // [0.6, 0.8): empty.
  EXPECT_EQ((*t)[3].count, 0);
  EXPECT_TRUE(std::isnan((*t)[3].mean_predicted));
  EXPECT_TRUE(std::isnan((*t)[3].observed_frequency));
  // The last bin holds 1.
  EXPECT_EQ((*t)[4].count, 2);
  EXPECT_DOUBLE_EQ((*t)[4].mean_predicted, 0.95);
  EXPECT_DOUBLE_EQ((*t)[4].observed_frequency, 1.0);
  // Brier: (0.05^2 + 0.9^2 + 0.3^2 + 0.6^2 + 0.5^2 + 0.1^2 + 0) / 7.
  EXPECT_NEAR(BrierScore(pts), (0.0025 + 0.81 + 0.09 + 0.36 + 0.25 + 0.01) / 7, 1e-12);
  EXPECT_TRUE(std::isnan(BrierScore({})));
}

TEST(ReliabilityTableTest, BadInputIsAnError) {
  EXPECT_FALSE(ReliabilityTable({{1.5, true}}).ok());
  EXPECT_FALSE(ReliabilityTable({{std::nan(""), true}}).ok());
  EXPECT_FALSE(ReliabilityTable({{-0.1, false}}).ok());
  EXPECT_FALSE(ReliabilityTable({}, 0).ok());
  auto empty = ReliabilityTable({}, 5);
  ASSERT_TRUE(empty.ok());
  for (const auto& b : *empty) EXPECT_EQ(b.count, 0);
}

pb::ControllerRun Run(const std::string& name, const std::string& status, double hours, double risk,
                      bool stranded_within) {
  pb::ControllerRun r;
  r.set_controller(name);
  r.set_status(status);
  r.set_travel_time_hours(hours);
  r.mutable_risk()->set_probability(risk);
  r.mutable_risk()->set_horizon_hours(72);
  r.mutable_risk()->set_stranded_within_horizon(stranded_within);
  return r;
}

// 20 missions: the baseline strands in 10, mtr in 2; the others succeed after 10 h.
std::vector<pb::MissionRecord> Records() {
  std::vector<pb::MissionRecord> out;
  for (int i = 0; i < 20; ++i) {
    pb::MissionRecord rec;
    rec.set_index(i);
    rec.set_forecast_rmse_mps(0.1);
    rec.mutable_hindsight()->set_controller("hindsight");
    rec.mutable_hindsight()->set_status("success");
    rec.mutable_hindsight()->set_travel_time_hours(10);
    *rec.add_runs() =
        i < 2 ? Run("mtr", "stranded", 50, 0.8, true) : Run("mtr", "success", 100, 0.1, false);
    *rec.add_runs() = i < 10 ? Run("mtr-no-obstacles", "stranded", 60, 0.7, true)
                             : Run("mtr-no-obstacles", "success", 10, 0.9, false);
    out.push_back(rec);
  }
  return out;
}

TEST(SafetySummaryTest, ZTestsAgainstTheBaselineByHand) {
  auto s = SummarizeRecordsAgainst(Records(), {"mtr", "mtr-no-obstacles"}, kSafetyBaseline);
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_EQ(s->size(), 3u);  // hindsight first
  const pb::ControllerSummary& mtr = (*s)[1];
  EXPECT_EQ(mtr.controller(), "mtr");
  EXPECT_DOUBLE_EQ(mtr.stranding_rate(), 0.1);
  EXPECT_NEAR(mtr.stranding_ci95_lo(), Wilson(2, 20).first, 1e-9);
  EXPECT_NEAR(mtr.stranding_ci95_hi(), Wilson(2, 20).second, 1e-9);
  // Stranding 10/20 against 2/20: pooled 0.3, se = sqrt(0.3 * 0.7 * (2 / 20)).
  const double z = (0.5 - 0.1) / std::sqrt(0.3 * 0.7 * 0.1);
  EXPECT_NEAR(mtr.z_stranding_vs_baseline(), z, 1e-9);
  EXPECT_NEAR(mtr.p_stranding_vs_baseline(), 0.5 * std::erfc(z / std::sqrt(2.0)), 1e-12);
  // Success 18/20 against 10/20: the same numbers.
  EXPECT_NEAR(mtr.z_success_vs_baseline(), z, 1e-9);
  EXPECT_EQ(mtr.baseline(), "mtr-no-obstacles");
  EXPECT_TRUE(std::isnan(mtr.z_vs_naive()));                   // no naive in a safety run
  EXPECT_TRUE(std::isnan((*s)[2].p_stranding_vs_baseline()));  // the baseline itself
}

TEST(SafetySummaryTest, ReliabilityLeavesOutArrivalsWithinTheHorizon) {
  pb::Results res;
  ASSERT_TRUE(SetReliability(Records(), {"mtr", "mtr-no-obstacles"}, &res).ok());
  // mtr: 2 strandings (p 0.8) and 18 arrivals at 100 h > 72 h (p 0.1, kept); the baseline's 10
  // arrivals at 10 h are censored, its 10 strandings (p 0.7) kept.
  ASSERT_EQ(res.reliability_size(), 5);
  EXPECT_EQ(res.reliability(0).count(), 18);
  EXPECT_EQ(res.reliability(0).stranded(), 0);
  EXPECT_EQ(res.reliability(3).count(), 10);  // 0.7
  EXPECT_EQ(res.reliability(3).stranded(), 10);
  EXPECT_EQ(res.reliability(4).count(), 2);  // 0.8
  ASSERT_EQ(res.reliability_by_controller_size(), 2);
  EXPECT_EQ(res.reliability_by_controller(0).count(), 20);
  EXPECT_NEAR(res.reliability_by_controller(0).mean_predicted(), (2 * 0.8 + 18 * 0.1) / 20, 1e-12);
  EXPECT_NEAR(res.reliability_by_controller(0).brier_score(), (2 * 0.2 * 0.2 + 18 * 0.1 * 0.1) / 20,
              1e-12);
  EXPECT_EQ(res.reliability_by_controller(1).count(), 10);
}

TEST(SafetySummaryTest, EvalPoolRefusesASafetyRun) {
  const std::string dir = hh::test::TestTempDir();
  pb::Results res;
  res.mutable_options()->set_kind("safety");
  res.mutable_options()->set_missions(0);
  std::string json;
  ASSERT_TRUE(MessageToJson(res, &json).ok());
  std::ofstream(dir + "/results.json") << json;
  std::ofstream(dir + "/journal.jsonl") << "";
  auto pooled = PoolRuns({dir});
  EXPECT_EQ(pooled.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(pooled.status().message().find("eval safety"), std::string::npos);
}

TEST(SafetyControllersTest, NamesAndErrors) {
  EXPECT_EQ(SafetyControllerNames(),
            (std::vector<std::string>{"mtr", "mtr-no-obstacles", "switching", "switching-obstacles",
                                      "floating"}));
  EXPECT_TRUE(PlansWithObstacles("mtr"));
  EXPECT_TRUE(PlansWithObstacles("switching-obstacles"));
  EXPECT_FALSE(PlansWithObstacles("mtr-no-obstacles"));
  EXPECT_FALSE(PlansWithObstacles("switching"));
  auto chart = eval_test::Truth();
  for (const std::string& n : SafetyControllerNames()) {
    auto c = MakeSafetyController(n, {}, chart, {});
    ASSERT_TRUE(c.ok()) << n;
    EXPECT_EQ((*c)->name(), n);
  }
  auto bad = MakeSafetyController("naive", {}, chart, {});
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("switching-obstacles"), std::string::npos);
  EXPECT_FALSE(MakeSafetyController("switching", {}, nullptr, {}).ok());
}

SafetyMissionOptions SmallSafety() {
  SafetyMissionOptions o;
  o.base = eval_test::Gen();
  o.base.min_land_distance_km = 0;
  o.base.target_radius_deg = 0.2;  // planning at the ocean's 0.05 deg
  o.base.truth_grid.min_target_cells = 2;
  o.target_obstacle_min_deg = 0.025;
  o.target_obstacle_max_deg = 0.8;
  return o;
}

TEST(SafetyMissionsTest, TargetsNearObstaclesAndStartsOnTheTrueTube) {
  auto truth = eval_test::Truth();
  const SafetyMissionOptions o = SmallSafety();
  auto nodes = SafetyMissionNodes(*truth, o);
  ASSERT_TRUE(nodes.ok()) << nodes.status();
  const double km_per_deg = kEarthRadiusM * kDegToRad / 1000;
  for (int index = 0; index < 3; ++index) {
    auto gm = GenerateSafetyMission(*truth, *nodes, o, index);
    ASSERT_TRUE(gm.ok()) << gm.status();
    const sim::Mission& m = gm->mission;
    const double d_km =
        DistanceToObstacleKm(truth->grid(), truth->land_mask(), m.target.lon_deg, m.target.lat_deg);
    EXPECT_GE(d_km, 0.025 * km_per_deg) << index;
    EXPECT_LE(d_km, 0.8 * km_per_deg) << index;
    EXPECT_GE(m.target.lon_deg, o.base.lon0_deg - 0.05);
    EXPECT_LE(m.target.lon_deg, o.base.lon1_deg + 0.05);
    // The start's time to reach on the truth solve lies in the lead range, and best in
    // hindsight gets there.
    auto a = QueryPoint(*gm->truth_value, m.start_lon_deg, m.start_lat_deg, m.start_unix_s);
    ASSERT_TRUE(a.ok());
    ASSERT_TRUE(a->ttr_s.has_value());
    EXPECT_GE(*a->ttr_s, o.base.lead_min_s);
    EXPECT_LE(*a->ttr_s, o.base.lead_max_s);
    EXPECT_EQ(gm->lead_s, *a->ttr_s);
    EXPECT_EQ(gm->hindsight.status, sim::Status::kSuccess);
    EXPECT_FALSE(truth->IsLandAt(m.start_lon_deg, m.start_lat_deg));
    EXPECT_EQ(m.t_max_s, o.base.t_max_s);
    // The draw is a function of (seed, index).
    auto again = GenerateSafetyMission(*truth, *nodes, o, index);
    ASSERT_TRUE(again.ok());
    EXPECT_EQ(again->mission.start_lon_deg, m.start_lon_deg);
    EXPECT_EQ(again->mission.target.lat_deg, m.target.lat_deg);
  }
}

TEST(SafetyMissionsTest, BadOptionsAreClearErrors) {
  auto truth = eval_test::Truth();
  SafetyMissionOptions o = SmallSafety();
  o.target_obstacle_min_deg = 1;
  o.target_obstacle_max_deg = 0.5;
  EXPECT_EQ(CheckSafetyMissionOptions(*truth, o).code(), absl::StatusCode::kInvalidArgument);
  o = SmallSafety();
  o.target_obstacle_min_deg = 5;  // no water that far from the land block inside the region
  o.target_obstacle_max_deg = 6;
  EXPECT_EQ(SafetyMissionNodes(*truth, o).status().code(), absl::StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace hh::eval
