// End-to-end tests of `hitchhike plan` and `query --json` (fixture: cli_plan_fixture.h): still
// water against closed forms (TTR, heading, inside the target, unreachable with the closest
// approach), grid resampling, every scheme agreeing, a single-time file, and a file whose
// latitudes run north to south.

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <regex>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "server/ingest/netcdf/netcdf_value.h"
#include "server/ingest/reader.h"
#include "server/planning/common/time_util.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/value_function.h"
#include "tests/cli_plan_fixture.h"
#include "tests/cli_util.h"
#include "tests/test_util.h"

namespace hh {
namespace {

using test::AngleDiffDeg;
using test::Axis;
using test::CliTest;
using test::JsonObject;
using test::JsonValue;
using test::kRadiusM;
using test::kStart;
using test::kT0;
using test::RunResult;
using test::WriteHandMadeCurrents;

// ---- plan + query on still water ----

TEST_F(CliTest, StillWaterQueryJsonMatchesClosedForm) {
  const std::string value = ZeroValue(24);
  struct Point {
    double lon, lat;
    const char* time;
    double t;
  };
  for (const Point& p : {Point{0.3, 0.2, kStart, kT0}, Point{-0.25, 0.35, kStart, kT0},
                         Point{0.1, -0.4, "2024-01-01T01:30:00Z", kT0 + 5400},
                         Point{-0.3, -0.3, "2024-01-01T02:00:00+01:00", kT0 + 3600}}) {
    SCOPED_TRACE(testing::Message() << p.lon << ", " << p.lat << " at " << p.time);
    JsonObject j = Query(value, p.lon, p.lat, p.time);
    const double d = GreatCircleDistanceM(p.lon, p.lat, 0, 0);
    const double expected_ttr = (d - kRadiusM) / 1.0;
    ASSERT_EQ(j["ttr_s"].kind, JsonValue::kNumber);
    EXPECT_NEAR(j["ttr_s"].number, expected_ttr, 0.01 * expected_ttr);
    ASSERT_EQ(j["reachable"].kind, JsonValue::kBool);
    EXPECT_TRUE(j["reachable"].boolean);
    ASSERT_EQ(j["heading_deg"].kind, JsonValue::kNumber);
    EXPECT_LT(AngleDiffDeg(j["heading_deg"].number, InitialBearingDeg(p.lon, p.lat, 0, 0)), 1.0)
        << "heading " << j["heading_deg"].number;
    EXPECT_GE(j["heading_deg"].number, 0.0);
    EXPECT_LT(j["heading_deg"].number, 360.0);
    ASSERT_EQ(j["thrust_fraction"].kind, JsonValue::kNumber);
    EXPECT_EQ(j["thrust_fraction"].number, 1.0);
    ASSERT_EQ(j["closest_approach_m"].kind, JsonValue::kNumber);
    EXPECT_EQ(j["closest_approach_m"].number, 0.0);
    ASSERT_EQ(j["arrival_time"].kind, JsonValue::kString);
    const std::string& arrival = j["arrival_time"].text;
    EXPECT_TRUE(std::regex_match(
        arrival, std::regex(R"(\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}(\.\d+)?(Z|[+-]\d{2}:\d{2}))")))
        << arrival;
    absl::StatusOr<double> arrival_s = ParseRfc3339(arrival);
    ASSERT_TRUE(arrival_s.ok()) << arrival_s.status();
    EXPECT_NEAR(*arrival_s, p.t + j["ttr_s"].number, 0.1);
  }
}

TEST_F(CliTest, StillWaterInsideTargetNeedsNoThrust) {
  const std::string value = ZeroValue(24);
  for (const auto& [lon, lat] :
       {std::pair{0.0, 0.0}, std::pair{0.02, 0.01}, std::pair{-0.05, 0.05}}) {
    SCOPED_TRACE(testing::Message() << lon << ", " << lat);
    ASSERT_LT(GreatCircleDistanceM(lon, lat, 0, 0), kRadiusM);
    JsonObject j = Query(value, lon, lat, "2024-01-01T06:00:00Z");
    ASSERT_EQ(j["ttr_s"].kind, JsonValue::kNumber);
    EXPECT_EQ(j["ttr_s"].number, 0.0);
    EXPECT_EQ(j["reachable"].kind, JsonValue::kBool);
    EXPECT_TRUE(j["reachable"].boolean);
    ASSERT_EQ(j["thrust_fraction"].kind, JsonValue::kNumber);
    EXPECT_EQ(j["thrust_fraction"].number, 0.0);
    ASSERT_EQ(j["arrival_time"].kind, JsonValue::kString);
    EXPECT_EQ(j["arrival_time"].text, "2024-01-01T06:00:00Z");
  }
}

TEST_F(CliTest, StillWaterUnreachableReportsClosestApproach) {
  const std::string value = ZeroValue(6);
  const double u_max = 1.0, horizon_s = 6 * 3600.0;
  struct Point {
    double lon, lat;
    const char* time;
    double remaining_s;
  };
  for (const Point& p : {Point{0.45, 0.45, kStart, horizon_s}, Point{-0.45, 0.4, kStart, horizon_s},
                         Point{0.3, -0.44, "2024-01-01T03:00:00Z", horizon_s - 3 * 3600},
                         Point{0.2, 0.2, "2024-01-01T03:00:00Z", horizon_s - 3 * 3600}}) {
    SCOPED_TRACE(testing::Message() << p.lon << ", " << p.lat << " at " << p.time);
    const double expected =
        GreatCircleDistanceM(p.lon, p.lat, 0, 0) - kRadiusM - u_max * p.remaining_s;
    ASSERT_GT(expected, 5000);  // the point really is out of reach
    JsonObject j = Query(value, p.lon, p.lat, p.time);
    EXPECT_EQ(j["ttr_s"].kind, JsonValue::kNull);
    ASSERT_EQ(j["reachable"].kind, JsonValue::kBool);
    EXPECT_FALSE(j["reachable"].boolean);
    EXPECT_EQ(j["arrival_time"].kind, JsonValue::kNull);
    ASSERT_EQ(j["closest_approach_m"].kind, JsonValue::kNumber);
    EXPECT_GT(j["closest_approach_m"].number, 0);
    EXPECT_NEAR(j["closest_approach_m"].number, expected, 0.02 * expected);
  }
}

// ---- plan options ----

TEST_F(CliTest, PlanGridDegResamples) {
  const std::string currents = ZeroCurrents();
  for (const auto& [deg, text, nodes] :
       {std::tuple{0.05, "0.05", 21}, std::tuple{0.03, "0.03", 34}}) {
    SCOPED_TRACE(text);
    const std::string value = Path(std::string("grid_") + text + ".nc");
    std::vector<std::string> args = PlanArgs(currents, 24, value);
    args.push_back("--grid-deg");
    args.push_back(text);
    RunOk(args);
    absl::StatusOr<ValueFunction> vf = ReadValueNetcdf(value);
    ASSERT_TRUE(vf.ok()) << vf.status();
    EXPECT_NEAR(vf->grid().dlon_deg, deg, 1e-9);
    EXPECT_NEAR(vf->grid().dlat_deg, deg, 1e-9);
    EXPECT_EQ(vf->grid().nlon, nodes);
    EXPECT_EQ(vf->grid().nlat, nodes);
    EXPECT_NEAR(vf->grid().lon0_deg, -0.5, 1e-9);
    EXPECT_NEAR(vf->grid().lat0_deg, -0.5, 1e-9);
    JsonObject j = Query(value, 0.3, 0.2, kStart);
    const double expected = GreatCircleDistanceM(0.3, 0.2, 0, 0) - kRadiusM;
    ASSERT_EQ(j["ttr_s"].kind, JsonValue::kNumber);
    EXPECT_NEAR(j["ttr_s"].number, expected, 0.03 * expected);
  }
}

TEST_F(CliTest, PlanEverySchemeAgrees) {
  const std::string currents = ZeroCurrents();
  const double expected = GreatCircleDistanceM(0.3, 0.2, 0, 0) - kRadiusM;
  double lo = 1e300, hi = 0;
  for (const char* scheme : {"first", "eno2", "weno3", "weno5"}) {
    SCOPED_TRACE(scheme);
    const std::string value = Path(std::string("scheme_") + scheme + ".nc");
    std::vector<std::string> args = PlanArgs(currents, 24, value);
    args.push_back("--scheme");
    args.push_back(scheme);
    RunOk(args);
    absl::StatusOr<ValueFunction> vf = ReadValueNetcdf(value);
    ASSERT_TRUE(vf.ok()) << vf.status();
    EXPECT_EQ(vf->meta().spatial_scheme, scheme);
    JsonObject j = Query(value, 0.3, 0.2, kStart);
    ASSERT_EQ(j["ttr_s"].kind, JsonValue::kNumber);
    const double ttr = j["ttr_s"].number;
    EXPECT_NEAR(ttr, expected, 0.05 * expected);
    lo = std::min(lo, ttr);
    hi = std::max(hi, ttr);
  }
  EXPECT_LT(hi / lo, 1.05) << "schemes disagree: " << lo << " .. " << hi;
}

TEST_F(CliTest, PlanSingleTimeFileIsSteadyWithANote) {
  const std::string file = Path("steady.nc");
  RunOk({"synth", "flow", "--kind", "uniform", "--u-mps", "0.2", "--region", "-0.5,-0.5,0.5,0.5",
         "--resolution-deg", "0.02", "--hours", "0", "--out", file});
  const std::string value = Path("steady_value.nc");
  RunResult r = RunOk(PlanArgs(file, 12, value));
  EXPECT_NE(r.err.find("note:"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("error"), std::string::npos) << r.err;
  JsonObject j = Query(value, -0.3, 0.0, kStart);
  // Straight east with a 0.2 m/s following current.
  const double expected = (GreatCircleDistanceM(-0.3, 0, 0, 0) - kRadiusM) / 1.2;
  ASSERT_EQ(j["ttr_s"].kind, JsonValue::kNumber);
  EXPECT_NEAR(j["ttr_s"].number, expected, 0.01 * expected);
  EXPECT_LT(AngleDiffDeg(j["heading_deg"].number, 90), 1.0);
}

// A hand-made file with latitude running north to south, a 0.3/0.2 m/s current and land north
// of 0.3 N: the reader must flip rows, and the land must stay in the north.
TEST_F(CliTest, NorthToSouthLatitudeFile) {
  const std::string file = Path("north_to_south.nc");
  const std::vector<double> lat = Axis(0.5, -0.02, 51), lon = Axis(-0.5, 0.02, 51);
  ASSERT_GT(lat.front(), lat.back());
  ASSERT_NO_FATAL_FAILURE(WriteHandMadeCurrents(
      file, lat, lon, {0, 12, 24},
      [](double, double la) {
        return la > 0.29 ? Velocity{NAN, NAN} : Velocity{0.3, 0.2};
      },
      /*write_v=*/true));
  absl::StatusOr<FlowField> flow = ReadCurrents({file});
  ASSERT_TRUE(flow.ok()) << flow.status();
  EXPECT_GT(flow->grid().dlat_deg, 0);
  EXPECT_NEAR(flow->grid().lat0_deg, -0.5, 1e-9);
  EXPECT_TRUE(flow->IsLandAt(0, 0.4));
  EXPECT_FALSE(flow->IsLandAt(0, -0.4));

  const std::string value = Path("north_to_south_value.nc");
  RunOk(PlanArgs(file, 12, value));
  const double lon0 = -0.3, lat0 = -0.2;
  const double dx = (0 - lon0) * kDegToRad * kEarthRadiusM * std::cos(0.5 * lat0 * kDegToRad);
  const double dy = (0 - lat0) * kDegToRad * kEarthRadiusM;
  const double expected = test::ConstantCurrentTtr(dx, dy, kRadiusM, 1.0, 0.3, 0.2);
  ASSERT_GT(expected, 0);
  JsonObject j = Query(value, lon0, lat0, kStart);
  ASSERT_EQ(j["ttr_s"].kind, JsonValue::kNumber);
  EXPECT_NEAR(j["ttr_s"].number, expected, 0.01 * expected);
  // The south is water (reachable), the north is land.
  JsonObject south = Query(value, 0, -0.4, kStart);
  EXPECT_TRUE(south["reachable"].boolean);
  EXPECT_EQ(south["ttr_s"].kind, JsonValue::kNumber);
  JsonObject north = Query(value, 0, 0.4, kStart);
  EXPECT_FALSE(north["reachable"].boolean);
  EXPECT_EQ(north["ttr_s"].kind, JsonValue::kNull);
  EXPECT_EQ(north["thrust_fraction"].number, 0.0);
}

}  // namespace
}  // namespace hh
