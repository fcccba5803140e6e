// CoarsenShallowest, ObstacleMask and AddBathymetryObstacles on small in-memory bathymetries.
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/ingest/bathy/bathymetry.h"
#include "server/ingest/bathy/coarsen.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/geo/lonlat_grid.h"

namespace hh {
namespace {

using ::testing::HasSubstr;

constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();

// A 1-degree bathymetry over lon [lon0, lon0 + n - 1], lat [0, m - 1], all at -1000 m.
Bathymetry Flat(double lon0, int n, int m) {
  Bathymetry b;
  b.grid = *LonLatGrid::Create(lon0, 0, 1, 1, n, m);
  b.elevation_m.assign(b.grid.size(), -1000.0f);
  b.source = "test";
  return b;
}

TEST(BathyCoarsenTest, CoarseNodeIsTheShallowestInItsCell) {
  Bathymetry b = Flat(0, 9, 9);
  b.elevation_m[b.grid.index(1, 1)] = -20;   // on the corner shared by four coarse cells
  b.elevation_m[b.grid.index(4, 5)] = -300;  // cell edge of two coarse nodes
  b.elevation_m[b.grid.index(8, 8)] = 15;
  // Coarse nodes every 2 deg at 0, 2, ..., 8: cells are [x-1, x+1] (closed).
  const LonLatGrid p = *LonLatGrid::Create(0, 0, 2, 2, 5, 5);
  absl::StatusOr<std::vector<float>> c = CoarsenShallowest(b, p);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_FLOAT_EQ((*c)[p.index(0, 0)], -20);   // [-1,1]^2 holds (1,1)
  EXPECT_FLOAT_EQ((*c)[p.index(1, 1)], -20);   // [1,3]^2 holds (1,1) too
  EXPECT_FLOAT_EQ((*c)[p.index(2, 2)], -300);  // [3,5]x[3,5] holds (4,5)
  EXPECT_FLOAT_EQ((*c)[p.index(2, 3)], -300);  // [3,5]x[5,7] holds (4,5)
  EXPECT_FLOAT_EQ((*c)[p.index(2, 4)], -1000);
  EXPECT_FLOAT_EQ((*c)[p.index(4, 4)], 15);
  EXPECT_FLOAT_EQ((*c)[p.index(3, 0)], -1000);
}

TEST(BathyCoarsenTest, FinerPlanningGridNeverLosesAnIsland) {
  Bathymetry b = Flat(0, 5, 5);
  b.elevation_m[b.grid.index(2, 2)] = 5;  // a one-node island
  // 0.3-degree planning grid, offset so that no planning node coincides with the island node.
  const LonLatGrid p = *LonLatGrid::Create(0.05, 0.05, 0.3, 0.3, 13, 13);
  absl::StatusOr<std::vector<float>> c = CoarsenShallowest(b, p);
  ASSERT_TRUE(c.ok()) << c.status();
  for (int j = 0; j < p.nlat; ++j) {
    for (int i = 0; i < p.nlon; ++i) {
      const int ni = static_cast<int>(std::lround(p.lon_deg(i)));
      const int nj = static_cast<int>(std::lround(p.lat_deg(j)));
      EXPECT_GE((*c)[p.index(i, j)], b.elevation_m[b.grid.index(ni, nj)]) << i << "," << j;
    }
  }
  // The planning node nearest the island (2.15, 2.15) is land.
  EXPECT_GE((*c)[p.index(7, 7)], 0.0f);
}

TEST(BathyCoarsenTest, LongitudesWrapModulo360) {
  Bathymetry east = Flat(230, 6, 4);  // 230..235 E, as a 0-360 file would be
  for (size_t k = 0; k < east.elevation_m.size(); ++k) east.elevation_m[k] = -10.0f * k;
  const LonLatGrid p = *LonLatGrid::Create(-130, 0, 1, 1, 6, 4);  // -130..-125
  absl::StatusOr<std::vector<float>> c = CoarsenShallowest(east, p);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(*c, east.elevation_m);
  // A planning cell straddling the bathymetry's western edge still sees the edge column.
  const LonLatGrid edge = *LonLatGrid::Create(-130.4, 0, 2, 1, 2, 4);
  c = CoarsenShallowest(east, edge);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_FLOAT_EQ((*c)[edge.index(0, 0)], 0.0f);  // holds (230, 0) = 0 m
}

TEST(BathyCoarsenTest, PeriodicBathymetryWrapsCells) {
  Bathymetry g;
  g.grid = *LonLatGrid::Create(0, 0, 10, 10, 36, 3);  // 0..350: spans 360 deg
  g.elevation_m.assign(g.grid.size(), -500.0f);
  g.elevation_m[g.grid.index(35, 1)] = -40;                       // 350 E
  const LonLatGrid p = *LonLatGrid::Create(-5, 0, 20, 10, 3, 3);  // cell of -5: [-15, 5]
  absl::StatusOr<std::vector<float>> c = CoarsenShallowest(g, p);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_FLOAT_EQ((*c)[p.index(0, 1)], -40);
  EXPECT_FLOAT_EQ((*c)[p.index(1, 1)], -500);
}

TEST(BathyCoarsenTest, NoDataIsNanAndOutsideFails) {
  Bathymetry b = Flat(0, 5, 5);
  b.elevation_m[b.grid.index(4, 4)] = kNanF;
  const LonLatGrid p = *LonLatGrid::Create(0, 0, 2, 2, 3, 3);
  absl::StatusOr<std::vector<float>> c = CoarsenShallowest(b, p);
  ASSERT_TRUE(c.ok());
  EXPECT_TRUE(std::isnan((*c)[p.index(2, 2)]));
  EXPECT_FLOAT_EQ((*c)[p.index(1, 1)], -1000);
  EXPECT_EQ(ObstacleMask(*c, 0)[p.index(2, 2)], 1);

  const LonLatGrid outside = *LonLatGrid::Create(3, 0, 1, 1, 3, 3);  // reaches 5.0 > 4.5
  c = CoarsenShallowest(b, outside);
  EXPECT_EQ(c.status().code(), absl::StatusCode::kOutOfRange);
  EXPECT_THAT(c.status().message(), HasSubstr("outside the bathymetry"));
}

TEST(BathyCoarsenTest, ObstacleMaskThresholds) {
  const std::vector<float> e = {-3000, -150, -149.9f, -0.1f, 0, 12, kNanF};
  EXPECT_EQ(ObstacleMask(e, 150), (std::vector<uint8_t>{0, 0, 1, 1, 1, 1, 1}));
  EXPECT_EQ(ObstacleMask(e, 0), (std::vector<uint8_t>{0, 0, 0, 0, 1, 1, 1}));
  EXPECT_EQ(ObstacleMask(e, -5), ObstacleMask(e, 0));
  EXPECT_EQ(ObstacleMask(e), ObstacleMask(e, 150));
}

TEST(BathyCoarsenTest, AddBathymetryObstaclesUnionsWithTheForecastLand) {
  const LonLatGrid grid = *LonLatGrid::Create(0, 0, 1, 1, 4, 3);
  std::vector<float> u(grid.size(), 0.5f), v(grid.size(), 0.1f);
  u[grid.index(0, 0)] = kNanF;  // forecast land
  absl::StatusOr<FlowField> flow = FlowField::Create(grid, {0.0}, u, v);
  ASSERT_TRUE(flow.ok()) << flow.status();
  Bathymetry b = Flat(0, 4, 3);
  b.elevation_m[b.grid.index(3, 2)] = -60;  // shallow, water at 0 m
  b.elevation_m[b.grid.index(2, 1)] = 3;    // land in the bathymetry only

  FlowField land_only = *flow;
  ASSERT_TRUE(AddBathymetryObstacles(&land_only, b, 0).ok());
  EXPECT_TRUE(land_only.IsLandNode(0, 0));
  EXPECT_TRUE(land_only.IsLandNode(2, 1));
  EXPECT_FALSE(land_only.IsLandNode(3, 2));
  EXPECT_EQ(land_only.u_slice(0)[grid.index(2, 1)], 0.0f);

  ASSERT_TRUE(AddBathymetryObstacles(&*flow, b, 150).ok());
  EXPECT_TRUE(flow->IsLandNode(0, 0));
  EXPECT_TRUE(flow->IsLandNode(2, 1));
  EXPECT_TRUE(flow->IsLandNode(3, 2));
  EXPECT_DOUBLE_EQ(flow->land_fraction(), 3.0 / 12.0);

  EXPECT_FALSE(AddBathymetryObstacles(nullptr, b, 0).ok());
}

}  // namespace
}  // namespace hh
