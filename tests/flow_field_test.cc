// Unit tests against closed forms: the lon/lat grid, sphere geometry, flow fields and their
// resampling, the analytic flows, and the UTC time helpers.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "gtest/gtest.h"
#include "server/planning/common/time_util.h"
#include "server/planning/flow/analytic.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/geo/lonlat_grid.h"
#include "server/planning/geo/sphere.h"

namespace hh {
namespace {

constexpr double kT0 = 1704067200.0;  // 2024-01-01T00:00:00Z
constexpr double kMPerDeg = 6371000.0 * 3.14159265358979323846 / 180.0;
constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();

LonLatGrid MakeGrid(double lon0, double lat0, double dlon, double dlat, int nlon, int nlat,
                    Metric metric = Metric::kSphere) {
  absl::StatusOr<LonLatGrid> g = LonLatGrid::Create(lon0, lat0, dlon, dlat, nlon, nlat, metric);
  EXPECT_TRUE(g.ok()) << g.status();
  return g.ok() ? *g : LonLatGrid{};
}

// Concatenated slices of a per-node function for each time.
struct Arrays {
  std::vector<float> u, v;
};
template <typename F>
Arrays Fill(const LonLatGrid& g, const std::vector<double>& times, F f) {
  Arrays a;
  for (double t : times) {
    for (int j = 0; j < g.nlat; ++j) {
      for (int i = 0; i < g.nlon; ++i) {
        const Velocity w = f(g.lon_deg(i), g.lat_deg(j), t);
        a.u.push_back(static_cast<float>(w.u_mps));
        a.v.push_back(static_cast<float>(w.v_mps));
      }
    }
  }
  return a;
}

// ================================ LonLatGrid ================================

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

// ================================ sphere ================================

TEST(SphereTest, GreatCircleDistanceKnownValues) {
  EXPECT_NEAR(GreatCircleDistanceM(0, 0, 0, 1), kMPerDeg, 1e-6);
  EXPECT_NEAR(GreatCircleDistanceM(0, 0, 0, 1), 111195, 1);
  EXPECT_NEAR(GreatCircleDistanceM(17, 45, 17, 46), kMPerDeg, 1e-6);
  EXPECT_NEAR(GreatCircleDistanceM(0, 0, 1, 0), kMPerDeg, 1e-6);  // along the equator
  const double at60 = 2 * 6371000.0 * std::asin(0.5 * std::sin(0.5 * kPi / 180));
  EXPECT_NEAR(GreatCircleDistanceM(10, 60, 11, 60), at60, 1e-6);
  EXPECT_NEAR(GreatCircleDistanceM(10, 60, 11, 60), 55.6e3, 0.1e3);
  EXPECT_NEAR(GreatCircleDistanceM(0, 0, 180, 0), kPi * 6371000.0, 1e-3);  // antipodes
  EXPECT_NEAR(GreatCircleDistanceM(0, 90, 0, -90), kPi * 6371000.0, 1e-3);
  EXPECT_EQ(GreatCircleDistanceM(3, 4, 3, 4), 0.0);
  EXPECT_NEAR(GreatCircleDistanceM(179.5, 0, -179.5, 0), kMPerDeg, 1e-6);  // across 180
  EXPECT_DOUBLE_EQ(GreatCircleDistanceM(1, 2, 3, 5), GreatCircleDistanceM(3, 5, 1, 2));
}

TEST(SphereTest, InitialBearingCardinalDirections) {
  EXPECT_NEAR(InitialBearingDeg(0, 0, 0, 1), 0, 1e-9);
  EXPECT_NEAR(InitialBearingDeg(0, 0, 1, 0), 90, 1e-9);
  EXPECT_NEAR(InitialBearingDeg(0, 0, 0, -1), 180, 1e-9);
  EXPECT_NEAR(InitialBearingDeg(0, 0, -1, 0), 270, 1e-9);
  EXPECT_NEAR(InitialBearingDeg(20, 45, 20, 50), 0, 1e-9);
  EXPECT_NEAR(InitialBearingDeg(20, 45, 20, 40), 180, 1e-9);
  // East along a parallel starts slightly north of east in the northern hemisphere.
  const double b = InitialBearingDeg(0, 45, 1, 45);
  EXPECT_GT(b, 89);
  EXPECT_LT(b, 90);
  EXPECT_GE(InitialBearingDeg(0, 0, -1, -1), 0);
  EXPECT_LT(InitialBearingDeg(0, 0, -1, -1), 360);
  EXPECT_NEAR(InitialBearingDeg(0, 0, -1, -1), 225, 0.01);
}

TEST(SphereTest, DestinationPointRoundTrip) {
  for (double lat : {-70.0, -30.0, 0.0, 24.3, 45.0, 80.0}) {
    for (double bearing : {0.0, 37.0, 90.0, 145.0, 200.0, 270.0, 315.0}) {
      for (double dist : {1e3, 5e4, 5e5}) {
        SCOPED_TRACE(absl::StrFormat("lat %g bearing %g dist %g", lat, bearing, dist));
        double lon2 = 0, lat2 = 0;
        DestinationPoint(-40, lat, bearing, dist, &lon2, &lat2);
        EXPECT_NEAR(GreatCircleDistanceM(-40, lat, lon2, lat2), dist, dist * 1e-9);
        const double back = InitialBearingDeg(-40, lat, lon2, lat2);
        const double diff = std::fmod(std::abs(back - bearing) + 180.0, 360.0) - 180.0;
        EXPECT_NEAR(diff, 0, 1e-6);
      }
    }
  }
  double lon = 0, lat = 0;
  DestinationPoint(0, 0, 0, kMPerDeg, &lon, &lat);  // 1 deg north
  EXPECT_NEAR(lat, 1, 1e-9);
  EXPECT_NEAR(lon, 0, 1e-9);
  DestinationPoint(0, 0, 90, kMPerDeg, &lon, &lat);  // 1 deg east on the equator
  EXPECT_NEAR(lat, 0, 1e-9);
  EXPECT_NEAR(lon, 1, 1e-9);
}

TEST(SphereTest, NormalizeBearing) {
  EXPECT_EQ(NormalizeBearingDeg(-90), 270);
  EXPECT_EQ(NormalizeBearingDeg(360), 0);
  EXPECT_EQ(NormalizeBearingDeg(720), 0);
  EXPECT_EQ(NormalizeBearingDeg(725), 5);
  EXPECT_EQ(NormalizeBearingDeg(-450), 270);
  EXPECT_EQ(NormalizeBearingDeg(45), 45);
  EXPECT_NEAR(NormalizeBearingDeg(359.5), 359.5, 1e-12);
  for (double d : {-0.0, -360.0, -720.0, 0.0, 360.0, -1e-20, -1e-14}) {
    const double r = NormalizeBearingDeg(d);
    EXPECT_EQ(r, 0.0) << d;
    EXPECT_FALSE(std::signbit(r)) << d;
  }
  for (double d : {-1e5, -359.999, -0.001, 0.001, 123.4, 359.999, 1e5}) {
    const double r = NormalizeBearingDeg(d);
    EXPECT_GE(r, 0) << d;
    EXPECT_LT(r, 360) << d;
    EXPECT_NEAR(std::remainder(r - d, 360.0), 0, 1e-9) << d;
  }
}

// ================================ FlowField ================================

TEST(FlowFieldTest, CreateRejectsSizeMismatchAndBadTimes) {
  const LonLatGrid g = MakeGrid(0, 0, 1, 1, 3, 2);
  const std::vector<float> six(6, 0.1f), twelve(12, 0.1f);
  EXPECT_TRUE(FlowField::Create(g, {kT0, kT0 + 60}, twelve, twelve).ok());
  EXPECT_FALSE(FlowField::Create(g, {kT0, kT0 + 60}, six, twelve).ok());
  EXPECT_FALSE(FlowField::Create(g, {kT0, kT0 + 60}, twelve, six).ok());
  EXPECT_FALSE(FlowField::Create(g, {kT0}, twelve, twelve).ok());
  EXPECT_FALSE(FlowField::Create(g, {kT0, kT0}, twelve, twelve).ok());
  EXPECT_FALSE(FlowField::Create(g, {kT0 + 60, kT0}, twelve, twelve).ok());
  EXPECT_FALSE(FlowField::Create(g, {}, {}, {}).ok());
  EXPECT_FALSE(FlowField::Create(g, {kT0, kT0 + 60, kT0 + 30}, std::vector<float>(18),
                                 std::vector<float>(18))
                   .ok());
}

TEST(FlowFieldTest, NonFiniteAtOneTimeMakesLandForAllTimes) {
  const LonLatGrid g = MakeGrid(0, 0, 1, 1, 4, 3);
  const std::vector<double> times = {kT0, kT0 + 3600, kT0 + 7200};
  Arrays a = Fill(g, times, [](double, double, double) { return Velocity{0.4, -0.3}; });
  const size_t n = g.size();
  a.u[1 * n + g.index(2, 1)] = kNanF;                                   // u NaN at the 2nd time
  a.v[2 * n + g.index(0, 0)] = kNanF;                                   // v NaN at the last time
  a.u[0 * n + g.index(3, 2)] = std::numeric_limits<float>::infinity();  // inf at the first
  absl::StatusOr<FlowField> f = FlowField::Create(g, times, a.u, a.v);
  ASSERT_TRUE(f.ok()) << f.status();
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 0; i < g.nlon; ++i) {
      const bool land = (i == 2 && j == 1) || (i == 0 && j == 0) || (i == 3 && j == 2);
      EXPECT_EQ(f->IsLandNode(i, j), land) << i << "," << j;
      EXPECT_EQ(f->land_mask()[g.index(i, j)], land ? 1 : 0);
      for (int k = 0; k < f->num_times(); ++k) {
        const float u = f->u_slice(k)[g.index(i, j)], v = f->v_slice(k)[g.index(i, j)];
        EXPECT_EQ(u, land ? 0.0f : 0.4f) << i << "," << j << " k=" << k;
        EXPECT_EQ(v, land ? 0.0f : -0.3f) << i << "," << j << " k=" << k;
      }
    }
  }
  EXPECT_DOUBLE_EQ(f->land_fraction(), 3.0 / 12.0);
  EXPECT_NEAR(f->max_speed_mps(), 0.5, 1e-6);
  Velocity w;
  ASSERT_TRUE(f->Sample(2, 1, kT0, &w));  // exactly on the land node, at a time it was finite
  EXPECT_EQ(w.u_mps, 0);
  EXPECT_EQ(w.v_mps, 0);
}

// u, v linear in lon, lat and lon*lat: bilinear interpolation reproduces them exactly.
Velocity Bilinear(double lon, double lat, double) {
  return {1 + 2 * lon - 3 * lat + 0.5 * lon * lat, -2 + 0.25 * lon + lat - 0.125 * lon * lat};
}

TEST(FlowFieldTest, SampleIsExactlyBilinearInSpace) {
  const LonLatGrid g = MakeGrid(10, 20, 0.5, 0.25, 9, 7);  // lon 10..14, lat 20..21.5
  Arrays a = Fill(g, {kT0}, Bilinear);
  absl::StatusOr<FlowField> f = FlowField::Create(g, {kT0}, a.u, a.v);
  ASSERT_TRUE(f.ok()) << f.status();
  const double pts[][2] = {{10, 20},        {14, 21.5},    {12.3, 20.9}, {10.01, 21.49},
                           {13.999, 20.01}, {11.75, 20.5}, {14, 20},     {12.123456, 21.31}};
  for (const auto& p : pts) {
    Velocity w;
    ASSERT_TRUE(f->Sample(p[0], p[1], kT0 + 999, &w)) << p[0] << "," << p[1];
    const Velocity e = Bilinear(p[0], p[1], 0);
    EXPECT_NEAR(w.u_mps, e.u_mps, 1e-9) << p[0] << "," << p[1];
    EXPECT_NEAR(w.v_mps, e.v_mps, 1e-9) << p[0] << "," << p[1];
  }
}

TEST(FlowFieldTest, SampleIsLinearInTimeAndHeldOutside) {
  const LonLatGrid g = MakeGrid(10, 20, 0.5, 0.25, 9, 7);
  const double dt = 3600;
  Arrays a = Fill(g, {kT0, kT0 + dt}, [](double lon, double lat, double t) {
    Velocity w = Bilinear(lon, lat, t);
    if (t > kT0) {
      w.u_mps += 10;
      w.v_mps -= 4;
    }
    return w;
  });
  absl::StatusOr<FlowField> f = FlowField::Create(g, {kT0, kT0 + dt}, a.u, a.v);
  ASSERT_TRUE(f.ok()) << f.status();
  const double lon = 12.3, lat = 20.9;
  const Velocity e = Bilinear(lon, lat, 0);
  for (double frac : {0.0, 0.25, 0.5, 0.9, 1.0}) {
    Velocity w;
    ASSERT_TRUE(f->Sample(lon, lat, kT0 + frac * dt, &w));
    EXPECT_NEAR(w.u_mps, e.u_mps + 10 * frac, 1e-9) << frac;
    EXPECT_NEAR(w.v_mps, e.v_mps - 4 * frac, 1e-9) << frac;
  }
  Velocity before, after;
  ASSERT_TRUE(f->Sample(lon, lat, kT0 - 5 * dt, &before));
  ASSERT_TRUE(f->Sample(lon, lat, kT0 + 5 * dt, &after));
  EXPECT_NEAR(before.u_mps, e.u_mps, 1e-9);
  EXPECT_NEAR(after.u_mps, e.u_mps + 10, 1e-9);
  EXPECT_TRUE(f->CoversTime(kT0));
  EXPECT_TRUE(f->CoversTime(kT0 + dt));
  EXPECT_FALSE(f->CoversTime(kT0 - 1));
  EXPECT_FALSE(f->CoversTime(kT0 + dt + 1));
}

TEST(FlowFieldTest, SampleOutsideGridReturnsFalse) {
  const LonLatGrid g = MakeGrid(10, 20, 0.5, 0.25, 9, 7);
  Arrays a = Fill(g, {kT0}, Bilinear);
  absl::StatusOr<FlowField> f = FlowField::Create(g, {kT0}, a.u, a.v);
  ASSERT_TRUE(f.ok());
  Velocity w;
  EXPECT_FALSE(f->Sample(9.99, 20.5, kT0, &w));
  EXPECT_FALSE(f->Sample(14.01, 20.5, kT0, &w));
  EXPECT_FALSE(f->Sample(12, 19.99, kT0, &w));
  EXPECT_FALSE(f->Sample(12, 21.51, kT0, &w));
  EXPECT_FALSE(f->Sample(std::numeric_limits<double>::quiet_NaN(), 20.5, kT0, &w));
  EXPECT_TRUE(f->Sample(372.3, 20.5, kT0, &w));  // 12.3 modulo 360
  EXPECT_NEAR(w.u_mps, Bilinear(12.3, 20.5, 0).u_mps, 1e-9);
}

TEST(FlowFieldTest, IsLandAtUsesTheNearestNode) {
  const LonLatGrid g = MakeGrid(0, 0, 1, 1, 5, 4);
  Arrays a = Fill(g, {kT0}, [](double, double, double) { return Velocity{0.1, 0.1}; });
  a.u[g.index(2, 1)] = kNanF;
  absl::StatusOr<FlowField> f = FlowField::Create(g, {kT0}, a.u, a.v);
  ASSERT_TRUE(f.ok());
  EXPECT_TRUE(f->IsLandAt(2, 1));
  EXPECT_TRUE(f->IsLandAt(2.45, 1.45));
  EXPECT_TRUE(f->IsLandAt(1.55, 0.55));
  EXPECT_FALSE(f->IsLandAt(2.55, 1));
  EXPECT_FALSE(f->IsLandAt(2, 1.55));
  EXPECT_FALSE(f->IsLandAt(1.45, 1));
  EXPECT_FALSE(f->IsLandAt(0, 0));
  EXPECT_TRUE(f->IsLandAt(-1, 1));  // outside the grid counts as land
  EXPECT_TRUE(f->IsLandAt(2, 3.5));
}

TEST(FlowFieldTest, AddObstaclesAndLandFraction) {
  const LonLatGrid g = MakeGrid(0, 0, 1, 1, 5, 4);
  const std::vector<double> times = {kT0, kT0 + 60};
  Arrays a = Fill(g, times, [](double, double, double) { return Velocity{0.3, 0.4}; });
  absl::StatusOr<FlowField> f = FlowField::Create(g, times, a.u, a.v);
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f->land_fraction(), 0.0);
  EXPECT_FALSE(f->AddObstacles(std::vector<uint8_t>(g.size() - 1, 0)).ok());
  EXPECT_FALSE(f->AddObstacles(std::vector<uint8_t>(g.size() + 1, 1)).ok());
  EXPECT_EQ(f->land_fraction(), 0.0);
  std::vector<uint8_t> mask(g.size(), 0);
  mask[g.index(1, 1)] = 1;
  mask[g.index(4, 3)] = 1;
  ASSERT_TRUE(f->AddObstacles(mask).ok());
  EXPECT_DOUBLE_EQ(f->land_fraction(), 2.0 / 20.0);
  EXPECT_TRUE(f->IsLandNode(1, 1));
  EXPECT_TRUE(f->IsLandNode(4, 3));
  EXPECT_FALSE(f->IsLandNode(1, 2));
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(f->u_slice(k)[g.index(1, 1)], 0.0f);
    EXPECT_EQ(f->v_slice(k)[g.index(4, 3)], 0.0f);
    EXPECT_EQ(f->u_slice(k)[g.index(1, 2)], 0.3f);
  }
  // Adding more never removes existing land.
  std::vector<uint8_t> more(g.size(), 0);
  more[g.index(0, 0)] = 1;
  ASSERT_TRUE(f->AddObstacles(more).ok());
  EXPECT_DOUBLE_EQ(f->land_fraction(), 3.0 / 20.0);
  EXPECT_TRUE(f->IsLandNode(1, 1));
}

TEST(FlowFieldTest, Bracket) {
  const LonLatGrid g = MakeGrid(0, 0, 1, 1, 2, 2);
  const std::vector<double> times = {kT0, kT0 + 10, kT0 + 30};
  absl::StatusOr<FlowField> f =
      FlowField::Create(g, times, std::vector<float>(12, 0), std::vector<float>(12, 0));
  ASSERT_TRUE(f.ok());
  auto expect = [&](double t, int k0, int k1, double w) {
    const TimeBracket b = f->Bracket(t);
    EXPECT_EQ(b.k0, k0) << t - kT0;
    EXPECT_EQ(b.k1, k1) << t - kT0;
    EXPECT_NEAR(b.w, w, 1e-12) << t - kT0;
  };
  expect(kT0 - 5, 0, 0, 0);
  expect(kT0, 0, 0, 0);
  expect(kT0 + 5, 0, 1, 0.5);
  expect(kT0 + 2.5, 0, 1, 0.25);
  expect(kT0 + 20, 1, 2, 0.5);
  expect(kT0 + 25, 1, 2, 0.75);
  expect(kT0 + 30, 2, 2, 0);
  expect(kT0 + 100, 2, 2, 0);
  {
    const TimeBracket b = f->Bracket(kT0 + 10);  // on a slice: that slice's weight is 1
    EXPECT_NEAR((b.w == 0 ? times[b.k0] : b.w == 1 ? times[b.k1] : -1), kT0 + 10, 1e-9);
  }
  absl::StatusOr<FlowField> steady =
      FlowField::Create(g, {kT0}, std::vector<float>(4, 0), std::vector<float>(4, 0));
  ASSERT_TRUE(steady.ok());
  const TimeBracket b = steady->Bracket(kT0 + 1e6);
  EXPECT_EQ(b.k0, 0);
  EXPECT_EQ(b.k1, 0);
}

// ================================ ResampleFlow ================================

Velocity Linear(double lon, double lat, double t) {
  return {0.3 + 0.1 * lon - 0.2 * (lat - 40) + 1e-5 * (t - kT0),
          -0.1 + 0.05 * lon + 0.15 * (lat - 40)};
}

TEST(ResampleFlowTest, LinearFieldIsResampledExactly) {
  const LonLatGrid src = MakeGrid(0, 40, 0.1, 0.1, 21, 11);  // 0..2 E, 40..41 N
  const std::vector<double> times = {kT0, kT0 + 3600};
  Arrays a = Fill(src, times, Linear);
  absl::StatusOr<FlowField> f = FlowField::Create(src, times, a.u, a.v, "lin");
  ASSERT_TRUE(f.ok());
  for (double deg : {0.07, 0.05, 0.25}) {
    SCOPED_TRACE(deg);
    absl::StatusOr<FlowField> r = ResampleFlow(*f, deg);
    ASSERT_TRUE(r.ok()) << r.status();
    const LonLatGrid& g = r->grid();
    EXPECT_NEAR(g.dlon_deg, deg, 1e-12);
    EXPECT_NEAR(g.dlat_deg, deg, 1e-12);
    EXPECT_NEAR(g.lon0_deg, 0, 1e-12);
    EXPECT_NEAR(g.lat0_deg, 40, 1e-12);
    EXPECT_EQ(g.nlon, static_cast<int>(std::floor(2 / deg + 1e-9)) + 1);
    EXPECT_EQ(g.nlat, static_cast<int>(std::floor(1 / deg + 1e-9)) + 1);
    EXPECT_LE(g.lon_max_deg(), 2 + 1e-9);
    EXPECT_LE(g.lat_max_deg(), 41 + 1e-9);
    EXPECT_EQ(r->times_unix_s(), times);
    EXPECT_EQ(r->land_fraction(), 0.0);
    for (int k = 0; k < 2; ++k) {
      for (int j = 0; j < g.nlat; ++j) {
        for (int i = 0; i < g.nlon; ++i) {
          const Velocity e = Linear(g.lon_deg(i), g.lat_deg(j), times[k]);
          EXPECT_NEAR(r->u_slice(k)[g.index(i, j)], e.u_mps, 2e-6) << i << "," << j;
          EXPECT_NEAR(r->v_slice(k)[g.index(i, j)], e.v_mps, 2e-6) << i << "," << j;
        }
      }
    }
  }
  EXPECT_FALSE(ResampleFlow(*f, 0).ok());
  EXPECT_FALSE(ResampleFlow(*f, -0.1).ok());
  EXPECT_FALSE(ResampleFlow(*f, std::numeric_limits<double>::quiet_NaN()).ok());
}

TEST(ResampleFlowTest, LandGrowsNeverShrinks) {
  const LonLatGrid src = MakeGrid(0, 40, 0.1, 0.1, 21, 11);
  const std::vector<double> times = {kT0, kT0 + 3600};
  Arrays a = Fill(src, times, Linear);
  const int land_nodes[][2] = {{5, 5}, {6, 5}, {12, 2}, {0, 0}, {20, 10}, {15, 8}};
  for (const auto& ln : land_nodes) a.u[src.index(ln[0], ln[1])] = kNanF;
  absl::StatusOr<FlowField> f = FlowField::Create(src, times, a.u, a.v);
  ASSERT_TRUE(f.ok());
  for (double deg : {0.07, 0.05, 0.13}) {
    SCOPED_TRACE(deg);
    absl::StatusOr<FlowField> r = ResampleFlow(*f, deg);
    ASSERT_TRUE(r.ok()) << r.status();
    const LonLatGrid& g = r->grid();
    int land = 0;
    for (int j = 0; j < g.nlat; ++j) {
      for (int i = 0; i < g.nlon; ++i) {
        // Source-cell offsets of the new node from every land node.
        bool touches = false, near = false;
        for (const auto& ln : land_nodes) {
          const double dx = std::abs(src.FracLon(g.lon_deg(i)) - ln[0]);
          const double dy = std::abs(src.FracLat(g.lat_deg(j)) - ln[1]);
          touches = touches || (dx < 1 - 1e-6 && dy < 1 - 1e-6);  // positive bilinear weight
          near = near || (dx < 1 + 1e-6 && dy < 1 + 1e-6);
        }
        const bool is_land = r->IsLandNode(i, j);
        land += is_land;
        if (touches) {
          EXPECT_TRUE(is_land) << "new node " << i << "," << j << " touches land";
        }
        if (!near) {
          EXPECT_FALSE(is_land) << "new node " << i << "," << j << " is far from land";
        }
        if (is_land) {
          EXPECT_EQ(r->u_slice(0)[g.index(i, j)], 0.0f);
          EXPECT_EQ(r->v_slice(1)[g.index(i, j)], 0.0f);
        }
      }
    }
    EXPECT_GT(land, 0);
    // Every source land node's position is land on the new grid.
    for (const auto& ln : land_nodes) {
      EXPECT_TRUE(r->IsLandAt(src.lon_deg(ln[0]), src.lat_deg(ln[1])) ||
                  !g.Contains(src.lon_deg(ln[0]), src.lat_deg(ln[1])))
          << ln[0] << "," << ln[1];
    }
  }
}

// ================================ analytic flows ================================

TEST(AnalyticFlowTest, ZeroAndUniform) {
  const AnalyticFlow z = ZeroFlow();
  const AnalyticFlow u = UniformFlow(0.7, -0.2);
  for (double lon : {-170.0, 0.0, 33.3}) {
    for (double lat : {-60.0, 0.0, 45.0}) {
      for (double t : {0.0, kT0, kT0 + 1e6}) {
        EXPECT_EQ(z.at(lon, lat, t).u_mps, 0);
        EXPECT_EQ(z.at(lon, lat, t).v_mps, 0);
        EXPECT_EQ(u.at(lon, lat, t).u_mps, 0.7);
        EXPECT_EQ(u.at(lon, lat, t).v_mps, -0.2);
      }
    }
  }
}

TEST(AnalyticFlowTest, UniformOscillatingAtQuarterPeriods) {
  const double period = 4000, t0 = kT0 + 1000;
  const AnalyticFlow f = UniformOscillatingFlow(0.1, -0.2, 0.3, 0.4, period, t0);
  auto at = [&](double t) { return f.at(5, 6, t); };
  EXPECT_NEAR(at(t0).u_mps, 0.1, 1e-12);
  EXPECT_NEAR(at(t0).v_mps, -0.2, 1e-12);
  EXPECT_NEAR(at(t0 + period / 4).u_mps, 0.4, 1e-12);
  EXPECT_NEAR(at(t0 + period / 4).v_mps, 0.2, 1e-12);
  EXPECT_NEAR(at(t0 + period / 2).u_mps, 0.1, 1e-12);
  EXPECT_NEAR(at(t0 + 3 * period / 4).u_mps, -0.2, 1e-12);
  EXPECT_NEAR(at(t0 + 3 * period / 4).v_mps, -0.6, 1e-12);
  EXPECT_NEAR(at(t0 + 5 * period / 4).u_mps, 0.4, 1e-12);
  EXPECT_NEAR(at(t0 - period / 4).u_mps, -0.2, 1e-12);
  // Uniform in space.
  EXPECT_EQ(f.at(-100, 50, t0 + 700).u_mps, f.at(100, -50, t0 + 700).u_mps);
}

TEST(AnalyticFlowTest, RigidRotation) {
  const double lon_c = 10, lat_c = 40, omega = 2e-5;
  const AnalyticFlow f = RigidRotationFlow(lon_c, lat_c, omega);
  const Velocity c = f.at(lon_c, lat_c, kT0);
  EXPECT_EQ(c.u_mps, 0);
  EXPECT_EQ(c.v_mps, 0);
  const double pts[][2] = {{10.3, 40}, {10, 40.2}, {9.6, 39.7}, {10.25, 40.25}, {9.9, 40.4}};
  for (const auto& p : pts) {
    SCOPED_TRACE(absl::StrFormat("%g, %g", p[0], p[1]));
    const double x = 6371000.0 * std::cos(p[1] * kPi / 180) * (p[0] - lon_c) * kPi / 180;
    const double y = 6371000.0 * (p[1] - lat_c) * kPi / 180;
    const Velocity w = f.at(p[0], p[1], kT0 + 12345);
    const double speed = std::hypot(w.u_mps, w.v_mps), r = std::hypot(x, y);
    EXPECT_NEAR(speed, omega * r, 1e-9 * omega * r);
    EXPECT_NEAR((w.u_mps * x + w.v_mps * y) / (speed * r), 0, 1e-12);  // perpendicular
    EXPECT_GT(x * w.v_mps - y * w.u_mps, 0);                           // counter-clockwise
  }
  // East of the centre the flow runs north at omega * x.
  const Velocity e = f.at(10.3, 40, kT0);
  EXPECT_NEAR(e.v_mps, omega * 6371000.0 * std::cos(40 * kPi / 180) * 0.3 * kPi / 180, 1e-12);
  EXPECT_NEAR(e.u_mps, 0, 1e-15);
  // Clockwise for negative omega.
  const Velocity cw = RigidRotationFlow(lon_c, lat_c, -omega).at(10.3, 40, kT0);
  EXPECT_NEAR(cw.v_mps, -e.v_mps, 1e-15);
}

TEST(AnalyticFlowTest, LinearShear) {
  const double k = 3e-5;
  const AnalyticFlow f = LinearShearFlow(k, 20);
  for (double lat : {19.0, 19.5, 20.0, 20.25, 21.0}) {
    for (double lon : {-5.0, 0.0, 7.0}) {
      const Velocity w = f.at(lon, lat, kT0 + lon * 100);
      EXPECT_NEAR(w.u_mps, k * 6371000.0 * (lat - 20) * kPi / 180, 1e-12) << lat;
      EXPECT_EQ(w.v_mps, 0);
    }
  }
  EXPECT_NEAR(f.at(0, 21, kT0).u_mps, k * kMPerDeg, 1e-12);
}

// Nondimensional double-gyre velocities at box coordinates (x in [0, 2], y in [0, 1]).
struct Box {
  double lon0, lon1, lat0, lat1;
  double lon(double x) const { return lon0 + 0.5 * x * (lon1 - lon0); }
  double lat(double y) const { return lat0 + y * (lat1 - lat0); }
};

TEST(AnalyticFlowTest, DoubleGyreIsDivergenceFreeWithNoNormalFlowOnTheBox) {
  const Box box{-92, -88, 24, 26};
  const double peak = 1.0, period = 2 * 86400.0;
  for (double eps : {0.0, 0.25}) {
    SCOPED_TRACE(eps);
    const AnalyticFlow f =
        DoubleGyreFlow(box.lon0, box.lon1, box.lat0, box.lat1, peak, eps, period, kT0);
    for (double t : {kT0, kT0 + 0.3 * period, kT0 + 0.77 * period}) {
      // du/dx + dv/dy = 0 in box coordinates, by central differences.
      const double h = 1e-5;
      for (double x : {0.1, 0.5, 0.9, 1.3, 1.77}) {
        for (double y : {0.1, 0.35, 0.5, 0.8}) {
          auto at = [&](double xx, double yy) { return f.at(box.lon(xx), box.lat(yy), t); };
          const double dudx = (at(x + h, y).u_mps - at(x - h, y).u_mps) / (2 * h);
          const double dvdy = (at(x, y + h).v_mps - at(x, y - h).v_mps) / (2 * h);
          EXPECT_NEAR(dudx + dvdy, 0, 1e-6) << x << "," << y << " du/dx " << dudx;
          EXPECT_LE(std::hypot(at(x, y).u_mps, at(x, y).v_mps), 2 * peak);
        }
      }
      // No flow through the box walls.
      for (double s : {0.0, 0.1, 0.37, 0.5, 0.93, 1.0}) {
        EXPECT_NEAR(f.at(box.lon0, box.lat(s), t).u_mps, 0, 1e-12) << "west " << s;
        EXPECT_NEAR(f.at(box.lon1, box.lat(s), t).u_mps, 0, 1e-12) << "east " << s;
        EXPECT_NEAR(f.at(box.lon(2 * s), box.lat0, t).v_mps, 0, 1e-12) << "south " << s;
        EXPECT_NEAR(f.at(box.lon(2 * s), box.lat1, t).v_mps, 0, 1e-12) << "north " << s;
      }
    }
  }
  // Steady: the peak speed pi*A at the gyre's edge midpoints, the sense of rotation, and the
  // closed form at an arbitrary point.
  const AnalyticFlow s = DoubleGyreFlow(box.lon0, box.lon1, box.lat0, box.lat1, peak, 0, 1, kT0);
  EXPECT_NEAR(s.at(box.lon(0.5), box.lat(0), kT0).u_mps, -peak, 1e-12);
  EXPECT_NEAR(s.at(box.lon(0.5), box.lat(1), kT0).u_mps, peak, 1e-12);
  EXPECT_NEAR(s.at(box.lon(1), box.lat(0.5), kT0).v_mps, -peak, 1e-12);
  EXPECT_NEAR(s.at(box.lon(0), box.lat(0.5), kT0).v_mps, peak, 1e-12);
  const double x = 0.3, y = 0.7;
  const Velocity w = s.at(box.lon(x), box.lat(y), kT0 + 5e5);  // steady: time does not matter
  EXPECT_NEAR(w.u_mps, -peak * std::sin(kPi * x) * std::cos(kPi * y), 1e-12);
  EXPECT_NEAR(w.v_mps, peak * std::cos(kPi * x) * std::sin(kPi * y), 1e-12);
}

TEST(AnalyticFlowTest, HighwayBand) {
  const AnalyticFlow f = HighwayFlow(-0.2, 0.2, 0.5, 0.1);
  for (double lat : {-0.2, -0.1, 0.0, 0.19, 0.2}) {
    EXPECT_EQ(f.at(3, lat, kT0).u_mps, 0.5) << lat;
    EXPECT_EQ(f.at(3, lat, kT0).v_mps, 0.1) << lat;
  }
  for (double lat : {-0.5, -0.2001, 0.2001, 1.0}) {
    EXPECT_EQ(f.at(3, lat, kT0).u_mps, 0) << lat;
    EXPECT_EQ(f.at(3, lat, kT0).v_mps, 0) << lat;
  }
}

TEST(AnalyticFlowTest, SampleFlowStoresTheFunctionAtEveryNodeAndTime) {
  const LonLatGrid g = MakeGrid(-92, 24, 0.5, 0.25, 9, 9);
  const AnalyticFlow gyre = DoubleGyreFlow(-92, -88, 24, 26, 1.0, 0.25, 86400, kT0);
  const std::vector<double> times = {kT0, kT0 + 3 * 3600, kT0 + 9 * 3600};
  absl::StatusOr<FlowField> f = SampleFlow(gyre, g, times);
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->times_unix_s(), times);
  EXPECT_TRUE(f->grid().SameNodes(g));
  EXPECT_EQ(f->land_fraction(), 0.0);
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < g.nlat; ++j) {
      for (int i = 0; i < g.nlon; ++i) {
        const Velocity e = gyre.at(g.lon_deg(i), g.lat_deg(j), times[k]);
        EXPECT_EQ(f->u_slice(k)[g.index(i, j)], static_cast<float>(e.u_mps));
        EXPECT_EQ(f->v_slice(k)[g.index(i, j)], static_cast<float>(e.v_mps));
      }
    }
  }
  EXPECT_FALSE(SampleFlow(gyre, g, {kT0, kT0}).ok());
}

TEST(AnalyticFlowTest, EvenTimes) {
  EXPECT_EQ(EvenTimes(kT0, 9, 3), (std::vector<double>{kT0, kT0 + 3, kT0 + 6, kT0 + 9}));
  EXPECT_EQ(EvenTimes(kT0, 10, 3), (std::vector<double>{kT0, kT0 + 3, kT0 + 6, kT0 + 9, kT0 + 10}));
  EXPECT_EQ(EvenTimes(kT0, 0, 3), (std::vector<double>{kT0}));
  EXPECT_EQ(EvenTimes(kT0, 2, 3), (std::vector<double>{kT0, kT0 + 2}));
  const std::vector<double> day = EvenTimes(kT0, 86400, 3 * 3600);
  ASSERT_EQ(day.size(), 9u);
  EXPECT_EQ(day.back(), kT0 + 86400);
  const std::vector<double> tenths = EvenTimes(0, 0.3, 0.1);  // 0.3/0.1 rounds below 3
  ASSERT_EQ(tenths.size(), 4u);
  EXPECT_NEAR(tenths.back(), 0.3, 1e-12);
}

// ================================ time_util ================================

TEST(TimeUtilTest, ParseRfc3339) {
  auto parse = [](const char* s) {
    absl::StatusOr<double> t = ParseRfc3339(s);
    EXPECT_TRUE(t.ok()) << s << ": " << t.status();
    return t.ok() ? *t : std::numeric_limits<double>::quiet_NaN();
  };
  EXPECT_EQ(parse("2024-01-01T00:00:00Z"), 1704067200.0);
  EXPECT_EQ(parse("1970-01-01T00:00:00Z"), 0.0);
  EXPECT_EQ(parse("2000-03-01T00:00:00Z"), 951868800.0);  // after a leap day
  EXPECT_EQ(parse("2024-01-01T02:00:00+02:00"), 1704067200.0);
  EXPECT_EQ(parse("2023-12-31T19:00:00-05:00"), 1704067200.0);
  EXPECT_EQ(parse("2024-01-01T05:30:00+05:30"), 1704067200.0);
  // Fractions to a microsecond (a double at 1.7e9 s resolves 2.4e-7 s).
  EXPECT_NEAR(parse("2024-01-01T00:00:00.5Z"), 1704067200.5, 1e-6);
  EXPECT_NEAR(parse("2024-01-01T00:00:00.123456Z"), 1704067200.123456, 1e-6);
  EXPECT_NEAR(parse("2024-01-01T01:00:00.25+01:00"), 1704067200.25, 1e-6);
  EXPECT_NEAR(parse("2024-01-01T00:00:00.001Z") - 1704067200.0, 0.001, 1e-6);
  EXPECT_EQ(parse("2024-01-01T12:34:56Z"), 1704067200.0 + 12 * 3600 + 34 * 60 + 56);
}

// time_util.h: "accepts YYYY-MM-DDTHH:MM[:SS[.fff]](Z|+hh:mm)" -- the seconds are optional.
TEST(TimeUtilTest, ParseRfc3339WithoutSeconds) {
  absl::StatusOr<double> t = ParseRfc3339("2024-01-01T06:30Z");
  ASSERT_TRUE(t.ok()) << t.status();
  EXPECT_EQ(*t, 1704067200.0 + 6.5 * 3600);
  absl::StatusOr<double> z = ParseRfc3339("2024-01-01T08:30+02:00");
  ASSERT_TRUE(z.ok()) << z.status();
  EXPECT_EQ(*z, 1704067200.0 + 6.5 * 3600);
}

TEST(TimeUtilTest, ParseRfc3339RejectsGarbage) {
  for (const char* s : {"", "yesterday", "2024-01-01", "2024-01-01T00:00:00",
                        "2024-01-01 00:00:00Z", "2024-13-01T00:00:00Z", "2024-01-32T00:00:00Z",
                        "2024-01-01T25:00:00Z", "2024-01-01T00:61:00Z", "2024-01-01T00:00:00Zjunk",
                        " 2024-01-01T00:00:00Z x", "1704067200", "2024-01-01T00:00:00+2"}) {
    absl::StatusOr<double> t = ParseRfc3339(s);
    EXPECT_FALSE(t.ok()) << "'" << s << "' parsed as " << (t.ok() ? *t : 0);
    if (!t.ok()) {
      EXPECT_EQ(t.status().code(), absl::StatusCode::kInvalidArgument) << s;
    }
  }
}

TEST(TimeUtilTest, FormatRfc3339) {
  EXPECT_EQ(FormatRfc3339(1704067200), "2024-01-01T00:00:00Z");
  EXPECT_EQ(FormatRfc3339(0), "1970-01-01T00:00:00Z");
  EXPECT_EQ(FormatRfc3339(-1), "1969-12-31T23:59:59Z");
  EXPECT_EQ(FormatRfc3339(951782400), "2000-02-29T00:00:00Z");
  EXPECT_EQ(FormatRfc3339(1704067200.5), "2024-01-01T00:00:00.500Z");
  EXPECT_EQ(FormatRfc3339(1704067200.25 + 86399), "2024-01-01T23:59:59.250Z");
  EXPECT_EQ(FormatRfc3339(-0.5), "1969-12-31T23:59:59.500Z");
}

// Fractional seconds are written to the nearest millisecond (not truncated: a double just below
// a millisecond boundary, such as 1704067200.123 = 1704067200.1229999, still reads .123).
TEST(TimeUtilTest, FormatRfc3339RoundsToTheNearestMillisecond) {
  EXPECT_EQ(FormatRfc3339(1704067200.123), "2024-01-01T00:00:00.123Z");
  EXPECT_EQ(FormatRfc3339(1704067200.0006), "2024-01-01T00:00:00.001Z");
  const std::string almost = FormatRfc3339(1704067200.9996);
  EXPECT_TRUE(almost == "2024-01-01T00:00:01Z" || almost == "2024-01-01T00:00:01.000Z") << almost;
}

TEST(TimeUtilTest, FormatParseRoundTrip) {
  // Whole seconds, across several years.
  for (double t = 0; t < 2e9; t += 12345677.0) {
    absl::StatusOr<double> back = ParseRfc3339(FormatRfc3339(t));
    ASSERT_TRUE(back.ok()) << FormatRfc3339(t);
    EXPECT_EQ(*back, t) << FormatRfc3339(t);
  }
  // Every millisecond of one second: text -> seconds -> the same text.
  int mismatches = 0;
  std::string first_mismatch;
  for (int ms = 1; ms < 1000; ++ms) {
    const std::string text = absl::StrFormat("2024-03-15T12:34:56.%03dZ", ms);
    absl::StatusOr<double> t = ParseRfc3339(text);
    ASSERT_TRUE(t.ok()) << text;
    const std::string again = FormatRfc3339(*t);
    if (again != text) {
      if (mismatches++ == 0) first_mismatch = text + " -> " + again;
    }
  }
  EXPECT_EQ(mismatches, 0) << "first: " << first_mismatch;
}

TEST(TimeUtilTest, ParseCfTimeUnits) {
  struct Case {
    const char* units;
    double seconds_per_unit;
    double reference;
  };
  const Case cases[] = {
      {"days since 2000-12-31", 86400, 978220800},
      {"hours since 1970-01-01 00:00:00", 3600, 0},
      {"seconds since 1970-01-01T00:00:00Z", 1, 0},
      {"days since 2024-01-01 00:00:00 UTC", 86400, 1704067200},
      {"minutes since 2024-01-01 12:30", 60, 1704067200 + 12.5 * 3600},
      {"minutes since 2024-01-01 12:30:00", 60, 1704067200 + 12.5 * 3600},
      {"hours since 1950-01-01", 3600, -631152000},
      {"Hours Since 1970-01-01 00:00:00", 3600, 0},
      {"hour since 1970-01-02", 3600, 86400},
      {"second since 1970-01-01 00:00:30.5", 1, 30.5},
      {"  days since 1970-1-1 0:0:0  ", 86400, 0},
  };
  for (const Case& c : cases) {
    absl::StatusOr<CfTimeUnits> u = ParseCfTimeUnits(c.units);
    ASSERT_TRUE(u.ok()) << c.units << ": " << u.status();
    EXPECT_EQ(u->seconds_per_unit, c.seconds_per_unit) << c.units;
    EXPECT_NEAR(u->reference_unix_s, c.reference, 1e-6) << c.units;
  }
  for (const char* bad : {"fortnights since 2000-01-01", "days after 2000", "days since",
                          "days since yesterday", "days since 2000-13-01", "since 2000-01-01",
                          "days", "", "days since 2000-01-01 00:00:00 junk"}) {
    absl::StatusOr<CfTimeUnits> u = ParseCfTimeUnits(bad);
    EXPECT_FALSE(u.ok()) << "'" << bad << "' parsed";
  }
}

}  // namespace
}  // namespace hh
