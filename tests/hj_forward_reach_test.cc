// Forward reachability by the time-reversed backward solve (server/planning/hj/forward_reach.h),
// against closed forms: the reversed flow's slices; a uniform current, where the earliest arrival
// at y from the start disk is the TTR from y to the disk in the negated current; and a current that
// turns around in time, where the reachable disk is centred on the drift integral (a solve on the
// flow reversed in the wrong order, or not negated, is hours off).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "server/planning/flow/analytic.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/forward_reach.h"
#include "tests/test_util.h"

namespace hh {
namespace {

using test::ConstantCurrentTtr;
using test::kT0;

LonLatGrid Box(double half_deg, double dx_deg) {
  const int n = static_cast<int>(std::lround(2 * half_deg / dx_deg)) + 1;
  auto g = LonLatGrid::FromBounds(-half_deg, half_deg, -half_deg, half_deg, n, n);
  EXPECT_TRUE(g.ok());
  return *g;
}

TEST(TimeReversedFlow, NegatesAndReversesTheBracketingSlices) {
  const LonLatGrid g = Box(0.5, 0.1);
  // u = hours since kT0 at every node, every 3 h over 24 h.
  auto f = SampleFlow({"ramp",
                       [](double, double, double t) {
                         return Velocity{(t - kT0) / 3600, 0.5};
                       }},
                      g, EvenTimes(kT0, 24 * 3600.0, 3 * 3600.0));
  ASSERT_TRUE(f.ok());
  // [4 h, 10 h] is bracketed by the slices at 3 h and 12 h.
  auto r = TimeReversedFlow(*f, kT0 + 4 * 3600, kT0 + 10 * 3600);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->num_times(), 4);  // 12, 9, 6, 3 h
  for (int q = 0; q < 4; ++q) {
    const double t_orig = kT0 + (12 - 3 * q) * 3600.0;
    EXPECT_DOUBLE_EQ(r->times_unix_s()[q], 2 * kT0 + 14 * 3600.0 - t_orig);
    EXPECT_FLOAT_EQ(r->u_slice(q)[7], -static_cast<float>(12 - 3 * q));
    EXPECT_FLOAT_EQ(r->v_slice(q)[7], -0.5f);
  }
  // Sampled at reversed time s, the reversed flow is minus the flow at t0 + t1 - s.
  Velocity a, b;
  ASSERT_TRUE(r->Sample(0.1, 0.2, kT0 + 5.5 * 3600, &a));
  ASSERT_TRUE(f->Sample(0.1, 0.2, kT0 + 8.5 * 3600, &b));
  EXPECT_NEAR(a.u_mps, -b.u_mps, 1e-6);
  EXPECT_NEAR(a.v_mps, -b.v_mps, 1e-6);
  EXPECT_EQ(TimeReversedFlow(*f, kT0 + 20 * 3600, kT0 + 30 * 3600).status().code(),
            absl::StatusCode::kFailedPrecondition);
}

TEST(ForwardReach, UniformCurrentIsTheReversedTtr) {
  const LonLatGrid g = Box(1.0, 0.02);
  const double u = 0.5, vx = 0.3, vy = -0.2, horizon = 48 * 3600.0;
  auto f = SampleFlow(UniformFlow(vx, vy), g, {kT0, kT0 + horizon});
  ASSERT_TRUE(f.ok());
  const double m = LonLatGrid::north_m_per_deg();
  const TargetDisk start{-0.2, 0.1, 0.05 * m};
  auto fr = ForwardReach(*f, start, u, kT0, horizon, SolverOptions{});
  ASSERT_TRUE(fr.ok()) << fr.status();
  int checked = 0;
  double worst = 0;  // s beyond 2 % of the closed form
  for (int j = 0; j < fr->grid.nlat; j += 3) {
    for (int i = 0; i < fr->grid.nlon; i += 3) {
      const double lon = fr->grid.lon_deg(i), lat = fr->grid.lat_deg(j);
      // From y to the start disk in the negated current (offsets planar at the equator).
      const double exact = ConstantCurrentTtr((start.lon_deg - lon) * m, (start.lat_deg - lat) * m,
                                              start.radius_m, u, -vx, -vy);
      if (!(exact > 3600 && exact < 0.8 * horizon)) continue;
      const double got = fr->arrival_at(i, j);
      ASSERT_FALSE(std::isnan(got)) << lon << "," << lat;
      // No target band in a fixed-time solve: the disk's edge adds O(h), here up to 240 s
      // (a twentieth of a cell's crossing at u_max: 2.2 km / 0.5 m/s).
      worst = std::max(worst, std::abs(got - exact) - 0.02 * exact);
      ++checked;
    }
  }
  EXPECT_GT(checked, 200);
  EXPECT_LT(worst, 300);
  // Beyond the horizon's reach: NaN.
  EXPECT_TRUE(std::isnan(fr->arrival_s[fr->grid.index(0, fr->grid.nlat - 1)]));
}

TEST(ForwardReach, ACurrentThatTurnsAroundCentresTheDiskOnItsDrift) {
  // u(t) = 0.6 m/s east for 12 h, then linearly to 0.6 m/s west at 24 h, and west after: the
  // drift integral D(t) is exact on the 1-hourly slices (piecewise linear in time).
  const LonLatGrid g = Box(1.0, 0.02);
  const double horizon = 36 * 3600.0, um = 0.3;
  auto u_of = [](double t) {
    const double h = (t - kT0) / 3600;
    return h <= 12 ? 0.6 : h >= 24 ? -0.6 : 0.6 - 1.2 * (h - 12) / 12;
  };
  auto f = SampleFlow({"turn",
                       [&](double, double, double t) {
                         return Velocity{u_of(t), 0};
                       }},
                      g, EvenTimes(kT0, horizon, 3600.0));
  ASSERT_TRUE(f.ok());
  const double m = LonLatGrid::north_m_per_deg();
  const TargetDisk start{0.0, 0.0, 0.05 * m};
  auto fr = ForwardReach(*f, start, um, kT0, horizon, SolverOptions{});
  ASSERT_TRUE(fr.ok()) << fr.status();
  auto drift_m = [&](double tau) {  // trapezoids on the piecewise-linear u
    double d = 0;
    for (double t = kT0; t < kT0 + tau - 1e-9;) {
      const double next = std::min(kT0 + tau, t + 60.0);
      d += 0.5 * (u_of(t) + u_of(next)) * (next - t);
      t = next;
    }
    return d;
  };
  int checked = 0;
  for (double lon : {0.4, 0.2, -0.1}) {
    for (double lat : {0.0, 0.1}) {
      // Earliest tau with |y - start - D(tau)| <= r + um tau, by a scan then bisection.
      auto gap = [&](double tau) {
        return std::hypot(lon * m - drift_m(tau), lat * m) - (start.radius_m + um * tau);
      };
      double lo = 0, hi = -1;
      for (double tau = 600; tau <= horizon; tau += 600) {
        if (gap(tau) <= 0) {
          hi = tau;
          break;
        }
        lo = tau;
      }
      if (hi < 0) continue;
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (lo + hi);
        (gap(mid) <= 0 ? hi : lo) = mid;
      }
      const int i = static_cast<int>(std::lround((lon - fr->grid.lon0_deg) / fr->grid.dlon_deg));
      const int j = static_cast<int>(std::lround((lat - fr->grid.lat0_deg) / fr->grid.dlat_deg));
      const double got = fr->arrival_at(i, j);
      ASSERT_FALSE(std::isnan(got)) << lon << "," << lat;
      EXPECT_NEAR(got, hi, 0.02 * hi + 600) << lon << "," << lat;
      ++checked;
    }
  }
  EXPECT_GE(checked, 5);
}

}  // namespace
}  // namespace hh
