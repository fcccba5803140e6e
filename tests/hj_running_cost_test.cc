// The general form dJ/dt = -max_u[grad J . f + l] + J/tau (seed §6.2), which the growth
// objective will use, against closed forms: growth l(x) = -(d/L)^2 in still water, where d is the
// great-circle distance to a point. The optimal vessel heads for the point at full speed, so with
// T* = min(tau_h, d/u) (tau_h = time left):
//   no discount:   V = -(d^3 - (d - u T*)^3) / (3 u L^2)
//   discount tau:  V = -(1/L^2) int_0^T* e^{-s/tau} (d - u s)^2 ds
// Errors must shrink under refinement.
#include <gtest/gtest.h>

#include <cmath>

#include "server/planning/flow/analytic.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/heading.h"
#include "server/planning/hj/solver.h"
#include "tests/test_util.h"

namespace hh {
namespace {

using test::kT0;

constexpr double kL = 100e3;  // growth length scale, m
constexpr double kU = 1.0;    // m/s

double ExactValue(double d, double tau_h, double discount_tau) {
  const double ts = std::min(tau_h, d / kU);
  if (!std::isfinite(discount_tau)) {
    return -(d * d * d - std::pow(d - kU * ts, 3)) / (3 * kU * kL * kL);
  }
  // Antiderivative of e^{-a s} p(s), p = (d - u s)^2: -e^{-a s} (p/a + p'/a^2 + p''/a^3).
  const double a = 1.0 / discount_tau;
  auto F = [&](double s) {
    const double p = (d - kU * s) * (d - kU * s), dp = -2 * kU * (d - kU * s), ddp = 2 * kU * kU;
    return -std::exp(-a * s) * (p / a + dp / (a * a) + ddp / (a * a * a));
  };
  return -(F(ts) - F(0)) / (kL * kL);
}

struct Errors {
  double max_abs = 0, mean_abs = 0, scale = 0;
};

// Growth l = -(d/L)^2 around (0, 0), still water, zero terminal value.
HjProblem GrowthProblem(const LonLatGrid& g, double horizon_s, double discount_tau) {
  HjProblem p;
  p.kind = "running-cost";
  p.objective = Objective::kMaximize;
  p.u_max_mps = kU;
  p.t_start_unix_s = kT0;
  p.t_end_unix_s = kT0 + horizon_s;
  p.terminal_value.assign(g.size(), 0.0);
  p.obstacle.assign(g.size(), 0);
  p.running_cost.resize(g.size());
  p.discount_tau_s = discount_tau;
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 0; i < g.nlon; ++i) {
      const double d = GreatCircleDistanceM(g.lon_deg(i), g.lat_deg(j), 0, 0);
      p.running_cost[g.index(i, j)] = -(d / kL) * (d / kL);
    }
  }
  return p;
}

Errors Solve(int n, double horizon_s, double discount_tau, SpatialScheme scheme) {
  auto g = LonLatGrid::FromBounds(-0.6, 0.6, -0.6, 0.6, n, n);
  EXPECT_TRUE(g.ok());
  auto flow = SampleFlow(ZeroFlow(), *g, {kT0});
  EXPECT_TRUE(flow.ok());
  const HjProblem p = GrowthProblem(*g, horizon_s, discount_tau);
  SolverOptions o;
  o.scheme = scheme;
  auto vf = SolveBackward(p, *flow, o);
  EXPECT_TRUE(vf.ok()) << vf.status();
  Errors e;
  int count = 0;
  const float* s0 = vf->slice(0);
  for (int j = 0; j < g->nlat; ++j) {
    for (int i = 0; i < g->nlon; ++i) {
      const double d = GreatCircleDistanceM(g->lon_deg(i), g->lat_deg(j), 0, 0);
      if (d > 0.5 * LonLatGrid::north_m_per_deg()) continue;  // away from the edges
      const double exact = ExactValue(d, horizon_s, discount_tau);
      const double err = std::abs(s0[g->index(i, j)] - exact);
      e.max_abs = std::max(e.max_abs, err);
      e.mean_abs += err;
      e.scale = std::max(e.scale, std::abs(exact));
      ++count;
    }
  }
  e.mean_abs /= count;
  return e;
}

TEST(RunningCost, GrowthClosedFormWithoutDiscount) {
  const double horizon_s = 10 * 3600.0;  // 36 km of travel: both branches of T* occur
  const Errors coarse = Solve(61, horizon_s, INFINITY, SpatialScheme::kWeno5);
  const Errors fine = Solve(121, horizon_s, INFINITY, SpatialScheme::kWeno5);
  std::printf("no discount: mean %.3g -> %.3g, max %.3g -> %.3g (scale %.3g)\n", coarse.mean_abs,
              fine.mean_abs, coarse.max_abs, fine.max_abs, fine.scale);
  EXPECT_LE(fine.max_abs, 5e-4 * fine.scale);
  EXPECT_LE(fine.mean_abs, 1e-4 * fine.scale);
  EXPECT_LT(fine.mean_abs, 0.35 * coarse.mean_abs);  // better than 1.5th order
}

TEST(RunningCost, GrowthClosedFormWithDiscount) {
  const double horizon_s = 10 * 3600.0, tau = 4 * 3600.0;
  const Errors coarse = Solve(61, horizon_s, tau, SpatialScheme::kWeno5);
  const Errors fine = Solve(121, horizon_s, tau, SpatialScheme::kWeno5);
  std::printf("discount: mean %.3g -> %.3g, max %.3g -> %.3g (scale %.3g)\n", coarse.mean_abs,
              fine.mean_abs, coarse.max_abs, fine.max_abs, fine.scale);
  EXPECT_LE(fine.max_abs, 5e-4 * fine.scale);
  EXPECT_LE(fine.mean_abs, 1e-4 * fine.scale);
  EXPECT_LT(fine.mean_abs, 0.35 * coarse.mean_abs);
  // The discount matters: the undiscounted value is clearly different.
  EXPECT_GT(std::abs(ExactValue(40e3, horizon_s, tau) - ExactValue(40e3, horizon_s, INFINITY)),
            0.1 * std::abs(ExactValue(40e3, horizon_s, INFINITY)));
}

TEST(RunningCost, MaximisingHeadingPointsUphill) {
  auto g = LonLatGrid::FromBounds(-0.6, 0.6, -0.6, 0.6, 61, 61);
  auto flow = SampleFlow(ZeroFlow(), *g, {kT0});
  const HjProblem p = GrowthProblem(*g, 5 * 3600.0, INFINITY);
  auto vf = SolveBackward(p, *flow, SolverOptions{});
  ASSERT_TRUE(vf.ok());
  auto a = QueryPoint(*vf, 0.3, 0.2, kT0);
  ASSERT_TRUE(a.ok() && a->heading_deg.has_value());
  EXPECT_FALSE(a->ttr_s.has_value());  // not a reachability value
  EXPECT_LE(std::abs(std::remainder(*a->heading_deg - InitialBearingDeg(0.3, 0.2, 0, 0), 360)),
            1.0);
}

}  // namespace
}  // namespace hh
