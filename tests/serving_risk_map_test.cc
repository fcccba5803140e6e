// Regional stranding-risk maps in the server (solve_publisher.h, api_risk_map.cc): the solve job
// computes the mission's map after publishing its value; floating risk queries are answered from
// it (also past the forecast's end, within the map's horizons), closed-loop ones and explicit
// ensembles are not; ExportRiskMap gives GeoJSON contours and NetCDF; a restart maps the stored
// map and inevitable set again; another operator gets PERMISSION_DENIED; the error model is
// calibrated on the catalogue once a source has history.
#include <gtest/gtest.h>

#include <cmath>

#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "server/planning/flow/analytic.h"
#include "server/planning/geo/sphere.h"
#include "server/serving/api.h"
#include "server/serving/names.h"
#include "tests/serving_test_util.h"
#include "tests/temp_dir.h"
#include "tests/test_util.h"

namespace hh::serving {
namespace {

namespace v1 = hitchhike::v1;
using test::kT0;

constexpr char kMission[] = "operators/acme/missions/m1";
constexpr double kLat = 25.0;
constexpr double kCoastLon = -87.0;  // land from here east
constexpr double kU = 0.3;           // m/s east

BackendOptions MapOptions() {
  BackendOptions o;
  o.risk_map.members = 4;
  o.risk_map.spacing_deg = 0.25;
  o.risk_map.horizons_s = {86400, 3 * 86400.0, 5 * 86400.0};
  o.risk_map.dt_s = 1800;
  o.risk_map.start_step_s = 12 * 3600.0;  // starts at 0, 12 and 24 h (span 24 h)
  o.risk_map.error_rmse_mps = 0;          // every member is the forecast drift: crisp 0 or 1
  return o;
}

class RiskMapServingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::FreshTestDir("risk_map");
    ASSERT_TRUE(Open().ok());
    v1::Mission m;
    ASSERT_TRUE(rig_.api
                    ->CreateMission(acme_,
                                    test_rig::MissionRequest("operators/acme", "m1", -89.5, kLat,
                                                             15000, 0.5, v1::Mission::NAVIGATION),
                                    &m)
                    .ok());
    rig_.backend->WaitIdle();
  }

  absl::Status Open() {
    auto grid = LonLatGrid::FromBounds(-90, -86, 24, 26, 81, 41);
    auto flow = SampleFlow(UniformFlow(kU, 0), *grid, EvenTimes(kT0, 96 * 3600.0, 3 * 3600.0));
    if (!flow.ok()) return flow.status();
    return test_rig::Open(
        dir_, *flow, MapOptions(), &rig_,
        test_rig::LandBox{
            .lon_min_deg = kCoastLon, .lon_max_deg = -86, .lat_min_deg = 24, .lat_max_deg = 26});
  }

  absl::StatusOr<v1::StrandingRisk> Risk(
      double lon, double hours,
      v1::StrandingRiskRequest::Source source = v1::StrandingRiskRequest::SOURCE_UNSPECIFIED,
      v1::StrandingRiskRequest::Policy policy = v1::StrandingRiskRequest::FLOATING,
      int members = 0) {
    v1::StrandingRiskRequest r;
    r.set_mission(kMission);
    r.mutable_position()->set_lon_deg(lon);
    r.mutable_position()->set_lat_deg(kLat);
    *r.mutable_time() = FromUnixSeconds(kT0 + 3600);
    r.set_policy(policy);
    r.set_horizon_hours(hours);
    r.set_source(source);
    r.set_members(members);
    v1::StrandingRisk out;
    absl::Status s = rig_.api->GetStrandingRisk(acme_, r, &out);
    if (!s.ok()) return s;
    return out;
  }

  std::string dir_;
  test_rig::Rig rig_;
  Caller acme_{"k1", "acme", false};
  Caller other_{"k2", "other", false};
};

TEST_F(RiskMapServingTest, FloatingQueriesAreAnsweredFromTheMap) {
  // 0.2 deg off the coast the drift strands in about 20 h; 2.5 deg off it does not in 3 days.
  auto near = Risk(kCoastLon - 0.2, 72);
  ASSERT_TRUE(near.ok()) << near.status();
  EXPECT_EQ(near->source(), "regional-map");
  EXPECT_EQ(near->policy(), "floating");
  EXPECT_EQ(near->members(), 4);
  EXPECT_DOUBLE_EQ(near->probability(), 1);
  EXPECT_EQ(near->risk_level(), v1::StrandingRisk::HIGH);
  ASSERT_TRUE(near->has_forecast_time_to_strand_s());
  const double m_per_deg = GreatCircleDistanceM(0, kLat, 1, kLat);
  EXPECT_NEAR(near->forecast_time_to_strand_s(),
              0.15 * m_per_deg / kU + 0.05 * m_per_deg / kU * std::log(2.0), 1800 + 60);
  EXPECT_NEAR(near->nearest_obstacle_km(), 0.2 * m_per_deg / 1000, 0.5);
  EXPECT_TRUE(near->has_risk_map_cell());
  EXPECT_FALSE(near->provenance().forecast_id().empty());
  auto far = Risk(-89.5, 72);
  ASSERT_TRUE(far.ok()) << far.status();
  EXPECT_EQ(far->source(), "regional-map");
  EXPECT_DOUBLE_EQ(far->probability(), 0);
  EXPECT_FALSE(far->has_forecast_time_to_strand_s());
  EXPECT_EQ(far->risk_level(), v1::StrandingRisk::LOW);
  // 120 h reaches past the 96 h forecast: the map answers (its drifts hold the last slice), the
  // ensemble refuses.
  // From 87.9 W the drift needs about 83 h (every map cell around it 55-105 h).
  auto long_map = Risk(-87.9, 120);
  ASSERT_TRUE(long_map.ok()) << long_map.status();
  EXPECT_EQ(long_map->source(), "regional-map");
  EXPECT_DOUBLE_EQ(long_map->probability(), 1);
  EXPECT_EQ(Risk(-87.9, 120, v1::StrandingRiskRequest::ENSEMBLE).status().code(),
            absl::StatusCode::kOutOfRange);
}

TEST_F(RiskMapServingTest, ClosedLoopAndExplicitEnsemblesRunTheEnsemble) {
  auto explicit_members = Risk(kCoastLon - 0.2, 48, v1::StrandingRiskRequest::SOURCE_UNSPECIFIED,
                               v1::StrandingRiskRequest::FLOATING, 16);
  ASSERT_TRUE(explicit_members.ok());
  EXPECT_EQ(explicit_members->source(), "ensemble");
  EXPECT_EQ(explicit_members->members(), 16);
  auto closed = Risk(kCoastLon - 0.2, 48, v1::StrandingRiskRequest::SOURCE_UNSPECIFIED,
                     v1::StrandingRiskRequest::CLOSED_LOOP);
  ASSERT_TRUE(closed.ok());
  EXPECT_EQ(closed->source(), "ensemble");
  EXPECT_EQ(Risk(kCoastLon - 0.2, 48, v1::StrandingRiskRequest::REGIONAL_MAP,
                 v1::StrandingRiskRequest::CLOSED_LOOP)
                .status()
                .code(),
            absl::StatusCode::kInvalidArgument);
  // A horizon shorter than the map's first (24 h) cannot come from the map.
  auto short_h = Risk(kCoastLon - 0.2, 12, v1::StrandingRiskRequest::REGIONAL_MAP);
  EXPECT_EQ(short_h.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(short_h.status().message().find("horizon"), std::string::npos);
  auto short_auto = Risk(kCoastLon - 0.2, 12);
  ASSERT_TRUE(short_auto.ok());
  EXPECT_EQ(short_auto->source(), "ensemble");
}

TEST_F(RiskMapServingTest, ExportsContoursAndNetcdf) {
  v1::ExportRiskMapRequest r;
  r.set_mission(kMission);
  r.set_format(v1::ExportRiskMapRequest::GEOJSON);
  v1::ExportRiskMapResponse out;
  ASSERT_TRUE(rig_.api->ExportRiskMap(acme_, r, &out).ok());
  EXPECT_EQ(out.content_type(), "application/geo+json");
  EXPECT_EQ(out.map().members(), 4);
  EXPECT_EQ(out.map().horizon_hours_size(), 3);
  EXPECT_DOUBLE_EQ(out.map().spacing_deg(), 0.25);
  google::protobuf::Struct fc;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(out.data(), &fc).ok());
  const auto& features = fc.fields().at("features").list_value();
  ASSERT_EQ(features.values_size(), 4);
  // The 50 % contour of the 72 h horizon lies where the drift takes 72 h to the coast:
  // kU * 72 h = 0.7 deg plus the last cell's fade, within a map cell.
  const auto& half = features.values(3).struct_value();
  EXPECT_DOUBLE_EQ(
      half.fields().at("properties").struct_value().fields().at("probability").number_value(), 0.5);
  const auto& lines =
      half.fields().at("geometry").struct_value().fields().at("coordinates").list_value();
  ASSERT_GT(lines.values_size(), 0);
  const double m_per_deg = GreatCircleDistanceM(0, kLat, 1, kLat);
  const double d_deg = (72 * 3600.0 * kU - 0.05 * m_per_deg * std::log(2.0)) / m_per_deg + 0.05;
  for (const auto& line : lines.values()) {
    for (const auto& pt : line.list_value().values()) {
      EXPECT_NEAR(pt.list_value().values(0).number_value(), kCoastLon - d_deg, 0.25 + 0.05);
    }
  }
  r.set_horizon_hours(100);
  EXPECT_EQ(rig_.api->ExportRiskMap(acme_, r, &out).code(), absl::StatusCode::kInvalidArgument);
  r.set_horizon_hours(0);
  r.add_levels(1.5);
  EXPECT_EQ(rig_.api->ExportRiskMap(acme_, r, &out).code(), absl::StatusCode::kInvalidArgument);
  v1::ExportRiskMapRequest nc;
  nc.set_mission(kMission);
  nc.set_format(v1::ExportRiskMapRequest::NETCDF);
  ASSERT_TRUE(rig_.api->ExportRiskMap(acme_, nc, &out).ok());
  EXPECT_EQ(out.content_type(), "application/x-netcdf");
  EXPECT_EQ(out.data().substr(1, 3), "HDF");
  EXPECT_EQ(rig_.api->ExportRiskMap(other_, nc, &out).code(), absl::StatusCode::kPermissionDenied);
}

TEST_F(RiskMapServingTest, ARestartMapsTheStoredMapAndInevitableSetAgain) {
  auto inevitable_at = [&](double lon) -> std::optional<bool> {
    v1::ComputeHeadingRequest h;
    h.set_mission(kMission);
    h.mutable_position()->set_lon_deg(lon);
    h.mutable_position()->set_lat_deg(kLat);
    *h.mutable_time() = FromUnixSeconds(kT0 + 3600);
    v1::HeadingAnswer a;
    if (!rig_.api->ComputeHeading(acme_, h, &a).ok() || !a.has_inevitable()) return std::nullopt;
    return a.inevitable();
  };
  // 0.5 m/s of thrust beats the 0.3 m/s current: nowhere inevitable, but assessed.
  ASSERT_EQ(inevitable_at(kCoastLon - 0.2), std::optional<bool>(false));
  rig_.api.reset();
  rig_.backend.reset();
  ASSERT_TRUE(Open().ok());  // ingests the same file again: no new forecast, no new solve
  v1::ExportRiskMapRequest r;
  r.set_mission(kMission);
  r.set_format(v1::ExportRiskMapRequest::GEOJSON);
  v1::ExportRiskMapResponse out;
  const absl::Status s = rig_.api->ExportRiskMap(acme_, r, &out);
  ASSERT_TRUE(s.ok()) << s;
  auto near = Risk(kCoastLon - 0.2, 72);
  ASSERT_TRUE(near.ok());
  EXPECT_EQ(near->source(), "regional-map");
  EXPECT_EQ(inevitable_at(kCoastLon - 0.2), std::optional<bool>(false));
}

// A Backend without maps on kU east over 90..86 W, 24..26 N for 96 h at 6-hourly steps, with
// mission m1 solved.
void OpenUniformWithMission(const std::string& dir, test_rig::Rig* rig) {
  auto grid = LonLatGrid::FromBounds(-90, -86, 24, 26, 41, 21);
  auto flow = SampleFlow(UniformFlow(kU, 0), *grid, EvenTimes(kT0, 96 * 3600.0, 6 * 3600.0));
  ASSERT_TRUE(flow.ok());
  ASSERT_TRUE(test_rig::Open(dir, *flow, BackendOptions{}, rig).ok());
  v1::Mission m;
  ASSERT_TRUE(rig->api
                  ->CreateMission(Caller{"k1", "acme", false},
                                  test_rig::MissionRequest("operators/acme", "m1", -89.5, kLat,
                                                           15000, 0.5, v1::Mission::NAVIGATION),
                                  &m)
                  .ok());
  rig->backend->WaitIdle();
}

// A floating query of m1 at 88 W, 25 N, `hours_after` past kT0, over 24 h.
v1::StrandingRiskRequest FloatingQuery(double hours_after) {
  v1::StrandingRiskRequest q;
  q.set_mission(kMission);
  q.mutable_position()->set_lon_deg(-88);
  q.mutable_position()->set_lat_deg(kLat);
  *q.mutable_time() = FromUnixSeconds(kT0 + hours_after * 3600);
  q.set_policy(v1::StrandingRiskRequest::FLOATING);
  q.set_horizon_hours(24);
  return q;
}

TEST(RiskMapServingOff, WithoutMapsFloatingRunsTheEnsembleAndExportSaysWhy) {
  test_rig::Rig rig;
  ASSERT_NO_FATAL_FAILURE(OpenUniformWithMission(test::FreshTestDir("risk_map_off"), &rig));
  const Caller acme{"k1", "acme", false};
  v1::ExportRiskMapRequest r;
  r.set_mission(kMission);
  v1::ExportRiskMapResponse out;
  const absl::Status s = rig.api->ExportRiskMap(acme, r, &out);
  EXPECT_EQ(s.code(), absl::StatusCode::kNotFound);
  EXPECT_NE(s.message().find("--risk-map-members"), std::string::npos);
  v1::StrandingRiskRequest q = FloatingQuery(1);
  v1::StrandingRisk risk;
  ASSERT_TRUE(rig.api->GetStrandingRisk(acme, q, &risk).ok());
  EXPECT_EQ(risk.source(), "ensemble");
  q.set_source(v1::StrandingRiskRequest::REGIONAL_MAP);
  EXPECT_EQ(rig.api->GetStrandingRisk(acme, q, &risk).code(),
            absl::StatusCode::kFailedPrecondition);
}

// Two forecasts of one source a day apart, the second 0.1 m/s faster: the risk answers' error
// model is calibrated on them (RMSE 0.1 m/s at a day's lead), not the flag's default.
TEST(RiskCalibration, AnswersUseTheCatalogueCalibrationWhenASourceHasHistory) {
  const std::string dir = test::FreshTestDir("risk_calibration");
  test_rig::Rig rig;
  ASSERT_NO_FATAL_FAILURE(OpenUniformWithMission(dir, &rig));
  const Caller acme{"k1", "acme", false};
  v1::StrandingRiskRequest q = FloatingQuery(30);
  v1::StrandingRisk before;
  ASSERT_TRUE(rig.api->GetStrandingRisk(acme, q, &before).ok());
  EXPECT_NE(before.error_model().find("not calibrated"), std::string::npos);
  EXPECT_DOUBLE_EQ(before.error_rmse_mps(), 0.2);

  auto grid = LonLatGrid::FromBounds(-90, -86, 24, 26, 41, 21);
  auto second = SampleFlow(UniformFlow(kU + 0.1, 0), *grid,
                           EvenTimes(kT0 + 24 * 3600.0, 96 * 3600.0, 6 * 3600.0));
  ASSERT_TRUE(second.ok());
  ASSERT_TRUE(WriteCfCurrents(*second, dir + "/g.nc").ok());
  ASSERT_TRUE(rig.backend->IngestFiles({dir + "/g.nc"}, "", "", "").ok());
  rig.backend->WaitIdle();
  v1::StrandingRisk after;
  ASSERT_TRUE(rig.api->GetStrandingRisk(acme, q, &after).ok());
  EXPECT_NE(after.error_model().find("calibrated on 1 forecast pairs"), std::string::npos)
      << after.error_model();
  // The value is now on the second forecast (leads 6-30 h from its issue); the one bin of the
  // calibration (the first forecast's leads 24-48 h: 0.1 m/s) holds there.
  EXPECT_NEAR(after.error_rmse_mps(), 0.1, 1e-3) << after.error_model();
}

}  // namespace
}  // namespace hh::serving
