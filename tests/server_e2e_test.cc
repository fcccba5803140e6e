// End-to-end tests of the hitchhiked daemon's API: the real binary on loopback ports, driven over
// REST, gRPC and the hitchhike CLI on the GOFS sample forecast (fixture: server_e2e_fixture.h):
// the whole flow, tenants, malformed inputs, limits, and a bad flag that stops the start. The
// daemon's lifecycle is in server_lifecycle_e2e_test.cc, its transports in
// server_transport_e2e_test.cc.
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/time_util.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "hitchhike/v1/forecast.grpc.pb.h"
#include "hitchhike/v1/mission.pb.h"
#include "hitchhike/v1/planning.grpc.pb.h"
#include "tests/cli_util.h"
#include "tests/server_e2e_fixture.h"
#include "tests/server_util.h"
#include "tests/temp_dir.h"

namespace hh::test {
namespace {

namespace v1 = ::hitchhike::v1;
using google::protobuf::util::TimeUtil;

// A bad scheme name stops the start with the accepted names (solver_presets.h), instead of
// serving with a silent fallback.
TEST(ServerFlags, ABadSchemeNameStopsTheStart) {
  const std::string dir = test::FreshTestDir("bad-scheme");
  for (const auto& flag : {std::vector<std::string>{"--scheme", "weno7"},
                           std::vector<std::string>{"--time-scheme", "rk9"}}) {
    ServerProcess p;
    std::string error;
    EXPECT_FALSE(p.Start(dir + "/data", dir + "/log", flag, &error, 20));
    EXPECT_NE(error.find("(status 512)"), std::string::npos) << error;  // exit code 2
    EXPECT_NE(error.find(flag[1]), std::string::npos) << error;
    EXPECT_NE(error.find(flag[1] == "weno7" ? "weno3" : "rk3"), std::string::npos) << error;
  }
}

TEST_F(ServerE2eTest, EndToEnd) {
  ASSERT_NO_FATAL_FAILURE(StartServer());
  ASSERT_NO_FATAL_FAILURE(ImportGofs());
  ASSERT_NO_FATAL_FAILURE(CreateMission());
  v1::Mission m = WaitReady();
  ASSERT_EQ(m.value_state(), v1::Mission::READY);
  EXPECT_EQ(m.value_version(), 1);

  const std::string nc = Path("value.nc");
  RunOk({"--server", server_->grpc_target(), "--api-key", acme_, "export", "--mission",
         "operators/acme/missions/m1", "--format", "netcdf", "--out", nc});
  ASSERT_TRUE(std::filesystem::exists(nc));

  auto stub = v1::PlanningService::NewStub(MakeChannel(server_->grpc_target()));
  struct Point {
    double lon, lat;
    std::string time;
  };
  const std::vector<Point> points = {{-125.7, 48.3, "2023-03-02T15:00:00Z"},
                                     {-125.0, 48.0, "2023-03-02T18:00:00Z"},
                                     {-125.2, 48.2, "2023-03-03T00:00:00Z"}};
  for (const Point& p : points) {
    SCOPED_TRACE(absl::StrCat(p.lon, ",", p.lat, " ", p.time));
    v1::ComputeHeadingRequest req;
    req.set_mission("operators/acme/missions/m1");
    req.mutable_position()->set_lon_deg(p.lon);
    req.mutable_position()->set_lat_deg(p.lat);
    ASSERT_TRUE(TimeUtil::FromString(p.time, req.mutable_time()));
    v1::HeadingAnswer g;
    {
      grpc::ClientContext ctx;
      PrepareContext(&ctx, acme_);
      grpc::Status st = stub->ComputeHeading(&ctx, req, &g);
      ASSERT_TRUE(st.ok()) << st.error_message();
    }
    v1::HeadingAnswer r = RestHeading(p.lon, p.lat, p.time);
    // gRPC and REST agree exactly.
    EXPECT_EQ(g.heading_deg(), r.heading_deg());
    EXPECT_EQ(g.thrust_fraction(), r.thrust_fraction());
    EXPECT_EQ(g.ttr_s(), r.ttr_s());
    EXPECT_EQ(g.reachable(), r.reachable());
    EXPECT_EQ(g.closest_approach_m(), r.closest_approach_m());
    EXPECT_EQ(g.arrival_time().seconds(), r.arrival_time().seconds());
    EXPECT_EQ(g.arrival_time().nanos(), r.arrival_time().nanos());
    EXPECT_EQ(g.provenance().forecast_id(), "fc-hycom-20230302T1200Z-d182e7c1");
    EXPECT_EQ(g.provenance().value_version(), 1);

    // ... and the offline query on the exported NetCDF gives the same answer.
    RunResult q = RunOk({"query", "--value", nc, "--lon", absl::StrCat(p.lon), "--lat",
                         absl::StrCat(p.lat), "--time", p.time, "--json"});
    google::protobuf::Struct s;
    ASSERT_TRUE(ParseJson(q.out, &s)) << q.out;
    const auto& f = s.fields();
    ASSERT_TRUE(f.contains("reachable") && f.contains("ttr_s") && f.contains("heading_deg"))
        << q.out;
    EXPECT_EQ(f.at("reachable").bool_value(), g.reachable()) << q.out;
    // All three points are chosen reachable, so every number is compared.
    EXPECT_TRUE(g.reachable());
    ExpectNear(g.ttr_s(), f.at("ttr_s").number_value(), 0.05, "ttr_s");
    ExpectNear(g.heading_deg(), f.at("heading_deg").number_value(), 0.0005, "heading_deg");
    ExpectNear(g.thrust_fraction(), f.at("thrust_fraction").number_value(), 0.0005, "thrust");

    // GetTimeToReach: hourly window whose first sample is ComputeHeading's ttr.
    v1::TimeToReachRequest tr;
    tr.set_mission(req.mission());
    *tr.mutable_position() = req.position();
    *tr.mutable_time() = req.time();
    *tr.mutable_window_start() = req.time();
    *tr.mutable_window_end() = req.time() + TimeUtil::SecondsToDuration(3 * 3600);
    v1::TimeToReachResponse tresp;
    {
      grpc::ClientContext ctx;
      PrepareContext(&ctx, acme_);
      grpc::Status st = stub->GetTimeToReach(&ctx, tr, &tresp);
      ASSERT_TRUE(st.ok()) << st.error_message();
    }
    ASSERT_GE(tresp.window_size(), 2);
    EXPECT_EQ(tresp.window(0).start_time(), req.time());
    for (int i = 1; i < tresp.window_size(); ++i) {
      EXPECT_EQ(TimeUtil::DurationToSeconds(tresp.window(i).start_time() -
                                            tresp.window(i - 1).start_time()),
                3600)
          << i;
    }
    EXPECT_EQ(tresp.window(0).reachable(), g.reachable());
    if (g.reachable()) {
      EXPECT_NEAR(tresp.window(0).ttr_s(), g.ttr_s(), 1e-9 * std::fabs(g.ttr_s()));
    }
  }

  ExpectHealthy();
  RestResult metrics = RestCall(server_->http_port(), "GET", "/metrics", "", "", false);
  EXPECT_EQ(metrics.status, 200);
  EXPECT_NE(
      metrics.body.find(R"(hh_requests_total{transport="http",method="ComputeHeading",code="OK"})"),
      std::string::npos)
      << metrics.body;
}

TEST_F(ServerE2eTest, Tenants) {
  ASSERT_NO_FATAL_FAILURE(StartServer());
  ASSERT_NO_FATAL_FAILURE(CreateMission());
  RestResult v = Rest("POST", "/v1/operators/acme/vessels", acme_,
                      R"({"vessel_id":"v1","mission":"operators/acme/missions/m1"})");
  ASSERT_EQ(v.status, 200) << v.body;

  RestResult get = Rest("GET", kMission, other_);
  ExpectRestError(get, 403, "PERMISSION_DENIED");
  ExpectRestError(Rest("POST", absl::StrCat(kMission, ":computeHeading"), other_,
                       HeadingBody(-125.7, 48.3, "2023-03-02T15:00:00Z")),
                  403, "PERMISSION_DENIED");
  ExpectRestError(Rest("GET", "/v1/operators/acme/vessels/v1", other_), 403, "PERMISSION_DENIED");
  ExpectRestError(Rest("GET", "/v1/operators/acme/missions", other_), 403, "PERMISSION_DENIED");

  RestResult own = Rest("GET", "/v1/operators/other/missions", other_);
  EXPECT_EQ(own.status, 200) << own.body;
  EXPECT_EQ(own.body.find("acme"), std::string::npos) << own.body;
  EXPECT_EQ(own.body.find("m1"), std::string::npos) << own.body;

  // No existence oracle: the same denial for a mission that does not exist.
  RestResult missing = Rest("GET", "/v1/operators/acme/missions/nope", other_);
  ExpectRestError(missing, 403, "PERMISSION_DENIED");
  EXPECT_FALSE(ErrorMessage(get.body).empty());
  // The message names the requested resource; apart from that it is identical.
  std::string masked = ErrorMessage(missing.body);
  const size_t pos = masked.find("missions/nope");
  ASSERT_NE(pos, std::string::npos) << masked;
  masked.replace(pos, std::string("missions/nope").size(), "missions/m1");
  EXPECT_EQ(masked, ErrorMessage(get.body));
  EXPECT_EQ(missing.body.size() - 2, get.body.size()) << missing.body << "\n" << get.body;
}

TEST_F(ServerE2eTest, MalformedInputs) {
  ASSERT_NO_FATAL_FAILURE(StartServer());
  ASSERT_NO_FATAL_FAILURE(ImportGofs());
  ASSERT_NO_FATAL_FAILURE(CreateMission());
  ASSERT_EQ(WaitReady().value_state(), v1::Mission::READY);
  const std::string heading = absl::StrCat(kMission, ":computeHeading");

  ExpectRestError(Rest("POST", heading, acme_, "{not json"), 400, "INVALID_ARGUMENT");
  ExpectRestError(
      Rest("POST", heading, acme_,
           R"({"position":{"lon_deg":"x","lat_deg":48.3},"time":"2023-03-02T15:00:00Z"})"),
      400, "INVALID_ARGUMENT");
  ExpectRestError(Rest("POST", heading, acme_, HeadingBody(-130.0, 48.3, "2023-03-02T15:00:00Z")),
                  400, "OUT_OF_RANGE");
  ExpectRestError(Rest("POST", heading, acme_, HeadingBody(-125.7, 48.3, "2023-03-10T00:00:00Z")),
                  400, "OUT_OF_RANGE");
  ExpectRestError(Rest("GET", "/v1/operators/acme/missions/nope", acme_), 404, "NOT_FOUND");
  ExpectRestError(Rest("POST", "/v1/operators/acme/missions/nope:computeHeading", acme_,
                       HeadingBody(-125.7, 48.3, "2023-03-02T15:00:00Z")),
                  404, "NOT_FOUND");
  ExpectRestError(RestCall(server_->http_port(), "GET", kMission, "", "", false), 401,
                  "UNAUTHENTICATED");
  ExpectRestError(Rest("GET", kMission, ""), 401, "UNAUTHENTICATED");
  ExpectRestError(Rest("POST", "/v1/operators/acme/missions", acme_,
                       R"({"mission_id":"Bad_ID","target":{"lon_deg":-125.3,"lat_deg":47.6},)"
                       R"("target_radius_m":5000,"u_max_mps":0.5,"objective":"NAVIGATION"})"),
                  400, "INVALID_ARGUMENT");

  // A non-admin key may not import forecasts.
  auto fstub = v1::ForecastService::NewStub(MakeChannel(server_->grpc_target()));
  v1::ImportForecastRequest imp;
  imp.set_content(ReadWhole(kGofs));
  imp.set_filename("gofs.nc");
  v1::Operation op;
  grpc::ClientContext ctx;
  PrepareContext(&ctx, other_);
  grpc::Status st = fstub->ImportForecast(&ctx, imp, &op);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::PERMISSION_DENIED) << st.error_message();

  ExpectHealthy();
}

TEST_F(ServerE2eTest, Limits) {
  ASSERT_NO_FATAL_FAILURE(StartServer(
      {"--rate-vessel-per-s", "0.5", "--rate-vessel-burst", "2", "--max-request-bytes", "100000"}));
  ASSERT_NO_FATAL_FAILURE(CreateMission());
  RestResult v = Rest("POST", "/v1/operators/acme/vessels", acme_,
                      R"({"vessel_id":"v1","mission":"operators/acme/missions/m1"})");
  ASSERT_EQ(v.status, 200) << v.body;
  const std::string report = HeadingBody(-125.7, 48.3, "2023-03-02T15:00:00Z");
  for (int i = 0; i < 2; ++i) {
    RestResult r = Rest("POST", "/v1/operators/acme/vessels/v1:reportPosition", acme_, report);
    EXPECT_NE(r.status, 429) << i << " " << r.body;
    EXPECT_NE(r.status, 0) << r.body;
  }
  RestResult r = Rest("POST", "/v1/operators/acme/vessels/v1:reportPosition", acme_, report);
  ExpectRestError(r, 429, "RESOURCE_EXHAUSTED");
  auto it = r.headers.find("Retry-After");
  ASSERT_NE(it, r.headers.end()) << r.body;
  EXPECT_GE(std::atoi(it->second.c_str()), 1) << it->second;

  std::string big =
      absl::StrCat(R"({"mission_id":"m2","note":")", std::string(200000, 'a'), R"("})");
  RestResult too_big = Rest("POST", "/v1/operators/acme/missions", acme_, big);
  EXPECT_EQ(too_big.status, 413) << too_big.body.substr(0, 300);
  ExpectHealthy();
}

}  // namespace
}  // namespace hh::test
