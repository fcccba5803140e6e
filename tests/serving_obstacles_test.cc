// Per-mission obstacle settings (serving/obstacles.h) on a real Backend and Api: the depth
// threshold (mission, server default, imported setting, land only), the safety margin from the
// exact distance map, the obstacles in words on the mission and in every answer's provenance, and
// bad settings refused.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "server/ingest/bathy/distance.h"
#include "server/planning/flow/analytic.h"
#include "server/serving/api.h"
#include "server/serving/names.h"
#include "server/serving/obstacles.h"
#include "tests/bathy_test_util.h"
#include "tests/serving_test_util.h"
#include "tests/temp_dir.h"
#include "tests/test_util.h"

namespace hh::serving {
namespace {

namespace v1 = hitchhike::v1;
using test::kT0;

// A bank 100 m deep over 88.0..87.8 W, 24.9..25.1 N in 400 m of water; land (elevation 10 m)
// east of 86.5 W in the bathymetry only (the forecast has no land).
double Elevation(double lon, double lat) {
  if (lon >= -86.5) return 10;
  if (lon >= -88.0 - 1e-9 && lon <= -87.8 + 1e-9 && lat >= 24.9 - 1e-9 && lat <= 25.1 + 1e-9) {
    return -100;
  }
  return -400;
}

class MissionObstaclesTest : public ::testing::Test {
 protected:
  void Open(bool with_bathymetry, BackendOptions o = {}) {
    dir_ = test::FreshTestDir("obstacles");
    if (with_bathymetry) {
      ASSERT_TRUE(
          test::ImportTestBathymetry(dir_ + "/data", -90.5, -85.5, 23.5, 26.5, 101, 61, Elevation)
              .ok());
    }
    auto grid = LonLatGrid::FromBounds(-90, -86, 24, 26, 81, 41);
    ASSERT_TRUE(grid.ok());
    auto flow = SampleFlow(UniformFlow(0.05, 0), *grid, EvenTimes(kT0, 48 * 3600.0, 6 * 3600.0));
    ASSERT_TRUE(flow.ok());
    const absl::Status opened = test_rig::Open(dir_, *flow, o, &rig_);
    ASSERT_TRUE(opened.ok()) << opened;
  }

  absl::StatusOr<v1::Mission> Create(const std::string& id, std::optional<double> min_depth_m,
                                     double margin_km = 0) {
    v1::CreateMissionRequest r =
        test_rig::MissionRequest("operators/acme", id, -89.5, 25.0, 15000, 0.5);
    if (min_depth_m) r.set_min_depth_m(*min_depth_m);
    r.set_safety_margin_km(margin_km);
    v1::Mission m;
    if (absl::Status s = rig_.api->CreateMission(acme_, r, &m); !s.ok()) return s;
    rig_.backend->WaitIdle();
    v1::GetMissionRequest g;
    g.set_name(m.name());
    if (absl::Status s = rig_.api->GetMission(acme_, g, &m); !s.ok()) return s;
    return m;
  }

  // Whether the forecast `mission` was solved on (with its obstacles, as the published value
  // holds it) has an obstacle node at (lon, lat). The value function itself lives on the
  // mission's planning box, which need not reach there.
  bool ObstacleAt(const std::string& mission, double lon, double lat) {
    auto v = rig_.backend->snapshot()->values.Get(mission);
    EXPECT_TRUE(v != nullptr && v->flow != nullptr) << mission;
    if (v == nullptr || v->flow == nullptr) return false;
    return v->flow->IsLandAt(lon, lat);
  }

  std::string dir_;
  test_rig::Rig rig_;
  Caller acme_{"k1", "acme", false};
};

TEST_F(MissionObstaclesTest, DepthThresholdFromTheMissionOrTheImportedSetting) {
  Open(/*with_bathymetry=*/true);
  auto by_default = Create("dflt", std::nullopt);
  ASSERT_TRUE(by_default.ok()) << by_default.status();
  ASSERT_EQ(by_default->value_state(), v1::Mission::READY) << by_default->value_error();
  EXPECT_FALSE(by_default->has_min_depth_m());
  EXPECT_EQ(by_default->obstacles(), "land + depth < 150 m (imported bathymetry setting)");
  EXPECT_EQ(by_default->value_provenance().obstacles(), by_default->obstacles());
  EXPECT_TRUE(ObstacleAt(by_default->name(), -87.9, 25.0));   // the 100 m bank
  EXPECT_FALSE(ObstacleAt(by_default->name(), -87.5, 25.0));  // 400 m
  EXPECT_TRUE(ObstacleAt(by_default->name(), -86.2, 25.0));   // the bathymetry's land

  auto shallow = Create("shallow", 50.0);
  ASSERT_TRUE(shallow.ok()) << shallow.status();
  ASSERT_EQ(shallow->value_state(), v1::Mission::READY) << shallow->value_error();
  EXPECT_EQ(shallow->min_depth_m(), 50);
  EXPECT_EQ(shallow->obstacles(), "land + depth < 50 m (mission)");
  EXPECT_FALSE(ObstacleAt(shallow->name(), -87.9, 25.0));
  EXPECT_TRUE(ObstacleAt(shallow->name(), -86.2, 25.0));

  // At 500 m everything is an obstacle, the target too: the solve fails and says so.
  auto deep = Create("deep", 500.0);
  ASSERT_TRUE(deep.ok()) << deep.status();
  EXPECT_EQ(deep->value_state(), v1::Mission::FAILED);
  EXPECT_NE(deep->value_error().find("on land or an obstacle"), std::string::npos)
      << deep->value_error();

  // Every planning answer says which obstacles it was solved with.
  v1::ComputeHeadingRequest q;
  q.set_mission(shallow->name());
  q.mutable_position()->set_lon_deg(-89.0);
  q.mutable_position()->set_lat_deg(25.0);
  *q.mutable_time() = FromUnixSeconds(kT0 + 3600);
  v1::HeadingAnswer a;
  ASSERT_TRUE(rig_.api->ComputeHeading(acme_, q, &a).ok());
  EXPECT_EQ(a.provenance().obstacles(), "land + depth < 50 m (mission)");
}

TEST_F(MissionObstaclesTest, ServerDefaultWinsOverTheImportedSettingAndLandOnlyIsZero) {
  BackendOptions o;
  o.obstacles_min_depth_m = 50;
  Open(/*with_bathymetry=*/true, o);
  auto by_default = Create("dflt", std::nullopt);
  ASSERT_TRUE(by_default.ok()) << by_default.status();
  EXPECT_EQ(by_default->obstacles(), "land + depth < 50 m (server default)");
  EXPECT_FALSE(ObstacleAt(by_default->name(), -87.9, 25.0));

  auto land_only = Create("land", 0.0);
  ASSERT_TRUE(land_only.ok()) << land_only.status();
  ASSERT_EQ(land_only->value_state(), v1::Mission::READY) << land_only->value_error();
  EXPECT_EQ(land_only->obstacles(), "land (bathymetry land included; mission)");
  EXPECT_FALSE(ObstacleAt(land_only->name(), -87.9, 25.0));
  EXPECT_TRUE(ObstacleAt(land_only->name(), -86.2, 25.0));
}

TEST_F(MissionObstaclesTest, SafetyMarginUsesTheExactDistanceToObstacles) {
  Open(/*with_bathymetry=*/true);
  auto m = Create("margin", std::nullopt, 20);
  ASSERT_TRUE(m.ok()) << m.status();
  ASSERT_EQ(m->value_state(), v1::Mission::READY) << m->value_error();
  EXPECT_EQ(m->obstacles(), "land + depth < 150 m (imported bathymetry setting) + 20 km margin");
  EXPECT_EQ(m->safety_margin_km(), 20);
  // 0.15 deg east of the bank at 25 N is 15.1 km, 0.25 deg is 25.2 km.
  EXPECT_TRUE(ObstacleAt(m->name(), -87.8 + 0.15, 25.0));
  EXPECT_FALSE(ObstacleAt(m->name(), -87.8 + 0.25, 25.0));
  // Every node of the value function is an obstacle exactly when its distance to the 150 m
  // obstacles (bank and land, without margin) is at most 20 km.
  auto base = Create("base", std::nullopt);
  ASSERT_TRUE(base.ok());
  auto with = rig_.backend->snapshot()->values.Get(m->name());
  auto without = rig_.backend->snapshot()->values.Get(base->name());
  ASSERT_TRUE(with && without && with->flow && without->flow);
  const LonLatGrid& g = with->flow->grid();
  const std::vector<uint8_t>& mask = without->flow->land_mask();
  const std::vector<float> d = DistanceToObstacleKm(g, mask);
  int margin_nodes = 0;
  for (size_t n = 0; n < g.size(); ++n) {
    EXPECT_EQ(with->flow->land_mask()[n] != 0, d[n] <= 20) << n;
    margin_nodes += with->flow->land_mask()[n] != 0 && mask[n] == 0;
  }
  EXPECT_GT(margin_nodes, 20);
  // The value function's own obstacles (its planning box) are those of the flow it was solved on.
  const LonLatGrid& vg = with->vf.grid();
  for (int j = 0; j < vg.nlat; ++j) {
    for (int i = 0; i < vg.nlon; ++i) {
      ASSERT_EQ(with->vf.IsObstacleNode(i, j), with->flow->IsLandAt(vg.lon_deg(i), vg.lat_deg(j)))
          << i << "," << j;
    }
  }
}

TEST_F(MissionObstaclesTest, WithoutBathymetryTheDefaultIsLandOnlyAndADepthIsRefused) {
  Open(/*with_bathymetry=*/false);
  auto m = Create("dflt", std::nullopt);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->obstacles(), "land only (no bathymetry imported)");
  EXPECT_EQ(m->value_state(), v1::Mission::READY) << m->value_error();
  auto zero = Create("zero", 0.0);
  ASSERT_TRUE(zero.ok()) << zero.status();
  EXPECT_EQ(zero->obstacles(), "land only (mission, no bathymetry imported)");
  auto deep = Create("deep", 150.0);
  EXPECT_EQ(deep.status().code(), absl::StatusCode::kFailedPrecondition) << deep.status();
  EXPECT_NE(deep.status().message().find("bathymetry import"), std::string::npos);
}

TEST_F(MissionObstaclesTest, BadSettingsAreInvalidArguments) {
  Open(/*with_bathymetry=*/true);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double depth : {-1.0, nan, inf, 20000.0}) {
    auto m = Create("bad", depth);
    EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument) << depth;
    EXPECT_NE(m.status().message().find("min_depth_m"), std::string::npos);
  }
  for (double margin : {-0.5, nan, inf, 501.0}) {
    auto m = Create("bad", std::nullopt, margin);
    EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument) << margin;
    EXPECT_NE(m.status().message().find("safety_margin_km"), std::string::npos);
  }
  EXPECT_TRUE(CheckObstacleSettings(11000.0, 500).ok());
}

}  // namespace
}  // namespace hh::serving
