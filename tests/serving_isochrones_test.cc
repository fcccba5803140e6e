// Isochrone GeoJSON against the closed form in still water on the sphere: the TTR-L isochrone
// is the circle of great-circle radius r + u_max * L around the target; across the antimeridian
// every coordinate stays in [-180, 180] and segments are split at the date line.
#include <gtest/gtest.h>

#include <cmath>

#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "server/planning/flow/analytic.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/solver.h"
#include "server/serving/isochrones.h"
#include "tests/test_util.h"

namespace hh::serving {
namespace {

using google::protobuf::Struct;
using test::kT0;

constexpr double kRadiusM = 20000, kUmax = 1.0;

ValueFunction StillWater(double lon_c) {
  auto grid = LonLatGrid::FromBounds(lon_c - 4, lon_c + 4, 58, 62, 161, 81);
  EXPECT_TRUE(grid.ok());
  auto flow = SampleFlow(UniformFlow(0, 0), *grid, EvenTimes(kT0, 36 * 3600.0, 6 * 3600.0));
  EXPECT_TRUE(flow.ok());
  auto problem = MakeReachProblem(*flow, TargetDisk{lon_c, 60, kRadiusM}, kUmax, kT0, 36 * 3600.0);
  EXPECT_TRUE(problem.ok());
  auto vf = SolveBackward(*problem, *flow, SolverOptions{});
  EXPECT_TRUE(vf.ok()) << vf.status();
  return *std::move(vf);
}

Struct Parse(const std::string& json) {
  Struct s;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(json, &s).ok()) << json.substr(0, 200);
  return s;
}

TEST(Isochrones, StillWaterIsochronesAreGreatCircles) {
  const ValueFunction vf = StillWater(0);
  auto json = IsochronesGeoJson(vf, kT0, 8 * 3600.0);
  ASSERT_TRUE(json.ok()) << json.status();
  const Struct fc = Parse(*json);
  EXPECT_EQ(fc.fields().at("type").string_value(), "FeatureCollection");
  const auto& features = fc.fields().at("features").list_value().values();
  ASSERT_EQ(features.size(), 4);  // 8, 16, 24, 32 h (36 h is the largest TTR)
  const double cell_m = 0.05 * kEarthRadiusM * kDegToRad;
  for (int f = 0; f < features.size(); ++f) {
    const auto& feat = features[f].struct_value().fields();
    const double level = feat.at("properties").struct_value().fields().at("ttr_s").number_value();
    EXPECT_DOUBLE_EQ(level, 8 * 3600.0 * (f + 1));
    const auto& lines = feat.at("geometry").struct_value().fields().at("coordinates").list_value();
    ASSERT_GT(lines.values_size(), 20);
    const double want_m = kRadiusM + kUmax * level;
    double worst = 0;
    for (const auto& line : lines.values()) {
      for (const auto& p : line.list_value().values()) {
        const double lon = p.list_value().values(0).number_value();
        const double lat = p.list_value().values(1).number_value();
        worst = std::max(worst, std::abs(GreatCircleDistanceM(lon, lat, 0, 60) - want_m));
      }
    }
    // Within a cell (the solver's error is far smaller; contouring is linear per cell).
    EXPECT_LT(worst, cell_m) << "level " << level / 3600 << " h: worst " << worst << " m";
  }
}

TEST(Isochrones, AntimeridianSegmentsAreSplitAndLongitudesWrapped) {
  const ValueFunction vf = StillWater(180);  // grid 176..184 E
  auto json = IsochronesGeoJson(vf, kT0, 8 * 3600.0);
  ASSERT_TRUE(json.ok()) << json.status();
  const Struct fc = Parse(*json);
  int at_dateline = 0;
  for (const auto& f : fc.fields().at("features").list_value().values()) {
    const auto& lines =
        f.struct_value().fields().at("geometry").struct_value().fields().at("coordinates");
    for (const auto& line : lines.list_value().values()) {
      const double a = line.list_value().values(0).list_value().values(0).number_value();
      const double b = line.list_value().values(1).list_value().values(0).number_value();
      EXPECT_GE(a, -180);
      EXPECT_LE(a, 180);
      EXPECT_LE(std::abs(a - b), 1.0) << a << " " << b;  // never a segment across the globe
      at_dateline += std::abs(std::abs(a) - 180) < 1e-9 || std::abs(std::abs(b) - 180) < 1e-9;
      const double lat = line.list_value().values(0).list_value().values(1).number_value();
      const double want_m = kRadiusM + kUmax * f.struct_value()
                                                   .fields()
                                                   .at("properties")
                                                   .struct_value()
                                                   .fields()
                                                   .at("ttr_s")
                                                   .number_value();
      EXPECT_LT(std::abs(GreatCircleDistanceM(a, lat, 180, 60) - want_m), 6000.0);
    }
  }
  // Each of the 4 circles crosses the date line twice, each crossing split into two ends.
  EXPECT_GE(at_dateline, 8);
}

TEST(Isochrones, TimeOutsideTheValueFunctionIsOutOfRange) {
  const ValueFunction vf = StillWater(0);
  EXPECT_TRUE(absl::IsOutOfRange(IsochronesGeoJson(vf, kT0 - 3600, 3600).status()));
  auto expired = IsochronesGeoJson(vf, kT0, 3600, [] { return true; });
  EXPECT_TRUE(absl::IsDeadlineExceeded(expired.status()));
}

}  // namespace
}  // namespace hh::serving
