// hitchhiked's REST front end against slow and idle clients (issue 13): a slowloris crowd, a
// crowd of idle keep-alive connections and the per-IP connection limit, on the real daemon.
// The old thread-per-connection server (64 threads) failed the first two by seconds: health did
// not answer at all while 64 connections trickled, and 100 idle keep-alive connections delayed
// the next request by 2 s. The latency bounds here are generous for a loaded 2-core machine.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "hitchhike/v1/common.pb.h"  // Links the protos server_util.h parses bodies with.
#include "tests/raw_http.h"
#include "tests/server_util.h"

namespace hh::test {
namespace {

constexpr char kHealth[] = "GET /v1/health HTTP/1.1\r\nHost: t\r\nConnection: close\r\n\r\n";

class SlowClientsTest : public ServerFixture {
 protected:
  void StartServer(std::vector<std::string> extra) {
    RaiseFdLimit();
    server_ = std::make_unique<ServerProcess>();
    std::string error;
    ASSERT_TRUE(server_->Start(data_, Path("server.log"), extra, &error)) << error;
    // Health is 200 once the (empty) data dir is loaded.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (RawRoundTrip(server_->http_port(), kHealth).status != 200) {
      ASSERT_LT(std::chrono::steady_clock::now(), deadline) << server_->Log();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }

  // Seconds for one health round trip on a fresh connection; -1 when it failed.
  double TimedHealth(double timeout_s = 10) {
    const auto t0 = std::chrono::steady_clock::now();
    RawResponse r = RawRoundTrip(server_->http_port(), kHealth, timeout_s);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r.status == 200 ? dt : -1;
  }

  static std::string Show(const std::vector<double>& v) {
    std::string out = "latencies (s):";
    for (double x : v) out += " " + std::to_string(x);
    return out;
  }

  static double Median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  }

  std::vector<int> fds_;
  void TearDown() override {
    for (int fd : fds_) ::close(fd);
    ServerFixture::TearDown();
  }
};

TEST_F(SlowClientsTest, HealthAnswersWhileAThousandConnectionsTrickle) {
  ASSERT_NO_FATAL_FAILURE(
      StartServer({"--http-max-connections-per-ip", "4000", "--http-header-timeout-s", "60"}));
  constexpr int kSlow = 1000;
  for (int i = 0; i < kSlow; ++i) {
    const int fd = RawConnect(server_->http_port());
    ASSERT_GE(fd, 0) << "connection " << i;
    fds_.push_back(fd);
    ASSERT_TRUE(RawSend(fd, "GET /v1/health HTTP/1.1\r\n"));
  }
  // Trickle one header byte per connection and second while health is asked, for ~4 s.
  std::atomic<bool> done{false};
  std::thread trickle([&] {
    while (!done) {
      for (int fd : fds_) RawSend(fd, "X");
      for (int k = 0; k < 10 && !done; ++k)
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  std::vector<double> latencies;
  for (int i = 0; i < 20; ++i) {
    latencies.push_back(TimedHealth());
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  done = true;
  trickle.join();
  for (double dt : latencies) ASSERT_GE(dt, 0) << "a health check failed; log:\n" << server_->Log();
  EXPECT_LT(Median(latencies), 0.1) << Show(latencies);
  EXPECT_LT(*std::max_element(latencies.begin(), latencies.end()), 2.0) << Show(latencies);
  // The trickling connections are still open (nothing answered them, nothing closed them).
  RawResponse none = RawRead(fds_[0], 0.05);
  EXPECT_EQ(none.status, 0);
  EXPECT_FALSE(none.closed);
}

TEST_F(SlowClientsTest, HeaderDeadlineCoversTheWholeHeader) {
  ASSERT_NO_FATAL_FAILURE(StartServer({"--http-header-timeout-s", "1"}));
  const int fd = RawConnect(server_->http_port());
  ASSERT_GE(fd, 0);
  fds_.push_back(fd);
  ASSERT_TRUE(RawSend(fd, "GET /v1/health HTTP/1.1\r\n"));
  // One byte every 200 ms never lets a per-read timeout fire; the whole-header deadline does.
  const auto t0 = std::chrono::steady_clock::now();
  bool closed = false;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(8)) {
    if (!RawSend(fd, "X") || RawRead(fd, 0.2).closed) {
      closed = true;
      break;
    }
  }
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(closed);
  EXPECT_LT(dt, 6.0);
}

TEST_F(SlowClientsTest, IdleKeepAliveConnectionsDoNotDelayANewRequest) {
  ASSERT_NO_FATAL_FAILURE(StartServer({"--http-keep-alive-timeout-s", "60"}));
  constexpr int kIdle = 300;
  for (int i = 0; i < kIdle; ++i) {
    const int fd = RawConnect(server_->http_port());
    ASSERT_GE(fd, 0);
    fds_.push_back(fd);
    ASSERT_TRUE(RawSend(fd, "GET /v1/health HTTP/1.1\r\nHost: t\r\n\r\n"));
    ASSERT_EQ(RawRead(fd, 10).status, 200) << i;  // Kept alive, then left idle.
  }
  std::vector<double> latencies;
  for (int i = 0; i < 10; ++i) latencies.push_back(TimedHealth());
  for (double dt : latencies) ASSERT_GE(dt, 0);
  EXPECT_LT(Median(latencies), 0.1) << Show(latencies);
  EXPECT_LT(*std::max_element(latencies.begin(), latencies.end()), 1.0) << Show(latencies);
  // The idle ones still work.
  ASSERT_TRUE(RawSend(fds_[7], "GET /v1/health HTTP/1.1\r\nHost: t\r\n\r\n"));
  EXPECT_EQ(RawRead(fds_[7], 10).status, 200);
}

TEST_F(SlowClientsTest, PerIpConnectionLimitRefusesWith429) {
  ASSERT_NO_FATAL_FAILURE(StartServer({"--http-max-connections-per-ip", "20"}));
  // Twenty accepted (and counted) connections, each answering a request. The readiness probe's
  // connection may still be counted for a moment after the probe closed it (the server sees the
  // close on its loop), so a refusal among these twenty is retried until a deadline.
  const auto open_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (fds_.size() < 20) {
    const int fd = RawConnect(server_->http_port());
    ASSERT_GE(fd, 0);
    ASSERT_TRUE(RawSend(fd, "GET /v1/health HTTP/1.1\r\nHost: t\r\n\r\n"));
    const int status = RawRead(fd, 10).status;
    if (status == 200) {
      fds_.push_back(fd);
      continue;
    }
    ::close(fd);
    ASSERT_EQ(status, 429);
    ASSERT_LT(std::chrono::steady_clock::now(), open_deadline)
        << "still refused with " << fds_.size();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  RawResponse refused = RawRoundTrip(server_->http_port(), kHealth);
  EXPECT_EQ(refused.status, 429) << refused.head;
  EXPECT_EQ(ErrorStatus(refused.body), "RESOURCE_EXHAUSTED") << refused.body;
  EXPECT_NE(refused.body.find("TOO_MANY_CONNECTIONS"), std::string::npos) << refused.body;
  // Closing one frees a place.
  ::close(fds_.back());
  fds_.pop_back();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline &&
         (status = RawRoundTrip(server_->http_port(), kHealth).status) != 200) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(status, 200);
}

}  // namespace
}  // namespace hh::test
