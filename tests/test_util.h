// Helpers shared by the solver tests: closed forms, grids and a closed-loop track integrator.
#ifndef HITCHHIKE_TESTS_TEST_UTIL_H_
#define HITCHHIKE_TESTS_TEST_UTIL_H_

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/flow/analytic.h"
#include "server/planning/geo/lonlat_grid.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/heading.h"
#include "server/planning/hj/reach_problem.h"
#include "server/planning/hj/value_function.h"

namespace hh::test {

inline constexpr double kT0 = 1704067200.0;  // 2024-01-01T00:00:00Z
// Metres per degree of a great circle on the model sphere (R = 6371 km).
inline constexpr double kMPerDeg = 6371000.0 * 3.14159265358979323846 / 180.0;

// LonLatGrid::Create, with a test failure (and an empty grid) when it refuses.
inline LonLatGrid MakeGrid(double lon0, double lat0, double dlon, double dlat, int nlon, int nlat,
                           Metric metric = Metric::kSphere) {
  absl::StatusOr<LonLatGrid> g = LonLatGrid::Create(lon0, lat0, dlon, dlat, nlon, nlat, metric);
  EXPECT_TRUE(g.ok()) << g.status();
  return g.ok() ? *g : LonLatGrid{};
}

// True in the sanitizer builds (CMake's HH_SANITIZE defines HH_SANITIZED), which run ~5-10x
// slower. Tests that are numerical statistics over many solves skip there; their code runs under
// the sanitizers in the smaller tests.
#ifdef HH_SANITIZED
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif

// Time-to-reach a disk of radius r (centre at offset d = c - x0, metres) moving at speed u in a
// constant current (vx, vy); negative when unreachable.
inline double ConstantCurrentTtr(double dx, double dy, double r, double u, double vx, double vy) {
  const double A = u * u - (vx * vx + vy * vy);
  const double B = r * u + dx * vx + dy * vy;
  const double C = dx * dx + dy * dy - r * r;
  if (C <= 0) return 0;
  const double disc = B * B + A * C;
  if (disc < 0) return -1;
  const double den = B + std::sqrt(disc);
  if (den <= 0) return -1;
  return C / den;
}

// Smallest absolute difference between two bearings, degrees.
inline double AngleDiffDeg(double a, double b) { return std::abs(std::remainder(a - b, 360.0)); }

// The Gaussian jet of hj_target_test (1.5 m/s, 20 km wide, along the equator) on `grid`, steady
// over [kT0, kT0 + horizon_s], and its reach problem to a disk of radius_m at (2 E, 0 N) with
// u_max 0.1 m/s (closed form on the axis: ride it at 1.6 m/s).
struct JetReach {
  FlowField flow;
  HjProblem problem;
};
inline absl::StatusOr<JetReach> MakeJetReach(const LonLatGrid& grid, double horizon_s,
                                             double radius_m) {
  auto flow = SampleFlow(GaussianJetFlow(0, 1.5, 20e3), grid, {kT0, kT0 + horizon_s});
  if (!flow.ok()) return flow.status();
  auto p = MakeReachProblem(*flow, TargetDisk{2.0, 0.0, radius_m}, 0.1, kT0, horizon_s);
  if (!p.ok()) return p.status();
  return JetReach{*std::move(flow), *std::move(p)};
}

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_TEST_UTIL_H_
