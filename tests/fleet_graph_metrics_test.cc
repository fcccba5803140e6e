// Fleet connectivity metrics (issue 16 §2, §6): the Fiedler value of path, cycle, star and
// complete graphs against their known eigenvalues, disconnected graphs at exactly 0, components
// and isolated vertices, the IPM of a constructed isolation schedule, the flock centre.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "server/planning/fleet/graph_metrics.h"
#include "server/planning/geo/lonlat_grid.h"
#include "server/planning/geo/sphere.h"

namespace hh::fleet {
namespace {

std::vector<Edge> Path(int n) {
  std::vector<Edge> e;
  for (int i = 0; i + 1 < n; ++i) e.emplace_back(i, i + 1);
  return e;
}

std::vector<Edge> Complete(int n) {
  std::vector<Edge> e;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) e.emplace_back(i, j);
  }
  return e;
}

TEST(FleetGraph, PathGraphFiedlerIsTwoMinusTwoCosPiOverN) {
  for (int n = 2; n <= 40; n += 3) {
    auto l2 = FiedlerValue(n, Path(n));
    ASSERT_TRUE(l2.ok()) << l2.status();
    EXPECT_NEAR(*l2, 2 - 2 * std::cos(M_PI / n), 1e-10) << n;
  }
}

TEST(FleetGraph, CycleStarAndCompleteGraphs) {
  for (int n : {3, 5, 8, 30}) {
    std::vector<Edge> cycle = Path(n);
    cycle.emplace_back(n - 1, 0);
    EXPECT_NEAR(*FiedlerValue(n, cycle), 2 - 2 * std::cos(2 * M_PI / n), 1e-10) << n;
    std::vector<Edge> star;
    for (int i = 1; i < n; ++i) star.emplace_back(0, i);
    EXPECT_NEAR(*FiedlerValue(n, star), 1.0, 1e-10) << n;
    EXPECT_NEAR(*FiedlerValue(n, Complete(n)), n, 1e-9) << n;
  }
}

TEST(FleetGraph, DisconnectedGraphsAreExactlyZero) {
  // Two triangles, a triangle and an isolated vertex, no edges at all.
  const std::vector<Edge> two = {{0, 1}, {1, 2}, {2, 0}, {3, 4}, {4, 5}, {5, 3}};
  EXPECT_EQ(*FiedlerValue(6, two), 0.0);
  EXPECT_EQ(*ComponentCount(6, two), 2);
  EXPECT_EQ(*FiedlerValue(4, {{0, 1}, {1, 2}, {2, 0}}), 0.0);
  EXPECT_EQ(*ComponentCount(4, {{0, 1}, {1, 2}, {2, 0}}), 2);
  EXPECT_EQ(*IsolatedVertices(4, {{0, 1}, {1, 2}, {2, 0}}), std::vector<int>{3});
  EXPECT_EQ(*FiedlerValue(5, {}), 0.0);
  EXPECT_EQ(*ComponentCount(5, {}), 5);
  EXPECT_EQ(IsolatedVertices(5, {})->size(), 5u);
  EXPECT_EQ(*FiedlerValue(1, {}), 0.0);
  EXPECT_EQ(*FiedlerValue(0, {}), 0.0);
}

TEST(FleetGraph, LaplacianIsDegreeMinusAdjacencyAndDuplicatesCountOnce) {
  auto l = Laplacian(3, {{0, 1}, {1, 0}, {1, 2}});
  ASSERT_TRUE(l.ok());
  const std::vector<double> want = {1, -1, 0, -1, 2, -1, 0, -1, 1};
  EXPECT_EQ(*l, want);
}

TEST(FleetGraph, BadEdgesAreInvalidArgument) {
  EXPECT_EQ(FiedlerValue(3, {{0, 3}}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ComponentCount(3, {{1, 1}}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Laplacian(-1, {}).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(FleetGraph, IpmIntegratesIsolatedCountOverTime) {
  // 2 isolated for 10 s, none for 20 s, 1 for 10 s: (20 + 0 + 10) / 40.
  IpmAccumulator ipm;
  EXPECT_TRUE(std::isnan(ipm.Value()));
  ASSERT_TRUE(ipm.Add(100, 2).ok());
  EXPECT_TRUE(std::isnan(ipm.Value()));
  ASSERT_TRUE(ipm.Add(110, 0).ok());
  ASSERT_TRUE(ipm.Add(130, 1).ok());
  ASSERT_TRUE(ipm.Add(140, 5).ok());  // the last sample ends the span; its count is not held
  EXPECT_DOUBLE_EQ(ipm.integral_s(), 30.0);
  EXPECT_DOUBLE_EQ(ipm.Value(), 0.75);
  EXPECT_EQ(ipm.Add(139, 0).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ipm.Add(150, -1).code(), absl::StatusCode::kInvalidArgument);
}

TEST(FleetGraph, CommunicationGraphFromDistances) {
  // Three points on the equator, 5 km and 5 km + 5 km apart, and one 100 km away: R_com 9 km
  // links neighbours only.
  const double m_per_deg = kEarthRadiusM * M_PI / 180;
  const std::vector<double> lon = {0, 5000 / m_per_deg, 10000 / m_per_deg, 100000 / m_per_deg};
  const std::vector<double> lat = {0, 0, 0, 0};
  const PairGeometry g = ComputePairGeometry(lon, lat);
  EXPECT_NEAR(g.Distance(0, 2), 10000, 1e-6);
  EXPECT_NEAR(g.east[g.At(0, 1)], 1, 1e-12);
  EXPECT_NEAR(g.east[g.At(1, 0)], -1, 1e-12);
  auto c = CommunicationGraph(g, 9000);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->edges, (std::vector<Edge>{{0, 1}, {1, 2}}));
  EXPECT_EQ(c->components, 2);
  EXPECT_EQ(c->lambda2, 0.0);
  EXPECT_EQ(c->isolated, std::vector<int>{3});
  EXPECT_NEAR(c->closest_m, 5000, 1e-6);
  EXPECT_EQ(CollisionPairs(g, 5000.001).size(), 2u);
  // Without the far one: a path of three, lambda2 = 2 - 2 cos(pi / 3) = 1.
  auto c3 = CommunicationGraph(ComputePairGeometry({lon[0], lon[1], lon[2]}, {0, 0, 0}), 9000);
  EXPECT_NEAR(c3->lambda2, 1.0, 1e-12);
}

TEST(FleetGraph, FlockCentreAndTargetDistance) {
  const LonLatPoint c = FlockCentre({9, 11}, {0, 0});
  EXPECT_NEAR(c.lon_deg, 10, 1e-12);
  EXPECT_NEAR(c.lat_deg, 0, 1e-12);
  const LonLatPoint c2 = FlockCentre({-30, -30}, {-5, 5});
  EXPECT_NEAR(c2.lon_deg, -30, 1e-12);
  EXPECT_NEAR(c2.lat_deg, 0, 1e-12);
  EXPECT_EQ(DistanceToTargetEdgeM(c, 10, 0, 500), 0.0);
  EXPECT_NEAR(DistanceToTargetEdgeM(c, 10, 1, 1000), kEarthRadiusM * M_PI / 180 - 1000, 1e-6);
}

}  // namespace
}  // namespace hh::fleet
