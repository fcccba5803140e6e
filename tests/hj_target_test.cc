// Small targets in strong currents: the target band against the closed form of a Gaussian jet
// (1.5 m/s, 20 km wide, u_max 0.1 m/s, target 2 degrees downstream: ride the axis at 1.6 m/s).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "server/planning/flow/analytic.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/heading.h"
#include "server/planning/hj/reach_problem.h"
#include "server/planning/hj/solver.h"
#include "tests/test_util.h"

namespace hh {
namespace {

using test::kT0;

struct JetCase {
  double dx_deg = 0.1;
  double radius_cells = 1.0;
  double peak_mps = 1.5;
  double width_m = 20e3;
  double u_max = 0.1;
  double target_lon = 2.0;
  double lon_min = -0.5, lon_max = 2.5;
  // Well beyond the axis start's TTR of 37-38 h: with 42 h the start lies near the edge of the
  // set reachable in time, whose jump then reaches it (ENO2 +0.7 %, WENO3 +0.5 % at 0.1 deg).
  double horizon_s = 72 * 3600.0;
  SpatialScheme scheme = SpatialScheme::kWeno3;
};

// TTR from (0, 0) on the jet axis, and the closed form: riding the axis at peak + u_max.
std::pair<double, double> JetTtr(const JetCase& c) {
  const int nx = static_cast<int>(std::lround((c.lon_max - c.lon_min) / c.dx_deg)) + 1;
  const int ny = static_cast<int>(std::lround(1.0 / c.dx_deg)) + 1;
  auto grid = LonLatGrid::FromBounds(c.lon_min, c.lon_max, -0.5, 0.5, nx, ny);
  EXPECT_TRUE(grid.ok());
  const double horizon = c.horizon_s;
  auto flow = SampleFlow(GaussianJetFlow(0, c.peak_mps, c.width_m), *grid, {kT0, kT0 + horizon});
  const double r = c.radius_cells * c.dx_deg * LonLatGrid::north_m_per_deg();
  TargetDisk tg{c.target_lon, 0.0, r};
  auto p = MakeReachProblem(*flow, tg, c.u_max, kT0, horizon);
  EXPECT_TRUE(p.ok()) << p.status();
  SolverOptions o;
  o.scheme = c.scheme;
  auto vf = SolveBackward(*p, *flow, o);
  EXPECT_TRUE(vf.ok()) << vf.status();
  auto a = QueryPoint(*vf, 0.0, 0.0, kT0);
  EXPECT_TRUE(a.ok());
  const double exact = (GreatCircleDistanceM(0, 0, c.target_lon, 0) - r) / (c.peak_mps + c.u_max);
  return {a->ttr_s.value_or(-1), exact};
}

// On the solver's own grid (no planning-grid refinement), every radius from one to five cells,
// including exactly one cell and a hair more (which used to give 0.45 against 1.00 of exact), with
// ENO2, WENO3 and WENO5 at 0.1, 1/12 and 0.05 degrees. Below one cell the jet is under-resolved
// on this grid; the planning grid refines it (hj_oracle_test).
TEST(JetTarget, OneToFiveCellsOnTheSolverGrid) {
  for (SpatialScheme s : {SpatialScheme::kEno2, SpatialScheme::kWeno3, SpatialScheme::kWeno5}) {
    for (double dx : {0.1, 1.0 / 12, 0.05}) {
      for (double rc : {1.0, 1.0 + 1e-6, 1.5, 2.0, 5.0}) {
        JetCase c;
        c.scheme = s;
        c.dx_deg = dx;
        c.radius_cells = rc;
        auto [ttr, exact] = JetTtr(c);
        std::printf("%s dx %.4f r %.2f cells: ttr %.2f h exact %.2f h ratio %.4f\n",
                    SchemeName(s).c_str(), dx, rc, ttr / 3600, exact / 3600, ttr / exact);
        EXPECT_NEAR(ttr / exact, 1.0, 0.01);
      }
    }
  }
}

// Convergence on the closed form (issue 10 §4), targets of 1, 2 and 5 cells at 0.1, 0.05 and
// 0.025 deg (the radius in cells fixed, so the disk shrinks with the cell). The TTR on the axis
// depends on the solution across it, where the jet's speed falls off: a smooth minimum of the
// TTR. Measured (relative error, coarse to fine):
//   first order: +0.119 +0.049 +0.025 (r 1), +0.108 +0.039 +0.015 (r 2), +0.095 +0.035 +0.012
//     (r 5): first order or better, and always long (monotone schemes only add dissipation);
//   ENO2: below 1e-7 everywhere (its stencil choice is exact for this axis solution);
//   WENO3: -2e-4 at 0.1 deg to -1e-5 at 0.025 (order 1.9-2.4 over the two halvings);
//   WENO5: r 2 and 5 as WENO3 or better. With a one-cell target WENO5 reads the TTR short, by
//     2.3 % at 1/40 deg and 4.1 % at 1/80 deg: the reachable cone near the target is a channel a
//     few cells wide, where WENO5 undershoots (the reason WENO3 is the default, docs/numerics.md).
TEST(JetTarget, ConvergesUnderRefinementForOneTwoAndFiveCellTargets) {
  if (test::kSanitized) GTEST_SKIP() << "27 solves; numerical, run in the optimised build";
  const std::vector<double> dxs = {0.1, 0.05, 0.025};
  for (SpatialScheme s : {SpatialScheme::kFirstOrder, SpatialScheme::kEno2, SpatialScheme::kWeno3,
                          SpatialScheme::kWeno5}) {
    for (double rc : {1.0, 2.0, 5.0}) {
      if (s == SpatialScheme::kWeno5 && rc < 2) continue;  // the undershoot above
      std::vector<double> err;
      for (double dx : dxs) {
        JetCase c;
        c.scheme = s;
        c.dx_deg = dx;
        c.radius_cells = rc;
        auto [ttr, exact] = JetTtr(c);
        err.push_back(ttr / exact - 1);
        std::printf("%s r %.0f cells dx %.3f: relative error %+.2e\n", SchemeName(s).c_str(), rc,
                    dx, err.back());
      }
      const std::string what = SchemeName(s) + " r " + std::to_string(rc);
      if (s == SpatialScheme::kFirstOrder) {
        for (size_t k = 0; k < err.size(); ++k) {
          EXPECT_GT(err[k], 0) << what;
          if (k > 0) {
            EXPECT_GE(std::log2(err[k - 1] / err[k]), 0.8) << what << " halving " << k;
          }
        }
      } else if (s == SpatialScheme::kEno2) {
        for (double e : err) EXPECT_LT(std::abs(e), 1e-6) << what;
      } else {
        for (double e : err) EXPECT_LT(std::abs(e), 2e-3) << what;
        EXPECT_LT(std::abs(err.back()), 3e-5) << what;
        EXPECT_GE(std::log2(std::abs(err.front() / err.back())) / 2, 1.5) << what;
      }
    }
  }
}

// The jet enters the box across the west edge, 1 degree upstream of the start (and, in a second
// box, at the start itself): the edge closure must neither slow nor block it. Every axis node
// from the edge to the target is within 1 % of the closed form.
TEST(JetTarget, EnteringAcrossTheWestEdgeIsNotSlowed) {
  for (double lon_min : {-1.0, 0.0}) {
    const double dx = 1.0 / 12;
    const int nx = static_cast<int>(std::lround((2.5 - lon_min) / dx)) + 1;
    const int ny = static_cast<int>(std::lround(1.0 / dx)) + 1;
    auto grid = LonLatGrid::FromBounds(lon_min, 2.5, -0.5, 0.5, nx, ny);
    ASSERT_TRUE(grid.ok());
    const double horizon = 72 * 3600.0;
    const double r = 2 * dx * LonLatGrid::north_m_per_deg();
    auto jet = test::MakeJetReach(*grid, horizon, r);
    ASSERT_TRUE(jet.ok()) << jet.status();
    SolverOptions o;
    o.scheme = SpatialScheme::kWeno3;
    auto vf = SolveBackward(jet->problem, jet->flow, o);
    ASSERT_TRUE(vf.ok()) << vf.status();
    int checked = 0;
    for (int i = 0; grid->lon_deg(i) < 2.0 - 4 * dx; ++i) {
      const double lon = grid->lon_deg(i);
      auto a = QueryPoint(*vf, lon, 0.0, kT0);
      ASSERT_TRUE(a.ok());
      const double exact = (GreatCircleDistanceM(lon, 0, 2.0, 0) - r) / 1.6;
      ASSERT_TRUE(a->ttr_s.has_value()) << lon;
      EXPECT_NEAR(*a->ttr_s / exact, 1.0, 0.01) << "edge " << lon_min << ", lon " << lon;
      ++checked;
    }
    EXPECT_GT(checked, 15);
  }
}

}  // namespace
}  // namespace hh
