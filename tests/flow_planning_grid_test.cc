// The planning grid: the speed-bound box (on the sphere), the operating area, refinement for
// small targets (forecast nodes stay nodes), the node cap, the regrid, and answers outside the box.
#include <gtest/gtest.h>

#include <cmath>

#include "server/planning/flow/analytic.h"
#include "server/planning/flow/planning_grid.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/heading.h"
#include "server/planning/hj/mission_solve.h"
#include "tests/test_util.h"

namespace hh {
namespace {

using test::kT0;

FlowField Uniform(double lon0, double lat0, double span_deg, double d_deg, double u, double v) {
  const int n = static_cast<int>(std::lround(span_deg / d_deg)) + 1;
  auto g = LonLatGrid::Create(lon0, lat0, d_deg, d_deg, n, n);
  EXPECT_TRUE(g.ok()) << g.status();
  return *SampleFlow(UniformFlow(u, v), *g, {kT0, kT0 + 86400.0});
}

TEST(PlanningGrid, SpeedBoundBoxOnTheSphere) {
  // 1 m/s current, u_max 0.1, 10 h: nothing beyond 39.6 km + r can arrive. At 60 N a degree of
  // longitude is half a degree of latitude, so the box is twice as wide in degrees as it is tall.
  const FlowField f = Uniform(-10, 50, 20, 0.05, 1.0, 0.0);
  const double r = 10e3, h = 10 * 3600.0;
  auto p = ChoosePlanningGrid(f, 0, 60, r, 0.1, h);
  ASSERT_TRUE(p.ok()) << p.status();
  const double bound = (1.0 + 0.1) * h + r;
  EXPECT_NEAR(p->bound_m, bound, 1.0);
  const double north_deg = bound / LonLatGrid::north_m_per_deg();
  EXPECT_GE(p->grid.lat_max_deg() - 60, north_deg);
  EXPECT_LE(p->grid.lat_max_deg() - 60, north_deg + 3 * 0.05);
  EXPECT_GE(60 - p->grid.lat0_deg, north_deg);
  // East-west: every point at the bound's distance due east or west is inside the box.
  for (double bearing : {90.0, 270.0, 45.0, 135.0}) {
    double lon, lat;
    DestinationPoint(0, 60, bearing, bound, &lon, &lat);
    EXPECT_TRUE(p->grid.Contains(lon, lat)) << bearing;
  }
  EXPECT_GT(p->grid.lon_max_deg() - p->grid.lon0_deg,
            1.8 * (p->grid.lat_max_deg() - p->grid.lat0_deg));
  // r = 10 km is 3.6 cells east but only 1.8 north at 0.05 deg: the coarser direction decides.
  EXPECT_EQ(p->refine, 2);
  EXPECT_NE(p->note.find("speed bound"), std::string::npos);
}

TEST(PlanningGrid, ClipsToTheForecastAndUsesTheOperatingArea) {
  const FlowField f = Uniform(0, 0, 2, 0.1, 2.0, 0.0);
  auto whole = ChoosePlanningGrid(f, 1, 1, 30e3, 0.1, 5 * 86400.0);
  ASSERT_TRUE(whole.ok());
  EXPECT_TRUE(whole->grid.SameNodes(f.grid()));
  PlanningGridOptions o;
  o.operating_area = LonLatBox{0.42, 1.58, 0.31, 1.2};
  auto area = ChoosePlanningGrid(f, 1, 1, 30e3, 0.1, 5 * 86400.0, o);
  ASSERT_TRUE(area.ok());
  // Snapped outward to forecast nodes.
  EXPECT_NEAR(area->grid.lon0_deg, 0.4, 1e-9);
  EXPECT_NEAR(area->grid.lon_max_deg(), 1.6, 1e-9);
  EXPECT_NEAR(area->grid.lat0_deg, 0.3, 1e-9);
  EXPECT_NEAR(area->grid.lat_max_deg(), 1.2, 1e-9);
  o.operating_area = LonLatBox{1, 0.5, 0, 1};
  EXPECT_FALSE(ChoosePlanningGrid(f, 1, 1, 20e3, 0.1, 3600, o).ok());
  EXPECT_FALSE(ChoosePlanningGrid(f, 5, 1, 20e3, 0.1, 3600).ok());  // target off the forecast
}

TEST(PlanningGrid, RefinesSmallTargetsAndKeepsForecastNodes) {
  const FlowField f = Uniform(0, 0, 2, 0.1, 0.5, 0.2);
  // r = 5 km is 0.45 cells of 0.1 deg (11.1 km): 2 cells need a 5-fold refinement.
  auto p = ChoosePlanningGrid(f, 1, 1, 5e3, 0.1, 6 * 3600.0);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->refine, 5);
  EXPECT_NEAR(p->grid.dlon_deg * 5, 0.1, 1e-12);
  const double x = (p->grid.lon0_deg - f.grid().lon0_deg) / f.grid().dlon_deg;
  EXPECT_NEAR(x, std::round(x), 1e-9);
  const double r_cells = 5e3 / (p->grid.dlat_deg * LonLatGrid::north_m_per_deg());
  EXPECT_GE(r_cells, 2.0);
  // Large targets are never coarsened.
  auto big = ChoosePlanningGrid(f, 1, 1, 80e3, 0.1, 6 * 3600.0);
  ASSERT_TRUE(big.ok());
  EXPECT_EQ(big->refine, 1);
  // The node cap wins over the refinement, and says so.
  PlanningGridOptions o;
  o.max_nodes = 500;
  auto capped = ChoosePlanningGrid(f, 1, 1, 5e3, 0.1, 6 * 3600.0, o);
  ASSERT_TRUE(capped.ok());
  EXPECT_LT(capped->refine, 5);
  EXPECT_LE(static_cast<double>(capped->grid.size()), 500);
  EXPECT_NE(capped->note.find("under-resolved"), std::string::npos);
}

TEST(PlanningGrid, RegridKeepsNodeValuesAndNeverShrinksLand) {
  const LonLatGrid g = *LonLatGrid::Create(0, 0, 0.1, 0.1, 11, 11);
  auto f = SampleFlow(LinearShearFlow(1e-5, 0), g, {kT0});
  ASSERT_TRUE(f.ok());
  std::vector<uint8_t> land(g.size(), 0);
  land[g.index(5, 5)] = 1;
  ASSERT_TRUE(f->AddObstacles(land).ok());
  const LonLatGrid fine = *LonLatGrid::Create(0.2, 0.2, 0.025, 0.025, 25, 25);
  auto r = RegridFlow(*f, fine);
  ASSERT_TRUE(r.ok()) << r.status();
  // Forecast node (3, 3) is fine node (4, 4); its value is the forecast's.
  EXPECT_NEAR(r->u_slice(0)[fine.index(4, 4)], f->u_slice(0)[g.index(3, 3)], 1e-6);
  // The land node and the fine nodes next to it are land; nodes a cell away are water.
  EXPECT_TRUE(r->IsLandNode(12, 12));
  EXPECT_TRUE(r->IsLandNode(13, 12));
  EXPECT_FALSE(r->IsLandNode(16, 12));
  EXPECT_FALSE(RegridFlow(*f, *LonLatGrid::Create(0.5, 0.5, 0.1, 0.1, 10, 2)).ok());
}

TEST(PlanningGrid, AnswersOutsideTheBoxAreUnreachableOutsideTheForecastErrors) {
  const FlowField f = Uniform(0, 0, 4, 0.05, 0.5, 0.0);
  SolverOptions so;
  so.scheme = SpatialScheme::kWeno3;
  auto vf = SolveReach(f, TargetDisk{2, 2, 10e3}, 0.1, kT0, 6 * 3600.0, so);
  ASSERT_TRUE(vf.ok()) << vf.status();
  EXPECT_LT(vf->grid().size(), f.grid().size() / 4);  // the box, not the forecast
  EXPECT_FALSE(vf->meta().planning_grid.empty());
  ASSERT_TRUE(vf->meta().forecast_box.has_value());
  auto out = QueryPoint(*vf, 0.2, 0.2, kT0);  // in the forecast, 250 km away: out of the box
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_FALSE(out->reachable);
  EXPECT_FALSE(out->ttr_s.has_value());
  EXPECT_NE(out->note.find("planning box"), std::string::npos);
  EXPECT_EQ(QueryPoint(*vf, 10, 2, kT0).status().code(), absl::StatusCode::kOutOfRange);
  EXPECT_EQ(QueryPoint(*vf, 0.2, 0.2, kT0 - 3600).status().code(), absl::StatusCode::kOutOfRange);
}

}  // namespace
}  // namespace hh
