// Multi-time reachability against closed forms: still water, constant currents (weak and
// strong), the equatorial reference case, refinement order and the sphere metric.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <vector>

#include "server/planning/flow/analytic.h"
#include "server/planning/hj/heading.h"
#include "server/planning/hj/reach_problem.h"
#include "server/planning/hj/solver.h"
#include "tests/test_util.h"

namespace hh {
namespace {

using test::ConstantCurrentTtr;
using test::kT0;

constexpr double kL = 111e3;  // the reference length scale, m

struct ErrorStats {
  double max_abs_s = 0;
  double mean_abs_s = 0;
  int count = 0;
};

struct Case {
  double lon_min = -1, lon_max = 1, lat_min = -1, lat_max = 1;
  int n = 101;
  Metric metric = Metric::kPlanar;
  double u_max = 1.0, radius_deg = 0.1, vx = 0.5, vy = 0.0;
  double horizon_s = 48 * 3600.0;
  SpatialScheme scheme = SpatialScheme::kWeno5;
  TimeScheme rk = TimeScheme::kRk3;
};

ValueFunction Solve(const Case& c, int threads = 1) {
  auto grid =
      LonLatGrid::FromBounds(c.lon_min, c.lon_max, c.lat_min, c.lat_max, c.n, c.n, c.metric);
  EXPECT_TRUE(grid.ok());
  auto flow = SampleFlow(UniformFlow(c.vx, c.vy), *grid, {kT0, kT0 + c.horizon_s});
  EXPECT_TRUE(flow.ok());
  const double lon_c = 0.5 * (c.lon_min + c.lon_max), lat_c = 0.5 * (c.lat_min + c.lat_max);
  TargetDisk target{lon_c, lat_c, c.radius_deg * LonLatGrid::north_m_per_deg()};
  auto problem = MakeReachProblem(*flow, target, c.u_max, kT0, c.horizon_s);
  EXPECT_TRUE(problem.ok()) << problem.status();
  SolverOptions opt;
  opt.scheme = c.scheme;
  opt.time_scheme = c.rk;
  opt.threads = threads;
  auto vf = SolveBackward(*problem, *flow, opt);
  EXPECT_TRUE(vf.ok()) << vf.status();
  return *std::move(vf);
}

// Planar comparison: offsets in metres with cos(lat) = 1.
// `edge`: skip nodes this close (in cells) to the domain edge. `gap`: skip nodes this close to
// one that the closed form calls unreachable within the horizon; in a strong current J jumps
// there (a vessel that just misses the disk drifts far away by T), and the scheme smears the
// jump over a few cells.
ErrorStats CompareWithClosedForm(const Case& c, const ValueFunction& vf, int edge = 0,
                                 int gap = 0) {
  ErrorStats e;
  const LonLatGrid& g = vf.grid();
  const double m = LonLatGrid::north_m_per_deg();
  const double lon_c = 0.5 * (c.lon_min + c.lon_max), lat_c = 0.5 * (c.lat_min + c.lat_max);
  const float* s0 = vf.slice(0);
  auto exact_at = [&](int i, int j) {
    return ConstantCurrentTtr((lon_c - g.lon_deg(i)) * m, (lat_c - g.lat_deg(j)) * m,
                              c.radius_deg * m, c.u_max, c.vx, c.vy);
  };
  auto near_unreachable = [&](int i, int j) {
    for (int b = std::max(0, j - gap); b <= std::min(g.nlat - 1, j + gap); ++b) {
      for (int a = std::max(0, i - gap); a <= std::min(g.nlon - 1, i + gap); ++a) {
        const double e = exact_at(a, b);
        if (e < 0 || e > c.horizon_s) return true;
      }
    }
    return false;
  };
  for (int j = edge; j < g.nlat - edge; ++j) {
    for (int i = edge; i < g.nlon - edge; ++i) {
      const double dx = (lon_c - g.lon_deg(i)) * m, dy = (lat_c - g.lat_deg(j)) * m;
      const double exact = ConstantCurrentTtr(dx, dy, c.radius_deg * m, c.u_max, c.vx, c.vy);
      if (!(exact > 0 && exact < 0.8 * c.horizon_s)) continue;
      if (gap > 0 && near_unreachable(i, j)) continue;
      const double ttr = vf.t_end() + s0[g.index(i, j)] - vf.t_start();
      const double err = std::abs(ttr - exact);
      e.max_abs_s = std::max(e.max_abs_s, err);
      e.mean_abs_s += err;
      ++e.count;
    }
  }
  if (e.count > 0) e.mean_abs_s /= e.count;
  return e;
}

// The bounds are the peer toolbox's accuracy on this case (hj_reachability, WENO5/RK3 on the same
// grid: max 4.1e-4, mean 6.6e-5 L/u; docs/numerics.md "Accuracy"), rounded up, not this solver's
// output: today it reads max 1.8e-4 and mean 2.7e-6.
TEST(ReferenceCase, Weno5Rk3MeetsPeerAccuracy) {
  Case c;
  const ErrorStats e = CompareWithClosedForm(c, Solve(c));
  ASSERT_GT(e.count, 1000);
  RecordProperty("max_err_over_L", e.max_abs_s / (kL / c.u_max));
  RecordProperty("mean_err_over_L", e.mean_abs_s / (kL / c.u_max));
  std::printf("weno5/rk3: max %.3g L/u, mean %.3g L/u over %d nodes\n", e.max_abs_s / kL,
              e.mean_abs_s / kL, e.count);
  EXPECT_LE(e.max_abs_s, 5e-4 * kL / c.u_max);
  EXPECT_LE(e.mean_abs_s, 1e-4 * kL / c.u_max);
}

TEST(ReferenceCase, Weno3Rk3) {
  Case c;
  c.scheme = SpatialScheme::kWeno3;
  const ErrorStats e = CompareWithClosedForm(c, Solve(c));
  std::printf("weno3/rk3: max %.3g L/u, mean %.3g L/u\n", e.max_abs_s / kL, e.mean_abs_s / kL);
  EXPECT_LE(e.max_abs_s, 3e-3 * kL / c.u_max);
}

TEST(ReferenceCase, FirstOrder) {
  Case c;
  c.scheme = SpatialScheme::kFirstOrder;
  c.rk = TimeScheme::kRk3;
  const ErrorStats e = CompareWithClosedForm(c, Solve(c));
  std::printf("first/rk3: max %.3g L/u, mean %.3g L/u\n", e.max_abs_s / kL, e.mean_abs_s / kL);
  EXPECT_LE(e.mean_abs_s, 3e-2 * kL / c.u_max);
}

TEST(ReferenceCase, Eno2Rk2) {
  Case c;
  c.scheme = SpatialScheme::kEno2;
  c.rk = TimeScheme::kRk2;
  const ErrorStats e = CompareWithClosedForm(c, Solve(c));
  std::printf("eno2/rk2: max %.3g L/u, mean %.3g L/u\n", e.max_abs_s / kL, e.mean_abs_s / kL);
  EXPECT_LE(e.mean_abs_s, 3e-3 * kL / c.u_max);
}

// Errors shrink at the order theory gives as the grid is refined (51, 101, 201 nodes). The TTR
// of a disk in a uniform current is smooth except for a kink along the cone from the disk, so a
// scheme of order p has an error O(h^p) away from the kink and O(h) in a band O(h) wide around it:
// the mean error converges at min(p, 2) or better once asymptotic, where p is the lower of the
// spatial and time orders. Asserted on the finer pair with 0.5 of pre-asymptotic slack. Measured
// 2026-12-17 (mean error order 51->101, 101->201): first/RK1 0.76, 0.92; ENO2/RK2 1.44, 1.67;
// WENO3/RK3 2.00, 2.39; WENO5/RK3 2.98, 3.14. The orders rise towards their limits as the grid
// is refined, which is asserted too.
TEST(ReferenceCase, RefinementOrder) {
  if (test::kSanitized) GTEST_SKIP() << "201 x 201 solves; the schemes run under ASan above";
  struct Expect {
    SpatialScheme s;
    TimeScheme rk;
    double p;  // min(spatial order, time order)
  };
  for (const Expect& x : {Expect{SpatialScheme::kFirstOrder, TimeScheme::kRk1, 1},
                          Expect{SpatialScheme::kEno2, TimeScheme::kRk2, 2},
                          Expect{SpatialScheme::kWeno3, TimeScheme::kRk3, 3},
                          Expect{SpatialScheme::kWeno5, TimeScheme::kRk3, 3}}) {
    std::vector<double> mean;
    for (int n : {51, 101, 201}) {
      Case c;
      c.scheme = x.s;
      c.rk = x.rk;
      c.n = n;
      mean.push_back(CompareWithClosedForm(c, Solve(c)).mean_abs_s);
    }
    const double coarse = std::log2(mean[0] / mean[1]), fine = std::log2(mean[1] / mean[2]);
    std::printf("%s: mean %.3g -> %.3g -> %.3g s, order %.2f then %.2f\n", SchemeName(x.s).c_str(),
                mean[0], mean[1], mean[2], coarse, fine);
    EXPECT_GE(fine, std::min(x.p, 2.0) - 0.5) << SchemeName(x.s);
    EXPECT_GE(fine, coarse - 0.1) << SchemeName(x.s);
  }
}

TEST(ClosedForm, StillWaterIsDistanceOverSpeed) {
  Case c;
  c.vx = 0;
  c.u_max = 0.5;
  c.horizon_s = 96 * 3600.0;
  const ErrorStats e = CompareWithClosedForm(c, Solve(c));
  std::printf("still water: max %.3g s, mean %.3g s\n", e.max_abs_s, e.mean_abs_s);
  EXPECT_LE(e.max_abs_s, 5e-4 * kL / c.u_max);
  EXPECT_LE(e.mean_abs_s, 1e-4 * kL / c.u_max);
}

TEST(ClosedForm, WeakAndStrongConstantCurrent) {
  for (double v : {0.6, 1.5}) {  // |v| < u and |v| > u
    Case c;
    c.vx = v * std::cos(0.3);
    c.vy = v * std::sin(0.3);
    c.horizon_s = 36 * 3600.0;
    const ValueFunction vf = Solve(c);
    // Edges use extrapolation, not an exact inflow condition: keep 5 nodes away from them, and
    // away from the singular edge of the reachable cone.
    const ErrorStats e = CompareWithClosedForm(c, vf, 5, v > 1.0 ? 8 : 0);
    std::printf("current %.1f: max %.3g L/u mean %.3g L/u over %d\n", v, e.max_abs_s / kL,
                e.mean_abs_s / kL, e.count);
    ASSERT_GT(e.count, 100);
    EXPECT_LE(e.max_abs_s, (v > 1.0 ? 5e-3 : 1.5e-3) * kL / c.u_max);
    EXPECT_LE(e.mean_abs_s, (v > 1.0 ? 3e-4 : 2e-4) * kL / c.u_max);
    // Unreachable by the closed form (at least 4 cells from any node it can reach within 1.1 T)
    // => J > 0 and the query says so.
    const LonLatGrid& g = vf.grid();
    const double m = LonLatGrid::north_m_per_deg();
    auto exact_at = [&](int i, int j) {
      return ConstantCurrentTtr(-g.lon_deg(i) * m, -g.lat_deg(j) * m, 0.1 * m, c.u_max, c.vx, c.vy);
    };
    int unreachable = 0, agree = 0;
    for (int j = 0; j < g.nlat; j += 3) {
      for (int i = 0; i < g.nlon; i += 3) {
        bool clear = true;
        for (int b = std::max(0, j - 4); b <= std::min(g.nlat - 1, j + 4) && clear; ++b) {
          for (int a = std::max(0, i - 4); a <= std::min(g.nlon - 1, i + 4) && clear; ++a) {
            const double e = exact_at(a, b);
            clear = e < 0 || e > 1.1 * c.horizon_s;
          }
        }
        if (!clear) continue;
        ++unreachable;
        auto a = QueryPoint(vf, g.lon_deg(i), g.lat_deg(j), vf.t_start());
        ASSERT_TRUE(a.ok());
        agree += !a->reachable;
      }
    }
    if (v > 1.0) {
      EXPECT_GT(unreachable, 10);
    }
    EXPECT_EQ(agree, unreachable);
  }
}

// On the sphere, one degree of longitude at 60 N is 55.6 km; the solver must see that.
TEST(SphereMetric, SixtyNorthOneDegreeEastIs55km) {
  auto grid = LonLatGrid::FromBounds(-1.5, 1.5, 59.0, 61.0, 151, 101);
  ASSERT_TRUE(grid.ok());
  auto flow = SampleFlow(ZeroFlow(), *grid, {kT0});
  ASSERT_TRUE(flow.ok());
  const double r = 5000, u = 1.0, horizon_s = 18 * 3600.0;
  TargetDisk target{1.0, 60.0, r};
  auto problem = MakeReachProblem(*flow, target, u, kT0, horizon_s);
  ASSERT_TRUE(problem.ok()) << problem.status();
  auto vf = SolveBackward(*problem, *flow, SolverOptions{});
  ASSERT_TRUE(vf.ok());
  auto a = QueryPoint(*vf, 0.0, 60.0, kT0);
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(a->ttr_s.has_value());
  const double exact = (GreatCircleDistanceM(0, 60, 1, 60) - r) / u;
  EXPECT_NEAR(GreatCircleDistanceM(0, 60, 1, 60), 55.6e3, 0.1e3);
  EXPECT_NEAR(*a->ttr_s, exact, 0.01 * exact);
  // Every direction: targets around the start at 8 bearings, TTR = (great-circle - r)/u.
  for (int b = 0; b < 360; b += 45) {
    double lon1, lat1;
    DestinationPoint(0.0, 60.0, b, 45e3, &lon1, &lat1);
    TargetDisk t2{lon1, lat1, r};
    auto p2 = MakeReachProblem(*flow, t2, u, kT0, horizon_s);
    ASSERT_TRUE(p2.ok());
    auto v2 = SolveBackward(*p2, *flow, SolverOptions{});
    ASSERT_TRUE(v2.ok());
    auto a2 = QueryPoint(*v2, 0.0, 60.0, kT0);
    ASSERT_TRUE(a2.ok() && a2->ttr_s.has_value());
    const double ex2 = (GreatCircleDistanceM(0, 60, lon1, lat1) - r) / u;
    EXPECT_NEAR(*a2->ttr_s, ex2, 0.005 * ex2) << "bearing " << b;
    ASSERT_TRUE(a2->heading_deg.has_value());
    const double dh = std::remainder(*a2->heading_deg - InitialBearingDeg(0, 60, lon1, lat1), 360);
    EXPECT_LE(std::abs(dh), 1.0) << "bearing " << b;
  }
}

TEST(Threads, BitIdenticalForOneAndFourThreads) {
  Case c;
  c.n = 61;
  c.scheme = SpatialScheme::kWeno5;
  const ValueFunction a = Solve(c, 1), b = Solve(c, 4);
  ASSERT_EQ(a.values().size(), b.values().size());
  EXPECT_EQ(0, std::memcmp(a.values().data(), b.values().data(), a.values().size() * 4));
}

}  // namespace
}  // namespace hh

namespace hh {
namespace {

using test::kT0;

TEST(SolverGuards, BadOptionsAndRunawaySolvesAreErrors) {
  auto grid = LonLatGrid::FromBounds(-0.5, 0.5, -0.5, 0.5, 21, 21);
  ASSERT_TRUE(grid.ok());
  auto flow = SampleFlow(ZeroFlow(), *grid, {kT0});
  ASSERT_TRUE(flow.ok());
  auto p = MakeReachProblem(*flow, TargetDisk{0, 0, 10e3}, 1.0, kT0, 3600 * 10.0);
  ASSERT_TRUE(p.ok());
  SolverOptions o;
  o.cfl = 1.5;
  EXPECT_EQ(SolveBackward(*p, *flow, o).status().code(), absl::StatusCode::kInvalidArgument);
  o = SolverOptions{};
  o.max_steps = 3;
  EXPECT_EQ(SolveBackward(*p, *flow, o).status().code(), absl::StatusCode::kResourceExhausted);
  o = SolverOptions{};
  o.max_output_bytes = 1000;
  EXPECT_EQ(SolveBackward(*p, *flow, o).status().code(), absl::StatusCode::kResourceExhausted);
  std::atomic<bool> cancel{true};
  o = SolverOptions{};
  o.cancel = &cancel;
  EXPECT_EQ(SolveBackward(*p, *flow, o).status().code(), absl::StatusCode::kCancelled);
  HjProblem bad = *p;
  bad.obstacle.pop_back();
  EXPECT_EQ(SolveBackward(bad, *flow, SolverOptions{}).status().code(),
            absl::StatusCode::kInvalidArgument);
  // The problem builder rejects what a user can get wrong.
  EXPECT_FALSE(MakeReachProblem(*flow, TargetDisk{0, 0, -1}, 1.0, kT0, 3600).ok());
  EXPECT_FALSE(MakeReachProblem(*flow, TargetDisk{0, 0, 1e4}, -1.0, kT0, 3600).ok());
  EXPECT_FALSE(MakeReachProblem(*flow, TargetDisk{5, 0, 1e4}, 1.0, kT0, 3600).ok());
  EXPECT_FALSE(MakeReachProblem(*flow, TargetDisk{0, 0, 1e4}, 1.0, kT0, 0).ok());
  // A disk smaller than a cell, between nodes, is a valid target (the band decides around it).
  EXPECT_TRUE(MakeReachProblem(*flow, TargetDisk{0.025, 0.025, 10}, 1.0, kT0, 3600).ok());
}

}  // namespace
}  // namespace hh
