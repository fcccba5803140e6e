// planning/risk/risk_map.h: the point lookup of a regional risk map is bilinear in space over the
// water corners, linear in start time and horizon (exact on a field that is linear in each), takes
// the quantiles from the nearest corner and start, and says which bound a query misses.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "server/planning/risk/risk_map.h"
#include "tests/risk_map_test_util.h"

namespace hh {
namespace {

using test::Linear;
using test::MakeMap;

TEST(RiskMapLookup, IsExactOnALinearField) {
  const RiskMap m = MakeMap();
  ASSERT_TRUE(m.Validate().ok());
  // A point at fractional cell (1.3, 2.6), 0.25 of the way from start 0 to 1, horizon 2 days
  // (halfway between the horizons).
  const double lon = 10 + 1.3 * 0.5, lat = 20 + 2.6 * 0.5;
  auto a = LookupRisk(m, lon, lat, 1000 + 0.25 * 86400, 2 * 86400);
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_NEAR(a->probability, Linear(1.3, 2.6, 0.25, 0.5), 1e-6);
  // The nearest corner is (1, 3), the nearest start 0.
  EXPECT_DOUBLE_EQ(a->cell_lon_deg, 10.5);
  EXPECT_DOUBLE_EQ(a->cell_lat_deg, 21.5);
  EXPECT_DOUBLE_EQ(a->start_unix_s, 1000);
  EXPECT_FLOAT_EQ(a->time_to_strand_p50_s, m.grid.index(1, 3));
  // At a node, start and horizon of the map: the stored value itself.
  auto node = LookupRisk(m, 11.0, 21.0, 1000 + 2 * 86400.0, 3 * 86400.0);
  ASSERT_TRUE(node.ok());
  EXPECT_NEAR(node->probability, Linear(2, 2, 2, 1), 1e-6);
  EXPECT_FLOAT_EQ(node->time_to_strand_p50_s, 2000.0f + m.grid.index(2, 2));
}

TEST(RiskMapLookup, ObstacleCornersAreLeftOutAndTheWeightsRenormalised) {
  RiskMap m = MakeMap();
  m.obstacle[m.grid.index(2, 1)] = 1;
  m.probability[m.ProbabilityIndex(0, 0, m.grid.index(2, 1))] =
      std::numeric_limits<float>::quiet_NaN();
  // Cell (1..2, 1..2) at fractions (0.5, 0.5): the three water corners weigh 1/3 each.
  auto a = LookupRisk(m, 10.75, 20.75, 1000, 86400);
  ASSERT_TRUE(a.ok());
  const double expect = (Linear(1, 1, 0, 0) + Linear(1, 2, 0, 0) + Linear(2, 2, 0, 0)) / 3;
  EXPECT_NEAR(a->probability, expect, 1e-6);
  // A cell whose four corners are obstacles has no answer.
  for (int j = 0; j <= 1; ++j) {
    for (int i = 3; i <= 4; ++i) m.obstacle[m.grid.index(i, j)] = 1;
  }
  auto none = LookupRisk(m, 11.75, 20.25, 1000, 86400);
  EXPECT_EQ(none.status().code(), absl::StatusCode::kNotFound);
}

TEST(RiskMapLookup, SaysWhichBoundAQueryMisses) {
  const RiskMap m = MakeMap();
  auto outside = LookupRisk(m, 9.0, 21.0, 1000, 86400);
  EXPECT_EQ(outside.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(outside.status().message().find("outside the risk map's region"), std::string::npos);
  auto early = LookupRisk(m, 11.0, 21.0, 999, 86400);
  EXPECT_NE(early.status().message().find("start times"), std::string::npos);
  auto late = LookupRisk(m, 11.0, 21.0, 1000 + 3 * 86400.0, 86400);
  EXPECT_EQ(late.status().code(), absl::StatusCode::kNotFound);
  auto short_h = LookupRisk(m, 11.0, 21.0, 1000, 3600);
  EXPECT_NE(short_h.status().message().find("horizon"), std::string::npos);
  auto long_h = LookupRisk(m, 11.0, 21.0, 1000, 4 * 86400.0);
  EXPECT_EQ(long_h.status().code(), absl::StatusCode::kNotFound);
  auto nan = LookupRisk(m, std::nan(""), 21.0, 1000, 86400);
  EXPECT_EQ(nan.status().code(), absl::StatusCode::kNotFound);
}

TEST(RiskMapLookup, ValidateNamesAMismatch) {
  RiskMap m = MakeMap();
  m.probability.pop_back();
  EXPECT_NE(m.Validate().message().find("probabilities"), std::string::npos);
  m = MakeMap();
  m.horizons_s = {3 * 86400.0, 86400};
  EXPECT_FALSE(m.Validate().ok());
  m = MakeMap();
  m.left_domain_fraction.clear();
  EXPECT_FALSE(m.Validate().ok());
  m = MakeMap();
  m.members = 0;
  EXPECT_FALSE(m.Validate().ok());
}

}  // namespace
}  // namespace hh
