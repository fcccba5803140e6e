// The closed-form flows (analytic.h): zero and uniform, oscillating, rigid rotation, shear, the
// double gyre (divergence-free, no normal flow on its box), the highway band, SampleFlow and
// EvenTimes.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "gtest/gtest.h"
#include "server/planning/flow/analytic.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/geo/lonlat_grid.h"
#include "server/planning/geo/sphere.h"
#include "tests/test_util.h"

namespace hh {
namespace {

constexpr double kT0 = 1704067200.0;  // 2024-01-01T00:00:00Z

using test::kMPerDeg;
using test::MakeGrid;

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

}  // namespace
}  // namespace hh
