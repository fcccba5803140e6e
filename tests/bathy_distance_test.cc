// DistanceToObstacleKm (per node and at any point) against exact haversine distances.
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "gtest/gtest.h"
#include "server/ingest/bathy/distance.h"
#include "server/planning/geo/lonlat_grid.h"
#include "server/planning/geo/sphere.h"

namespace hh {
namespace {

// float32 output: allow its rounding plus a metre.
void ExpectKm(float got_km, double want_km, const char* what, int i, int j) {
  EXPECT_NEAR(got_km, want_km, 1e-3 + 2e-7 * want_km) << what << " at node " << i << "," << j;
}

TEST(BathyDistanceTest, SingleObstaclePointIsExactHaversine) {
  absl::StatusOr<LonLatGrid> g = LonLatGrid::Create(-20, 30, 0.5, 0.25, 61, 81);
  ASSERT_TRUE(g.ok());
  std::vector<uint8_t> mask(g->size(), 0);
  const int oi = 17, oj = 52;
  mask[g->index(oi, oj)] = 1;
  const std::vector<float> d = DistanceToObstacleKm(*g, mask);
  ASSERT_EQ(d.size(), g->size());
  for (int j = 0; j < g->nlat; ++j) {
    for (int i = 0; i < g->nlon; ++i) {
      const double want =
          GreatCircleDistanceM(g->lon_deg(i), g->lat_deg(j), g->lon_deg(oi), g->lat_deg(oj)) /
          1000.0;
      ExpectKm(d[g->index(i, j)], want, "single point", i, j);
    }
  }
  EXPECT_EQ(d[g->index(oi, oj)], 0.0f);
}

TEST(BathyDistanceTest, StraightCoastlineAt45NIsTheMeridianDistance) {
  // Land south of (and on) 45N: the nearest coast point is due south, R * dlat.
  absl::StatusOr<LonLatGrid> g = LonLatGrid::Create(-10, 40, 0.5, 0.125, 41, 81);
  ASSERT_TRUE(g.ok());
  std::vector<uint8_t> mask(g->size(), 0);
  for (int j = 0; j < g->nlat; ++j) {
    for (int i = 0; i < g->nlon; ++i) mask[g->index(i, j)] = g->lat_deg(j) <= 45.0 + 1e-9;
  }
  const std::vector<float> d = DistanceToObstacleKm(*g, mask);
  for (int j = 0; j < g->nlat; ++j) {
    const double want = std::max(0.0, g->lat_deg(j) - 45.0) * kDegToRad * kEarthRadiusM / 1000.0;
    for (int i = 0; i < g->nlon; ++i) ExpectKm(d[g->index(i, j)], want, "coastline", i, j);
  }
  // 5 degrees north of the coast: 555.97 km, whatever the longitude.
  EXPECT_NEAR(d[g->index(0, 80)], 555.975, 1e-2);
}

TEST(BathyDistanceTest, MatchesBruteForceOnARandomMask) {
  absl::StatusOr<LonLatGrid> g = LonLatGrid::Create(-70, -60, 2.0, 1.5, 50, 40);  // -60..-1.5
  ASSERT_TRUE(g.ok());
  std::mt19937 rng(7);
  std::bernoulli_distribution obstacle(0.01);
  std::vector<uint8_t> mask(g->size(), 0);
  for (auto& m : mask) m = obstacle(rng);
  const std::vector<float> d = DistanceToObstacleKm(*g, mask);
  for (int j = 0; j < g->nlat; ++j) {
    for (int i = 0; i < g->nlon; ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (int jj = 0; jj < g->nlat; ++jj) {
        for (int ii = 0; ii < g->nlon; ++ii) {
          if (!mask[g->index(ii, jj)]) continue;
          best = std::min(best, GreatCircleDistanceM(g->lon_deg(i), g->lat_deg(j), g->lon_deg(ii),
                                                     g->lat_deg(jj)));
        }
      }
      ExpectKm(d[g->index(i, j)], best / 1000.0, "random", i, j);
    }
  }
}

// The point version, at points between nodes (and outside the grid's rows), against brute force.
TEST(BathyDistanceTest, PointDistanceMatchesBruteForceBetweenNodes) {
  absl::StatusOr<LonLatGrid> g = LonLatGrid::Create(-90, 20, 0.1, 0.08, 80, 70);
  ASSERT_TRUE(g.ok());
  std::mt19937 rng(3);
  std::bernoulli_distribution obstacle(0.005);
  std::vector<uint8_t> mask(g->size(), 0);
  for (auto& m : mask) m = obstacle(rng);
  std::uniform_real_distribution<double> lon(-90.5, -81.6), lat(19.5, 26.0);
  const std::vector<float> nodes = DistanceToObstacleKm(*g, mask);
  for (int k = 0; k < 400; ++k) {
    const double x = lon(rng), y = lat(rng);
    double best = std::numeric_limits<double>::infinity();
    for (int j = 0; j < g->nlat; ++j) {
      for (int i = 0; i < g->nlon; ++i) {
        if (mask[g->index(i, j)]) {
          best = std::min(best, GreatCircleDistanceM(x, y, g->lon_deg(i), g->lat_deg(j)));
        }
      }
    }
    EXPECT_NEAR(DistanceToObstacleKm(*g, mask, x, y), best / 1000.0, 1e-9) << x << ", " << y;
  }
  // At a node it is the node's value.
  for (int k = 0; k < 50; ++k) {
    const int i = static_cast<int>(rng() % g->nlon), j = static_cast<int>(rng() % g->nlat);
    ExpectKm(nodes[g->index(i, j)], DistanceToObstacleKm(*g, mask, g->lon_deg(i), g->lat_deg(j)),
             "point at node", i, j);
  }
  EXPECT_TRUE(std::isinf(DistanceToObstacleKm(*g, std::vector<uint8_t>(g->size(), 0), -85, 23)));
  EXPECT_TRUE(std::isnan(DistanceToObstacleKm(*g, std::vector<uint8_t>(3, 0), -85, 23)));
}

TEST(BathyDistanceTest, NoObstacleIsInfinityAndSizeMismatchIsEmpty) {
  absl::StatusOr<LonLatGrid> g = LonLatGrid::Create(0, 0, 1, 1, 4, 3);
  ASSERT_TRUE(g.ok());
  const std::vector<float> d = DistanceToObstacleKm(*g, std::vector<uint8_t>(12, 0));
  ASSERT_EQ(d.size(), 12u);
  for (float v : d) EXPECT_TRUE(std::isinf(v));
  EXPECT_TRUE(DistanceToObstacleKm(*g, std::vector<uint8_t>(11, 0)).empty());
}

}  // namespace
}  // namespace hh
