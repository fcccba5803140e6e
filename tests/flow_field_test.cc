// FlowField against closed forms: creation checks, land from non-finite values, bilinear
// sampling in space and linear in time, obstacles and land fraction, time brackets, and
// resampling onto another grid (linear fields exactly, land only grows).
#include "server/planning/flow/flow_field.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "server/planning/flow/analytic.h"
#include "server/planning/geo/lonlat_grid.h"
#include "tests/test_util.h"

namespace hh {
namespace {

constexpr double kT0 = 1704067200.0;  // 2024-01-01T00:00:00Z
constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();

using test::MakeGrid;

// Concatenated slices of a per-node function for each time.
struct Arrays {
  std::vector<float> u, v;
};
template <typename F>
Arrays Fill(const LonLatGrid& g, const std::vector<double>& times, F f) {
  Arrays a;
  for (double t : times) {
    for (int j = 0; j < g.nlat; ++j) {
      for (int i = 0; i < g.nlon; ++i) {
        const Velocity w = f(g.lon_deg(i), g.lat_deg(j), t);
        a.u.push_back(static_cast<float>(w.u_mps));
        a.v.push_back(static_cast<float>(w.v_mps));
      }
    }
  }
  return a;
}

// ================================ FlowField ================================

TEST(FlowFieldTest, CreateRejectsSizeMismatchAndBadTimes) {
  const LonLatGrid g = MakeGrid(0, 0, 1, 1, 3, 2);
  const std::vector<float> six(6, 0.1f), twelve(12, 0.1f);
  EXPECT_TRUE(FlowField::Create(g, {kT0, kT0 + 60}, twelve, twelve).ok());
  EXPECT_FALSE(FlowField::Create(g, {kT0, kT0 + 60}, six, twelve).ok());
  EXPECT_FALSE(FlowField::Create(g, {kT0, kT0 + 60}, twelve, six).ok());
  EXPECT_FALSE(FlowField::Create(g, {kT0}, twelve, twelve).ok());
  EXPECT_FALSE(FlowField::Create(g, {kT0, kT0}, twelve, twelve).ok());
  EXPECT_FALSE(FlowField::Create(g, {kT0 + 60, kT0}, twelve, twelve).ok());
  EXPECT_FALSE(FlowField::Create(g, {}, {}, {}).ok());
  EXPECT_FALSE(FlowField::Create(g, {kT0, kT0 + 60, kT0 + 30}, std::vector<float>(18),
                                 std::vector<float>(18))
                   .ok());
}

TEST(FlowFieldTest, NonFiniteAtOneTimeMakesLandForAllTimes) {
  const LonLatGrid g = MakeGrid(0, 0, 1, 1, 4, 3);
  const std::vector<double> times = {kT0, kT0 + 3600, kT0 + 7200};
  Arrays a = Fill(g, times, [](double, double, double) { return Velocity{0.4, -0.3}; });
  const size_t n = g.size();
  a.u[1 * n + g.index(2, 1)] = kNanF;                                   // u NaN at the 2nd time
  a.v[2 * n + g.index(0, 0)] = kNanF;                                   // v NaN at the last time
  a.u[0 * n + g.index(3, 2)] = std::numeric_limits<float>::infinity();  // inf at the first
  absl::StatusOr<FlowField> f = FlowField::Create(g, times, a.u, a.v);
  ASSERT_TRUE(f.ok()) << f.status();
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 0; i < g.nlon; ++i) {
      const bool land = (i == 2 && j == 1) || (i == 0 && j == 0) || (i == 3 && j == 2);
      EXPECT_EQ(f->IsLandNode(i, j), land) << i << "," << j;
      EXPECT_EQ(f->land_mask()[g.index(i, j)], land ? 1 : 0);
      for (int k = 0; k < f->num_times(); ++k) {
        const float u = f->u_slice(k)[g.index(i, j)], v = f->v_slice(k)[g.index(i, j)];
        EXPECT_EQ(u, land ? 0.0f : 0.4f) << i << "," << j << " k=" << k;
        EXPECT_EQ(v, land ? 0.0f : -0.3f) << i << "," << j << " k=" << k;
      }
    }
  }
  EXPECT_DOUBLE_EQ(f->land_fraction(), 3.0 / 12.0);
  EXPECT_NEAR(f->max_speed_mps(), 0.5, 1e-6);
  Velocity w;
  ASSERT_TRUE(f->Sample(2, 1, kT0, &w));  // exactly on the land node, at a time it was finite
  EXPECT_EQ(w.u_mps, 0);
  EXPECT_EQ(w.v_mps, 0);
}

// u, v linear in lon, lat and lon*lat: bilinear interpolation reproduces them exactly.
Velocity Bilinear(double lon, double lat, double) {
  return {1 + 2 * lon - 3 * lat + 0.5 * lon * lat, -2 + 0.25 * lon + lat - 0.125 * lon * lat};
}

TEST(FlowFieldTest, SampleIsExactlyBilinearInSpace) {
  const LonLatGrid g = MakeGrid(10, 20, 0.5, 0.25, 9, 7);  // lon 10..14, lat 20..21.5
  Arrays a = Fill(g, {kT0}, Bilinear);
  absl::StatusOr<FlowField> f = FlowField::Create(g, {kT0}, a.u, a.v);
  ASSERT_TRUE(f.ok()) << f.status();
  const double pts[][2] = {{10, 20},        {14, 21.5},    {12.3, 20.9}, {10.01, 21.49},
                           {13.999, 20.01}, {11.75, 20.5}, {14, 20},     {12.123456, 21.31}};
  for (const auto& p : pts) {
    Velocity w;
    ASSERT_TRUE(f->Sample(p[0], p[1], kT0 + 999, &w)) << p[0] << "," << p[1];
    const Velocity e = Bilinear(p[0], p[1], 0);
    EXPECT_NEAR(w.u_mps, e.u_mps, 1e-9) << p[0] << "," << p[1];
    EXPECT_NEAR(w.v_mps, e.v_mps, 1e-9) << p[0] << "," << p[1];
  }
}

TEST(FlowFieldTest, SampleIsLinearInTimeAndHeldOutside) {
  const LonLatGrid g = MakeGrid(10, 20, 0.5, 0.25, 9, 7);
  const double dt = 3600;
  Arrays a = Fill(g, {kT0, kT0 + dt}, [](double lon, double lat, double t) {
    Velocity w = Bilinear(lon, lat, t);
    if (t > kT0) {
      w.u_mps += 10;
      w.v_mps -= 4;
    }
    return w;
  });
  absl::StatusOr<FlowField> f = FlowField::Create(g, {kT0, kT0 + dt}, a.u, a.v);
  ASSERT_TRUE(f.ok()) << f.status();
  const double lon = 12.3, lat = 20.9;
  const Velocity e = Bilinear(lon, lat, 0);
  for (double frac : {0.0, 0.25, 0.5, 0.9, 1.0}) {
    Velocity w;
    ASSERT_TRUE(f->Sample(lon, lat, kT0 + frac * dt, &w));
    EXPECT_NEAR(w.u_mps, e.u_mps + 10 * frac, 1e-9) << frac;
    EXPECT_NEAR(w.v_mps, e.v_mps - 4 * frac, 1e-9) << frac;
  }
  Velocity before, after;
  ASSERT_TRUE(f->Sample(lon, lat, kT0 - 5 * dt, &before));
  ASSERT_TRUE(f->Sample(lon, lat, kT0 + 5 * dt, &after));
  EXPECT_NEAR(before.u_mps, e.u_mps, 1e-9);
  EXPECT_NEAR(after.u_mps, e.u_mps + 10, 1e-9);
  EXPECT_TRUE(f->CoversTime(kT0));
  EXPECT_TRUE(f->CoversTime(kT0 + dt));
  EXPECT_FALSE(f->CoversTime(kT0 - 1));
  EXPECT_FALSE(f->CoversTime(kT0 + dt + 1));
  EXPECT_FALSE(f->steady());
}

TEST(FlowFieldTest, OneSliceIsSteadyAndCoversEveryTime) {
  const LonLatGrid g = MakeGrid(10, 20, 0.5, 0.25, 9, 7);
  Arrays a = Fill(g, {kT0}, [](double lon, double lat, double t) { return Bilinear(lon, lat, t); });
  absl::StatusOr<FlowField> f = FlowField::Create(g, {kT0}, a.u, a.v);
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_TRUE(f->steady());
  const Velocity e = Bilinear(12.3, 20.9, 0);
  for (double t : {kT0 - 86400.0 * 30, kT0, kT0 + 3600.0, kT0 + 86400.0 * 30}) {
    EXPECT_TRUE(f->CoversTime(t)) << t - kT0;
    Velocity w;
    ASSERT_TRUE(f->Sample(12.3, 20.9, t, &w));
    EXPECT_NEAR(w.u_mps, e.u_mps, 1e-6);
    EXPECT_NEAR(w.v_mps, e.v_mps, 1e-6);
  }
}

TEST(FlowFieldTest, SampleOutsideGridReturnsFalse) {
  const LonLatGrid g = MakeGrid(10, 20, 0.5, 0.25, 9, 7);
  Arrays a = Fill(g, {kT0}, Bilinear);
  absl::StatusOr<FlowField> f = FlowField::Create(g, {kT0}, a.u, a.v);
  ASSERT_TRUE(f.ok());
  Velocity w;
  EXPECT_FALSE(f->Sample(9.99, 20.5, kT0, &w));
  EXPECT_FALSE(f->Sample(14.01, 20.5, kT0, &w));
  EXPECT_FALSE(f->Sample(12, 19.99, kT0, &w));
  EXPECT_FALSE(f->Sample(12, 21.51, kT0, &w));
  EXPECT_FALSE(f->Sample(std::numeric_limits<double>::quiet_NaN(), 20.5, kT0, &w));
  EXPECT_TRUE(f->Sample(372.3, 20.5, kT0, &w));  // 12.3 modulo 360
  EXPECT_NEAR(w.u_mps, Bilinear(12.3, 20.5, 0).u_mps, 1e-9);
}

TEST(FlowFieldTest, IsLandAtUsesTheNearestNode) {
  const LonLatGrid g = MakeGrid(0, 0, 1, 1, 5, 4);
  Arrays a = Fill(g, {kT0}, [](double, double, double) { return Velocity{0.1, 0.1}; });
  a.u[g.index(2, 1)] = kNanF;
  absl::StatusOr<FlowField> f = FlowField::Create(g, {kT0}, a.u, a.v);
  ASSERT_TRUE(f.ok());
  EXPECT_TRUE(f->IsLandAt(2, 1));
  EXPECT_TRUE(f->IsLandAt(2.45, 1.45));
  EXPECT_TRUE(f->IsLandAt(1.55, 0.55));
  EXPECT_FALSE(f->IsLandAt(2.55, 1));
  EXPECT_FALSE(f->IsLandAt(2, 1.55));
  EXPECT_FALSE(f->IsLandAt(1.45, 1));
  EXPECT_FALSE(f->IsLandAt(0, 0));
  EXPECT_TRUE(f->IsLandAt(-1, 1));  // outside the grid counts as land
  EXPECT_TRUE(f->IsLandAt(2, 3.5));
}

TEST(FlowFieldTest, AddObstaclesAndLandFraction) {
  const LonLatGrid g = MakeGrid(0, 0, 1, 1, 5, 4);
  const std::vector<double> times = {kT0, kT0 + 60};
  Arrays a = Fill(g, times, [](double, double, double) { return Velocity{0.3, 0.4}; });
  absl::StatusOr<FlowField> f = FlowField::Create(g, times, a.u, a.v);
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f->land_fraction(), 0.0);
  EXPECT_FALSE(f->AddObstacles(std::vector<uint8_t>(g.size() - 1, 0)).ok());
  EXPECT_FALSE(f->AddObstacles(std::vector<uint8_t>(g.size() + 1, 1)).ok());
  EXPECT_EQ(f->land_fraction(), 0.0);
  std::vector<uint8_t> mask(g.size(), 0);
  mask[g.index(1, 1)] = 1;
  mask[g.index(4, 3)] = 1;
  ASSERT_TRUE(f->AddObstacles(mask).ok());
  EXPECT_DOUBLE_EQ(f->land_fraction(), 2.0 / 20.0);
  EXPECT_TRUE(f->IsLandNode(1, 1));
  EXPECT_TRUE(f->IsLandNode(4, 3));
  EXPECT_FALSE(f->IsLandNode(1, 2));
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(f->u_slice(k)[g.index(1, 1)], 0.0f);
    EXPECT_EQ(f->v_slice(k)[g.index(4, 3)], 0.0f);
    EXPECT_EQ(f->u_slice(k)[g.index(1, 2)], 0.3f);
  }
  // Adding more never removes existing land.
  std::vector<uint8_t> more(g.size(), 0);
  more[g.index(0, 0)] = 1;
  ASSERT_TRUE(f->AddObstacles(more).ok());
  EXPECT_DOUBLE_EQ(f->land_fraction(), 3.0 / 20.0);
  EXPECT_TRUE(f->IsLandNode(1, 1));
}

TEST(FlowFieldTest, Bracket) {
  const LonLatGrid g = MakeGrid(0, 0, 1, 1, 2, 2);
  const std::vector<double> times = {kT0, kT0 + 10, kT0 + 30};
  absl::StatusOr<FlowField> f =
      FlowField::Create(g, times, std::vector<float>(12, 0), std::vector<float>(12, 0));
  ASSERT_TRUE(f.ok());
  auto expect = [&](double t, int k0, int k1, double w) {
    const TimeBracket b = f->Bracket(t);
    EXPECT_EQ(b.k0, k0) << t - kT0;
    EXPECT_EQ(b.k1, k1) << t - kT0;
    EXPECT_NEAR(b.w, w, 1e-12) << t - kT0;
  };
  expect(kT0 - 5, 0, 0, 0);
  expect(kT0, 0, 0, 0);
  expect(kT0 + 5, 0, 1, 0.5);
  expect(kT0 + 2.5, 0, 1, 0.25);
  expect(kT0 + 20, 1, 2, 0.5);
  expect(kT0 + 25, 1, 2, 0.75);
  expect(kT0 + 30, 2, 2, 0);
  expect(kT0 + 100, 2, 2, 0);
  {
    const TimeBracket b = f->Bracket(kT0 + 10);  // on a slice: that slice's weight is 1
    EXPECT_NEAR((b.w == 0 ? times[b.k0] : b.w == 1 ? times[b.k1] : -1), kT0 + 10, 1e-9);
  }
  absl::StatusOr<FlowField> steady =
      FlowField::Create(g, {kT0}, std::vector<float>(4, 0), std::vector<float>(4, 0));
  ASSERT_TRUE(steady.ok());
  const TimeBracket b = steady->Bracket(kT0 + 1e6);
  EXPECT_EQ(b.k0, 0);
  EXPECT_EQ(b.k1, 0);
}

// ================================ ResampleFlow ================================

Velocity Linear(double lon, double lat, double t) {
  return {0.3 + 0.1 * lon - 0.2 * (lat - 40) + 1e-5 * (t - kT0),
          -0.1 + 0.05 * lon + 0.15 * (lat - 40)};
}

TEST(ResampleFlowTest, LinearFieldIsResampledExactly) {
  const LonLatGrid src = MakeGrid(0, 40, 0.1, 0.1, 21, 11);  // 0..2 E, 40..41 N
  const std::vector<double> times = {kT0, kT0 + 3600};
  Arrays a = Fill(src, times, Linear);
  absl::StatusOr<FlowField> f = FlowField::Create(src, times, a.u, a.v, "lin");
  ASSERT_TRUE(f.ok());
  for (double deg : {0.07, 0.05, 0.25}) {
    SCOPED_TRACE(deg);
    absl::StatusOr<FlowField> r = ResampleFlow(*f, deg);
    ASSERT_TRUE(r.ok()) << r.status();
    const LonLatGrid& g = r->grid();
    EXPECT_NEAR(g.dlon_deg, deg, 1e-12);
    EXPECT_NEAR(g.dlat_deg, deg, 1e-12);
    EXPECT_NEAR(g.lon0_deg, 0, 1e-12);
    EXPECT_NEAR(g.lat0_deg, 40, 1e-12);
    EXPECT_EQ(g.nlon, static_cast<int>(std::floor(2 / deg + 1e-9)) + 1);
    EXPECT_EQ(g.nlat, static_cast<int>(std::floor(1 / deg + 1e-9)) + 1);
    EXPECT_LE(g.lon_max_deg(), 2 + 1e-9);
    EXPECT_LE(g.lat_max_deg(), 41 + 1e-9);
    EXPECT_EQ(r->times_unix_s(), times);
    EXPECT_EQ(r->land_fraction(), 0.0);
    for (int k = 0; k < 2; ++k) {
      for (int j = 0; j < g.nlat; ++j) {
        for (int i = 0; i < g.nlon; ++i) {
          const Velocity e = Linear(g.lon_deg(i), g.lat_deg(j), times[k]);
          EXPECT_NEAR(r->u_slice(k)[g.index(i, j)], e.u_mps, 2e-6) << i << "," << j;
          EXPECT_NEAR(r->v_slice(k)[g.index(i, j)], e.v_mps, 2e-6) << i << "," << j;
        }
      }
    }
  }
  EXPECT_FALSE(ResampleFlow(*f, 0).ok());
  EXPECT_FALSE(ResampleFlow(*f, -0.1).ok());
  EXPECT_FALSE(ResampleFlow(*f, std::numeric_limits<double>::quiet_NaN()).ok());
}

TEST(ResampleFlowTest, LandGrowsNeverShrinks) {
  const LonLatGrid src = MakeGrid(0, 40, 0.1, 0.1, 21, 11);
  const std::vector<double> times = {kT0, kT0 + 3600};
  Arrays a = Fill(src, times, Linear);
  const int land_nodes[][2] = {{5, 5}, {6, 5}, {12, 2}, {0, 0}, {20, 10}, {15, 8}};
  for (const auto& ln : land_nodes) a.u[src.index(ln[0], ln[1])] = kNanF;
  absl::StatusOr<FlowField> f = FlowField::Create(src, times, a.u, a.v);
  ASSERT_TRUE(f.ok());
  for (double deg : {0.07, 0.05, 0.13}) {
    SCOPED_TRACE(deg);
    absl::StatusOr<FlowField> r = ResampleFlow(*f, deg);
    ASSERT_TRUE(r.ok()) << r.status();
    const LonLatGrid& g = r->grid();
    int land = 0;
    for (int j = 0; j < g.nlat; ++j) {
      for (int i = 0; i < g.nlon; ++i) {
        // Source-cell offsets of the new node from every land node.
        bool touches = false, near = false;
        for (const auto& ln : land_nodes) {
          const double dx = std::abs(src.FracLon(g.lon_deg(i)) - ln[0]);
          const double dy = std::abs(src.FracLat(g.lat_deg(j)) - ln[1]);
          touches = touches || (dx < 1 - 1e-6 && dy < 1 - 1e-6);  // positive bilinear weight
          near = near || (dx < 1 + 1e-6 && dy < 1 + 1e-6);
        }
        const bool is_land = r->IsLandNode(i, j);
        land += is_land;
        if (touches) {
          EXPECT_TRUE(is_land) << "new node " << i << "," << j << " touches land";
        }
        if (!near) {
          EXPECT_FALSE(is_land) << "new node " << i << "," << j << " is far from land";
        }
        if (is_land) {
          EXPECT_EQ(r->u_slice(0)[g.index(i, j)], 0.0f);
          EXPECT_EQ(r->v_slice(1)[g.index(i, j)], 0.0f);
        }
      }
    }
    EXPECT_GT(land, 0);
    // Every source land node's position is land on the new grid.
    for (const auto& ln : land_nodes) {
      EXPECT_TRUE(r->IsLandAt(src.lon_deg(ln[0]), src.lat_deg(ln[1])) ||
                  !g.Contains(src.lon_deg(ln[0]), src.lat_deg(ln[1])))
          << ln[0] << "," << ln[1];
    }
  }
}

}  // namespace
}  // namespace hh
