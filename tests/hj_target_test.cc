// Small targets in strong currents: the target band against the closed form of a Gaussian jet
// (1.5 m/s, 20 km wide, u_max 0.1 m/s, target 2 degrees downstream: ride the axis at 1.6 m/s).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "server/flow/analytic.h"
#include "server/geo/sphere.h"
#include "server/hj/heading.h"
#include "server/hj/reach_problem.h"
#include "server/hj/solver.h"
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
  SpatialScheme scheme = SpatialScheme::kWeno3;
};

// TTR from (0, 0) on the jet axis, and the closed form: riding the axis at peak + u_max.
std::pair<double, double> JetTtr(const JetCase& c) {
  const int nx = static_cast<int>(std::lround((c.lon_max - c.lon_min) / c.dx_deg)) + 1;
  const int ny = static_cast<int>(std::lround(1.0 / c.dx_deg)) + 1;
  auto grid = LonLatGrid::FromBounds(c.lon_min, c.lon_max, -0.5, 0.5, nx, ny);
  EXPECT_TRUE(grid.ok());
  const double horizon = 72 * 3600.0;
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
