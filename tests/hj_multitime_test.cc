// Multi-time reachability: one backward solve answers every start time. Along a closed-loop
// track TTR falls by the elapsed time (2 % of TTR), and a time-varying uniform current gives
// start-time dependent TTR that matches min{T : |x0 + int v - c| <= r + u*T}.
#include <gtest/gtest.h>

#include <cmath>

#include "server/planning/flow/analytic.h"
#include "server/planning/hj/heading.h"
#include "server/planning/hj/reach_problem.h"
#include "server/planning/hj/solver.h"
#include "server/sim/closed_loop.h"
#include "tests/test_util.h"

namespace hh {
namespace {

using test::kT0;

TEST(MultiTime, TtrFallsByElapsedTimeAlongClosedLoopTrack) {
  // The periodic double gyre of the demo: strong (1 m/s), time-varying, weak vessel (0.1 m/s).
  const double horizon_s = 5 * 86400.0;
  const AnalyticFlow gyre = DoubleGyreFlow(-92, -88, 24, 26, 1.0, 0.25, 2 * 86400.0, kT0);
  auto g = LonLatGrid::Create(-92, 24, 0.025, 0.025, 161, 81);
  ASSERT_TRUE(g.ok());
  auto flow = SampleFlow(gyre, *g, EvenTimes(kT0, horizon_s, 3 * 3600.0));
  ASSERT_TRUE(flow.ok());
  auto p = MakeReachProblem(*flow, TargetDisk{-90.6, 25.3, 20e3}, 0.1, kT0, horizon_s);
  ASSERT_TRUE(p.ok());
  SolverOptions o;
  o.threads = 2;
  auto vf = SolveBackward(*p, *flow, o);
  ASSERT_TRUE(vf.ok());
  const Track track = SimulateClosedLoop(*vf, gyre.at, nullptr, -91.8, 24.3, kT0, kT0 + horizon_s);
  ASSERT_EQ(track.status, sim::Status::kSuccess);
  const double t_arrive = track.points.back().t_unix_s;
  const double ttr0 = track.points.front().ttr_s;
  // Prediction at the start matches the realised arrival within 2 %.
  EXPECT_NEAR(t_arrive - kT0, ttr0, 0.02 * ttr0);
  // At every step (600 s) and every 6 h along the track, TTR(x(t+dt), t+dt) = TTR(x(t), t) - dt
  // within 2 % of TTR(x(t), t) (of two hours in the final approach, where the disk edge dominates).
  int checked = 0;
  for (size_t stride : {size_t{1}, size_t{36}}) {
    for (size_t k = 0; k + stride < track.points.size() - 1; k += stride) {
      const TrackPoint &a = track.points[k], &b = track.points[k + stride];
      const double dt = b.t_unix_s - a.t_unix_s;
      EXPECT_NEAR(b.ttr_s, a.ttr_s - dt, 0.02 * std::max(a.ttr_s, 7200.0))
          << "at +" << (a.t_unix_s - kT0) / 3600 << " h, stride " << stride;
      ++checked;
    }
  }
  EXPECT_GE(checked, 500);
}

// Exact TTR in u(t) = u0 + du*sin(2 pi (t - t0)/P) (east), v = 0, by scanning T finely and
// refining by bisection on the reach condition, planar metres.
double OscillatingTtr(double x0, double y0, double cx, double cy, double r, double um, double u0,
                      double du, double period_s, double t_start) {
  auto drift = [&](double T) {  // int_{t_start}^{t_start+T} u dt
    const double w = 2 * kPi / period_s;
    return u0 * T - du / w * (std::cos(w * (t_start + T - kT0)) - std::cos(w * (t_start - kT0)));
  };
  auto gap = [&](double T) { return std::hypot(x0 + drift(T) - cx, y0 - cy) - (r + um * T); };
  double prev = 0;
  for (double T = 60; T < 30 * 86400.0; T += 60) {
    if (gap(T) <= 0) {
      double lo = prev, hi = T;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (gap(mid) <= 0 ? hi : lo) = mid;
      }
      return hi;
    }
    prev = T;
  }
  return -1;
}

TEST(MultiTime, OscillatingUniformCurrentGivesStartTimeDependentTtr) {
  auto g = LonLatGrid::FromBounds(-1, 1, -1, 1, 101, 101, Metric::kPlanar);
  ASSERT_TRUE(g.ok());
  const double horizon_s = 72 * 3600.0, period_s = 24 * 3600.0, u0 = 0.3, du = 0.5, um = 0.6;
  const AnalyticFlow flow_fn = UniformOscillatingFlow(u0, 0, du, 0, period_s, kT0);
  auto flow = SampleFlow(flow_fn, *g, EvenTimes(kT0, horizon_s, 1800.0));
  ASSERT_TRUE(flow.ok());
  const double m = LonLatGrid::north_m_per_deg();
  const TargetDisk target{0.5, 0.2, 0.1 * m};
  auto p = MakeReachProblem(*flow, target, um, kT0, horizon_s);
  ASSERT_TRUE(p.ok());
  auto vf = SolveBackward(*p, *flow, SolverOptions{});
  ASSERT_TRUE(vf.ok());
  const double x0 = -0.5, y0 = -0.1;
  double ttr_min = 1e30, ttr_max = 0;
  for (double h = 0; h <= 24; h += 3) {
    const double t = kT0 + h * 3600;
    const double exact = OscillatingTtr(x0 * m, y0 * m, target.lon_deg * m, target.lat_deg * m,
                                        target.radius_m, um, u0, du, period_s, t);
    ASSERT_GT(exact, 0);
    auto a = QueryPoint(*vf, x0, y0, t);
    ASSERT_TRUE(a.ok() && a->ttr_s.has_value());
    EXPECT_NEAR(*a->ttr_s, exact, 0.01 * exact) << "start +" << h << " h";
    ttr_min = std::min(ttr_min, exact);
    ttr_max = std::max(ttr_max, exact);
  }
  // The case really is start-time dependent.
  EXPECT_GT(ttr_max - ttr_min, 3600.0);
}

// The same current given only every 6 h: the solver sees the slices linearly interpolated in time
// (the FlowField contract), so the closed form drifts with that piecewise-linear current, whose
// integral is exact by trapezoids. Half-way between slices the interpolation weights matter: with
// them swapped in the solver's flow lookup the error is 2.8-6.4 % (0.1-0.3 % as it is).
TEST(MultiTime, CoarseSlicesAreInterpolatedLinearlyInTime) {
  auto g = LonLatGrid::FromBounds(-1, 1, -1, 1, 101, 101, Metric::kPlanar);
  ASSERT_TRUE(g.ok());
  const double horizon_s = 72 * 3600.0, step_s = 6 * 3600.0, um = 0.3;
  // Slices alternate between 0.9 and -0.1 m/s east: each 6 h interval ramps across 1 m/s.
  const std::vector<double> times = EvenTimes(kT0, horizon_s, step_s);
  const size_t n = g->size();
  std::vector<float> u(n * times.size()), v(n * times.size(), 0.0f);
  std::vector<double> slice_u(times.size());
  for (size_t k = 0; k < times.size(); ++k) {
    slice_u[k] = k % 2 == 0 ? 0.9 : -0.1;
    std::fill(u.begin() + k * n, u.begin() + (k + 1) * n, static_cast<float>(slice_u[k]));
  }
  auto flow = FlowField::Create(*g, times, std::move(u), std::move(v));
  ASSERT_TRUE(flow.ok());
  auto u_at = [&](double t) {
    const size_t k = std::min(times.size() - 2, static_cast<size_t>((t - kT0) / step_s));
    const double w = (t - times[k]) / step_s;
    return (1 - w) * slice_u[k] + w * slice_u[k + 1];
  };
  auto drift = [&](double t0, double T) {  // exact for a piecewise-linear integrand
    double sum = 0, t = t0;
    while (t < t0 + T - 1e-9) {
      const double next =
          std::min(t0 + T, kT0 + (std::floor((t - kT0) / step_s + 1e-9) + 1) * step_s);
      sum += 0.5 * (u_at(t) + u_at(next)) * (next - t);
      t = next;
    }
    return sum;
  };
  const double m = LonLatGrid::north_m_per_deg();
  const TargetDisk target{0.6, 0.0, 0.1 * m};
  auto p = MakeReachProblem(*flow, target, um, kT0, horizon_s);
  ASSERT_TRUE(p.ok());
  // WENO5: the solution is smooth (a uniform current), and its lower dissipation leaves the
  // interpolation weights as the main error (WENO3 reads 2 % long here, too close to the 2.8 %
  // that swapped weights give).
  SolverOptions so;
  so.scheme = SpatialScheme::kWeno5;
  auto vf = SolveBackward(*p, *flow, so);
  ASSERT_TRUE(vf.ok());
  const double x0 = -0.3, y0 = 0.05;
  for (double h : {0.0, 3.0, 9.0}) {
    const double t0 = kT0 + h * 3600;
    auto gap = [&](double T) {
      return std::hypot(x0 * m + drift(t0, T) - target.lon_deg * m, (y0 - target.lat_deg) * m) -
             (target.radius_m + um * T);
    };
    double lo = 0, hi = -1;
    for (double T = 60; T < 60 * 3600.0; T += 60) {
      if (gap(T) <= 0) {
        hi = T;
        break;
      }
      lo = T;
    }
    ASSERT_GT(hi, 0);
    for (int it = 0; it < 50; ++it) {
      const double mid = 0.5 * (lo + hi);
      (gap(mid) <= 0 ? hi : lo) = mid;
    }
    auto a = QueryPoint(*vf, x0, y0, t0);
    ASSERT_TRUE(a.ok() && a->ttr_s.has_value());
    EXPECT_NEAR(*a->ttr_s, hi, 0.01 * hi) << "start +" << h << " h";
  }
}

}  // namespace
}  // namespace hh
