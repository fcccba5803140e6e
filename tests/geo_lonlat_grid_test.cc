// LonLatGrid: creation checks, bounds and nodes, row-major indexing, longitude wrapping,
// containment, and the sphere and planar metrics against closed forms.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "server/planning/geo/lonlat_grid.h"
#include "server/planning/geo/sphere.h"
#include "tests/test_util.h"

namespace hh {
namespace {

using test::kMPerDeg;
using test::MakeGrid;

TEST(LonLatGridTest, CreateRejectsBadSpacingSizesAndLatitudes) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(LonLatGrid::Create(0, 0, 0, 1, 10, 10).ok());
  EXPECT_FALSE(LonLatGrid::Create(0, 0, -0.5, 1, 10, 10).ok());
  EXPECT_FALSE(LonLatGrid::Create(0, 0, 1, 0, 10, 10).ok());
  EXPECT_FALSE(LonLatGrid::Create(0, 0, 1, -1, 10, 10).ok());
  EXPECT_FALSE(LonLatGrid::Create(0, 0, nan, 1, 10, 10).ok());
  EXPECT_FALSE(LonLatGrid::Create(0, 0, 1, 1, 1, 10).ok());
  EXPECT_FALSE(LonLatGrid::Create(0, 0, 1, 1, 10, 1).ok());
  EXPECT_FALSE(LonLatGrid::Create(0, 0, 1, 1, 0, 0).ok());
  EXPECT_FALSE(LonLatGrid::Create(0, -89.5, 1, 1, 10, 10).ok());
  EXPECT_FALSE(LonLatGrid::Create(0, 80, 1, 1, 10, 11).ok());   // top row at 90
  EXPECT_FALSE(LonLatGrid::Create(0, 88.5, 1, 1, 10, 2).ok());  // top row at 89.5
  const absl::StatusOr<LonLatGrid> bad = LonLatGrid::Create(0, 0, 0, 1, 10, 10);
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  // The limits themselves are allowed.
  EXPECT_TRUE(LonLatGrid::Create(0, -89, 1, 1, 10, 179).ok());
  EXPECT_TRUE(LonLatGrid::Create(0, 0, 1, 1, 2, 2).ok());
}

TEST(LonLatGridTest, FromBoundsSpacingAndNodes) {
  absl::StatusOr<LonLatGrid> g = LonLatGrid::FromBounds(-10, 10, 20, 30, 41, 21);
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_DOUBLE_EQ(g->dlon_deg, 0.5);
  EXPECT_DOUBLE_EQ(g->dlat_deg, 0.5);
  EXPECT_DOUBLE_EQ(g->lon0_deg, -10);
  EXPECT_DOUBLE_EQ(g->lat0_deg, 20);
  EXPECT_DOUBLE_EQ(g->lon_max_deg(), 10);
  EXPECT_DOUBLE_EQ(g->lat_max_deg(), 30);
  EXPECT_DOUBLE_EQ(g->lon_deg(3), -8.5);
  EXPECT_DOUBLE_EQ(g->lat_deg(4), 22);
  EXPECT_EQ(g->size(), 41u * 21u);
  EXPECT_FALSE(LonLatGrid::FromBounds(10, -10, 20, 30, 41, 21).ok());
  EXPECT_FALSE(LonLatGrid::FromBounds(-10, 10, 20, 30, 1, 21).ok());
}

TEST(LonLatGridTest, IndexIsRowMajorLatitudeSlow) {
  const LonLatGrid g = MakeGrid(0, 0, 1, 1, 7, 5);
  EXPECT_EQ(g.index(0, 0), 0u);
  EXPECT_EQ(g.index(6, 0), 6u);
  EXPECT_EQ(g.index(0, 1), 7u);
  EXPECT_EQ(g.index(3, 4), 4u * 7u + 3u);
  EXPECT_EQ(g.index(6, 4), g.size() - 1);
}

TEST(LonLatGridTest, FracLonWrapsIntoTheGrid) {
  const LonLatGrid east = MakeGrid(0, -10, 1, 1, 360, 21);  // 0 .. 359
  EXPECT_NEAR(east.FracLon(-10), 350, 1e-9);
  EXPECT_NEAR(east.FracLon(370), 10, 1e-9);
  EXPECT_NEAR(east.FracLon(12.5), 12.5, 1e-12);
  EXPECT_TRUE(east.Contains(-10, 0));
  EXPECT_FALSE(east.Contains(-0.5, 0));  // 359.5: between the last node and 360, outside the hull

  const LonLatGrid centred = MakeGrid(-180, -10, 1, 1, 361, 21);  // -180 .. 180
  EXPECT_NEAR(centred.FracLon(190), 10, 1e-9);
  EXPECT_NEAR(centred.FracLon(-190), 350, 1e-9);
  EXPECT_NEAR(centred.FracLon(180), 360, 1e-9);
  EXPECT_TRUE(centred.Contains(190, 5));

  const LonLatGrid g = MakeGrid(-0.5, -0.5, 0.02, 0.02, 51, 51);
  EXPECT_NEAR(g.FracLon(0.1), 30, 1e-9);
  EXPECT_NEAR(g.FracLon(360.1), 30, 1e-6);
  EXPECT_NEAR(g.FracLat(0.1), 30, 1e-9);
}

TEST(LonLatGridTest, Contains) {
  const LonLatGrid g = MakeGrid(-0.5, -0.5, 0.02, 0.02, 51, 51);
  EXPECT_TRUE(g.Contains(0, 0));
  EXPECT_TRUE(g.Contains(-0.5, -0.5));
  EXPECT_TRUE(g.Contains(0.5, 0.5));
  EXPECT_TRUE(g.Contains(360, 0.2));
  EXPECT_TRUE(g.Contains(-359.7, 0.2));
  EXPECT_FALSE(g.Contains(0.5001, 0));
  EXPECT_FALSE(g.Contains(-0.5001, 0));
  EXPECT_FALSE(g.Contains(0, 0.5001));
  EXPECT_FALSE(g.Contains(0, -0.51));
  EXPECT_FALSE(g.Contains(5, 0));
  EXPECT_FALSE(g.Contains(std::numeric_limits<double>::quiet_NaN(), 0));
  EXPECT_FALSE(g.Contains(0, std::numeric_limits<double>::infinity()));
}

TEST(LonLatGridTest, SphereAndPlanarMetric) {
  const LonLatGrid g = MakeGrid(5, 30, 0.5, 10, 4, 4);  // rows at 30, 40, 50, 60 N
  for (int j = 0; j < g.nlat; ++j) {
    const double lat = 30 + 10 * j;
    EXPECT_NEAR(g.cos_lat(j), std::cos(lat * kPi / 180), 1e-15);
    EXPECT_NEAR(g.east_m_per_deg(j), kMPerDeg * std::cos(lat * kPi / 180), 1e-9) << lat;
  }
  EXPECT_NEAR(g.east_m_per_deg(3), kMPerDeg / 2, 1e-9);  // cos 60 = 1/2
  EXPECT_NEAR(LonLatGrid::north_m_per_deg(), kMPerDeg, 1e-9);
  EXPECT_NEAR(LonLatGrid::north_m_per_deg(), 111194.93, 0.01);

  const LonLatGrid p = MakeGrid(5, 30, 0.5, 10, 4, 4, Metric::kPlanar);
  for (int j = 0; j < p.nlat; ++j) {
    EXPECT_EQ(p.cos_lat(j), 1.0);
    EXPECT_DOUBLE_EQ(p.east_m_per_deg(j), LonLatGrid::north_m_per_deg());
  }
  EXPECT_EQ(p.cos_lat_at(75), 1.0);
}

}  // namespace
}  // namespace hh
