// Forbidden-zone polygons (server/planning/geo/polygon.h): containment inside, outside, on the
// edge and in holes; the antimeridian; the ring errors; and conservative rasterisation checked
// node by node against a brute-force "the cell touches the closed region" on every grid node.
#include <gtest/gtest.h>

#include <random>

#include "server/planning/geo/polygon.h"

namespace hh {
namespace {

using Ring = std::vector<LonLatPoint>;

Polygon Box(double lon0, double lon1, double lat0, double lat1) {
  return Polygon{{{{lon0, lat0}, {lon1, lat0}, {lon1, lat1}, {lon0, lat1}, {lon0, lat0}}}};
}

Polygon Normalized(Polygon p) {
  const absl::Status s = NormalizePolygon("zone", &p);
  EXPECT_TRUE(s.ok()) << s;
  return p;
}

TEST(Polygon, InsideOutsideEdgeAndHoles) {
  Polygon p = Box(0, 4, 0, 4);
  p.rings.push_back({{1, 1}, {1, 3}, {3, 3}, {3, 1}, {1, 1}});  // a hole
  p = Normalized(p);
  EXPECT_TRUE(PolygonContains(p, 0.5, 0.5));
  EXPECT_FALSE(PolygonContains(p, 2, 2));      // in the hole
  EXPECT_TRUE(PolygonContains(p, 1, 2));       // on the hole's edge: part of the polygon
  EXPECT_TRUE(PolygonContains(p, 4, 2));       // on the outer edge
  EXPECT_TRUE(PolygonContains(p, 0, 0));       // a vertex
  EXPECT_FALSE(PolygonContains(p, 4.001, 2));  // just outside
  EXPECT_FALSE(PolygonContains(p, -1, -1));
  EXPECT_TRUE(PolygonContains(p, 360.5, 0.5));  // modulo 360
}

TEST(Polygon, AntimeridianEdgesTakeTheShortWay) {
  // 178 E .. 178 W, written in -180..180 longitudes.
  Polygon p = Normalized(Polygon{{{{178, -1}, {-178, -1}, {-178, 1}, {178, 1}, {178, -1}}}});
  EXPECT_TRUE(PolygonContains(p, 179.5, 0));
  EXPECT_TRUE(PolygonContains(p, -179.5, 0));
  EXPECT_TRUE(PolygonContains(p, 180, 0));
  EXPECT_FALSE(PolygonContains(p, 0, 0));  // not the long way round
  EXPECT_FALSE(PolygonContains(p, 177.9, 0));
  EXPECT_FALSE(PolygonContains(p, -177.9, 0));
  // On a -180..180 grid and on a 0..360 grid the same nodes are marked.
  auto west = LonLatGrid::FromBounds(-180, -170, -2, 2, 101, 41);
  auto east = LonLatGrid::FromBounds(170, 180, -2, 2, 101, 41);
  auto across = LonLatGrid::FromBounds(175, 185, -2, 2, 101, 41);
  ASSERT_TRUE(west.ok() && east.ok() && across.ok());
  auto count = [&](const LonLatGrid& g) {
    int n = 0;
    for (uint8_t b : RasterisePolygons({p}, g)) n += b;
    return n;
  };
  // 4 deg wide (41 nodes, whose cells end half a cell short of the next node) by 2 deg (21) on
  // the grid across 180; the part west of 178 W alone on the western grid, east of 178 E on the
  // eastern one.
  EXPECT_EQ(count(*across), 41 * 21);
  EXPECT_EQ(count(*west), 21 * 21);
  EXPECT_EQ(count(*east), 21 * 21);
}

TEST(Polygon, RingErrorsNameTheRing) {
  auto error = [](Polygon p) {
    const absl::Status s = NormalizePolygon("zone z polygon 0", &p);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
    return std::string(s.message());
  };
  EXPECT_NE(error(Polygon{{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}}}).find("ring 0 is not closed"),
            std::string::npos);
  EXPECT_NE(error(Polygon{{{{0, 0}, {1, 0}, {0, 0}}}}).find("at least 4 positions"),
            std::string::npos);
  // A bow tie.
  EXPECT_NE(error(Polygon{{{{0, 0}, {1, 1}, {1, 0}, {0, 1}, {0, 0}}}}).find("crosses itself"),
            std::string::npos);
  // A spike folding back along its edge.
  EXPECT_NE(error(Polygon{{{{0, 0}, {2, 0}, {1, 0}, {1, 1}, {0, 0}}}}).find("crosses itself"),
            std::string::npos);
  EXPECT_NE(error(Polygon{{{{0, 0}, {1, 0}, {1, 0}, {0, 1}, {0, 0}}}}).find("same point"),
            std::string::npos);
  EXPECT_NE(error(Polygon{{{{0, 0}, {1, 0}, {1, 91}, {0, 1}, {0, 0}}}}).find("position 2"),
            std::string::npos);
  EXPECT_NE(error(Polygon{{{{0, 0}, {1, 0}, {NAN, 1}, {0, 1}, {0, 0}}}}).find("finite"),
            std::string::npos);
  // Round the pole: every edge is 120 deg east.
  EXPECT_NE(error(Polygon{{{{0, 80}, {120, 80}, {240, 80}, {360, 80}, {0, 80}}}}).find("pole"),
            std::string::npos);
  Polygon holed = Box(0, 4, 0, 4);
  holed.rings.push_back({{3, 3}, {5, 3}, {5, 5}, {3, 5}, {3, 3}});
  const std::string hole = error(holed);
  EXPECT_NE(hole.find("ring 1"), std::string::npos) << hole;
  EXPECT_NE(hole.find("inside the outer ring"), std::string::npos) << hole;
  Polygon bad_hole = Box(0, 4, 0, 4);
  bad_hole.rings.push_back({{1, 1}, {2, 1}, {2, 2}});
  EXPECT_NE(error(bad_hole).find("ring 1"), std::string::npos);
}

// The closed segment ab meets the closed rectangle.
bool SegmentMeetsRect(LonLatPoint a, LonLatPoint b, double x0, double x1, double y0, double y1) {
  // Liang-Barsky, written independently of the rasteriser's row-band clipping.
  double t0 = 0, t1 = 1;
  const double dx = b.lon_deg - a.lon_deg, dy = b.lat_deg - a.lat_deg;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {a.lon_deg - x0, x1 - a.lon_deg, a.lat_deg - y0, y1 - a.lat_deg};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0) {
      if (q[k] < 0) return false;
    } else {
      const double t = q[k] / p[k];
      if (p[k] < 0) t0 = std::max(t0, t);
      if (p[k] > 0) t1 = std::min(t1, t);
    }
  }
  return t0 <= t1;
}

void ExpectConservative(const Polygon& p, const LonLatGrid& g) {
  const std::vector<uint8_t> mask = RasterisePolygons({p}, g);
  int marked = 0;
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 0; i < g.nlon; ++i) {
      const double x = g.lon_deg(i), y = g.lat_deg(j);
      bool touches = PolygonContains(p, x, y);
      for (const Ring& r : p.rings) {
        for (size_t k = 0; k + 1 < r.size() && !touches; ++k) {
          // The contract's 1e-9 deg slack: node coordinates are rounded.
          const double hx = g.dlon_deg / 2 + 1e-9, hy = g.dlat_deg / 2 + 1e-9;
          touches = SegmentMeetsRect(r[k], r[k + 1], x - hx, x + hx, y - hy, y + hy);
        }
      }
      ASSERT_EQ(mask[g.index(i, j)] != 0, touches)
          << "node " << i << "," << j << " (" << x << ", " << y << ")";
      marked += touches;
    }
  }
  EXPECT_GT(marked, 0);
}

TEST(Polygon, RasterisationMarksExactlyTheCellsThatTouch) {
  auto g = LonLatGrid::FromBounds(-2, 2, -2, 2, 41, 41);  // 0.1 deg cells
  ASSERT_TRUE(g.ok());
  // A holed box, a thin diagonal sliver, a zone smaller than a cell and an edge exactly on cell
  // borders.
  Polygon holed = Box(-1.23, 1.17, -0.91, 1.33);
  holed.rings.push_back({{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}, {-0.5, -0.5}});
  ExpectConservative(Normalized(holed), *g);
  ExpectConservative(
      Normalized(Polygon{{{{-1.9, -1.9}, {1.9, 1.85}, {1.9, 1.9}, {-1.9, -1.86}, {-1.9, -1.9}}}}),
      *g);
  ExpectConservative(Normalized(Box(0.31, 0.33, 0.71, 0.72)), *g);
  ExpectConservative(Normalized(Box(-0.05, 0.25, 0.05, 0.45)), *g);
  // Random star-shaped polygons.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> r(0.3, 1.8), c(-0.4, 0.4);
  for (int trial = 0; trial < 20; ++trial) {
    const double cx = c(rng), cy = c(rng);
    Ring ring;
    const int n = 5 + trial;
    for (int k = 0; k < n; ++k) {
      const double a = 2 * 3.14159265358979 * k / n;
      const double rad = r(rng) * (k % 2 ? 0.5 : 1);
      ring.push_back({cx + rad * std::cos(a), cy + rad * std::sin(a)});
    }
    ring.push_back(ring.front());
    ExpectConservative(Normalized(Polygon{{ring}}), *g);
  }
}

}  // namespace
}  // namespace hh
