// The inevitable set (planning/hj/avoid.h) against closed forms: a uniform current of speed v
// straight onto a coast. With thrust u_max < v the best a vessel can do is full thrust away, and
// its clearance falls at v - u_max, so V(x, t) = d(x) - (v - u_max)(t_end - t) (floored at the
// land's clearance, minus half a cell) and the inevitable set is the strip
// d(x) <= (v - u_max)(t_end - t). With u_max > v nothing off the coast is
// inevitable (V = d). A current along the coast makes nothing inevitable either.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "server/ingest/bathy/distance.h"
#include "server/planning/flow/analytic.h"
#include "server/planning/hj/avoid.h"
#include "tests/test_util.h"

namespace hh {
namespace {

using test::kT0;

constexpr double kHorizonS = 48 * 3600.0;
constexpr double kCoastLon = 0.5;  // land from here east

struct Coast {
  FlowField flow;
  std::vector<double> clearance_m;
};

Coast MakeCoast(double ue_mps, double vn_mps) {
  auto grid = LonLatGrid::FromBounds(-1.0, 1.0, -0.5, 0.5, 41, 21);  // 0.05 deg
  EXPECT_TRUE(grid.ok());
  auto flow = SampleFlow(UniformFlow(ue_mps, vn_mps), *grid, EvenTimes(kT0, kHorizonS, 3 * 3600.0));
  EXPECT_TRUE(flow.ok());
  std::vector<uint8_t> land(grid->size(), 0);
  for (int j = 0; j < grid->nlat; ++j) {
    for (int i = 0; i < grid->nlon; ++i) land[grid->index(i, j)] = grid->lon_deg(i) >= kCoastLon;
  }
  EXPECT_TRUE(flow->AddObstacles(land).ok());
  std::vector<double> c = AvoidClearanceM(*flow, DistanceToObstacleKm(*grid, land));
  return Coast{*std::move(flow), std::move(c)};
}

// Metres east from lon to the coast line, which lies half a cell west of the first land node.
double ToCoastM(double lon) {
  return (kCoastLon - 0.025 - lon) * LonLatGrid::north_m_per_deg();  // on the equator
}

TEST(Avoid, OntoTheCoastFasterThanTheVesselIsInevitableInAStripThatGrowsWithTime) {
  Coast c = MakeCoast(0.3, 0.0);
  SolverOptions o;
  auto vf = SolveAvoid(c.flow, c.clearance_m, 0.1, kT0, kHorizonS, o);
  ASSERT_TRUE(vf.ok()) << vf.status();
  EXPECT_EQ(vf->meta().kind, "avoid");
  const double cell_m = 0.05 * LonLatGrid::north_m_per_deg();
  int inevitable = 0, free = 0;
  for (double t : {kT0, kT0 + 24 * 3600.0}) {
    const double strip_m = 0.2 * (kT0 + kHorizonS - t);
    for (double lon = -0.9; lon < kCoastLon - 0.05; lon += 0.0125) {
      // The clearance of every land node is minus half a cell, so V bottoms out there.
      const double raw = ToCoastM(lon) - strip_m;
      const double exact = std::max(raw, -0.5 * cell_m);
      if (std::abs(raw + 0.5 * cell_m) > cell_m) {  // away from that kink, which the grid smears
        EXPECT_NEAR(vf->ValueAt(lon, 0.0, t), exact, 0.5 * cell_m) << lon << " " << t;
      }
      if (std::abs(raw) < 1.5 * cell_m) continue;  // the strip's edge
      EXPECT_EQ(Inevitable(*vf, lon, 0.0, t), raw < 0) << lon << " " << t;
      (raw < 0 ? inevitable : free) += 1;
    }
  }
  EXPECT_GT(inevitable, 10);
  EXPECT_GT(free, 10);
  // On the coast itself it is inevitable whatever the time.
  EXPECT_TRUE(Inevitable(*vf, kCoastLon + 0.2, 0.0, kT0 + kHorizonS));
}

TEST(Avoid, AVesselFasterThanTheCurrentOrACurrentAlongTheCoastEscapes) {
  for (const auto& [ue, vn, um] : {std::tuple{0.3, 0.0, 0.5}, std::tuple{0.0, 0.8, 0.1}}) {
    Coast c = MakeCoast(ue, vn);
    auto vf = SolveAvoid(c.flow, c.clearance_m, um, kT0, kHorizonS, SolverOptions{});
    ASSERT_TRUE(vf.ok()) << vf.status();
    const double cell_m = 0.05 * LonLatGrid::north_m_per_deg();
    for (double lon = -0.9; lon < kCoastLon - 0.1; lon += 0.05) {
      EXPECT_FALSE(Inevitable(*vf, lon, 0.0, kT0)) << lon << " current " << ue << "," << vn;
      EXPECT_NEAR(vf->ValueAt(lon, 0.0, kT0), ToCoastM(lon), 0.5 * cell_m) << lon;
    }
  }
}

// The running minimum matters when the danger passes: 0.3 m/s onshore for 23 h, turning to 0.3
// m/s offshore by 25 h. With 0.1 m/s of thrust away the vessel still loses 16.8 km of clearance
// (0.2 m/s for 23 h, then while the current still exceeds u_max) before it is carried back out,
// so the strip d < 16.8 km is inevitable at the start although every such vessel ends the 48 h
// far from the coast. Without the ceiling (the terminal clearance only) nothing would be. The
// server's scheme (first order, RK1) and WENO3 both.
TEST(Avoid, ACoastTouchedMidwayIsInevitableThoughTheVesselEndsOffshore) {
  Coast c = MakeCoast(0.0, 0.0);
  const LonLatGrid& g = c.flow.grid();
  const std::vector<double> times = {kT0, kT0 + 23 * 3600.0, kT0 + 25 * 3600.0, kT0 + kHorizonS};
  std::vector<float> u, v;
  for (double ue : {0.3, 0.3, -0.3, -0.3}) {
    for (size_t q = 0; q < g.size(); ++q) {
      u.push_back(c.flow.land_mask()[q] ? std::nanf("") : static_cast<float>(ue));
      v.push_back(c.flow.land_mask()[q] ? std::nanf("") : 0.0f);
    }
  }
  auto flow = FlowField::Create(g, times, u, v);
  ASSERT_TRUE(flow.ok()) << flow.status();
  const double cell_m = 0.05 * LonLatGrid::north_m_per_deg();
  const double lost_m = 0.2 * 23 * 3600 + (0.2 * 2400 - 0.15 * 2400.0 * 2400 / 3600);
  for (auto [scheme, time] : {std::pair{SpatialScheme::kFirstOrder, TimeScheme::kRk1},
                              std::pair{SpatialScheme::kWeno3, TimeScheme::kRk3}}) {
    SolverOptions o;
    o.scheme = scheme;
    o.time_scheme = time;
    auto vf = SolveAvoid(*flow, c.clearance_m, 0.1, kT0, kHorizonS, o);
    ASSERT_TRUE(vf.ok()) << vf.status();
    int inevitable = 0, free = 0;
    for (double lon = -0.9; lon < kCoastLon - 0.05; lon += 0.0125) {
      const double raw = ToCoastM(lon) - lost_m;
      if (std::abs(raw) < 1.5 * cell_m) continue;
      EXPECT_EQ(Inevitable(*vf, lon, 0.0, kT0), raw < 0) << lon << " " << SchemeName(scheme);
      (raw < 0 ? inevitable : free) += 1;
      if (raw > cell_m) {
        EXPECT_NEAR(vf->ValueAt(lon, 0.0, kT0), raw, 0.5 * cell_m) << lon << SchemeName(scheme);
      }
    }
    EXPECT_GE(inevitable, 4);
    EXPECT_GT(free, 10);
  }
}

TEST(Avoid, BadInputIsRefused) {
  Coast c = MakeCoast(0.3, 0.0);
  EXPECT_FALSE(SolveAvoid(c.flow, {1.0, 2.0}, 0.1, kT0, kHorizonS, SolverOptions{}).ok());
  EXPECT_FALSE(SolveAvoid(c.flow, c.clearance_m, 0.1, kT0, 0, SolverOptions{}).ok());
  EXPECT_FALSE(SolveAvoid(c.flow, c.clearance_m, 0.1, kT0, 10 * kHorizonS, SolverOptions{}).ok());
}

}  // namespace
}  // namespace hh
