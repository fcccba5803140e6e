// End-to-end tests of the hitchhiked daemon: the real binary on loopback ports, driven over REST,
// gRPC and the hitchhike CLI, on the GOFS sample forecast.
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/time_util.h>
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "cli_util.h"
#include "hitchhike/v1/forecast.grpc.pb.h"
#include "hitchhike/v1/mission.pb.h"
#include "hitchhike/v1/planning.grpc.pb.h"
#include "hitchhike/v1/vessel.pb.h"
#include "server/serving/wire/sbd.h"
#include "server_util.h"
#include "tests/temp_dir.h"

namespace hh::test {
namespace {

namespace v1 = ::hitchhike::v1;
using google::protobuf::util::TimeUtil;

const char kGofs[] = HH_SHARED_DATA_DIR "/hycom/gofs31_glby008_wa-coast_3h.nc";
const char kMission[] = "/v1/operators/acme/missions/m1";
const char kMissionBody[] =
    R"({"mission_id":"m1","target":{"lon_deg":-125.3,"lat_deg":47.6},"target_radius_m":5000,)"
    R"("u_max_mps":0.5,"objective":"NAVIGATION"})";

std::string HeadingBody(double lon, double lat, const std::string& time) {
  return absl::StrCat(R"({"position":{"lon_deg":)", lon, R"(,"lat_deg":)", lat, R"(},"time":")",
                      time, R"("})");
}

class ServerE2eTest : public ServerFixture {
 protected:
  void StartServer(std::vector<std::string> extra = {}) {
    server_ = std::make_unique<ServerProcess>();
    std::string error;
    ASSERT_TRUE(
        server_->Start(data_, Path(absl::StrCat("server", ++starts_, ".log")), extra, &error))
        << error;
  }

  void ImportGofs() {
    RunOk({"--server", server_->grpc_target(), "--api-key", acme_, "forecasts", "import", "--file",
           kGofs, "--wait", "--json"});
  }

  void CreateMission() {
    RestResult r = Rest("POST", "/v1/operators/acme/missions", acme_, kMissionBody);
    ASSERT_EQ(r.status, 200) << r.body;
  }

  // Polls the mission until READY (120 s: sanitizer builds solve slowly); returns it.
  v1::Mission WaitReady() {
    v1::Mission m;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (std::chrono::steady_clock::now() < deadline) {
      RestResult r = Rest("GET", kMission, acme_);
      m.Clear();
      EXPECT_EQ(r.status, 200) << r.body;
      if (r.status == 200 && ParseJson(r.body, &m) && m.value_state() == v1::Mission::READY) {
        return m;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ADD_FAILURE() << "mission not READY after 120 s: " << m.ShortDebugString() << "\nlog:\n"
                  << server_->Log();
    return m;
  }

  v1::HeadingAnswer RestHeading(double lon, double lat, const std::string& time) {
    RestResult r =
        Rest("POST", absl::StrCat(kMission, ":computeHeading"), acme_, HeadingBody(lon, lat, time));
    v1::HeadingAnswer a;
    EXPECT_EQ(r.status, 200) << r.body;
    EXPECT_TRUE(ParseJson(r.body, &a)) << r.body;
    return a;
  }

  void ExpectHealthy() {
    RestResult h = RestCall(server_->http_port(), "GET", "/v1/health", "", "", false);
    EXPECT_EQ(h.status, 200) << h.body;
    EXPECT_NE(h.body.find(R"("status":"SERVING")"), std::string::npos) << h.body;
  }

  // Two synthetic forecast cycles (issued 2024-01-01 and 2024-01-02, 5-day horizons) over a 2 deg
  // box at `resolution_deg`: every time from 2024-01-02 to 2024-01-06 is valid in both.
  std::vector<std::string> SynthCycles(const std::string& dir, double resolution_deg) {
    RunOk({"synth", "ocean", "--region", "-90,24,-88,26", "--start", "2024-01-01T00:00:00Z",
           "--days", "2", "--resolution-deg", absl::StrCat(resolution_deg), "--out-dir", dir});
    std::vector<std::string> files;
    for (const char* day : {"20240101", "20240102"}) {
      for (const auto& e :
           std::filesystem::directory_iterator(absl::StrCat(dir, "/forecasts/", day))) {
        files.push_back(e.path().string());
      }
    }
    return files;
  }

  int starts_ = 0;
};

void ExpectRestError(const RestResult& r, int code, const std::string& status) {
  EXPECT_EQ(r.status, code) << r.body;
  EXPECT_EQ(ErrorStatus(r.body), status) << r.body;
}

// Close within the CLI's printed precision (`query --json` rounds) or 1e-6 relative.
void ExpectNear(double got, double want, double printed_half_ulp, const std::string& what) {
  const double tol = std::max(1e-6 * std::fabs(want), printed_half_ulp * 1.000001);
  EXPECT_NEAR(got, want, tol) << what;
}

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

TEST_F(ServerE2eTest, InboxAndRestart) {
  const std::vector<std::string> flags = {"--inbox-poll-s", "0.2", "--inbox-min-age-s", "0.2"};
  ASSERT_NO_FATAL_FAILURE(StartServer(flags));
  ASSERT_NO_FATAL_FAILURE(CreateMission());
  {
    v1::Mission m;
    RestResult r = Rest("GET", kMission, acme_);
    ASSERT_TRUE(ParseJson(r.body, &m)) << r.body;
    EXPECT_EQ(m.value_state(), v1::Mission::PENDING);
  }
  std::filesystem::create_directories(absl::StrCat(data_, "/inbox"));
  const std::string tmp = absl::StrCat(data_, "/x.tmp");
  std::filesystem::copy_file(kGofs, tmp);
  std::filesystem::rename(tmp, absl::StrCat(data_, "/inbox/gofs.nc"));
  v1::Mission before = WaitReady();
  ASSERT_EQ(before.value_state(), v1::Mission::READY);
  const v1::HeadingAnswer a1 = RestHeading(-125.7, 48.3, "2023-03-02T15:00:00Z");

  server_->Kill(SIGKILL);
  const int status = server_->Wait();
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << status;
  ASSERT_NO_FATAL_FAILURE(StartServer(flags));

  v1::Mission after;
  RestResult r = Rest("GET", kMission, acme_);
  ASSERT_EQ(r.status, 200) << r.body;
  ASSERT_TRUE(ParseJson(r.body, &after)) << r.body;
  EXPECT_EQ(after.value_state(), v1::Mission::READY) << r.body;
  EXPECT_EQ(after.value_version(), before.value_version());
  EXPECT_EQ(after.value_provenance().computed_time(), before.value_provenance().computed_time())
      << r.body;
  const v1::HeadingAnswer a2 = RestHeading(-125.7, 48.3, "2023-03-02T15:00:00Z");
  EXPECT_EQ(a2.heading_deg(), a1.heading_deg());
  EXPECT_EQ(a2.ttr_s(), a1.ttr_s());
  EXPECT_EQ(a2.reachable(), a1.reachable());
  EXPECT_EQ(a2.provenance().value_version(), a1.provenance().value_version());
  EXPECT_EQ(a2.provenance().computed_time(), a1.provenance().computed_time());
}

const char kSynthMissionBody[] =
    R"({"mission_id":"m1","target":{"lon_deg":-88.7,"lat_deg":25.0},"target_radius_m":10000,)"
    R"("u_max_mps":0.5,"objective":"NAVIGATION"})";

TEST_F(ServerE2eTest, HotSwapUnderLoadSwitchesVersionOnceWithNoFailures) {
  // The swap does not depend on the resolution: a coarse grid keeps the second solve short. The
  // load threads pause 1 ms between calls. Unthrottled, they kept both cores busy, and the solver
  // runs niced, so a sanitizer build's second solve starved past the deadline.
  const std::vector<std::string> cycles = SynthCycles(Path("synth"), 0.1);
  ASSERT_EQ(cycles.size(), 2u);
  ASSERT_NO_FATAL_FAILURE(StartServer({"--rate-query-per-s", "0"}));
  RunOk({"--server", server_->grpc_target(), "--api-key", acme_, "forecasts", "import", "--file",
         cycles[0], "--wait"});
  // A 25 km target: the planning grid makes its cells at most half the target radius, so a 10 km
  // target would refine the grid to 0.045 deg whatever the forecast's resolution.
  const std::string body = absl::StrReplaceAll(kSynthMissionBody, {{"10000", "25000"}});
  ASSERT_EQ(Rest("POST", "/v1/operators/acme/missions", acme_, body).status, 200);
  ASSERT_EQ(WaitReady().value_version(), 1);

  std::atomic<bool> stop{false};
  struct Seen {
    int failures = 0, calls = 0, switches = 0, first = 0, last = 0;
    std::string error;
  };
  std::vector<Seen> seen(2);
  std::vector<std::thread> load;
  for (int t = 0; t < 2; ++t) {
    load.emplace_back([&, t] {
      auto stub = v1::PlanningService::NewStub(MakeChannel(server_->grpc_target()));
      v1::ComputeHeadingRequest req;
      req.set_mission("operators/acme/missions/m1");
      req.mutable_position()->set_lon_deg(-89.5);
      req.mutable_position()->set_lat_deg(25.2 + 0.01 * t);
      *req.mutable_time() = TimeUtil::SecondsToTimestamp(1704175200);  // 2024-01-02T06:00Z
      while (!stop.load()) {
        grpc::ClientContext ctx;
        PrepareContext(&ctx, acme_);
        v1::HeadingAnswer a;
        grpc::Status st = stub->ComputeHeading(&ctx, req, &a);
        ++seen[t].calls;
        if (!st.ok()) {
          ++seen[t].failures;
          seen[t].error = st.error_message();
          continue;
        }
        const int v = a.provenance().value_version();
        if (seen[t].first == 0) seen[t].first = v;
        if (seen[t].last != 0 && v != seen[t].last) ++seen[t].switches;
        seen[t].last = v;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    });
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  RunOk({"--server", server_->grpc_target(), "--api-key", acme_, "forecasts", "import", "--file",
         cycles[1], "--wait"});
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  v1::Mission m;
  while (std::chrono::steady_clock::now() < deadline) {
    m.Clear();
    if (ParseJson(Rest("GET", kMission, acme_).body, &m) && m.value_version() == 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(m.value_version(), 2) << "no version 2 after 120 s: " << m.ShortDebugString()
                                  << "\nlog:\n"
                                  << server_->Log();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  stop = true;
  for (auto& th : load) th.join();
  for (const Seen& s : seen) {
    EXPECT_GT(s.calls, 10);
    EXPECT_EQ(s.failures, 0) << s.error;
    EXPECT_EQ(s.first, 1);
    EXPECT_EQ(s.last, 2);
    EXPECT_EQ(s.switches, 1);  // 1 -> 2 exactly once, never back
  }
}

TEST_F(ServerE2eTest, KillDuringASolveKeepsTheLastGoodSnapshotAndRerunsTheJob) {
  // A fine grid so that the second solve runs long enough to be killed in the middle (a few
  // seconds optimised, with the nested TTR caps) and that its value file exceeds gRPC's default
  // 4 MB message. Sanitizer builds are ~5x slower: they use a grid with 12x less work, still
  // seconds per solve there, and leave the large export to the optimised build.
#ifdef HH_SANITIZED
  const double resolution_deg = 0.035;
  const bool large_value = false;
#else
  const double resolution_deg = 0.016;
  const bool large_value = true;
#endif
  const std::vector<std::string> cycles = SynthCycles(Path("synth"), resolution_deg);
  ASSERT_EQ(cycles.size(), 2u);
  const std::vector<std::string> flags = {"--scheme", "weno5", "--solve-threads", "1"};
  ASSERT_NO_FATAL_FAILURE(StartServer(flags));
  RunOk({"--server", server_->grpc_target(), "--api-key", acme_, "forecasts", "import", "--file",
         cycles[0], "--wait"});
  ASSERT_EQ(Rest("POST", "/v1/operators/acme/missions", acme_, kSynthMissionBody).status, 200);
  const v1::Mission good = WaitReady();
  ASSERT_EQ(good.value_version(), 1);
  RunOk({"--server", server_->grpc_target(), "--api-key", acme_, "forecasts", "import", "--file",
         cycles[1], "--wait"});
  // Wait until the solve on the new forecast is running, then kill -9.
  std::string op;
  bool running = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!running && std::chrono::steady_clock::now() < deadline) {
    v1::Mission m;
    ASSERT_TRUE(ParseJson(Rest("GET", kMission, acme_).body, &m));
    op = m.latest_operation();
    RestResult r = Rest("GET", absl::StrCat("/v1/", op), acme_);
    running = r.status == 200 && r.body.find(R"("state":"RUNNING")") != std::string::npos;
    if (!running) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(running) << "the second solve never ran";
  server_->Kill(SIGKILL);
  server_->Wait();

  ASSERT_NO_FATAL_FAILURE(StartServer(flags));
  v1::Mission after;
  ASSERT_TRUE(ParseJson(Rest("GET", kMission, acme_).body, &after));
  EXPECT_EQ(after.value_state(), v1::Mission::READY);
  EXPECT_EQ(after.value_version(), 1);  // the last good snapshot, straight from storage
  EXPECT_EQ(after.value_provenance().computed_time(), good.value_provenance().computed_time());
  RestResult h = Rest("POST", absl::StrCat(kMission, ":computeHeading"), acme_,
                      HeadingBody(-89.5, 25.2, "2024-01-02T06:00:00Z"));
  EXPECT_EQ(h.status, 200) << h.body;
  // The killed job runs again, under the same operation name, and publishes version 2.
  RestResult rerun = Rest("GET", absl::StrCat("/v1/", op), acme_);
  EXPECT_EQ(rerun.status, 200) << rerun.body;
  EXPECT_NE(rerun.body.find(R"("trigger":"restart")"), std::string::npos) << rerun.body;
  const auto deadline2 = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  v1::Mission m;
  while (std::chrono::steady_clock::now() < deadline2) {
    ASSERT_TRUE(ParseJson(Rest("GET", kMission, acme_).body, &m));
    if (m.value_version() == 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_EQ(m.value_version(), 2) << server_->Log();
  // The value function (larger than gRPC's default 4 MB message when large_value) exports.
  const std::string nc = Path("big.nc");
  RunOk({"--server", server_->grpc_target(), "--api-key", acme_, "export", "--mission",
         "operators/acme/missions/m1", "--format", "netcdf", "--out", nc});
  if (large_value) {
    EXPECT_GT(std::filesystem::file_size(nc), 4u << 20);
  }
  RunOk({"query", "--value", nc, "--lon", "-89.5", "--lat", "25.2", "--time",
         "2024-01-02T06:00:00Z", "--json"});
}

TEST_F(ServerE2eTest, SigtermDrainsAndExitsZero) {
  ASSERT_NO_FATAL_FAILURE(StartServer());
  ASSERT_NO_FATAL_FAILURE(ImportGofs());
  ASSERT_NO_FATAL_FAILURE(CreateMission());
  WaitReady();
  // A request in flight when SIGTERM arrives still completes. How long an export takes on this
  // machine right now (sanitizers, parallel tests) is measured first, and SIGTERM is sent a
  // third of the way into the second one, so that it is in flight and not yet answered.
  const std::string export_path = absl::StrCat(kMission, ":export?format=NETCDF");
  const auto w0 = std::chrono::steady_clock::now();
  ASSERT_EQ(Rest("GET", export_path, acme_).status, 200);
  const auto took = std::chrono::steady_clock::now() - w0;
  std::thread slow([&] {
    RestResult r = Rest("GET", export_path, acme_);
    EXPECT_EQ(r.status, 200) << r.body.substr(0, 200);
  });
  std::this_thread::sleep_for(
      std::max<std::chrono::steady_clock::duration>(std::chrono::milliseconds(5), took / 3));
  const auto t0 = std::chrono::steady_clock::now();
  server_->Kill(SIGTERM);
  slow.join();
  const int status = server_->Wait();
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status << "\n" << server_->Log();
  EXPECT_LT(dt, 25.0);
  EXPECT_NE(server_->Log().find(R"("msg":"stopped")"), std::string::npos) << server_->Log();
  // Every log line is one JSON object.
  for (const std::string& line : NonEmptyLines(server_->Log())) {
    google::protobuf::Struct s;
    EXPECT_TRUE(ParseJson(line, &s)) << line;
  }
}

TEST_F(ServerE2eTest, TlsOnBothPorts) {
  const std::string cert = Path("cert.pem"), key = Path("key.pem");
  std::filesystem::create_directories(Path("openssl"));
  RunResult gen = RunCommand(
      "/usr/bin/openssl",
      {"req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", key, "-out", cert, "-days", "2",
       "-subj", "/CN=localhost", "-addext", "subjectAltName=DNS:localhost,IP:127.0.0.1"},
      Path("openssl"));
  ASSERT_EQ(gen.exit_code, 0) << gen.err;
  ASSERT_NO_FATAL_FAILURE(StartServer({"--tls-cert", cert, "--tls-key", key}));
  httplib::SSLClient https("127.0.0.1", server_->http_port());
  https.set_ca_cert_path(cert.c_str());
  https.enable_server_certificate_verification(true);
  auto r = https.Get("/v1/health");
  ASSERT_TRUE(r) << httplib::to_string(r.error());
  EXPECT_EQ(r->status, 200);
  // Plain HTTP to the TLS port fails.
  httplib::Client plain("127.0.0.1", server_->http_port());
  plain.set_read_timeout(2);
  auto p = plain.Get("/v1/health");
  EXPECT_TRUE(!p || p->status != 200);
  grpc::SslCredentialsOptions so;
  so.pem_root_certs = ReadWhole(cert);
  auto channel = grpc::CreateChannel(server_->grpc_target(), grpc::SslCredentials(so));
  auto stub = v1::ForecastService::NewStub(channel);
  grpc::ClientContext ctx;
  PrepareContext(&ctx, acme_);
  v1::ListForecastsResponse resp;
  grpc::Status st = stub->ListForecasts(&ctx, v1::ListForecastsRequest(), &resp);
  EXPECT_TRUE(st.ok()) << st.error_message();
}

// Waits for one completion-queue event with tag `want`.
bool Await(grpc::CompletionQueue& cq, void* want) {
  void* tag = nullptr;
  bool ok = false;
  const auto deadline = std::chrono::system_clock::now() + std::chrono::seconds(10);
  return cq.AsyncNext(&tag, &ok, deadline) == grpc::CompletionQueue::GOT_EVENT && tag == want && ok;
}

TEST_F(ServerE2eTest, StandardHealthAndReflectionServices) {
  ASSERT_NO_FATAL_FAILURE(StartServer());
  auto channel = MakeChannel(server_->grpc_target());
  grpc::GenericStub stub(channel);
  grpc::CompletionQueue cq;
  int t1, t2, t3, t4;
  {
    // grpc.health.v1.Health/Check with an empty HealthCheckRequest (service "").
    grpc::ClientContext ctx;
    grpc::ByteBuffer req, resp;
    grpc::Slice empty("", 0);
    req = grpc::ByteBuffer(&empty, 1);
    auto call = stub.PrepareUnaryCall(&ctx, "/grpc.health.v1.Health/Check", req, &cq);
    call->StartCall();
    grpc::Status st;
    call->Finish(&resp, &st, &t1);
    ASSERT_TRUE(Await(cq, &t1));
    ASSERT_TRUE(st.ok()) << st.error_message();
    std::vector<grpc::Slice> slices;
    ASSERT_TRUE(resp.Dump(&slices).ok());
    std::string bytes;
    for (const auto& sl : slices)
      bytes.append(reinterpret_cast<const char*>(sl.begin()), sl.size());
    EXPECT_EQ(bytes, std::string("\x08\x01", 2));  // status: SERVING (1)
  }
  {
    // grpc.reflection.v1alpha list_services (field 7, empty string).
    grpc::ClientContext ctx;
    auto call = stub.PrepareCall(
        &ctx, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", &cq);
    call->StartCall(&t1);
    ASSERT_TRUE(Await(cq, &t1));
    grpc::Slice list_services("\x3a\x00", 2);
    grpc::ByteBuffer req(&list_services, 1), resp;
    call->Write(req, &t2);
    ASSERT_TRUE(Await(cq, &t2));
    call->Read(&resp, &t3);
    ASSERT_TRUE(Await(cq, &t3));
    std::vector<grpc::Slice> slices;
    ASSERT_TRUE(resp.Dump(&slices).ok());
    std::string bytes;
    for (const auto& sl : slices)
      bytes.append(reinterpret_cast<const char*>(sl.begin()), sl.size());
    for (const char* svc : {"hitchhike.v1.PlanningService", "hitchhike.v1.MissionService",
                            "hitchhike.v1.VesselService", "hitchhike.v1.ForecastService",
                            "hitchhike.v1.OperationsService", "grpc.health.v1.Health"}) {
      EXPECT_NE(bytes.find(svc), std::string::npos) << svc;
    }
    call->WritesDone(&t4);
    ASSERT_TRUE(Await(cq, &t4));
    grpc::Status st;
    call->Finish(&st, &t4);
    Await(cq, &t4);
  }
  cq.Shutdown();
}

TEST_F(ServerE2eTest, ClientSubcommandsAgainstTheServer) {
  ASSERT_NO_FATAL_FAILURE(StartServer());
  ASSERT_NO_FATAL_FAILURE(ImportGofs());
  ASSERT_NO_FATAL_FAILURE(CreateMission());
  WaitReady();
  const std::vector<std::string> c = {"--server", server_->grpc_target(), "--api-key", acme_};
  auto cli = [&](std::vector<std::string> args) {
    args.insert(args.begin(), c.begin(), c.end());
    return RunOk(args).out;
  };
  const std::string m = "operators/acme/missions/m1", v = "operators/acme/vessels/v1";
  v1::Vessel reg;
  ASSERT_TRUE(ParseJson(
      cli({"vessels", "register", "--operator", "acme", "--id", "v1", "--mission", m, "--json"}),
      &reg));
  EXPECT_EQ(reg.name(), v);
  EXPECT_GT(reg.sbd_handle(), 0u);
  cli({"vessels", "report", "--vessel", v, "--lon", "-125.7", "--lat", "48.3", "--time",
       "2023-03-02T15:00:00Z", "--json"});
  const v1::HeadingAnswer want = RestHeading(-125.7, 48.3, "2023-03-02T15:00:00Z");
  v1::HeadingAnswer by_vessel;
  ASSERT_TRUE(ParseJson(cli({"heading", "--vessel", v, "--json"}), &by_vessel));
  EXPECT_EQ(by_vessel.heading_deg(), want.heading_deg());
  EXPECT_EQ(by_vessel.ttr_s(), want.ttr_s());
  v1::ListVesselsResponse vessels;
  ASSERT_TRUE(ParseJson(cli({"vessels", "list", "--operator", "acme", "--json"}), &vessels));
  ASSERT_EQ(vessels.vessels_size(), 1);
  EXPECT_EQ(vessels.vessels(0).heading_deg(), want.heading_deg());  // GetVessel carries the plan
  EXPECT_EQ(vessels.vessels(0).ttr_s(), want.ttr_s());

  // Schedule: 48 half-hour steps, the SBD bytes on disk decode to the JSON steps.
  const std::string sbd = Path("schedule.sbd");
  v1::HeadingSchedule sched;
  ASSERT_TRUE(ParseJson(cli({"schedule", "--vessel", v, "--horizon-hours", "24", "--step-s", "1800",
                             "--sbd-out", sbd, "--json"}),
                        &sched));
  ASSERT_EQ(sched.steps_size(), 48);
  const std::string bytes = ReadWhole(sbd);
  EXPECT_LE(bytes.size(), 270u);
  auto msg = wire::DecodeHeadingSchedule(bytes);
  ASSERT_TRUE(msg.ok()) << msg.status();
  ASSERT_EQ(msg->steps.size(), 48u);
  EXPECT_EQ(msg->vessel_handle, reg.sbd_handle());
  for (int k = 0; k < 48; ++k) {
    EXPECT_LE(
        std::abs(std::remainder(msg->steps[k].heading_deg - sched.steps(k).heading_deg(), 360.0)),
        wire::kHeadingQuantumDeg / 2 + 1e-9);
  }
  EXPECT_EQ(sched.steps(0).heading_deg(), want.heading_deg());

  // TTR window, GeoJSON export, forecasts list, mission list and delete.
  v1::TimeToReachResponse ttr;
  ASSERT_TRUE(ParseJson(cli({"ttr", "--mission", m, "--lon", "-125.7", "--lat", "48.3", "--time",
                             "2023-03-02T15:00:00Z", "--window-start", "2023-03-02T12:00:00Z",
                             "--window-end", "2023-03-02T18:00:00Z", "--json"}),
                        &ttr));
  EXPECT_EQ(ttr.window_size(), 7);
  const std::string geo = Path("iso.json");
  cli({"export", "--mission", m, "--format", "geojson", "--out", geo, "--isochrone-hours", "6"});
  google::protobuf::Struct fc;
  ASSERT_TRUE(ParseJson(ReadWhole(geo), &fc));
  EXPECT_EQ(fc.fields().at("type").string_value(), "FeatureCollection");
  EXPECT_GT(fc.fields().at("features").list_value().values_size(), 0);
  v1::ListForecastsResponse forecasts;
  ASSERT_TRUE(ParseJson(cli({"forecasts", "list", "--json"}), &forecasts));
  ASSERT_EQ(forecasts.forecasts_size(), 1);
  EXPECT_EQ(forecasts.forecasts(0).source(), "hycom");
  v1::ListMissionsResponse missions;
  ASSERT_TRUE(ParseJson(cli({"missions", "list", "--operator", "acme", "--json"}), &missions));
  ASSERT_EQ(missions.missions_size(), 1);
  cli({"missions", "delete", m});
  EXPECT_EQ(Rest("GET", kMission, acme_).status, 404);
}

}  // namespace
}  // namespace hh::test
