// The vessel integrator (server/sim/kinematics.h) against closed forms on the sphere: one step in
// a uniform eastward current at 60 N, Simpson exactness of RK4 for a velocity cubic in time, the
// RK4 polynomial in a linear field, the rhumb line (Mercator) of a constant east + north velocity
// over many steps, the thrust vector, the stage times, and a failing stage.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "server/planning/geo/lonlat_grid.h"
#include "server/sim/kinematics.h"

namespace hh::sim {
namespace {

constexpr double kT0 = 1704067200.0;

TEST(Kinematics, RateConvertsMetresPerSecondToDegreesPerSecond) {
  // 1 m/s east at 60 N is R cos(60) = R / 2 in the lon rate; 1 m/s north is R everywhere.
  const LonLatRate r = RateDegPerS(Velocity{1.0, 1.0}, 60.0);
  EXPECT_NEAR(r.lon_deg_per_s, 2.0 / kEarthRadiusM * 180.0 / kPi, 1e-12 * r.lon_deg_per_s);
  EXPECT_NEAR(r.lat_deg_per_s, 1.0 / kEarthRadiusM * 180.0 / kPi, 1e-12 * r.lat_deg_per_s);
}

TEST(Kinematics, UniformEastwardCurrentAt60N) {
  // v*dt / (R cos 60) radians of longitude, no latitude change.
  const double v_mps = 0.7, dt_s = 3600;
  auto east = [&](double, double, double, Velocity* v) {
    *v = Velocity{v_mps, 0};
    return true;
  };
  const auto next = Rk4Step(-30.0, 60.0, kT0, dt_s, east);
  ASSERT_TRUE(next.has_value());
  const double expect_deg = v_mps * dt_s / (kEarthRadiusM * std::cos(60 * kPi / 180)) * 180 / kPi;
  EXPECT_NEAR(next->lon_deg - (-30.0), expect_deg, 1e-12);
  EXPECT_NEAR(expect_deg, 0.045326, 1e-6);  // 2.52 km at 60 N
  EXPECT_EQ(next->lat_deg, 60.0);
}

TEST(Kinematics, ExactForAVelocityCubicInTime) {
  // v_east(t) = a + b s + c s^2 + d s^3 with s = t - kT0, none north: the latitude stays, so
  // the lon rate depends on t only and RK4 reduces to Simpson's rule, exact for cubics. Wrong
  // weights (e.g. 1/4 each) or stage times would miss by about c*dt^3 and d*dt^4.
  const double a = 0.2, b = 1e-4, c = -3e-8, d = 5e-12, dt_s = 7200, lat = 35.0;
  auto cubic = [&](double, double, double t, Velocity* v) {
    const double s = t - kT0;
    *v = Velocity{a + b * s + c * s * s + d * s * s * s, 0};
    return true;
  };
  const auto next = Rk4Step(10.0, lat, kT0, dt_s, cubic);
  ASSERT_TRUE(next.has_value());
  const double h = dt_s;
  const double metres =
      a * h + b * h * h / 2 + c * h * h * h / 3 + d * h * h * h * h / 4;  // int_0^h v ds
  const double expect_deg = metres / (kEarthRadiusM * std::cos(lat * kPi / 180)) * 180 / kPi;
  EXPECT_NEAR(next->lon_deg - 10.0, expect_deg, 1e-13);
  // The trapezoid rule (a wrong weighting) misses by far more than the tolerance.
  const double trapezoid_m = h / 2 * (a + (a + b * h + c * h * h + d * h * h * h));
  EXPECT_GT(
      std::abs(trapezoid_m - metres) / (kEarthRadiusM * std::cos(lat * kPi / 180)) * 180 / kPi,
      1e-3);
  EXPECT_EQ(next->lat_deg, lat);
}

TEST(Kinematics, RhumbLineOfAConstantVelocity) {
  // A constant (u east, v north) velocity keeps a constant bearing: lat(t) = lat0 + v t / R, and
  // lon(t) - lon0 = (u / v) [ln tan(pi/4 + phi/2)] from phi0 to phi(t) (the Mercator ordinate).
  // The lon rate 1 / cos(lat) must be evaluated at each stage's latitude: with the start's
  // latitude instead, 24 one-hour steps from 55 N miss by 2.8e-4 deg.
  const double u = 0.5, v = 1.0, dt_s = 3600, lon0 = 5.0, lat0 = 55.0;
  auto constant = [&](double, double, double, Velocity* w) {
    *w = Velocity{u, v};
    return true;
  };
  double lon = lon0, lat = lat0, t = kT0;
  for (int k = 0; k < 24; ++k) {
    const auto next = Rk4Step(lon, lat, t, dt_s, constant);
    ASSERT_TRUE(next.has_value());
    lon = next->lon_deg;
    lat = next->lat_deg;
    t += dt_s;
  }
  const double phi0 = lat0 * kPi / 180, phi1 = phi0 + v * (t - kT0) / kEarthRadiusM;
  auto mercator = [](double phi) { return std::log(std::tan(kPi / 4 + phi / 2)); };
  EXPECT_NEAR(lat, phi1 * 180 / kPi, 1e-10);
  EXPECT_NEAR(lon, lon0 + u / v * (mercator(phi1) - mercator(phi0)) * 180 / kPi, 1e-10);
}

TEST(Kinematics, LinearFieldGivesTheRk4Polynomial) {
  // A northward velocity proportional to the distance from a parallel: d(lat)/dt = kappa (lat -
  // lat_c). One RK4 step multiplies lat - lat_c by exactly 1 + z + z^2/2 + z^3/6 + z^4/24 with
  // z = kappa dt (not by e^z): each stage's position enters, so a stage built from the wrong
  // slope, a wrong weight or a wrong m/s -> deg/s rate changes the factor.
  const double lat_c = 20.0, lat0 = 20.5, dt_s = 1800, z = 0.5, kappa = z / dt_s;
  auto linear = [&](double, double lat, double, Velocity* v) {
    *v = Velocity{0, kappa * (lat - lat_c) * kDegToRad * kEarthRadiusM};
    return true;
  };
  const auto next = Rk4Step(-60.0, lat0, kT0, dt_s, linear);
  ASSERT_TRUE(next.has_value());
  const double factor = 1 + z + z * z / 2 + z * z * z / 6 + z * z * z * z / 24;
  EXPECT_NEAR(next->lat_deg - lat_c, (lat0 - lat_c) * factor, 1e-13);
  EXPECT_GT(std::abs((lat0 - lat_c) * (std::exp(z) - factor)), 1e-4);  // not the exact flow
  EXPECT_EQ(next->lon_deg, -60.0);
}

TEST(Kinematics, StagesAtTheClassicTimesAndPositions) {
  std::vector<double> lons, lats, times;
  auto record = [&](double lon, double lat, double t, Velocity* w) {
    lons.push_back(lon);
    lats.push_back(lat);
    times.push_back(t);
    *w = Velocity{0.3, -0.2};
    return true;
  };
  const double h = 600;
  ASSERT_TRUE(Rk4Step(1.0, 2.0, kT0, h, record).has_value());
  ASSERT_EQ(times.size(), 4u);
  EXPECT_EQ(times[0], kT0);
  EXPECT_EQ(times[1], kT0 + h / 2);
  EXPECT_EQ(times[2], kT0 + h / 2);
  EXPECT_EQ(times[3], kT0 + h);
  const LonLatRate k1 = RateDegPerS(Velocity{0.3, -0.2}, 2.0);
  EXPECT_NEAR(lons[1], 1.0 + h / 2 * k1.lon_deg_per_s, 1e-15);
  EXPECT_NEAR(lats[1], 2.0 + h / 2 * k1.lat_deg_per_s, 1e-15);
  EXPECT_EQ(lons[0], 1.0);
  EXPECT_EQ(lats[0], 2.0);
}

TEST(Kinematics, AFailingStageStopsTheStep) {
  for (int fail_at = 1; fail_at <= 4; ++fail_at) {
    int calls = 0;
    auto flaky = [&](double, double, double, Velocity* w) {
      *w = Velocity{0.1, 0.1};
      return ++calls != fail_at;
    };
    EXPECT_FALSE(Rk4Step(0, 0, kT0, 600, flaky).has_value()) << fail_at;
    EXPECT_EQ(calls, fail_at) << "no stage after the failing one";
  }
}

TEST(Kinematics, ThrustPointsAlongTheHeading) {
  const Velocity east = ThrustMps(0.5, 1.0, 90);
  EXPECT_NEAR(east.u_mps, 0.5, 1e-15);
  EXPECT_NEAR(east.v_mps, 0.0, 1e-15);
  const Velocity north = ThrustMps(0.5, 0.4, 0);
  EXPECT_NEAR(north.u_mps, 0.0, 1e-15);
  EXPECT_NEAR(north.v_mps, 0.2, 1e-15);
  const Velocity sw = ThrustMps(1.0, 1.0, 225);
  EXPECT_NEAR(sw.u_mps, -std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(sw.v_mps, -std::sqrt(0.5), 1e-15);
}

}  // namespace
}  // namespace hh::sim
