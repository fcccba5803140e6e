// The fleet evaluation's pieces (issue 16 §4): fleet starts are connected, collision-free and
// deterministic; the summary's rates, means, z-tests and Welch tests against hand-computed values.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hitchhike/eval/v1/fleet.pb.h"
#include "server/planning/fleet/graph_metrics.h"
#include "server/sim/eval/fleet.h"
#include "server/sim/stats.h"

namespace hh::eval {
namespace {

TEST(EvalFleet, StartsAreConnectedCollisionFreeAndDeterministic) {
  auto accept = [](double lon, double) { return lon > -88.3; };  // a "coast" to the west
  synth::Rng rng(42), again(42);
  auto s = DrawFleetStarts({-88, 26}, 30, 2000, 6000, accept, rng);
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_EQ(s->size(), 30u);
  EXPECT_EQ((*s)[0].lon_deg, -88);
  std::vector<double> lon, lat;
  for (const auto& p : *s) {
    EXPECT_GT(p.lon_deg, -88.3);
    lon.push_back(p.lon_deg);
    lat.push_back(p.lat_deg);
  }
  const fleet::PairGeometry g = fleet::ComputePairGeometry(lon, lat);
  auto c = fleet::CommunicationGraph(g, 6000 + 1e-6);  // the tree's edges are <= 6 km
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->components, 1);
  EXPECT_GE(c->closest_m, 2000 - 1e-6);
  auto s2 = DrawFleetStarts({-88, 26}, 30, 2000, 6000, accept, again);
  for (size_t k = 0; k < 30; ++k) EXPECT_EQ((*s)[k].lat_deg, (*s2)[k].lat_deg);
  synth::Rng r3(1);
  EXPECT_EQ(DrawFleetStarts(
                {-88, 26}, 3, 2000, 6000, [](double, double) { return false; }, r3)
                .status()
                .code(),
            absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(DrawFleetStarts({-88, 26}, 3, 6000, 2000, accept, r3).status().code(),
            absl::StatusCode::kInvalidArgument);
}

hitchhike::eval::v1::FleetRun MakeRun(const std::string& c, bool collision, bool disconnected,
                                      double ipm, double lambda2, double d_min_m, int arrived) {
  hitchhike::eval::v1::FleetRun r;
  r.set_setting("hc-hc");
  r.set_coordination(c);
  r.set_collision(collision);
  r.set_disconnected(disconnected);
  r.set_ipm(ipm);
  r.set_lambda2_min(lambda2);
  r.set_d_min_m(d_min_m);
  r.set_arrived(arrived);
  for (int k = 0; k < 2; ++k) r.add_vessels();
  return r;
}

TEST(EvalFleet, SummaryRatesMeansAndTestsAgainstLisic) {
  // Four missions. Reactive: collisions in 2 of 4, IPM 1,2,3,4; LISIC: none, IPM 0,0,1,1.
  std::vector<hitchhike::eval::v1::FleetMissionRecord> records(4);
  const double ipm_r[] = {1, 2, 3, 4}, ipm_l[] = {0, 0, 1, 1};
  for (int i = 0; i < 4; ++i) {
    records[i].set_index(i);
    *records[i].add_runs() = MakeRun("reactive", i < 2, i < 3, ipm_r[i], 0.5, 1000, 1);
    *records[i].add_runs() = MakeRun("lisic", false, i == 0, ipm_l[i], 1.5, 3000, 2);
  }
  auto s = SummarizeFleetRecords(records, {"hc-hc"}, {"reactive", "lisic"});
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_EQ(s->size(), 2u);
  const auto& re = (*s)[0];
  const auto& li = (*s)[1];
  EXPECT_EQ(re.coordination(), "reactive");
  EXPECT_DOUBLE_EQ(re.collision_rate(), 0.5);
  EXPECT_DOUBLE_EQ(re.disconnection_rate(), 0.75);
  EXPECT_DOUBLE_EQ(li.disconnection_rate(), 0.25);
  EXPECT_DOUBLE_EQ(re.mean_ipm(), 2.5);
  EXPECT_NEAR(re.sd_ipm(), std::sqrt(5.0 / 3), 1e-12);
  EXPECT_DOUBLE_EQ(li.mean_ipm(), 0.5);
  EXPECT_DOUBLE_EQ(re.vessel_arrival_rate(), 0.5);
  EXPECT_DOUBLE_EQ(li.vessel_arrival_rate(), 1.0);
  EXPECT_DOUBLE_EQ(li.mean_d_min_m(), 3000);
  // Collisions 2/4 against 0/4: pooled p = 1/4, se = sqrt(1/4 * 3/4 * (1/4 + 1/4)), z = 0.5 / se.
  const double z = 0.5 / std::sqrt(0.25 * 0.75 * 0.5);
  EXPECT_NEAR(re.p_collision_vs_lisic(), 0.5 * std::erfc(z / std::sqrt(2.0)), 1e-12);
  // IPM: means 2.5 and 0.5, variances 5/3 and 1/3: se^2 = (5/3 + 1/3) / 4 = 0.5,
  // t = 2 / sqrt(0.5), df = 0.5^2 / ((5/12)^2 / 3 + (1/12)^2 / 3) = 0.25 / (26 / 432).
  EXPECT_GT(re.p_ipm_vs_lisic(), 0.0);
  EXPECT_LT(re.p_ipm_vs_lisic(), 0.1);
  auto w = sim::WelchTTest({1, 2, 3, 4}, {0, 0, 1, 1});
  EXPECT_NEAR(w->t, 2 / std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(w->df, 0.25 / (26.0 / 432), 1e-12);
  EXPECT_DOUBLE_EQ(re.p_ipm_vs_lisic(), w->p_two_sided);
  // Constant lambda2 samples on both sides (0.5 vs 1.5): zero variance, p = 0.
  EXPECT_EQ(re.p_lambda2_min_vs_lisic(), 0.0);
  EXPECT_TRUE(std::isnan(li.p_collision_vs_lisic()));
  // A coordination missing from a mission is data loss.
  records[3].mutable_runs()->RemoveLast();
  EXPECT_EQ(SummarizeFleetRecords(records, {"hc-hc"}, {"reactive", "lisic"}).status().code(),
            absl::StatusCode::kDataLoss);
}

}  // namespace
}  // namespace hh::eval
