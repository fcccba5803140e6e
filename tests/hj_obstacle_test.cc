// Obstacles: the value is infinite inside, never leaks into water, and a closed-loop track goes
// around a disk obstacle on the straight path without entering it, in about the shortest time.
#include <gtest/gtest.h>

#include <cmath>

#include "server/planning/flow/analytic.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/heading.h"
#include "server/planning/hj/reach_problem.h"
#include "server/planning/hj/solver.h"
#include "server/sim/closed_loop.h"
#include "tests/test_util.h"

namespace hh {
namespace {

using test::kT0;

struct DiskWorld {
  LonLatGrid grid;
  FlowField flow;
  double ob_lon = 0, ob_lat = 0, ob_radius_m = 0;
  bool InObstacle(double lon, double lat) const {
    return GreatCircleDistanceM(lon, lat, ob_lon, ob_lat) <= ob_radius_m;
  }
};

DiskWorld MakeWorld(const AnalyticFlow& truth, double horizon_s) {
  auto g = LonLatGrid::FromBounds(-1, 1, -1, 1, 101, 101);
  EXPECT_TRUE(g.ok());
  auto f = SampleFlow(truth, *g, {kT0, kT0 + horizon_s});
  EXPECT_TRUE(f.ok());
  DiskWorld w{*g, *std::move(f), 0.0, 0.0, 0.25 * LonLatGrid::north_m_per_deg()};
  // Conservative rasterisation, as for real coastlines: a node is an obstacle if its cell (half a
  // diagonal around it) touches the disk, so the grid obstacle covers the true one.
  const double half_diag_m = 0.5 * std::sqrt(2.0) * g->dlat_deg * LonLatGrid::north_m_per_deg();
  std::vector<uint8_t> mask(g->size(), 0);
  for (int j = 0; j < g->nlat; ++j) {
    for (int i = 0; i < g->nlon; ++i) {
      mask[g->index(i, j)] = GreatCircleDistanceM(g->lon_deg(i), g->lat_deg(j), w.ob_lon,
                                                  w.ob_lat) <= w.ob_radius_m + half_diag_m;
    }
  }
  EXPECT_TRUE(w.flow.AddObstacles(mask).ok());
  return w;
}

TEST(Obstacle, ValueIsInfiniteInsideAndFiniteOutside) {
  const DiskWorld w = MakeWorld(ZeroFlow(), 48 * 3600.0);
  const TargetDisk target{0.7, 0.0, 0.1 * LonLatGrid::north_m_per_deg()};
  auto p = MakeReachProblem(w.flow, target, 1.0, kT0, 48 * 3600.0);
  ASSERT_TRUE(p.ok());
  auto vf = SolveBackward(*p, w.flow, SolverOptions{});
  ASSERT_TRUE(vf.ok());
  for (int k = 0; k < vf->num_slices(); k += 12) {
    for (size_t c = 0; c < w.grid.size(); ++c) {
      const float v = vf->slice(k)[c];
      if (w.flow.land_mask()[c]) {
        EXPECT_TRUE(std::isinf(v) && v > 0);
      } else {
        ASSERT_TRUE(std::isfinite(v)) << "node " << c << " slice " << k;
      }
    }
  }
  auto a = QueryPoint(*vf, 0.0, 0.05, kT0);
  ASSERT_TRUE(a.ok());
  EXPECT_TRUE(a->obstacle);
  EXPECT_FALSE(a->ttr_s.has_value());
  EXPECT_EQ(a->thrust_fraction, 0.0);
}

// Shortest path around a disk of radius R between two points at distance D from its centre on
// opposite sides: two tangents and an arc.
double AroundDiskM(double D, double R) {
  const double tangent = std::sqrt(D * D - R * R);
  const double arc = R * (kPi - 2 * std::acos(R / D));
  return 2 * tangent + arc;
}

TEST(Obstacle, ClosedLoopGoesAroundWithoutEntering) {
  for (double cross_mps : {0.0, 0.3}) {
    const AnalyticFlow truth = UniformFlow(0.0, cross_mps);
    const double horizon_s = 60 * 3600.0;
    const DiskWorld w = MakeWorld(truth, horizon_s);
    const double m = LonLatGrid::north_m_per_deg();
    const TargetDisk target{0.7, 0.0, 0.05 * m};
    auto p = MakeReachProblem(w.flow, target, 1.0, kT0, horizon_s);
    ASSERT_TRUE(p.ok());
    auto vf = SolveBackward(*p, w.flow, SolverOptions{});
    ASSERT_TRUE(vf.ok());
    const Track track = SimulateClosedLoop(
        *vf, truth.at, [&](double lon, double lat) { return w.InObstacle(lon, lat); }, -0.7, 0.0,
        kT0, kT0 + horizon_s, 600.0);
    ASSERT_EQ(track.status, sim::Status::kSuccess) << "cross " << cross_mps;
    double min_clearance_m = 1e30;
    for (const TrackPoint& q : track.points) {
      min_clearance_m = std::min(min_clearance_m,
                                 GreatCircleDistanceM(q.lon_deg, q.lat_deg, 0, 0) - w.ob_radius_m);
    }
    EXPECT_GT(min_clearance_m, 0.0) << "cross " << cross_mps;
    const double elapsed = track.points.back().t_unix_s - kT0;
    auto a = QueryPoint(*vf, -0.7, 0.0, kT0);
    ASSERT_TRUE(a.ok() && a->ttr_s.has_value());
    // Predicted and realised times agree; in still water both match the geometric shortest path.
    EXPECT_NEAR(elapsed, *a->ttr_s, 0.02 * *a->ttr_s + 600);
    if (cross_mps == 0.0) {
      // The grid obstacle lies between the disk and the disk grown by one cell diagonal.
      const double h = std::sqrt(2.0) * 0.02 * m;
      const double lo = (AroundDiskM(0.7 * m, w.ob_radius_m) - target.radius_m) / 1.0;
      const double hi = (AroundDiskM(0.7 * m, w.ob_radius_m + h) - target.radius_m) / 1.0;
      EXPECT_GE(*a->ttr_s, 0.995 * lo);
      EXPECT_LE(*a->ttr_s, 1.02 * hi);  // the wall treatment costs about 1 % (numerics.md)
    }
  }
}

}  // namespace
}  // namespace hh
