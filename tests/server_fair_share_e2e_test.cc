// Fair sharing between tenants on a real hitchhiked (issue 13 §2): operator "acme" floods
// ComputeHeading over REST (many keep-alive connections) and gRPC (many calls in flight) while
// operator "victim" asks ComputeHeading one call at a time on its own mission. The server runs
// small worker pools with small queues (2 workers, 8 queued, per transport; every gRPC call on
// the pool) and no other per-key limit, so that only the pools' fair sharing stands between the
// flood and the victim: with one
// FIFO queue the flood fills it and the victim gets 503 / UNAVAILABLE. Asserted: every victim
// call answers 200 / OK; the flooder is limited (429 TOO_MANY_REQUESTS_IN_FLIGHT over REST,
// RESOURCE_EXHAUSTED over gRPC) but still served, and never gets a "server busy" answer either.
// No latency is asserted (scripts/bench_server.sh FLOOD_ONLY=1 measures it).
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "google/protobuf/util/time_util.h"
#include "hitchhike/v1/mission.pb.h"
#include "hitchhike/v1/planning.grpc.pb.h"
#include "tests/raw_http.h"
#include "tests/server_e2e_fixture.h"
#include "tests/server_util.h"

namespace hh::test {
namespace {

constexpr double kLon = -125.7, kLat = 48.3;
constexpr char kTime[] = "2023-03-02T15:00:00Z";
constexpr char kVictimMission[] = "/v1/operators/victim/missions/m1";

class FairShareE2eTest : public ServerE2eTest {
 protected:
  void SetUp() override {
    ServerE2eTest::SetUp();
    if (HasFatalFailure()) return;
    victim_ = MakeKey("victim", false);
    ASSERT_FALSE(victim_.empty());
  }

  // Polls victim/m1 until READY.
  void WaitVictimReady() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    v1::Mission m;
    while (std::chrono::steady_clock::now() < deadline) {
      RestResult r = Rest("GET", kVictimMission, victim_);
      m.Clear();
      if (r.status == 200 && ParseJson(r.body, &m) && m.value_state() == v1::Mission::READY) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    FAIL() << "victim/m1 not READY: " << m.ShortDebugString() << "\n" << server_->Log();
  }

  // A daemon with `flags`, the GOFS forecast, and a READY mission m1 for the flooder (the
  // fixture's key) and for the victim.
  void StartWithMissions(const std::vector<std::string>& flags) {
    ASSERT_NO_FATAL_FAILURE(StartServer(flags));
    ASSERT_NO_FATAL_FAILURE(ImportGofs());
    ASSERT_NO_FATAL_FAILURE(CreateMission());
    RestResult created = Rest("POST", "/v1/operators/victim/missions", victim_, kMissionBody);
    ASSERT_EQ(created.status, 200) << created.body;
    WaitReady();
    ASSERT_NO_FATAL_FAILURE(WaitVictimReady());
  }

  v1::ComputeHeadingRequest HeadingRequest(const std::string& mission) {
    v1::ComputeHeadingRequest req;
    req.set_mission(mission);
    req.mutable_position()->set_lon_deg(kLon);
    req.mutable_position()->set_lat_deg(kLat);
    google::protobuf::util::TimeUtil::FromString(kTime, req.mutable_time());
    return req;
  }

  std::string victim_;
};

// Counts answers by status (HTTP code, or gRPC code + 1000) and keeps one body per status.
struct Tally {
  std::mutex mu;
  std::map<int, int> counts;
  std::map<int, std::string> sample;
  void Add(int status, const std::string& body) {
    std::lock_guard<std::mutex> lock(mu);
    ++counts[status];
    if (!sample.count(status)) sample[status] = body.substr(0, 400);
  }
  int Get(int status) {
    std::lock_guard<std::mutex> lock(mu);
    return counts.count(status) ? counts[status] : 0;
  }
  std::string Show() {
    std::lock_guard<std::mutex> lock(mu);
    std::string out;
    for (const auto& [s, n] : counts) absl::StrAppend(&out, s, ": ", n, " (", sample[s], ")\n");
    return out;
  }
};

constexpr int kGrpc = 1000;  // Tally offset of gRPC codes.

// The value of one series in a /metrics text (-1 when it is absent).
double MetricValue(const std::string& text, const std::string& series) {
  const size_t at = text.find("\n" + series + " ");
  if (at == std::string::npos) return -1;
  return std::strtod(text.c_str() + at + series.size() + 2, nullptr);
}

// REST flooder: `connections` keep-alive connections of `key`, each sending the next
// ComputeHeading as soon as the previous one is answered, until Stop.
class RestFlood {
 public:
  RestFlood(int port, const std::string& key, int connections, Tally* tally) {
    const std::string body = HeadingBody(kLon, kLat, kTime);
    request_ = absl::StrCat(
        "POST ", kMission, ":computeHeading HTTP/1.1\r\nHost: t\r\nauthorization: Bearer ", key,
        "\r\ncontent-type: application/json\r\ncontent-length: ", body.size(), "\r\n\r\n", body);
    for (int c = 0; c < connections; ++c) {
      threads_.emplace_back([this, port, tally] {
        int fd = -1;
        while (!stop_) {
          if (fd < 0) fd = RawConnect(port);
          if (fd < 0) {
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
            continue;
          }
          RawResponse r = RawSend(fd, request_) ? RawRead(fd, 30) : RawResponse{};
          if (r.status != 0) tally->Add(r.status, r.body);
          if (r.status == 0 || r.closed || r.head.find("onnection: close") != std::string::npos) {
            ::close(fd);
            fd = -1;
          }
        }
        if (fd >= 0) ::close(fd);
      });
    }
  }
  ~RestFlood() { Stop(); }
  void Stop() {
    stop_ = true;
    for (std::thread& t : threads_) t.join();
    threads_.clear();
  }

 private:
  std::string request_;
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

TEST_F(FairShareE2eTest, AFloodingKeyIsLimitedAndTheVictimIsAlwaysServed) {
  ASSERT_NO_FATAL_FAILURE(StartWithMissions(
      {"--http-threads", "2", "--http-max-queued", "8", "--http-max-in-flight-per-key", "0",
       "--grpc-threads", "2", "--grpc-max-queued", "8", "--grpc-max-queued-per-key", "0",
       "--max-in-flight-per-key", "0", "--rate-query-per-s", "0", "--grpc-inline-per-key", "0"}));

  // REST flooder: kRestConnections keep-alive connections, each sending the next request as soon
  // as the previous one is answered.
  constexpr int kRestConnections = 24;
  constexpr int kGrpcInFlight = 32;
  std::atomic<bool> stop{false};
  Tally flood;
  const std::string flood_request = absl::StrCat(
      "POST ", kMission, ":computeHeading HTTP/1.1\r\nHost: t\r\nauthorization: Bearer ", acme_,
      "\r\ncontent-type: application/json\r\ncontent-length: ",
      HeadingBody(kLon, kLat, kTime).size(), "\r\n\r\n", HeadingBody(kLon, kLat, kTime));
  std::vector<std::thread> flooders;
  for (int c = 0; c < kRestConnections; ++c) {
    flooders.emplace_back([&] {
      int fd = -1;
      while (!stop) {
        if (fd < 0) fd = RawConnect(server_->http_port());
        if (fd < 0) {
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
          continue;
        }
        RawResponse r = RawSend(fd, flood_request) ? RawRead(fd, 30) : RawResponse{};
        if (r.status != 0) flood.Add(r.status, r.body);
        if (r.status == 0 || r.closed || r.head.find("onnection: close") != std::string::npos) {
          ::close(fd);
          fd = -1;
        }
      }
      if (fd >= 0) ::close(fd);
    });
  }
  // gRPC flooder: kGrpcInFlight calls outstanding on one channel, each replaced when it ends.
  flooders.emplace_back([&] {
    auto stub = v1::PlanningService::NewStub(MakeChannel(server_->grpc_target()));
    struct Call {
      grpc::ClientContext ctx;
      v1::HeadingAnswer answer;
      grpc::Status status;
      std::unique_ptr<grpc::ClientAsyncResponseReader<v1::HeadingAnswer>> reader;
    };
    grpc::CompletionQueue cq;
    const v1::ComputeHeadingRequest req = HeadingRequest("operators/acme/missions/m1");
    auto issue = [&] {
      auto* call = new Call();
      PrepareContext(&call->ctx, acme_);
      call->reader = stub->AsyncComputeHeading(&call->ctx, req, &cq);
      call->reader->Finish(&call->answer, &call->status, call);
    };
    for (int i = 0; i < kGrpcInFlight; ++i) issue();
    int outstanding = kGrpcInFlight;
    void* tag = nullptr;
    bool ok = false;
    while (outstanding > 0 && cq.Next(&tag, &ok)) {
      std::unique_ptr<Call> call(static_cast<Call*>(tag));
      flood.Add(kGrpc + call->status.error_code(), call->status.error_message());
      if (stop) {
        --outstanding;
      } else {
        issue();
      }
    }
    cq.Shutdown();
    while (cq.Next(&tag, &ok)) {
    }
  });
  auto stop_flood = [&] {
    stop = true;
    for (std::thread& t : flooders) t.join();
    flooders.clear();
  };

  // The flood is on and limited on both transports before the victim starts.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while ((flood.Get(429) == 0 || flood.Get(kGrpc + grpc::RESOURCE_EXHAUSTED) == 0) &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (flood.Get(429) == 0 || flood.Get(kGrpc + grpc::RESOURCE_EXHAUSTED) == 0) {
    stop_flood();
    FAIL() << "the flooder was never limited:\n" << flood.Show();
  }

  // The victim, one call at a time, alternating transports.
  constexpr int kVictimCalls = 40;
  Tally victim;
  auto vstub = v1::PlanningService::NewStub(MakeChannel(server_->grpc_target()));
  const v1::ComputeHeadingRequest vreq = HeadingRequest("operators/victim/missions/m1");
  const std::string vbody = HeadingBody(kLon, kLat, kTime);
  for (int i = 0; i < kVictimCalls; ++i) {
    RestResult r = Rest("POST", absl::StrCat(kVictimMission, ":computeHeading"), victim_, vbody);
    victim.Add(r.status, r.body);
    grpc::ClientContext ctx;
    PrepareContext(&ctx, victim_);
    v1::HeadingAnswer a;
    grpc::Status st = vstub->ComputeHeading(&ctx, vreq, &a);
    victim.Add(kGrpc + st.error_code(), st.error_message());
  }
  const int flood_429_during = flood.Get(429);
  stop_flood();

  // Every call a pool refused is in hh_requests_total with its code, though it never reached
  // the Pipeline (the flooder saw each refusal it counted; some answers it never read).
  const std::string metrics = Rest("GET", "/metrics", "").body;
  EXPECT_GE(MetricValue(metrics, R"(hh_requests_total{transport="http",method="ComputeHeading",)"
                                 R"(code="RESOURCE_EXHAUSTED"})"),
            flood.Get(429))
      << metrics;
  EXPECT_GE(MetricValue(metrics, R"(hh_requests_total{transport="grpc",method="ComputeHeading",)"
                                 R"(code="RESOURCE_EXHAUSTED"})"),
            flood.Get(kGrpc + grpc::RESOURCE_EXHAUSTED))
      << metrics;

  EXPECT_EQ(victim.Get(200), kVictimCalls) << victim.Show();
  EXPECT_EQ(victim.Get(kGrpc + grpc::OK), kVictimCalls) << victim.Show();
  // The flooder: limited with its own key's answer, served too, never told the server is busy.
  EXPECT_GT(flood_429_during, 0);
  EXPECT_GT(flood.Get(200), 0) << flood.Show();
  EXPECT_GT(flood.Get(kGrpc + grpc::OK), 0) << flood.Show();
  EXPECT_EQ(flood.Get(503), 0) << flood.Show();
  EXPECT_EQ(flood.Get(kGrpc + grpc::UNAVAILABLE), 0) << flood.Show();
  {
    std::lock_guard<std::mutex> lock(flood.mu);
    EXPECT_NE(flood.sample[429].find("TOO_MANY_REQUESTS_IN_FLIGHT"), std::string::npos)
        << flood.sample[429];
    EXPECT_NE(flood.sample[kGrpc + grpc::RESOURCE_EXHAUSTED].find("too many calls queued"),
              std::string::npos)
        << flood.sample[kGrpc + grpc::RESOURCE_EXHAUSTED];
  }
  ExpectHealthy();
}

// Backpressure at the REST event loop: a key with more ready keep-alive connections than its
// in-flight budget (4 here) is not read beyond it; its further connections wait parked, unread,
// and are served in turn, so the flooder is never refused (no 429: the old front end answered
// every request over the budget 429 TOO_MANY_REQUESTS_IN_FLIGHT and read it again), while the
// victim, a key with nothing in flight, is never parked and all its calls succeed. Counted by
// the server: connections parked (> 0) and kept-alive requests read while their key had no free
// slot (0).
TEST_F(FairShareE2eTest, AFloodingKeysConnectionsBeyondItsBudgetAreNotRead) {
  ASSERT_NO_FATAL_FAILURE(StartWithMissions(
      {"--http-threads", "2", "--http-max-queued", "64", "--http-max-in-flight-per-key", "4",
       "--max-in-flight-per-key", "0", "--rate-query-per-s", "0"}));

  Tally flood;
  RestFlood flooder(server_->http_port(), acme_, /*connections=*/24, &flood);
  // Wait until the flood has connections parked.
  double parked_max = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (parked_max <= 0 && std::chrono::steady_clock::now() < deadline) {
    parked_max = std::max(
        parked_max, MetricValue(Rest("GET", "/metrics", "").body, "hh_http_parked_connections"));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  constexpr int kVictimCalls = 40;
  Tally victim;
  const std::string vbody = HeadingBody(kLon, kLat, kTime);
  for (int i = 0; i < kVictimCalls; ++i) {
    RestResult r = Rest("POST", absl::StrCat(kVictimMission, ":computeHeading"), victim_, vbody);
    victim.Add(r.status, r.body);
    parked_max = std::max(
        parked_max, MetricValue(Rest("GET", "/metrics", "").body, "hh_http_parked_connections"));
  }
  flooder.Stop();
  const std::string metrics = Rest("GET", "/metrics", "").body;

  EXPECT_EQ(victim.Get(200), kVictimCalls) << victim.Show();
  EXPECT_GT(parked_max, 0) << "the flood was never parked\n" << metrics;
  EXPECT_GT(MetricValue(metrics, "hh_http_parks"), 0) << metrics;
  EXPECT_EQ(MetricValue(metrics, "hh_http_reads_over_budget"), 0) << metrics;
  EXPECT_GT(flood.Get(200), 0) << flood.Show();
  EXPECT_EQ(flood.Get(429), 0) << flood.Show();  // Parked and served, never refused.
  EXPECT_EQ(flood.Get(503), 0) << flood.Show();
  ExpectHealthy();
}

}  // namespace
}  // namespace hh::test
