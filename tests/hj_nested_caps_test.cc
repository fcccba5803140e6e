// The TTR cap (HjProblem::ttr_cap_s) and SolveReach's nested capped solves: a short TTR must not
// depend on how long the horizon is (docs/numerics.md, "TTR across jumps").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "server/planning/flow/analytic.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/heading.h"
#include "server/planning/hj/mission_solve.h"
#include "server/planning/hj/reach_problem.h"
#include "server/planning/hj/solver.h"
#include "server/sim/eval/metrics.h"
#include "tests/test_util.h"

namespace hh {
namespace {

using test::kT0;

// On the Gaussian jet (closed form: ride the axis at 1.6 m/s), a cap of 12 h over a 72 h solve:
// axis nodes whose exact TTR is below 0.6 x the cap (where SolveReach trusts a capped solve) keep
// the uncapped answer, nodes beyond 14 h read the cap exactly (the capped value is
// min(TTR, cap)). Between 0.6 and 0.8 x the cap the smear of the cap's own jump reaches 2 %.
TEST(TtrCap, KeepsTtrBelowTheCapAndPinsTheRestToIt) {
  const double dx = 1.0 / 12, horizon = 72 * 3600.0, cap = 12 * 3600.0;
  auto grid = LonLatGrid::FromBounds(-0.5, 2.5, -0.5, 0.5, 37, 13);
  ASSERT_TRUE(grid.ok());
  const double r = 2 * dx * LonLatGrid::north_m_per_deg();
  auto jet = test::MakeJetReach(*grid, horizon, r);
  ASSERT_TRUE(jet.ok()) << jet.status();
  SolverOptions o;
  o.scheme = SpatialScheme::kWeno3;
  auto free = SolveBackward(jet->problem, jet->flow, o);
  ASSERT_TRUE(free.ok()) << free.status();
  jet->problem.ttr_cap_s = cap;
  auto capped = SolveBackward(jet->problem, jet->flow, o);
  ASSERT_TRUE(capped.ok()) << capped.status();
  int below = 0, beyond = 0;
  for (int i = 0; i < grid->nlon; ++i) {
    const double lon = grid->lon_deg(i);
    if (lon > 2.0 - 3 * dx) break;
    const double exact = (GreatCircleDistanceM(lon, 0, 2.0, 0) - r) / 1.6;
    auto a = QueryPoint(*free, lon, 0.0, kT0);
    auto b = QueryPoint(*capped, lon, 0.0, kT0);
    ASSERT_TRUE(a.ok() && b.ok());
    ASSERT_TRUE(a->ttr_s.has_value() && b->ttr_s.has_value()) << lon;
    if (exact < 0.6 * cap) {
      EXPECT_NEAR(*b->ttr_s / *a->ttr_s, 1.0, 0.01) << lon;
      ++below;
    } else if (exact > 14 * 3600) {
      EXPECT_NEAR(*b->ttr_s, cap, 1.0) << lon;
      ++beyond;
    }
  }
  EXPECT_GE(below, 4);
  EXPECT_GE(beyond, 5);
}

// A steady 1.5 m/s double gyre at 0.05 degrees, u_max 0.1 m/s, a 0.1-degree target: TTR jumps
// across the separatrices. Solved over 40 h and over 150 h, the nodes that the 40 h solve reaches
// in under 30 h must read the same TTR. Without the nested caps the 150 h solve read a median of
// 1.14x and a p90 of 2.4x the 40 h one; with them 1.00 and 1.16.
// The capped solve skips nodes whose whole stencil sits at the cap (their dJ/ds is exactly 0).
// That skip is off when the problem has a running cost, so a running cost of zeros gives the
// same problem computed everywhere: the values must be bit-identical, with an obstacle block
// across the jet's edge, for every scheme. Most nodes must be at the cap at the start (or
// nothing was skipped and the comparison tests nothing).
TEST(TtrCap, SkippingNodesAtTheCapChangesNoBit) {
  const double dx = 1.0 / 12, horizon = 72 * 3600.0, cap = 12 * 3600.0;
  auto grid = LonLatGrid::FromBounds(-2.0, 2.5, -1.0, 1.0, 55, 25);
  ASSERT_TRUE(grid.ok());
  auto jet = test::MakeJetReach(*grid, horizon, 2 * dx * LonLatGrid::north_m_per_deg());
  ASSERT_TRUE(jet.ok()) << jet.status();
  for (int j = 14; j < 18; ++j) {
    for (int i = 30; i < 34; ++i) jet->problem.obstacle[grid->index(i, j)] = 1;
  }
  jet->problem.ttr_cap_s = cap;
  for (SpatialScheme s :
       {SpatialScheme::kFirstOrder, SpatialScheme::kWeno3, SpatialScheme::kWeno5}) {
    SolverOptions o;
    o.scheme = s;
    HjProblem skipped = jet->problem, everywhere = jet->problem;
    everywhere.running_cost.assign(grid->size(), 0.0);
    auto a = SolveBackward(skipped, jet->flow, o);
    auto b = SolveBackward(everywhere, jet->flow, o);
    ASSERT_TRUE(a.ok() && b.ok());
    ASSERT_EQ(a->values().size(), b->values().size());
    size_t differ = 0, at_cap = 0;
    for (size_t q = 0; q < a->values().size(); ++q) {
      const float x = a->values()[q], y = b->values()[q];
      if (!(x == y || (std::isnan(x) && std::isnan(y)))) ++differ;
    }
    for (int c = 0; c < static_cast<int>(grid->size()); ++c) {
      const double ttr = a->t_end() + a->slice(0)[c] - a->t_start();
      if (!a->IsObstacleNode(c % grid->nlon, c / grid->nlon) && std::abs(ttr - cap) < 1) ++at_cap;
    }
    EXPECT_EQ(differ, 0u) << SchemeName(s);
    EXPECT_GT(at_cap, grid->size() / 2) << SchemeName(s);
  }
}

TEST(NestedCaps, ShortTtrDoesNotDependOnTheHorizon) {
  auto grid = LonLatGrid::FromBounds(-4, 4, -2, 2, 161, 81);
  ASSERT_TRUE(grid.ok());
  const double h_long = 150 * 3600.0;
  auto flow = SampleFlow(DoubleGyreFlow(-4, 4, -2, 2, 1.5, 0, 24 * 3600.0, kT0), *grid,
                         {kT0, kT0 + h_long});
  ASSERT_TRUE(flow.ok());
  const TargetDisk tg{0.5, 0.3, 0.1 * kDegToRad * kEarthRadiusM};
  SolverOptions o;
  o.scheme = SpatialScheme::kWeno3;
  PlanningGridOptions box;
  box.operating_area = LonLatBox{-4, 4, -2, 2};
  auto short_vf = SolveReach(*flow, tg, 0.1, kT0, 40 * 3600.0, o, box);
  ASSERT_TRUE(short_vf.ok()) << short_vf.status();
  auto long_vf = SolveReach(*flow, tg, 0.1, kT0, h_long, o, box);
  ASSERT_TRUE(long_vf.ok()) << long_vf.status();
  std::vector<double> ratios;
  for (int j = 0; j < grid->nlat; ++j) {
    for (int i = 0; i < grid->nlon; ++i) {
      const double lon = grid->lon_deg(i), lat = grid->lat_deg(j);
      auto a = QueryPoint(*short_vf, lon, lat, kT0);
      if (!a.ok() || !a->ttr_s || *a->ttr_s < 3600 || *a->ttr_s > 30 * 3600) continue;
      auto b = QueryPoint(*long_vf, lon, lat, kT0);
      ASSERT_TRUE(b.ok());
      ratios.push_back(b->ttr_s ? *b->ttr_s / *a->ttr_s : 99.0);
    }
  }
  ASSERT_GE(ratios.size(), 100u);
  EXPECT_NEAR(eval::Quantile(ratios, 0.5), 1.0, 0.02);
  EXPECT_LE(eval::Quantile(ratios, 0.9), 1.25);
}

}  // namespace
}  // namespace hh
