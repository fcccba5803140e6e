// Optimal headings from the value gradient: still water points at the target on the sphere, a
// uniform cross-current makes the vessel crab so that u + v points at the target, and thrust is
// zero (with a reason) inside the target and where the gradient vanishes.
#include <gtest/gtest.h>

#include <cmath>

#include "server/planning/flow/analytic.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/heading.h"
#include "server/planning/hj/reach_problem.h"
#include "server/planning/hj/solver.h"
#include "tests/test_util.h"

namespace hh {
namespace {

using test::kT0;

ValueFunction SolveUniform(const LonLatGrid& g, double vx, double vy, TargetDisk target,
                           double u_max, double horizon_s) {
  auto flow = SampleFlow(UniformFlow(vx, vy), g, {kT0, kT0 + horizon_s});
  EXPECT_TRUE(flow.ok());
  auto p = MakeReachProblem(*flow, target, u_max, kT0, horizon_s);
  EXPECT_TRUE(p.ok()) << p.status();
  auto vf = SolveBackward(*p, *flow, SolverOptions{});
  EXPECT_TRUE(vf.ok());
  return *std::move(vf);
}

using test::AngleDiffDeg;

TEST(Heading, StillWaterPointsAtTargetOnTheSphere) {
  auto g = LonLatGrid::FromBounds(-1.5, 1.5, 44.0, 46.0, 151, 101);
  ASSERT_TRUE(g.ok());
  const TargetDisk target{0.2, 45.1, 8e3};
  const ValueFunction vf = SolveUniform(*g, 0, 0, target, 1.0, 30 * 3600.0);
  int checked = 0;
  for (double lon = -1.3; lon <= 1.3; lon += 0.2) {
    for (double lat = 44.2; lat <= 45.8; lat += 0.2) {
      const double d = GreatCircleDistanceM(lon, lat, target.lon_deg, target.lat_deg);
      if (d < 25e3) continue;  // a few cells from the target disk
      auto a = QueryPoint(vf, lon, lat, kT0);
      ASSERT_TRUE(a.ok());
      ASSERT_TRUE(a->heading_deg.has_value()) << lon << "," << lat;
      EXPECT_EQ(a->thrust_fraction, 1.0);
      const double want = InitialBearingDeg(lon, lat, target.lon_deg, target.lat_deg);
      EXPECT_LE(AngleDiffDeg(*a->heading_deg, want), 1.0) << lon << "," << lat;
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

// For a disk target the optimal ground track aims at the point where the drifting vessel first
// touches the disk: thrust is parallel to d - v*T (d = centre - start, T the closed-form TTR), so
// u + v points at the centre only as r/(u*T) -> 0. Both are checked.
TEST(Heading, CrossCurrentCrabsSoThatGroundTrackPointsAtTarget) {
  // Planar metric near the equator: the closed form is a straight ground track.
  auto g = LonLatGrid::FromBounds(-1, 1, -1, 1, 101, 101, Metric::kPlanar);
  ASSERT_TRUE(g.ok());
  const double u = 1.0, vx = 0.0, vy = 0.5, m = LonLatGrid::north_m_per_deg();
  const TargetDisk target{0.6, 0.0, 0.1 * m};
  const ValueFunction vf = SolveUniform(*g, vx, vy, target, u, 72 * 3600.0);
  int checked = 0;
  for (double lon = -0.8; lon <= 0.2; lon += 0.1) {
    for (double lat = -0.6; lat <= 0.6; lat += 0.1) {
      auto a = QueryPoint(vf, lon, lat, kT0);
      ASSERT_TRUE(a.ok());
      ASSERT_TRUE(a->reachable);
      ASSERT_TRUE(a->heading_deg.has_value());
      const double dx = (target.lon_deg - lon) * m, dy = (target.lat_deg - lat) * m;
      const double T = test::ConstantCurrentTtr(dx, dy, target.radius_m, u, vx, vy);
      const double want_heading =
          NormalizeBearingDeg(std::atan2(dx - vx * T, dy - vy * T) * kRadToDeg);
      EXPECT_LE(AngleDiffDeg(*a->heading_deg, want_heading), 1.0) << lon << "," << lat;
      // Ground track u + v versus the bearing to the centre: within the disk's angular offset.
      const double h = *a->heading_deg * kDegToRad;
      const double track =
          NormalizeBearingDeg(std::atan2(u * std::sin(h) + vx, u * std::cos(h) + vy) * kRadToDeg);
      const double to_centre = NormalizeBearingDeg(std::atan2(dx, dy) * kRadToDeg);
      const double disk_offset_deg = std::asin(target.radius_m / std::hypot(dx, dy)) * kRadToDeg;
      EXPECT_LE(AngleDiffDeg(track, to_centre), disk_offset_deg + 1.0) << lon << "," << lat;
      // The heading itself is a crab angle into the current, not the bearing to the target.
      EXPECT_GT(AngleDiffDeg(*a->heading_deg, to_centre), 10.0);
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(Heading, ZeroThrustInsideTargetAndOnFlatValue) {
  auto g = LonLatGrid::FromBounds(-1, 1, -1, 1, 61, 61);
  ASSERT_TRUE(g.ok());
  const TargetDisk target{0, 0, 20e3};
  const ValueFunction vf = SolveUniform(*g, 0.2, 0, target, 1.0, 10 * 3600.0);
  auto in = QueryPoint(vf, 0.05, 0.05, kT0);
  ASSERT_TRUE(in.ok());
  EXPECT_TRUE(in->in_target);
  EXPECT_EQ(in->thrust_fraction, 0.0);
  EXPECT_FALSE(in->heading_deg.has_value());
  EXPECT_EQ(*in->ttr_s, 0.0);
  EXPECT_FALSE(in->note.empty());

  // A running-cost problem with l = 0 and zero terminal value has J = 0 everywhere.
  auto flow = SampleFlow(ZeroFlow(), *g, {kT0});
  HjProblem p;
  p.kind = "running-cost";
  p.objective = Objective::kMaximize;
  p.u_max_mps = 1.0;
  p.t_start_unix_s = kT0;
  p.t_end_unix_s = kT0 + 3600;
  p.terminal_value.assign(g->size(), 0.0);
  p.obstacle.assign(g->size(), 0);
  auto flat = SolveBackward(p, *flow, SolverOptions{});
  ASSERT_TRUE(flat.ok());
  auto a = QueryPoint(*flat, 0.3, 0.2, kT0);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->thrust_fraction, 0.0);
  EXPECT_FALSE(a->heading_deg.has_value());
  EXPECT_NE(a->note.find("numerically zero"), std::string::npos);
}

}  // namespace
}  // namespace hh
