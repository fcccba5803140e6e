// The what-if service end to end on the real hitchhiked process: create over REST, poll over
// gRPC with progress rising, sane results, cancel, tenancy, and the same request through
// `hitchhike whatif` (remote --wait and offline --data-dir) giving the same results.
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/time_util.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "cli_util.h"
#include "hitchhike/v1/mission.pb.h"
#include "hitchhike/v1/operations.grpc.pb.h"
#include "hitchhike/v1/planning.grpc.pb.h"
#include "server_util.h"

namespace hh::test {
namespace {

namespace v1 = ::hitchhike::v1;
using google::protobuf::util::TimeUtil;

const char kMission[] = "operators/acme/missions/m1";

// Sanitizer builds run ~5x slower: a coarser ocean and a target twice as wide (the planning grid
// resolves the target radius with 2 cells, so the target sets the grid) keep the test well under
// a minute there.
#ifdef HH_SANITIZED
constexpr double kResolutionDeg = 0.08;
constexpr int kTargetRadiusM = 20000;
#else
constexpr double kResolutionDeg = 0.04;
constexpr int kTargetRadiusM = 10000;
#endif
const std::string kMissionBody = absl::StrCat(
    R"({"mission_id":"m1","target":{"lon_deg":-88.7,"lat_deg":25.0},"target_radius_m":)",
    kTargetRadiusM, R"(,"u_max_mps":0.5,"objective":"NAVIGATION"})");

// Two starts (the second 3 h later) and a 3-member ensemble.
const std::vector<std::string> kStarts = {"-89.5,25.2,2024-01-02T00:00:00Z",
                                          "-89.2,24.6,2024-01-02T03:00:00Z"};
constexpr char kWhatIfBody[] =
    R"({"starts":[{"lon_deg":-89.5,"lat_deg":25.2,"start_time":"2024-01-02T00:00:00Z"},)"
    R"({"lon_deg":-89.2,"lat_deg":24.6,"start_time":"2024-01-02T03:00:00Z"}],)"
    R"("controller":"mtr","t_max_hours":120,)"
    R"("ensemble":{"members":3,"error_rmse_mps":0.1,"seed":"5"}})";

class ServerWhatIfE2eTest : public ServerFixture {
 protected:
  // A server with the two synthetic cycles imported and mission m1 READY.
  void StartWithReadyMission() {
    RunOk({"synth", "ocean", "--region", "-90,24,-88,26", "--start", "2024-01-01T00:00:00Z",
           "--days", "2", "--resolution-deg", absl::StrCat(kResolutionDeg), "--out-dir",
           Path("synth")});
    server_ = std::make_unique<ServerProcess>();
    std::string error;
    ASSERT_TRUE(server_->Start(data_, Path("server.log"),
                               {"--rate-query-per-s", "0", "--whatif-sched-idle", "false"}, &error))
        << error;
    for (const char* day : {"20240101", "20240102"}) {
      for (const auto& e :
           std::filesystem::directory_iterator(Path(absl::StrCat("synth/forecasts/", day)))) {
        RunOk({"--server", server_->grpc_target(), "--api-key", acme_, "forecasts", "import",
               "--file", e.path().string(), "--wait"});
      }
    }
    ASSERT_EQ(Rest("POST", "/v1/operators/acme/missions", acme_, kMissionBody).status, 200);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (std::chrono::steady_clock::now() < deadline) {
      v1::Mission m;
      if (ParseJson(Rest("GET", absl::StrCat("/v1/", kMission), acme_).body, &m) &&
          m.value_state() == v1::Mission::READY) {
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    FAIL() << "mission not READY after 120 s; log:\n" << server_->Log();
  }

  grpc::Status GetOp(const std::string& key, const std::string& name, v1::Operation* op) {
    auto stub = v1::OperationsService::NewStub(MakeChannel(server_->grpc_target()));
    grpc::ClientContext ctx;
    PrepareContext(&ctx, key);
    v1::GetOperationRequest r;
    r.set_name(name);
    return stub->GetOperation(&ctx, r, op);
  }

  // Polls until done; returns the progress values seen.
  std::vector<double> WaitDone(const std::string& name, v1::Operation* op) {
    std::vector<double> seen;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
      grpc::Status st = GetOp(acme_, name, op);
      EXPECT_TRUE(st.ok()) << st.error_message();
      v1::WhatIfMetadata md;
      EXPECT_TRUE(op->metadata().UnpackTo(&md));
      seen.push_back(md.progress_percent());
      if (!st.ok() || op->done()) return seen;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ADD_FAILURE() << "what-if " << name << " not done after 60 s";
    return seen;
  }

  std::vector<std::string> WhatIfArgs() {
    std::vector<std::string> a = {"whatif"};
    for (const std::string& s : kStarts) {
      a.push_back("--start");
      a.push_back(s);
    }
    for (const char* f : {"--controller", "mtr", "--t-max-hours", "120", "--members", "3",
                          "--error-rmse-mps", "0.1", "--seed", "5", "--json"}) {
      a.push_back(f);
    }
    return a;
  }
};

void ExpectSameRuns(const v1::WhatIfResult& got, const v1::WhatIfResult& want,
                    const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(got.runs_size(), want.runs_size());
  EXPECT_EQ(got.truth_forecast_id(), want.truth_forecast_id());
  for (int k = 0; k < want.runs_size(); ++k) {
    SCOPED_TRACE(k);
    EXPECT_EQ(got.runs(k).start_index(), want.runs(k).start_index());
    EXPECT_EQ(got.runs(k).member(), want.runs(k).member());
    EXPECT_EQ(got.runs(k).status(), want.runs(k).status());
    EXPECT_EQ(got.runs(k).arrival_time().seconds(), want.runs(k).arrival_time().seconds());
    EXPECT_EQ(got.runs(k).min_distance_m(), want.runs(k).min_distance_m());
    EXPECT_EQ(got.runs(k).duration_hours(), want.runs(k).duration_hours());
  }
}

TEST_F(ServerWhatIfE2eTest, CreatePollCancelTenancyAndTheCliAgree) {
  ASSERT_NO_FATAL_FAILURE(StartWithReadyMission());
  const std::string url = absl::StrCat("/v1/", kMission, ":whatIf");

  // Validation comes back synchronously, naming the field.
  RestResult bad = Rest("POST", url, acme_, R"({"starts":[],"controller":"mtr"})");
  EXPECT_EQ(bad.status, 400) << bad.body;
  EXPECT_NE(ErrorMessage(bad.body).find("starts"), std::string::npos) << bad.body;
  bad = Rest("POST", url, acme_,
             R"({"starts":[{"lon_deg":-89.5,"lat_deg":25.2,"start_time":"2024-01-02T00:00:00Z"}],)"
             R"("controller":"warp"})");
  EXPECT_EQ(bad.status, 400) << bad.body;
  EXPECT_NE(ErrorMessage(bad.body).find("controller"), std::string::npos) << bad.body;
  EXPECT_EQ(Rest("POST", url, other_, kWhatIfBody).status, 403);

  // Create over REST, poll over gRPC.
  RestResult created = Rest("POST", url, acme_, kWhatIfBody);
  ASSERT_EQ(created.status, 200) << created.body;
  v1::Operation op;
  ASSERT_TRUE(ParseJson(created.body, &op)) << created.body;
  ASSERT_TRUE(op.name().rfind("operations/whatif-", 0) == 0) << op.name();
  // Another tenant can neither read nor cancel it.
  v1::Operation denied;
  EXPECT_EQ(GetOp(other_, op.name(), &denied).error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(Rest("POST", absl::StrCat("/v1/", op.name(), ":cancel"), other_, "{}").status, 403);
  EXPECT_EQ(Rest("GET", absl::StrCat("/v1/", op.name()), other_).status, 403);

  const std::vector<double> progress = WaitDone(op.name(), &op);
  ASSERT_TRUE(op.done());
  ASSERT_TRUE(op.has_response()) << op.ShortDebugString();
  for (size_t i = 1; i < progress.size(); ++i) EXPECT_GE(progress[i], progress[i - 1]);
  EXPECT_EQ(progress.back(), 100);
  int intermediate = 0;
  for (double p : progress) intermediate += p > 0 && p < 100 ? 1 : 0;
  EXPECT_GE(intermediate, 1) << "no progress between 0 and 100 observed";

  v1::WhatIfResult server;
  ASSERT_TRUE(op.response().UnpackTo(&server));
  ASSERT_EQ(server.runs_size(), 6);
  EXPECT_EQ(server.summary().runs(), 6);
  EXPECT_EQ(server.u_max_mps(), 0.5);
  const double starts[2][3] = {{-89.5, 25.2, 1704153600}, {-89.2, 24.6, 1704164400}};
  for (const v1::WhatIfRun& run : server.runs()) {
    SCOPED_TRACE(run.ShortDebugString().substr(0, 200));
    const double* s = starts[run.start_index()];
    EXPECT_TRUE(run.status() == "success" || run.status() == "timeout" ||
                run.status() == "stranded" || run.status() == "out-of-domain");
    EXPECT_GE(run.duration_hours(), 0);
    EXPECT_LE(run.duration_hours(), 120 + 1e-9);
    if (run.status() == "success") {
      const double arrival = run.arrival_time().seconds() + 1e-9 * run.arrival_time().nanos();
      EXPECT_GT(arrival, s[2]);
      EXPECT_LE(arrival, s[2] + 120 * 3600);
      EXPECT_EQ(run.min_distance_m(), 0);
    }
    google::protobuf::Struct geo;
    ASSERT_TRUE(ParseJson(run.track_geojson(), &geo)) << run.track_geojson().substr(0, 200);
    EXPECT_EQ(geo.fields().at("type").string_value(), "Feature");
    const auto& g = geo.fields().at("geometry").struct_value().fields();
    EXPECT_EQ(g.at("type").string_value(), "LineString");
    const auto& first = g.at("coordinates").list_value().values(0).list_value();
    EXPECT_NEAR(first.values(0).number_value(), s[0], 1e-6);
    EXPECT_NEAR(first.values(1).number_value(), s[1], 1e-6);
    const auto& times = geo.fields().at("properties").struct_value().fields().at("times_unix_s");
    EXPECT_EQ(times.list_value().values(0).number_value(), s[2]);
  }
  // REST GetOperation gives the same result.
  RestResult got = Rest("GET", absl::StrCat("/v1/", op.name()), acme_);
  ASSERT_EQ(got.status, 200) << got.body.substr(0, 300);
  v1::Operation rest_op;
  ASSERT_TRUE(ParseJson(got.body, &rest_op));
  v1::WhatIfResult rest_result;
  ASSERT_TRUE(rest_op.response().UnpackTo(&rest_result));
  ExpectSameRuns(rest_result, server, "REST GetOperation");

  // The remote CLI with --wait prints the same result.
  std::vector<std::string> remote = {"--server", server_->grpc_target(), "--api-key", acme_};
  for (const std::string& a : WhatIfArgs()) remote.push_back(a);
  remote.insert(remote.end(), {"--mission", kMission, "--wait", "--poll-interval-s", "0.05"});
  RunResult r = RunOk(remote);
  v1::WhatIfResult cli_remote;
  ASSERT_TRUE(ParseJson(r.out, &cli_remote)) << r.out;
  ExpectSameRuns(cli_remote, server, "hitchhike whatif --server --wait");
  EXPECT_NE(r.err.find("100.0%"), std::string::npos) << r.err;

  // A long what-if (32 runs) is cancelled while heading queries keep being answered.
  std::string big = R"({"starts":[)";
  for (int i = 0; i < 4; ++i) {
    absl::StrAppend(&big, i ? "," : "", R"({"lon_deg":)", -89.5 + 0.1 * i,
                    R"(,"lat_deg":25.2,"start_time":"2024-01-02T00:00:00Z"})");
  }
  absl::StrAppend(&big, R"(],"dt_s":120,"ensemble":{"members":8,"error_rmse_mps":0.1}})");
  created = Rest("POST", url, acme_, big);
  ASSERT_EQ(created.status, 200) << created.body;
  v1::Operation long_op;
  ASSERT_TRUE(ParseJson(created.body, &long_op));
  RestResult heading =
      Rest("POST", absl::StrCat("/v1/", kMission, ":computeHeading"), acme_,
           R"({"position":{"lon_deg":-89.5,"lat_deg":25.2},"time":"2024-01-02T06:00:00Z"})");
  EXPECT_EQ(heading.status, 200) << heading.body;
  RestResult cancel = Rest("POST", absl::StrCat("/v1/", long_op.name(), ":cancel"), acme_, "{}");
  ASSERT_EQ(cancel.status, 200) << cancel.body;
  WaitDone(long_op.name(), &long_op);
  ASSERT_TRUE(long_op.done());
  EXPECT_FALSE(long_op.has_response());
  EXPECT_EQ(long_op.error().code(), grpc::StatusCode::CANCELLED) << long_op.ShortDebugString();
  v1::WhatIfMetadata md;
  ASSERT_TRUE(long_op.metadata().UnpackTo(&md));
  EXPECT_EQ(md.state(), v1::SolveMetadata::CANCELLED);
  EXPECT_LT(md.runs_done(), 32);
  EXPECT_EQ(md.runs_total(), 32);
  // Both are listed for acme, neither for the other tenant.
  v1::ListOperationsResponse list;
  RestResult listed = Rest("GET", absl::StrCat("/v1/operations?mission=", kMission), acme_);
  ASSERT_TRUE(ParseJson(listed.body, &list)) << listed.body.substr(0, 300);
  int whatifs = 0;
  for (const v1::Operation& o : list.operations())
    whatifs += o.name() == op.name() || o.name() == long_op.name();
  EXPECT_EQ(whatifs, 2);
  ASSERT_TRUE(ParseJson(Rest("GET", "/v1/operations", other_).body, &list));
  for (const v1::Operation& o : list.operations()) {
    EXPECT_NE(o.name(), op.name());
    EXPECT_NE(o.name(), long_op.name());
  }

  // Offline: the same request on the same data dir (the server holds the catalogue lock, so it
  // stops first) gives the same statuses, arrival times and min distances.
  server_->Kill(SIGTERM);
  const int status = server_->Wait();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  std::vector<std::string> local = WhatIfArgs();
  local.insert(local.end(), {std::string("--data-dir"), data_, std::string("--mission-target"),
                             absl::StrCat("-88.7,25.0,", kTargetRadiusM), std::string("--u-max"),
                             std::string("0.5")});
  r = RunOk(local);
  v1::WhatIfResult cli_local;
  ASSERT_TRUE(ParseJson(r.out, &cli_local)) << r.out;
  ExpectSameRuns(cli_local, server, "hitchhike whatif --data-dir");
}

}  // namespace
}  // namespace hh::test
