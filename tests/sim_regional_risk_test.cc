// sim/regional_risk.h: a regional stranding-risk map of floating drifts. A uniform current onto
// a straight coast gives, without forecast error, the exact time to strand of each cell, hence
// probability 1 within the horizons that reach the coast and 0 within those that do not; the
// map is independent of the thread count; bad input is refused.
#include <gtest/gtest.h>

#include <cmath>

#include "server/planning/flow/analytic.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/geo/sphere.h"
#include "server/sim/regional_risk.h"
#include "tests/test_util.h"

namespace hh::sim {
namespace {

using test::kT0;
constexpr double kU = 0.5;              // m/s eastward
constexpr double kLastWaterLon = 2.95;  // land from 3.0 E

// kU east over 0..4 E, 1 S..1 N at 0.05 deg for 48 h; land (NaN) from 3 E.
FlowField Coast() {
  auto grid = LonLatGrid::FromBounds(0, 4, -1, 1, 81, 41);
  const std::vector<double> times = EvenTimes(kT0, 48 * 3600.0, 6 * 3600.0);
  std::vector<float> u, v;
  for (size_t k = 0; k < times.size(); ++k) {
    for (size_t q = 0; q < grid->size(); ++q) {
      const bool land = grid->lon_deg(static_cast<int>(q % grid->nlon)) >= 3.0 - 1e-9;
      u.push_back(land ? NAN : static_cast<float>(kU));
      v.push_back(land ? NAN : 0.0f);
    }
  }
  return *FlowField::Create(*grid, times, std::move(u), std::move(v));
}

// The drift's time to reach the stranding line (the midpoint of the last cell, where the
// nearest node turns land): full speed to the last water node, then the bilinear fade of the
// last cell (u falls linearly to 0 over its width L: x(t) reaches L/2 after (L/u) ln 2).
double ExactTimeToStrandS(double lon, double lat) {
  const double m_per_deg = GreatCircleDistanceM(0, lat, 1, lat);
  return (kLastWaterLon - lon) * m_per_deg / kU + 0.05 * m_per_deg / kU * std::log(2.0);
}

TEST(RegionalRisk, WithoutErrorTheCoastIsReachedAtTheExactTime) {
  const FlowField f = Coast();
  RegionalRiskOptions o;
  o.spacing_deg = 0.25;
  o.horizons_s = {86400, 2 * 86400.0, 3 * 86400.0};
  o.members = 4;
  o.dt_s = 600;
  o.error_rmse_mps = 0;
  auto map = ComputeRiskMap(f, {0.5, 2.5, -0.5, 0.5}, kT0, kT0, o);
  ASSERT_TRUE(map.ok()) << map.status();
  ASSERT_TRUE(map->Validate().ok());
  EXPECT_EQ(map->grid.nlon, 9);
  EXPECT_EQ(map->grid.nlat, 5);
  ASSERT_EQ(map->starts_unix_s.size(), 1u);
  int decided = 0, stranding = 0;
  for (int j = 0; j < map->grid.nlat; ++j) {
    for (int i = 0; i < map->grid.nlon; ++i) {
      const size_t q = map->grid.index(i, j);
      const double exact = ExactTimeToStrandS(map->grid.lon_deg(i), map->grid.lat_deg(j));
      // Checked at the end of 600 s steps: strands in the step that crosses the line; +inf when
      // that is past the longest horizon.
      const float fc = map->forecast_time_to_strand_s[map->CellIndex(0, q)];
      const float p50 = map->time_to_strand_p50_s[map->CellIndex(0, q)];
      if (exact < 3 * 86400.0 - 700) {
        EXPECT_NEAR(fc, exact, 600 + 60) << "cell " << i << "," << j;
        EXPECT_NEAR(p50, exact, 600 + 60);
        ++stranding;
      } else if (exact > 3 * 86400.0 + 700) {
        EXPECT_TRUE(std::isinf(fc)) << "cell " << i << "," << j;
        EXPECT_TRUE(std::isinf(p50));
      }
      for (int h = 0; h < 3; ++h) {
        const double horizon = o.horizons_s[h];
        if (std::abs(exact - horizon) < 700) continue;  // within a step of the horizon
        EXPECT_EQ(map->probability[map->ProbabilityIndex(0, h, q)], exact < horizon ? 1.0f : 0.0f)
            << "cell " << i << "," << j << " horizon " << h;
        ++decided;
      }
      EXPECT_EQ(map->left_domain_fraction[map->CellIndex(0, q)], 0.0f);
    }
  }
  EXPECT_GT(decided, 100);
  EXPECT_GE(stranding, 10);  // the cells within 130 km of the coast
  EXPECT_EQ(map->members, 4);
  EXPECT_NE(map->error_model.find("rmse=0"), std::string::npos);
  EXPECT_DOUBLE_EQ(map->forecast_end_unix_s, kT0 + 48 * 3600.0);
}

TEST(RegionalRisk, CellsOnLandAreObstaclesAndStartsFollowTheStep) {
  const FlowField f = Coast();
  RegionalRiskOptions o;
  o.spacing_deg = 0.5;
  o.horizons_s = {86400};
  o.members = 2;
  o.start_step_s = 12 * 3600.0;
  auto map = ComputeRiskMap(f, {2.0, 3.5, -0.5, 0.5}, kT0, kT0 + 24 * 3600.0, o);
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_EQ(map->starts_unix_s, (std::vector<double>{kT0, kT0 + 43200.0, kT0 + 86400.0}));
  for (int j = 0; j < map->grid.nlat; ++j) {
    for (int i = 0; i < map->grid.nlon; ++i) {
      const size_t q = map->grid.index(i, j);
      const bool land = map->grid.lon_deg(i) >= 2.975;
      EXPECT_EQ(map->obstacle[q], land ? 1 : 0) << map->grid.lon_deg(i);
      EXPECT_EQ(std::isnan(map->probability[map->ProbabilityIndex(2, 0, q)]), land);
    }
  }
}

TEST(RegionalRisk, IsIndependentOfTheThreadCount) {
  const FlowField f = Coast();
  RegionalRiskOptions o;
  o.spacing_deg = 0.25;
  o.horizons_s = {86400, 2 * 86400.0};
  o.members = 6;
  o.error_rmse_mps = 0.2;
  o.seed = 7;
  auto one = ComputeRiskMap(f, {0.5, 2.5, -0.5, 0.5}, kT0, kT0 + 86400, o);
  o.threads = 2;
  auto two = ComputeRiskMap(f, {0.5, 2.5, -0.5, 0.5}, kT0, kT0 + 86400, o);
  ASSERT_TRUE(one.ok() && two.ok());
  EXPECT_EQ(one->probability, two->probability);
  EXPECT_EQ(one->time_to_strand_p10_s, two->time_to_strand_p10_s);
  EXPECT_EQ(one->time_to_strand_p90_s, two->time_to_strand_p90_s);
  // The error spreads the members: some cell's probability is strictly between 0 and 1.
  bool spread = false;
  for (float p : one->probability) spread = spread || (p > 0 && p < 1);
  EXPECT_TRUE(spread);
}

TEST(RegionalRisk, RefusesBadInputAndStopsWhenCancelled) {
  const FlowField f = Coast();
  RegionalRiskOptions o;
  o.members = 2;
  EXPECT_FALSE(ComputeRiskMap(f, {-1, 2, 0, 0.5}, kT0, kT0, o).ok());  // outside the grid
  EXPECT_FALSE(ComputeRiskMap(f, {1, 1, 0, 0.5}, kT0, kT0, o).ok());   // empty
  RegionalRiskOptions bad = o;
  bad.spacing_deg = 0;
  EXPECT_FALSE(ComputeRiskMap(f, {0.5, 2.5, -0.5, 0.5}, kT0, kT0, bad).ok());
  bad = o;
  bad.horizons_s = {2 * 86400.0, 86400};
  EXPECT_FALSE(ComputeRiskMap(f, {0.5, 2.5, -0.5, 0.5}, kT0, kT0, bad).ok());
  bad = o;
  bad.members = 0;
  EXPECT_FALSE(ComputeRiskMap(f, {0.5, 2.5, -0.5, 0.5}, kT0, kT0, bad).ok());
  bad = o;
  bad.spacing_deg = 1e-4;  // 20 000 x 10 000 cells
  auto huge = ComputeRiskMap(f, {0.5, 2.5, -0.5, 0.5}, kT0, kT0, bad);
  EXPECT_NE(huge.status().message().find("coarsen"), std::string::npos) << huge.status();
  bad = o;
  bad.cancelled = [] { return true; };
  EXPECT_EQ(ComputeRiskMap(f, {0.5, 2.5, -0.5, 0.5}, kT0, kT0, bad).status().code(),
            absl::StatusCode::kCancelled);
}

}  // namespace
}  // namespace hh::sim
