// End-to-end tests of the hitchhiked daemon's lifecycle (fixture: server_e2e_fixture.h): the
// inbox and a restart, a hot swap under load, a kill during a solve (the last good snapshot
// serves and the job reruns), SIGTERM draining.
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/time_util.h>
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
  // A fine grid so that the second solve runs long enough to be killed in the middle and that
  // its value file exceeds gRPC's default 4 MB message (101 x 101 nodes x 121 slices: 4.9 MB).
  // WENO5 in this ocean's currents at 0.02 deg takes about 12 s per solve optimised and alone
  // (the CFL step is short), several times that under ctest -j2. Sanitizer builds are ~5x
  // slower: they use a grid with 6x less work and leave the large export to the optimised build.
#ifdef HH_SANITIZED
  const double resolution_deg = 0.035;
  const bool large_value = false;
#else
  const double resolution_deg = 0.02;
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
  const auto deadline2 = std::chrono::steady_clock::now() + std::chrono::seconds(300);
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

}  // namespace
}  // namespace hh::test
