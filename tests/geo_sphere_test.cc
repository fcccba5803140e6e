// Sphere geometry (sphere.h) against known values: great-circle distances, cardinal bearings,
// destination points round trip, bearing normalisation.
#include <cmath>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "gtest/gtest.h"
#include "server/planning/geo/lonlat_grid.h"
#include "server/planning/geo/sphere.h"
#include "tests/test_util.h"

namespace hh {
namespace {

using test::kMPerDeg;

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

}  // namespace
}  // namespace hh
