// HttpServer (server/transport/rest/http_server.h) on a real loopback socket: round trips, 413, raw
// handlers, concurrency, the observer, and Shutdown letting an in-flight request finish.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <future>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "google/protobuf/util/json_util.h"
#include "hhtest/rest_test.pb.h"
#include "hitchhike/v1/common.pb.h"
#include "server/serving/errors.h"
#include "server/transport/rest/http_server.h"
#include "server/transport/rest/router.h"
#include "tests/raw_http.h"

namespace hh::rest {
namespace {

namespace pb = google::protobuf;
using ::testing::HasSubstr;

hitchhike::v1::ErrorBody ParseErrorBody(const std::string& json) {
  hitchhike::v1::ErrorBody body;
  EXPECT_TRUE(pb::util::JsonStringToMessage(json, &body).ok()) << json;
  return body;
}

class HttpServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const pb::ServiceDescriptor* service =
        hhtest::Book::descriptor()->file()->FindServiceByName("Library");
    ASSERT_TRUE(
        router_
            .AddMethod(service->FindMethodByName("GetBook"),
                       [this](const RestRequest& http, const pb::Message& req, pb::Message* resp) {
                         const auto& in = static_cast<const hhtest::GetBookRequest&>(req);
                         auto* book = static_cast<hhtest::Book*>(resp);
                         book->set_name(in.name());
                         book->set_title(http.peer.empty() ? "no peer" : "peer");
                         if (in.name() == "shelves/s/books/slow") {
                           slow_started_.set_value();
                           std::this_thread::sleep_for(std::chrono::milliseconds(400));
                           book->set_read(true);
                           slow_finished_ = true;
                         }
                         return absl::OkStatus();
                       })
            .ok());
    ASSERT_TRUE(router_
                    .AddMethod(service->FindMethodByName("CreateShelf"),
                               [](const RestRequest&, const pb::Message& req, pb::Message* resp) {
                                 resp->CopyFrom(
                                     static_cast<const hhtest::CreateShelfRequest&>(req).shelf());
                                 return absl::OkStatus();
                               })
                    .ok());
  }

  void StartServer(HttpServerOptions options = {}) {
    options.keep_alive_timeout_s = 1;
    server_ = std::make_unique<HttpServer>(options, &router_);
    server_->AddRawHandler("GET", "/metrics", [](const RestRequest&) {
      RestResponse r;
      r.content_type = "text/plain; version=0.0.4";
      r.body = "hh_up 1\n";
      return r;
    });
    server_->AddRawHandler("GET", "/v1/throw", [](const RestRequest&) -> RestResponse {
      throw std::runtime_error("raw boom");
    });
    server_->SetObserver([this](const std::string& route, int status, double duration_s) {
      std::lock_guard<std::mutex> lock(mu_);
      observed_.push_back(route + " " + std::to_string(status));
      EXPECT_GE(duration_s, 0.0);
    });
    absl::Status st = server_->Start();
    ASSERT_TRUE(st.ok()) << st;
    ASSERT_GT(server_->port(), 0);
  }

  std::vector<std::string> Observed() {
    std::lock_guard<std::mutex> lock(mu_);
    return observed_;
  }

  Router router_;
  std::unique_ptr<HttpServer> server_;
  std::promise<void> slow_started_;
  std::atomic<bool> slow_finished_{false};  // set as the slow handler returns
  std::mutex mu_;
  std::vector<std::string> observed_;
};

TEST_F(HttpServerTest, RequestsRoundTrip) {
  StartServer();
  httplib::Client client("127.0.0.1", server_->port());
  auto res = client.Get("/v1/shelves/s/books/b%20x?include_notes=true");
  ASSERT_TRUE(res) << httplib::to_string(res.error());
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/json");
  hhtest::Book book;
  ASSERT_TRUE(pb::util::JsonStringToMessage(res->body, &book).ok()) << res->body;
  EXPECT_EQ(book.name(), "shelves/s/books/b x");
  EXPECT_EQ(book.title(), "peer");

  res = client.Post("/v1/shelves", R"({"shelf":{"theme":"sea","capacity":3}})", "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->body, R"({"name":"","theme":"sea","capacity":3,"public":false})");

  res = client.Get("/v1/nowhere");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 404);
  EXPECT_EQ(ParseErrorBody(res->body).error().status(), "NOT_FOUND");

  res = client.Post("/v1/shelves/s/books/b", "{}", "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 405);
  EXPECT_EQ(res->get_header_value("Allow"), "GET");

  // A bad query string and a query parameter the request type lacks are 400s.
  res = client.Get("/v1/shelves/s/books/b?x=%zz");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  res = client.Get("/v1/shelves/s/books/b?nope=1");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  EXPECT_THAT(res->body, HasSubstr("INVALID_QUERY_PARAMETER"));

  server_->Shutdown();
  EXPECT_THAT(Observed(),
              ::testing::ElementsAre("GET /v1/{name=shelves/*/books/*} 200", "POST /v1/shelves 200",
                                     "unmatched 404", "unmatched 405", "unmatched 400",
                                     "GET /v1/{name=shelves/*/books/*} 400"));
}

TEST_F(HttpServerTest, OversizedBodyIs413) {
  HttpServerOptions options;
  options.max_request_body_bytes = 1024;
  StartServer(options);
  httplib::Client client("127.0.0.1", server_->port());
  std::string big = "{\"request_id\":\"" + std::string(4096, 'x') + "\"}";
  auto res = client.Post("/v1/shelves", big, "application/json");
  ASSERT_TRUE(res) << httplib::to_string(res.error());
  EXPECT_EQ(res->status, 413);
  hitchhike::v1::ErrorBody body = ParseErrorBody(res->body);
  EXPECT_EQ(body.error().code(), 413);
  EXPECT_EQ(body.error().status(), "RESOURCE_EXHAUSTED");
  // Just under the limit still works.
  res = client.Post("/v1/shelves", "{\"request_id\":\"" + std::string(900, 'x') + "\"}",
                    "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  server_->Shutdown();
  EXPECT_THAT(Observed(), ::testing::ElementsAre("unmatched 413", "POST /v1/shelves 200"));
}

TEST_F(HttpServerTest, RawHandlersComeFirstAndNeverLeakExceptions) {
  StartServer();
  httplib::Client client("127.0.0.1", server_->port());
  auto res = client.Get("/metrics");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->body, "hh_up 1\n");
  EXPECT_EQ(res->get_header_value("Content-Type"), "text/plain; version=0.0.4");
  res = client.Get("/v1/throw");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 500);
  EXPECT_EQ(ParseErrorBody(res->body).error().status(), "INTERNAL");
  // Hostile paths: very long, control characters, broken escapes. The server must survive.
  for (const std::string& path : {"/v1/" + std::string(8000, 'a'), std::string("/v1/%0A%00x"),
                                  std::string("/v1/%"), "/v1/" + std::string(3000, '/')}) {
    res = client.Get(path);
    ASSERT_TRUE(res) << path.substr(0, 20);
    EXPECT_GE(res->status, 400);
  }
  res = client.Get("/metrics");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
}

TEST_F(HttpServerTest, ConcurrentRequestsAllSucceed) {
  HttpServerOptions options;
  options.worker_threads = 4;
  options.io_threads = 2;  // Two event-loop threads: connections on strands of one io_context.
  StartServer(options);
  constexpr int kThreads = 8;
  constexpr int kPerThread = 13;  // 104 requests.
  std::atomic<int> ok{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      httplib::Client client("127.0.0.1", server_->port());
      for (int i = 0; i < kPerThread; ++i) {
        std::string name = "shelves/s" + std::to_string(t) + "/books/b" + std::to_string(i);
        auto res = client.Get("/v1/" + name);
        if (!res || res->status != 200) continue;
        hhtest::Book book;
        if (pb::util::JsonStringToMessage(res->body, &book).ok() && book.name() == name) ++ok;
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(ok.load(), kThreads * kPerThread);
  server_->Shutdown();
  EXPECT_EQ(Observed().size(), static_cast<size_t>(kThreads * kPerThread));
}

TEST_F(HttpServerTest, ShutdownLetsTheRequestInFlightFinish) {
  StartServer();
  const int port = server_->port();
  std::future<void> started = slow_started_.get_future();
  auto in_flight = std::async(std::launch::async, [port] {
    httplib::Client client("127.0.0.1", port);
    client.set_read_timeout(5, 0);
    return client.Get("/v1/shelves/s/books/slow");
  });
  ASSERT_EQ(started.wait_for(std::chrono::seconds(5)), std::future_status::ready);
  server_->Shutdown();
  // Shutdown returned only after the handler (which sleeps 400 ms after it started) had ended.
  EXPECT_TRUE(slow_finished_.load());
  httplib::Result res = in_flight.get();
  ASSERT_TRUE(res) << httplib::to_string(res.error());
  EXPECT_EQ(res->status, 200);
  hhtest::Book book;
  ASSERT_TRUE(pb::util::JsonStringToMessage(res->body, &book).ok()) << res->body;
  EXPECT_TRUE(book.read());  // Set after the handler's sleep: it ran to the end.
  // Nothing listens any more.
  httplib::Client after("127.0.0.1", port);
  after.set_connection_timeout(1, 0);
  EXPECT_FALSE(after.Get("/metrics"));
  server_->Shutdown();  // Idempotent.
}

TEST_F(HttpServerTest, StartErrors) {
  StartServer();
  HttpServerOptions same;
  same.port = server_->port();
  HttpServer second(same, &router_);
  EXPECT_EQ(second.Start().code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(server_->Start().code(), absl::StatusCode::kFailedPrecondition);
  HttpServerOptions tls;
  tls.tls_cert_path = "/nonexistent/cert.pem";
  HttpServer half(tls, &router_);
  EXPECT_EQ(half.Start().code(), absl::StatusCode::kInvalidArgument);
  tls.tls_key_path = "/nonexistent/key.pem";
  HttpServer missing(tls, &router_);
  EXPECT_EQ(missing.Start().code(), absl::StatusCode::kInvalidArgument);
  // Start then immediately Shutdown must not hang.
  HttpServer quick(HttpServerOptions{}, &router_);
  ASSERT_TRUE(quick.Start().ok());
  quick.Shutdown();
}

// ---- Issue 13: the event-driven front end's HTTP-level rules, on a real socket ----

TEST_F(HttpServerTest, PostWithoutBodyOrContentLengthIsAnEmptyBody) {
  StartServer();
  test::RawResponse r = test::RawRoundTrip(
      server_->port(), "POST /v1/shelves HTTP/1.1\r\nHost: t\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(r.status, 200) << r.head << r.body;
  EXPECT_EQ(r.body, R"({"name":"","theme":"","capacity":0,"public":false})");
}

TEST_F(HttpServerTest, BodyOver8KiBWithoutContentTypeIsAccepted) {
  StartServer();
  const std::string body = R"({"shelf":{"theme":")" + std::string(20000, 't') + R"("}})";
  test::RawResponse r = test::RawRoundTrip(
      server_->port(), "POST /v1/shelves HTTP/1.1\r\nHost: t\r\nConnection: close\r\n" +
                           std::string("Content-Length: ") + std::to_string(body.size()) +
                           "\r\n\r\n" + body);
  EXPECT_EQ(r.status, 200) << r.head;
  EXPECT_NE(r.body.find(std::string(20000, 't')), std::string::npos);
}

TEST_F(HttpServerTest, HugeContentLengthIs413AtOnce) {
  StartServer();  // read_timeout_s 60: waiting for the body would take a minute.
  const auto t0 = std::chrono::steady_clock::now();
  test::RawResponse r = test::RawRoundTrip(
      server_->port(),
      "POST /v1/shelves HTTP/1.1\r\nHost: t\r\nContent-Length: 1000000000000\r\n\r\n", 30);
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.status, 413) << r.head;
  EXPECT_EQ(ParseErrorBody(r.body).error().status(), "RESOURCE_EXHAUSTED");
  EXPECT_LT(dt, 5.0);  // The old server answered after its 10 s read timeout.
}

TEST_F(HttpServerTest, TwoAuthorizationHeadersAreRefused) {
  StartServer();
  test::RawResponse r = test::RawRoundTrip(
      server_->port(),
      "GET /v1/shelves/s/books/b HTTP/1.1\r\nHost: t\r\nAuthorization: Bearer a\r\n"
      "authorization: Bearer b\r\n\r\n");
  EXPECT_EQ(r.status, 400) << r.head;
  hitchhike::v1::ErrorBody body = ParseErrorBody(r.body);
  EXPECT_EQ(body.error().status(), "INVALID_ARGUMENT");
  EXPECT_THAT(r.body, HasSubstr("DUPLICATE_AUTHORIZATION"));
  server_->Shutdown();
  EXPECT_THAT(Observed(), ::testing::ElementsAre("unmatched 400"));  // No handler ran.
}

TEST_F(HttpServerTest, TrailingCommasAndDuplicateKeysAre400) {
  StartServer();
  httplib::Client client("127.0.0.1", server_->port());
  for (const char* body :
       {R"({"shelf":{"theme":"sea",}})", R"({"shelf":{"theme":"a","theme":"b"}})",
        R"({"shelf":{"theme":"a"},"shelf":{"theme":"b"}})", R"([1,])"}) {
    auto res = client.Post("/v1/shelves", body, "application/json");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 400) << body;
    EXPECT_THAT(res->body, HasSubstr("INVALID_BODY")) << body;
  }
  auto res = client.Post("/v1/shelves", R"({"shelf":{"theme":"a"}})", "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
}

TEST_F(HttpServerTest, ErrorBodiesDoNotEchoHugeInput) {
  StartServer();
  httplib::Client client("127.0.0.1", server_->port());
  // The unknown query parameter's name is echoed in the message: cut, not sent back whole.
  auto res = client.Get("/v1/shelves/s/books/b?" + std::string(12000, 'q') + "=1");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  EXPECT_LT(res->body.size(), 2000u) << res->body.size();
  EXPECT_EQ(ParseErrorBody(res->body).error().code(), 400);
}

TEST_F(HttpServerTest, HeadKeepsContentLengthWithoutBody) {
  StartServer();
  test::RawResponse r = test::RawRoundTrip(
      server_->port(), "HEAD /metrics HTTP/1.1\r\nHost: t\r\nConnection: close\r\n\r\n", 5);
  EXPECT_EQ(r.status, 200);
  EXPECT_THAT(r.head, HasSubstr("Content-Length: 8"));
  EXPECT_EQ(r.body, "");
}

TEST_F(HttpServerTest, ExpectContinueGetsA100First) {
  StartServer();
  const int fd = test::RawConnect(server_->port());
  ASSERT_GE(fd, 0);
  const std::string body = R"({"shelf":{"theme":"sea"}})";
  ASSERT_TRUE(test::RawSend(fd,
                            "POST /v1/shelves HTTP/1.1\r\nHost: t\r\nExpect: 100-continue\r\n"
                            "Content-Length: " +
                                std::to_string(body.size()) + "\r\n\r\n"));
  test::RawResponse cont = test::RawRead(fd, 5);
  EXPECT_EQ(cont.status, 100);
  ASSERT_TRUE(test::RawSend(fd, body));
  test::RawResponse r = test::RawRead(fd, 5);
  EXPECT_EQ(r.status, 200) << r.head;
  ::close(fd);
}

TEST_F(HttpServerTest, KeepAliveMaxRequestsClosesTheConnection) {
  HttpServerOptions options;
  options.keep_alive_max_count = 2;
  StartServer(options);
  const int fd = test::RawConnect(server_->port());
  ASSERT_GE(fd, 0);
  const std::string get = "GET /metrics HTTP/1.1\r\nHost: t\r\n\r\n";
  ASSERT_TRUE(test::RawSend(fd, get));
  test::RawResponse first = test::RawRead(fd, 5);
  EXPECT_EQ(first.status, 200);
  EXPECT_THAT(first.head, ::testing::Not(HasSubstr("close")));
  ASSERT_TRUE(test::RawSend(fd, get));
  test::RawResponse second = test::RawRead(fd, 5);
  EXPECT_EQ(second.status, 200);
  EXPECT_THAT(second.head, HasSubstr("Connection: close"));
  EXPECT_TRUE(test::RawRead(fd, 5).closed);
  ::close(fd);
}

// A worker raw handler that blocks until released, for saturating the worker pool.
class SaturationTest : public HttpServerTest {
 protected:
  void StartBlocking(HttpServerOptions options) {
    if (options.keep_alive_timeout_s == HttpServerOptions{}.keep_alive_timeout_s) {
      options.keep_alive_timeout_s = 1;
    }
    server_ = std::make_unique<HttpServer>(options, &router_);
    server_->AddRawHandler("GET", "/v1/block", [this](const RestRequest&) {
      ++blocked_;
      released_.wait();
      RestResponse r;
      r.body = "{}";
      return r;
    });
    server_->AddRawHandler(
        "GET", "/v1/health",
        [](const RestRequest&) {
          RestResponse r;
          r.body = R"({"status":"SERVING"})";
          return r;
        },
        RawHandlerMode::kOnLoop);
    server_->AddRawHandler("GET", "/metrics", [](const RestRequest&) { return RestResponse{}; });
    ASSERT_TRUE(server_->Start().ok());
  }
  // Sends a request without waiting; the socket is kept for reading later.
  int Send(const std::string& path, const std::string& key = "") {
    const int fd = test::RawConnect(server_->port());
    EXPECT_GE(fd, 0);
    std::string req = "GET " + path + " HTTP/1.1\r\nHost: t\r\n";
    if (!key.empty()) req += "Authorization: " + key + "\r\n";
    EXPECT_TRUE(test::RawSend(fd, req + "\r\n"));
    fds_.push_back(fd);
    return fd;
  }
  void WaitBlocked(int n) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (blocked_.load() < n && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_EQ(blocked_.load(), n);
  }
  void TearDown() override {
    release_.set_value();
    if (server_) server_->Shutdown();
    for (int fd : fds_) ::close(fd);
  }

  std::promise<void> release_;
  std::shared_future<void> released_ = release_.get_future().share();
  std::atomic<int> blocked_{0};
  // Polls the server's stats until `done` holds (10 s at most).
  template <class Pred>
  HttpServerStats WaitStats(Pred done) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    HttpServerStats st = server_->Stats();
    while (!done(st) && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      st = server_->Stats();
    }
    return st;
  }

  std::vector<int> fds_;
};

TEST_F(SaturationTest, HealthIsServedWhenEveryWorkerIsBusyAndTheQueueIsFull) {
  HttpServerOptions options;
  options.worker_threads = 1;
  options.max_queued_requests = 1;
  ASSERT_NO_FATAL_FAILURE(StartBlocking(options));
  const int running = Send("/v1/block");
  ASSERT_NO_FATAL_FAILURE(WaitBlocked(1));
  const int queued = Send("/v1/block");
  // The queue holds one: wait until the server has read the second request.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  test::RawResponse busy = test::RawRead(Send("/v1/block"), 5);
  EXPECT_EQ(busy.status, 503) << busy.head;
  EXPECT_THAT(busy.body, HasSubstr("SERVER_BUSY"));
  EXPECT_THAT(busy.head, HasSubstr("Retry-After: 1"));
  test::RawResponse health = test::RawRead(Send("/v1/health"), 5);
  EXPECT_EQ(health.status, 200);
  EXPECT_EQ(health.body, R"({"status":"SERVING"})");
  release_.set_value();
  EXPECT_EQ(test::RawRead(running, 5).status, 200);
  EXPECT_EQ(test::RawRead(queued, 5).status, 200);
  server_->Shutdown();
  release_ = std::promise<void>();  // TearDown releases again.
}

// A key with no free in-flight slot is parked, not refused: its new connection's request waits
// (read, not handled) until the key's running request ends; other keys are served meanwhile.
TEST_F(SaturationTest, AKeyOverItsBudgetWaitsAndOtherKeysAreServed) {
  HttpServerOptions options;
  options.worker_threads = 2;
  options.max_in_flight_per_key = 1;
  options.max_connections_per_key = 2;
  ASSERT_NO_FATAL_FAILURE(StartBlocking(options));
  const int a1 = Send("/v1/block", "Bearer a");
  ASSERT_NO_FATAL_FAILURE(WaitBlocked(1));
  const int a2 = Send("/metrics", "Bearer a");
  EXPECT_EQ(WaitStats([](const HttpServerStats& s) { return s.parked_now == 1; }).parked_now, 1);
  // Another key is served meanwhile.
  EXPECT_EQ(test::RawRead(Send("/metrics", "Bearer b"), 5).status, 200);
  // Key a's second connection (the parked one) is still open: a third is one too many.
  test::RawResponse conns = test::RawRead(Send("/metrics", "Bearer a"), 5);
  EXPECT_EQ(conns.status, 429) << conns.head;
  EXPECT_THAT(conns.body, HasSubstr("TOO_MANY_CONNECTIONS"));
  release_.set_value();
  EXPECT_EQ(test::RawRead(a1, 5).status, 200);
  EXPECT_EQ(test::RawRead(a2, 5).status, 200);  // Its turn came when a1 ended.
  const HttpServerStats st = server_->Stats();
  EXPECT_EQ(st.parked_now, 0);
  EXPECT_EQ(st.parked_total, 1);
  server_->Shutdown();
  release_ = std::promise<void>();
}

// Backpressure before reading: a kept-alive connection of a key with no free slot is not read
// (its next request stays in the socket) until the key's request in flight ends. Without a key
// the client address is the key.
TEST_F(SaturationTest, AKeptAliveConnectionOfAKeyOverItsBudgetIsNotRead) {
  HttpServerOptions options;
  options.worker_threads = 2;
  options.max_in_flight_per_key = 1;
  options.keep_alive_timeout_s = 60;  // The kept-alive connection must outlive a slow machine.
  ASSERT_NO_FATAL_FAILURE(StartBlocking(options));
  for (const std::string key : {"Bearer a", ""}) {
    SCOPED_TRACE(key);
    const int64_t before = server_->Stats().parked_total;
    const std::string auth = key.empty() ? "" : "Authorization: " + key + "\r\n";
    const std::string get = "GET /metrics HTTP/1.1\r\nHost: t\r\n" + auth + "\r\n";
    const int kept = test::RawConnect(server_->port());
    ASSERT_GE(kept, 0);
    fds_.push_back(kept);
    ASSERT_TRUE(test::RawSend(kept, get));
    ASSERT_EQ(test::RawRead(kept, 5).status, 200);  // The key had a free slot.
    // Counted before the send: the handler may enter before this thread reads blocked_ again.
    const int blocked_before = blocked_.load();
    const int blocker = Send("/v1/block", key);
    ASSERT_NO_FATAL_FAILURE(WaitBlocked(blocked_before + 1));
    ASSERT_TRUE(test::RawSend(kept, get));  // Its key's one slot is taken by the blocker.
    const HttpServerStats parked =
        WaitStats([&](const HttpServerStats& s) { return s.parked_total == before + 1; });
    EXPECT_EQ(parked.parked_total, before + 1);
    EXPECT_EQ(parked.parked_now, 1);
    // Health on a connection of its own is answered at once, and the parked one is still waiting.
    EXPECT_EQ(test::RawRead(Send("/v1/health", key), 5).status, 200);
    EXPECT_EQ(server_->Stats().parked_now, 1);
    release_.set_value();
    EXPECT_EQ(test::RawRead(blocker, 5).status, 200);
    EXPECT_EQ(test::RawRead(kept, 5).status, 200);
    EXPECT_EQ(server_->Stats().reads_over_budget, 0);
    release_ = std::promise<void>();
    released_ = release_.get_future().share();
  }
}

}  // namespace
}  // namespace hh::rest
