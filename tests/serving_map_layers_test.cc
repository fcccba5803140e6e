// Map layers (server/serving/map_layers.h): obstacle boxes on small hand-made masks and
// block-averaged currents, against values worked out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "server/serving/map_layers.h"

namespace hh::serving {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// nlon x nlat nodes at lon 0, 1, ... and lat 10, 11, ...; `land` lists (i, j) obstacle nodes.
FlowField MaskField(int nlon, int nlat, const std::vector<std::pair<int, int>>& land) {
  auto grid = LonLatGrid::Create(0, 10, 1, 1, nlon, nlat);
  EXPECT_TRUE(grid.ok());
  std::vector<float> u(grid->size(), 0.1f), v(grid->size(), 0.0f);
  for (auto [i, j] : land) u[grid->index(i, j)] = kNaN;
  auto f = FlowField::Create(*grid, {0.0}, u, v);
  EXPECT_TRUE(f.ok()) << f.status();
  return *std::move(f);
}

void ExpectRect(const LonLatRect& r, double w, double s, double e, double n) {
  EXPECT_DOUBLE_EQ(r.west_deg, w);
  EXPECT_DOUBLE_EQ(r.south_deg, s);
  EXPECT_DOUBLE_EQ(r.east_deg, e);
  EXPECT_DOUBLE_EQ(r.north_deg, n);
}

// Sorted by west then south, so that the expectations do not depend on the emission order.
std::vector<LonLatRect> Sorted(std::vector<LonLatRect> b) {
  std::sort(b.begin(), b.end(), [](const LonLatRect& a, const LonLatRect& c) {
    return a.west_deg != c.west_deg ? a.west_deg < c.west_deg : a.south_deg < c.south_deg;
  });
  return b;
}

TEST(MapLayersTest, RunsMergeAlongRowsAndAcrossEqualRows) {
  // Rows 0 and 1: nodes 1..2 (one 2 x 2 block); row 2: node 4 alone.
  FlowField f = MaskField(6, 4, {{1, 0}, {2, 0}, {1, 1}, {2, 1}, {4, 2}});
  ObstacleBoxes b = BoxObstacles(f, 1);
  EXPECT_EQ(b.obstacle_nodes, 5);
  ASSERT_EQ(b.boxes.size(), 2u);
  std::vector<LonLatRect> s = Sorted(b.boxes);
  ExpectRect(s[0], 0.5, 9.5, 2.5, 11.5);   // nodes 1..2 x 10..11 with half a cell around
  ExpectRect(s[1], 3.5, 11.5, 4.5, 12.5);  // node (4, 12)
}

TEST(MapLayersTest, CoarseCellsAreObstaclesWhenAnyNodeIs) {
  FlowField f = MaskField(6, 4, {{1, 0}, {2, 0}, {1, 1}, {2, 1}, {4, 2}});
  ObstacleBoxes b = BoxObstacles(f, 2);
  EXPECT_EQ(b.stride, 2);
  ASSERT_EQ(b.boxes.size(), 2u);
  std::vector<LonLatRect> s = Sorted(b.boxes);
  // Coarse row 0 (lat 10..11): cells of nodes 0-1 and 2-3 hold obstacles -> lon -0.5 .. 3.5.
  ExpectRect(s[0], -0.5, 9.5, 3.5, 11.5);
  // Coarse row 1 (lat 12..13): the cell of nodes 4-5.
  ExpectRect(s[1], 3.5, 11.5, 5.5, 13.5);
}

TEST(MapLayersTest, NoObstaclesGiveNoBoxes) {
  FlowField f = MaskField(5, 5, {});
  EXPECT_TRUE(BoxObstacles(f, 1).boxes.empty());
  EXPECT_EQ(BoxObstacles(f, 1).obstacle_nodes, 0);
}

TEST(MapLayersTest, FitDoublesTheStrideUntilTheBoxesFit) {
  // A checkerboard on 8 x 8: 32 isolated nodes, 32 boxes at stride 1; at stride 2 every coarse
  // cell holds one, so the whole grid is one box.
  std::vector<std::pair<int, int>> land;
  for (int j = 0; j < 8; ++j) {
    for (int i = 0; i < 8; ++i) {
      if ((i + j) % 2 == 0) land.push_back({i, j});
    }
  }
  FlowField f = MaskField(8, 8, land);
  auto all = FitObstacleBoxes(f, 32);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->stride, 1);
  EXPECT_EQ(all->boxes.size(), 32u);
  auto fit = FitObstacleBoxes(f, 10);
  ASSERT_TRUE(fit.ok());
  EXPECT_EQ(fit->stride, 2);
  ASSERT_EQ(fit->boxes.size(), 1u);
  ExpectRect(fit->boxes[0], -0.5, 9.5, 7.5, 17.5);
  EXPECT_EQ(FitObstacleBoxes(f, 0).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(MapLayersTest, CurrentsAreBlockMeansOverWaterAtTheRequestedTime) {
  // 4 x 2 nodes, two slices at t = 0 and 100 s: u = i + 10 k, v = j. At t = 25 (w = 0.25),
  // u = i + 2.5. Node (3, 1) is land (NaN in the first slice only: land for the whole field).
  auto grid = LonLatGrid::Create(0, 10, 1, 1, 4, 2);
  ASSERT_TRUE(grid.ok());
  std::vector<float> u(16), v(16);
  for (int k = 0; k < 2; ++k) {
    for (int j = 0; j < 2; ++j) {
      for (int i = 0; i < 4; ++i) {
        u[k * 8 + grid->index(i, j)] = static_cast<float>(i + 10 * k);
        v[k * 8 + grid->index(i, j)] = static_cast<float>(j);
      }
    }
  }
  u[grid->index(3, 1)] = kNaN;
  auto f = FlowField::Create(*grid, {0.0, 100.0}, u, v);
  ASSERT_TRUE(f.ok());
  auto s = StridedCurrents(*f, 25, 2);
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_EQ(s->lon_deg.size(), 2u);
  ASSERT_EQ(s->lat_deg.size(), 1u);
  EXPECT_DOUBLE_EQ(s->lon_deg[0], 0.5);
  EXPECT_DOUBLE_EQ(s->lon_deg[1], 2.5);
  EXPECT_DOUBLE_EQ(s->lat_deg[0], 10.5);
  // Block 0: nodes i = 0, 1 both rows: u = 0.5 + 2.5, v = 0.5.
  EXPECT_NEAR(s->u_mps[0], 3.0, 1e-6);
  EXPECT_NEAR(s->v_mps[0], 0.5, 1e-6);
  EXPECT_FALSE(s->land[0]);
  // Block 1 without the land node: (2,0), (3,0), (2,1): u = 7/3 + 2.5, v = 1/3.
  EXPECT_NEAR(s->u_mps[1], 7.0 / 3 + 2.5, 1e-5);
  EXPECT_NEAR(s->v_mps[1], 1.0 / 3, 1e-6);
  EXPECT_NEAR(s->max_speed_mps, std::hypot(7.0 / 3 + 2.5, 1.0 / 3), 1e-5);
  // Held at the last slice after it: u = i + 10.
  auto late = StridedCurrents(*f, 1000, 4);
  ASSERT_TRUE(late.ok());
  ASSERT_EQ(late->u_mps.size(), 1u);
  EXPECT_NEAR(late->u_mps[0], (0 + 1 + 2 + 3 + 0 + 1 + 2) / 7.0 + 10, 1e-5);
}

TEST(MapLayersTest, ABlockOfObstaclesOnlyIsLandWithZeroCurrent) {
  // 3 x 2 nodes, column 2 land in both rows; at stride 2 its block (column 2 only) is all land.
  auto grid = LonLatGrid::Create(0, 10, 1, 1, 3, 2);
  ASSERT_TRUE(grid.ok());
  auto f = FlowField::Create(*grid, {0.0}, {1.0f, 1.0f, kNaN, 1.0f, 1.0f, kNaN},
                             {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f});
  ASSERT_TRUE(f.ok());
  auto s = StridedCurrents(*f, 0, 2);
  ASSERT_TRUE(s.ok());
  ASSERT_EQ(s->land.size(), 2u);
  EXPECT_FALSE(s->land[0]);
  EXPECT_TRUE(s->land[1]);
  EXPECT_EQ(s->u_mps[1], 0.0f);
  EXPECT_DOUBLE_EQ(s->lon_deg[1], 2.0);  // the last, one-node block
  EXPECT_EQ(StridedCurrents(*f, 0, 0).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace hh::serving
