// Mission generation (eval/missions.h; issue 5 §3, issue 10 §5): generated missions are
// feasible (every one is reached by best in hindsight, checked by an independent closed loop that
// replans on the truth every day, and for the path draw by walking the recorded path), starts
// respect the region, window and land distance (great circle from the start point itself, brute
// force), forward-draw targets are in the forward reachable set at their lead, best in hindsight
// arrives when its TTR says, generation is deterministic per index, and bad regions are refused.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "server/ingest/bathy/distance.h"
#include "server/planning/geo/sphere.h"
#include "server/sim/controllers.h"
#include "server/sim/eval/metrics.h"
#include "server/sim/eval/missions.h"
#include "server/sim/synth/random.h"
#include "server/sim/synth/synthetic_ocean.h"
#include "tests/eval_test_util.h"
#include "tests/test_util.h"

namespace hh::eval {
namespace {

using eval_test::Gen;
using eval_test::kT0;
using eval_test::Truth;

// Brute force: the great-circle distance from a point to the nearest land node of the grid.
double NearestLandKm(const FlowField& f, double lon, double lat) {
  const LonLatGrid& g = f.grid();
  double best = INFINITY;
  for (int j = 0; j < g.nlat; ++j)
    for (int i = 0; i < g.nlon; ++i)
      if (f.land_mask()[g.index(i, j)])
        best = std::min(best, GreatCircleDistanceM(lon, lat, g.lon_deg(i), g.lat_deg(j)) / 1000);
  return best;
}

// Starts are jittered within their node's cell; the start point itself (not only its node)
// keeps the land distance. Many starts drawn around the land block, where a good share of the
// start nodes are within a cell of the limit (so a half-cell jitter towards the coast would break
// it: the test counts those near the limit to be sure it could fail).
TEST(MissionGeneration, StartsKeepTheLandDistanceByGreatCircleFromTheStartPoint) {
  auto truth = Truth();
  MissionGenOptions g = Gen();
  g.lon0_deg = -88;
  g.lon1_deg = -86.6;
  g.lat0_deg = 24.4;
  g.lat1_deg = 26;
  g.min_land_distance_km = 30;
  auto nodes = StartNodes(*truth, g);
  ASSERT_TRUE(nodes.ok()) << nodes.status();
  const double cell_km = 0.05 * kDegToRad * kEarthRadiusM / 1000;
  int near_limit = 0;
  for (int k = 0; k < 3000; ++k) {
    synth::Rng rng(synth::MixSeed(11, static_cast<uint64_t>(k)));
    const sim::Mission m = DrawStart(*truth, *nodes, g, rng);
    const double d = NearestLandKm(*truth, m.start_lon_deg, m.start_lat_deg);
    ASSERT_GE(d, g.min_land_distance_km)
        << "start " << k << " at " << m.start_lon_deg << ", " << m.start_lat_deg;
    near_limit += d < g.min_land_distance_km + cell_km;
    EXPECT_GE(m.start_lon_deg, g.lon0_deg - 0.025);
    EXPECT_LE(m.start_lon_deg, g.lon1_deg + 0.025);
    EXPECT_GE(m.start_unix_s, g.window_start_unix_s);
    EXPECT_LE(m.start_unix_s, g.window_end_unix_s);
  }
  EXPECT_GT(near_limit, 100);
}

TEST(MissionGeneration, EveryMissionIsReachedByBestInHindsightAndRespectsTheDraw) {
  auto truth = Truth();
  const MissionGenOptions g = Gen();
  auto nodes = StartNodes(*truth, g);
  ASSERT_TRUE(nodes.ok()) << nodes.status();
  const std::vector<float> land_km = DistanceToObstacleKm(truth->grid(), truth->land_mask());
  const double radius_m = 0.1 * kDegToRad * kEarthRadiusM;
  for (int i = 0; i < 6; ++i) {
    auto m = GenerateMission(*truth, *nodes, g, i);
    ASSERT_TRUE(m.ok()) << m.status();
    const sim::Mission& ms = m->mission;
    EXPECT_GE(ms.start_unix_s, g.window_start_unix_s);
    EXPECT_LE(ms.start_unix_s, g.window_end_unix_s);
    // Within half a cell of a region node that is >= 30 km from land.
    EXPECT_GE(ms.start_lon_deg, g.lon0_deg - 0.05);
    EXPECT_LE(ms.start_lat_deg, g.lat1_deg + 0.05);
    const LonLatGrid& grid = truth->grid();
    const int ni = static_cast<int>(std::lround(grid.FracLon(ms.start_lon_deg)));
    const int nj = static_cast<int>(std::lround(grid.FracLat(ms.start_lat_deg)));
    EXPECT_GE(land_km[grid.index(ni, nj)], 30.0f);
    EXPECT_GE(NearestLandKm(*truth, ms.start_lon_deg, ms.start_lat_deg), 30.0) << "mission " << i;
    EXPECT_NEAR(ms.target.radius_m, radius_m, 1e-6);
    EXPECT_GE(GreatCircleDistanceM(ms.start_lon_deg, ms.start_lat_deg, ms.target.lon_deg,
                                   ms.target.lat_deg),
              2 * radius_m);
    EXPECT_GE(m->lead_s, g.lead_min_s);
    EXPECT_LE(m->lead_s, g.lead_max_s);
    // The target is in the true forward reachable set at `lead`: the recorded constant control,
    // integrated on the truth from the start for `lead`, ends on the target centre.
    EXPECT_GE(m->path_control.thrust_fraction, 0.0);
    EXPECT_LE(m->path_control.thrust_fraction, 1.0);
    sim::Mission path = ms;
    path.t_max_s = m->lead_s;
    path.target = TargetDisk{ms.start_lon_deg + 180, -ms.start_lat_deg, 1.0};  // never reached
    sim::ConstantController walker(m->path_control);
    sim::TruthSource ignored(truth);
    auto walked = sim::Simulate(path, *truth, ignored, walker, g.sim);
    ASSERT_TRUE(walked.ok()) << walked.status();
    EXPECT_EQ(walked->status, sim::Status::kTimeout) << "the path stranded or left the domain";
    EXPECT_LT(GreatCircleDistanceM(walked->track.back().lon_deg, walked->track.back().lat_deg,
                                   ms.target.lon_deg, ms.target.lat_deg),
              1.0);
    // The independent bound: that path reaches the centre at `lead`, so the disk is reached no
    // later, and the truth solve's TTR (best in hindsight) cannot be longer, up to the scheme's
    // error (docs/results.md: about 1 % on the truth solve's grid).
    EXPECT_LE(m->hindsight_ttr_s, 1.03 * m->lead_s) << "mission " << i;
    EXPECT_EQ(m->hindsight.status, sim::Status::kSuccess);

    // Independent check: MTR replanning every day on the truth reaches it too.
    sim::TruthSource truth_source(truth);
    sim::MtrController mtr(g.solver);
    auto r = sim::Simulate(ms, *truth, truth_source, mtr, g.sim);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->status, sim::Status::kSuccess) << "mission " << i;
    EXPECT_NEAR(r->arrival_unix_s, m->hindsight.arrival_unix_s, 0.05 * m->hindsight_ttr_s + 1800);
  }
}

// The forward draw (missions.h): targets from the true forward reachable set, at an earliest
// arrival in the lead range. Its lead and best in hindsight's TTR come from two independent
// solves (forward fixed-time on the reversed truth, backward multi-time reachability), so they
// agree only to the schemes' error on this eddy field: 16 missions read TTR/lead 0.81-1.23,
// median 1.00 (on a grid twice as coarse 0.63-1.17: the tolerance below would catch it).
TEST(MissionGeneration, ForwardDrawTargetsAreInTheForwardReachableSetAtTheirLead) {
  auto truth = Truth();
  MissionGenOptions g = Gen();
  g.draw = MissionDraw::kForwardReach;
  auto nodes = StartNodes(*truth, g);
  ASSERT_TRUE(nodes.ok()) << nodes.status();
  std::vector<double> off;
  const int n = test::kSanitized ? 3 : 8;
  for (int i = 0; i < n; ++i) {
    auto m = GenerateMission(*truth, *nodes, g, i);
    ASSERT_TRUE(m.ok()) << m.status();
    EXPECT_GE(m->lead_s, g.lead_min_s) << "mission " << i;
    EXPECT_LE(m->lead_s, g.lead_max_s) << "mission " << i;
    EXPECT_GE(GreatCircleDistanceM(m->mission.start_lon_deg, m->mission.start_lat_deg,
                                   m->mission.target.lon_deg, m->mission.target.lat_deg),
              2 * m->mission.target.radius_m);
    EXPECT_TRUE(std::isnan(m->path_control.heading_deg));  // no path behind it
    EXPECT_EQ(m->hindsight.status, sim::Status::kSuccess);
    const double r = m->hindsight_ttr_s / m->lead_s;
    EXPECT_GT(r, 0.75) << "mission " << i;
    EXPECT_LT(r, 1.3) << "mission " << i;
    off.push_back(std::abs(r - 1));
  }
  EXPECT_LT(Quantile(off, 0.5), 0.1);
  // The same index draws a different target from the paths draw.
  auto a = GenerateMission(*truth, *nodes, Gen(), 0);
  auto b = GenerateMission(*truth, *nodes, g, 0);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NE(a->mission.target.lon_deg, b->mission.target.lon_deg);
  EXPECT_EQ(ParseMissionDraw("teleport").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(*ParseMissionDraw(MissionDrawName(MissionDraw::kForwardReach)),
            MissionDraw::kForwardReach);
}

// Lagrangian consistency of the reference (issue 10 §5): best in hindsight, following its own
// heading on the truth, arrives when its TTR says: a median within 2 % and a p90 within 5 % over
// the missions. With the controllers' planning grid (target >= 2 cells instead of 4) the 24
// missions read a median of 1.033 and a p90 of 1.117.
TEST(MissionGeneration, BestInHindsightArrivesWhenItsTtrSays) {
  // A statistic over 24 missions (3 minutes under ASan); the same generation code runs under the
  // sanitizers in EveryMissionIsReachedByBestInHindsightAndRespectsTheDraw.
  if (test::kSanitized) GTEST_SKIP() << "numerical statistic, run in the optimised build";
  auto truth = Truth();
  MissionGenOptions g = Gen();
  g.window_end_unix_s = kT0 + 72 * 3600;
  g.lead_max_s = 90 * 3600;
  g.t_max_s = 110 * 3600;
  auto nodes = StartNodes(*truth, g);
  ASSERT_TRUE(nodes.ok()) << nodes.status();
  std::vector<double> ratios;
  for (int i = 0; i < 24; ++i) {
    auto m = GenerateMission(*truth, *nodes, g, i);
    ASSERT_TRUE(m.ok()) << m.status();
    ratios.push_back(m->hindsight_ttr_s / (m->hindsight.arrival_unix_s - m->mission.start_unix_s));
  }
  EXPECT_GE(Quantile(ratios, 0.5), 0.98);
  EXPECT_LE(Quantile(ratios, 0.5), 1.02);
  EXPECT_LE(Quantile(ratios, 0.9), 1.05);
}

TEST(MissionGeneration, IsDeterministicPerIndexAndIndicesDiffer) {
  auto truth = Truth();
  const MissionGenOptions g = Gen();
  auto nodes = StartNodes(*truth, g);
  ASSERT_TRUE(nodes.ok());
  auto a = GenerateMission(*truth, *nodes, g, 4);
  auto b = GenerateMission(*truth, *nodes, g, 4);
  auto c = GenerateMission(*truth, *nodes, g, 5);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a->mission.start_lon_deg, b->mission.start_lon_deg);
  EXPECT_EQ(a->mission.target.lat_deg, b->mission.target.lat_deg);
  EXPECT_EQ(a->hindsight.arrival_unix_s, b->hindsight.arrival_unix_s);
  EXPECT_NE(a->mission.start_lon_deg, c->mission.start_lon_deg);
}

TEST(MissionGeneration, RegionOutsideTheGridOrEmptyIsAnInvalidArgument) {
  auto truth = Truth();  // lon -88..-85, lat 23..26
  for (auto [lon0, lat0, lon1, lat1] :
       {std::array<double, 4>{-95, 23.2, -90, 25}, std::array<double, 4>{-87, 23.2, -84, 25},
        std::array<double, 4>{-86, 23.5, -87, 25}, std::array<double, 4>{-87, 24, -86, 24}}) {
    MissionGenOptions g = Gen();
    g.lon0_deg = lon0;
    g.lat0_deg = lat0;
    g.lon1_deg = lon1;
    g.lat1_deg = lat1;
    auto nodes = StartNodes(*truth, g);
    EXPECT_EQ(nodes.status().code(), absl::StatusCode::kInvalidArgument) << lon0 << " " << lon1;
    EXPECT_EQ(CheckMissionGenOptions(*truth, g).code(), absl::StatusCode::kInvalidArgument);
  }
}

TEST(MissionGeneration, RegionWithoutFarWaterFailsClearly) {
  MissionGenOptions g = Gen();
  g.lon0_deg = -88;
  g.lon1_deg = -87.4;
  g.lat0_deg = 25.3;
  g.lat1_deg = 26;  // inside the land block
  auto nodes = StartNodes(*Truth(), g);
  EXPECT_EQ(nodes.status().code(), absl::StatusCode::kFailedPrecondition);
}
}  // namespace
}  // namespace hh::eval
