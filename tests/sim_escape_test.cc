// The switching controller's reactive escape (server/sim/escape.h): a vessel near a straight
// coast escapes perpendicular to it, one beyond the escape distance follows its planner, and the
// obstacle forecast source adds obstacles to a copy under another id.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "server/planning/flow/flow_field.h"
#include "server/planning/geo/sphere.h"
#include "server/sim/controllers.h"
#include "server/sim/escape.h"
#include "server/sim/obstacle_source.h"
#include "server/sim/simulator.h"

namespace hh::sim {
namespace {

constexpr double kT0 = 1.7e9;
constexpr double kKmPerDeg = 6371.0 * M_PI / 180;  // along a meridian or the equator

// Still water on [-1, 1] x [-1, 1] at 0.01 deg; obstacles east of lon 0.5 (coast = "east") or
// north of lat 0.5 ("north").
std::shared_ptr<const FlowField> Coast(const char* side) {
  auto g = LonLatGrid::Create(-1, -1, 0.01, 0.01, 201, 201);
  EXPECT_TRUE(g.ok());
  std::vector<float> u(g->size(), 0.0f), v(g->size(), 0.0f);
  for (int j = 0; j < g->nlat; ++j) {
    for (int i = 0; i < g->nlon; ++i) {
      const bool land =
          std::string(side) == "east" ? g->lon_deg(i) >= 0.5 - 1e-9 : g->lat_deg(j) >= 0.5 - 1e-9;
      if (land) u[g->index(i, j)] = v[g->index(i, j)] = NAN;
    }
  }
  auto f = FlowField::Create(*g, {kT0}, std::move(u), std::move(v));
  EXPECT_TRUE(f.ok()) << f.status();
  return std::make_shared<const FlowField>(*std::move(f));
}

Mission AnyMission() {
  Mission m;
  m.target = TargetDisk{-0.9, 0, 5000};
  m.u_max_mps = 0.1;
  return m;
}

// Always steers 45 deg at 70 % thrust: what the planner says, unless the escape overrides it.
std::unique_ptr<Controller> Planner() {
  return std::make_unique<ConstantController>(Control{45, 0.7});
}

TEST(EscapeTest, TenKilometresFromAStraightCoastEscapesPerpendicular) {
  // 10 km west of the coast at lon 0.5 on the equator: the nearest obstacle is due east.
  const double lon = 0.5 - 10 / kKmPerDeg;
  auto east = Coast("east");
  auto h = EscapeHeadingDeg(*east, lon, 0, Velocity{}, 0.1);
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(*h, 270);  // due west
  // A coast to the north: due south.
  auto north = Coast("north");
  auto hs = EscapeHeadingDeg(*north, 0, 0.5 - 10 / kKmPerDeg, Velocity{}, 0.1);
  ASSERT_TRUE(hs.has_value());
  EXPECT_EQ(*hs, 180);

  SwitchingController c(Planner(), east, "switching");
  VesselState s{lon, 0, kT0};
  const Control u = c.Decide(s, AnyMission());
  EXPECT_EQ(u.heading_deg, 270);
  EXPECT_EQ(u.thrust_fraction, 1.0);  // full thrust
  EXPECT_EQ(c.escape_steps(), 1);
}

TEST(EscapeTest, ThirtyKilometresFromTheCoastFollowsThePlanner) {
  auto east = Coast("east");
  SwitchingController c(Planner(), east, "switching");
  VesselState s{0.5 - 30 / kKmPerDeg, 0, kT0};
  const Control u = c.Decide(s, AnyMission());
  EXPECT_EQ(u.heading_deg, 45);
  EXPECT_EQ(u.thrust_fraction, 0.7);
  EXPECT_EQ(c.escape_steps(), 0);
  // Either side of the 20 km threshold.
  EXPECT_EQ(c.Decide(VesselState{0.5 - 19.5 / kKmPerDeg, 0, kT0}, AnyMission()).heading_deg, 270);
  EXPECT_EQ(c.Decide(VesselState{0.5 - 20.5 / kKmPerDeg, 0, kT0}, AnyMission()).heading_deg, 45);
}

TEST(EscapeTest, AroundMtrItFollowsMtrFarFromTheCoastAndEscapesNearIt) {
  // Still water, the coast east of lon 0.5, a target to the north-west: MTR heads about 315 deg.
  auto east = Coast("east");
  Mission m;
  m.start_lon_deg = 0.2;
  m.start_lat_deg = 0;
  m.start_unix_s = kT0;
  m.target = TargetDisk{-0.3, 0.5, 10000};
  m.u_max_mps = 0.5;
  m.t_max_s = 48 * 3600;
  const ForecastCycle cycle{"still", kT0, east};
  MtrController alone;
  SwitchingController c(std::make_unique<MtrController>(), east, "switching");
  ASSERT_TRUE(alone.OnForecast(cycle, m).ok());
  ASSERT_TRUE(c.OnForecast(cycle, m).ok());
  const VesselState far{0.5 - 30 / kKmPerDeg, 0, kT0};
  const Control a = alone.Decide(far, m), b = c.Decide(far, m);
  EXPECT_EQ(b.heading_deg, a.heading_deg);
  EXPECT_EQ(b.thrust_fraction, a.thrust_fraction);
  const double bearing = NormalizeBearingDeg(InitialBearingDeg(far.lon_deg, 0, -0.3, 0.5));
  EXPECT_NEAR(a.heading_deg, bearing, 10);  // MTR in still water: about the great circle
  const VesselState near{0.5 - 10 / kKmPerDeg, 0, kT0};
  EXPECT_GT(std::fabs(alone.Decide(near, m).heading_deg - 270), 20);
  EXPECT_EQ(c.Decide(near, m).heading_deg, 270);
  EXPECT_EQ(c.escape_steps(), 1);
}

TEST(EscapeTest, AnOnshoreCurrentStillEscapesAwayFromTheCoast) {
  // 0.05 m/s towards the coast: every candidate moves east by 180 m in the step, and the best
  // is still straight away (a linear distance field keeps its argmax under a shift).
  auto east = Coast("east");
  auto h = EscapeHeadingDeg(*east, 0.5 - 10 / kKmPerDeg, 0, Velocity{0.05, 0}, 0.1);
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(*h, 270);
}

TEST(EscapeTest, NoObstacleOrOutsideTheMapGivesNoEscape) {
  auto g = LonLatGrid::Create(-1, -1, 0.1, 0.1, 21, 21);
  ASSERT_TRUE(g.ok());
  auto f = FlowField::Create(*g, {kT0}, std::vector<float>(g->size(), 0.0f),
                             std::vector<float>(g->size(), 0.0f));
  ASSERT_TRUE(f.ok());
  EXPECT_FALSE(EscapeHeadingDeg(*f, 0, 0, Velocity{}, 0.1).has_value());
  EXPECT_FALSE(EscapeHeadingDeg(*Coast("east"), 5, 0, Velocity{}, 0.1).has_value());
  SwitchingController c(Planner(), std::make_shared<const FlowField>(*std::move(f)), "s");
  EXPECT_EQ(c.Decide(VesselState{0, 0, kT0}, AnyMission()).heading_deg, 45);
}

// A source of one steady cycle of still water, counting its calls.
class StillSource : public ForecastSource {
 public:
  explicit StillSource(std::shared_ptr<const FlowField> f) : f_(std::move(f)) {}
  absl::StatusOr<ForecastCycle> CycleIssuedAt(double t) override {
    ++calls;
    return ForecastCycle{"still", t, f_};
  }
  int calls = 0;

 private:
  std::shared_ptr<const FlowField> f_;
};

TEST(ObstacleSourceTest, AddsObstaclesToACopyUnderASuffixedIdOnce) {
  auto g = LonLatGrid::Create(0, 0, 1, 1, 3, 3);
  ASSERT_TRUE(g.ok());
  auto f = FlowField::Create(*g, {kT0}, std::vector<float>(9, 0.5f), std::vector<float>(9, 0.0f));
  ASSERT_TRUE(f.ok());
  auto base = std::make_shared<StillSource>(std::make_shared<const FlowField>(*std::move(f)));
  int conversions = 0;
  ObstacleForecastSource src(
      base,
      [&](FlowField* flow) {
        ++conversions;
        std::vector<uint8_t> mask(9, 0);
        mask[4] = 1;  // the centre node
        return flow->AddObstacles(mask);
      },
      "+obstacles");
  auto a = src.CycleIssuedAt(kT0);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->id, "still+obstacles");
  EXPECT_TRUE(a->flow->IsLandNode(1, 1));
  EXPECT_FALSE(a->flow->IsLandNode(0, 0));
  auto plain = base->CycleIssuedAt(kT0);
  EXPECT_FALSE(plain->flow->IsLandNode(1, 1));  // the wrapped cycle is untouched
  auto b = src.CycleIssuedAt(kT0 + 3600);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->flow.get(), a->flow.get());  // converted once
  EXPECT_EQ(conversions, 1);
}

}  // namespace
}  // namespace hh::sim
