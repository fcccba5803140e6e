// The HTTP front end's pure parts: the request reading rules (http_request_reader.h), the
// admission counters (connection_limits.h), the bounded worker pool (worker_pool.h) and the
// strict JSON check (json_strict.h).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <future>
#include <string>
#include <vector>

#include "google/protobuf/util/json_util.h"
#include "hitchhike/v1/common.pb.h"
#include "server/transport/rest/connection_limits.h"
#include "server/transport/rest/http_request_reader.h"
#include "server/transport/rest/in_flight_budget.h"
#include "server/transport/rest/json_strict.h"
#include "server/transport/rest/worker_pool.h"

namespace hh::rest {
namespace {

using Outcome = ParsedHttpRequest::Outcome;
using ::testing::HasSubstr;

// The refusal's body, after checking that it is an AIP-193 body with the response's code.
std::string Reason(const RestResponse& r) {
  hitchhike::v1::ErrorBody body;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(r.body, &body).ok()) << r.body;
  EXPECT_EQ(body.error().code(), r.status) << r.body;
  return r.body;
}

TEST(HttpRequestReader, CompleteRequestBecomesARestRequest) {
  ParsedHttpRequest p =
      ParseHttpRequest("GET /v1/a%20b?x=1&y=%7E HTTP/1.1\r\nHost: h\r\nX-Thing: v\r\n\r\n",
                       HttpLimits{}, "1.2.3.4:5");
  ASSERT_EQ(p.outcome, Outcome::kComplete);
  EXPECT_EQ(p.request.method, "GET");
  EXPECT_EQ(p.request.path, "/v1/a%20b");
  ASSERT_EQ(p.request.query.size(), 2u);
  EXPECT_EQ(p.request.query[1].second, "~");
  EXPECT_EQ(p.request.peer, "1.2.3.4:5");
  EXPECT_THAT(p.request.headers,
              ::testing::Contains(std::make_pair(std::string("x-thing"), std::string("v"))));
  EXPECT_TRUE(p.keep_alive);
  // HEAD is routed as GET; HTTP/1.0 without keep-alive closes.
  p = ParseHttpRequest("HEAD /v1/h HTTP/1.0\r\n\r\n", HttpLimits{});
  ASSERT_EQ(p.outcome, Outcome::kComplete);
  EXPECT_EQ(p.request.method, "GET");
  EXPECT_FALSE(p.keep_alive);
  // Custom verbs reach the router.
  p = ParseHttpRequest("PURGE /v1/h HTTP/1.1\r\n\r\n", HttpLimits{});
  ASSERT_EQ(p.outcome, Outcome::kComplete);
  EXPECT_EQ(p.request.method, "PURGE");
}

TEST(HttpRequestReader, PostWithoutBodyOrLengthIsAnEmptyBody) {
  ParsedHttpRequest p =
      ParseHttpRequest("POST /v1/m:computeHeading HTTP/1.1\r\nHost: h\r\n\r\n", HttpLimits{});
  ASSERT_EQ(p.outcome, Outcome::kComplete);
  EXPECT_EQ(p.request.method, "POST");
  EXPECT_EQ(p.request.body, "");
}

TEST(HttpRequestReader, BodyLimitIgnoresContentTypeAndRefusesEarly) {
  HttpLimits limits;
  limits.max_body_bytes = 20000;
  const std::string body(10000, 'x');
  ParsedHttpRequest p =
      ParseHttpRequest("POST /v1/x HTTP/1.1\r\nContent-Length: 10000\r\n\r\n" + body, limits);
  ASSERT_EQ(p.outcome, Outcome::kComplete);
  EXPECT_EQ(p.request.body.size(), 10000u);
  // Over the limit: refused from the header alone, before any body byte.
  p = ParseHttpRequest("POST /v1/x HTTP/1.1\r\nContent-Length: 99999999999\r\n\r\n", limits);
  ASSERT_EQ(p.outcome, Outcome::kRejected);
  EXPECT_EQ(p.rejection.status, 413);
  EXPECT_THAT(p.rejection.body, HasSubstr("REQUEST_TOO_LARGE"));
  // Chunked bodies are refused once the chunks pass the limit.
  limits.max_body_bytes = 10;
  p = ParseHttpRequest(
      "POST /v1/x HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n8\r\n12345678\r\n8\r\n12345678\r\n"
      "0\r\n\r\n",
      limits);
  ASSERT_EQ(p.outcome, Outcome::kRejected);
  EXPECT_EQ(p.rejection.status, 413);
}

TEST(HttpRequestReader, RefusalsHaveAip193Bodies) {
  HttpLimits limits;
  limits.max_header_bytes = 256;
  ParsedHttpRequest p =
      ParseHttpRequest("GET /v1/" + std::string(1000, 'a') + " HTTP/1.1\r\n\r\n", limits);
  ASSERT_EQ(p.outcome, Outcome::kRejected);
  EXPECT_EQ(p.rejection.status, 431);
  EXPECT_THAT(Reason(p.rejection), HasSubstr("REQUEST_HEADER_TOO_LARGE"));

  p = ParseHttpRequest(
      "GET /v1/x HTTP/1.1\r\nAuthorization: Bearer a\r\nauthorization: Bearer b\r\n\r\n",
      HttpLimits{});
  ASSERT_EQ(p.outcome, Outcome::kRejected);
  EXPECT_EQ(p.rejection.status, 400);
  EXPECT_THAT(Reason(p.rejection), HasSubstr("DUPLICATE_AUTHORIZATION"));

  p = ParseHttpRequest("GET /v1/x HTTP/1.1\r\nBad Header\r\n\r\n", HttpLimits{});
  ASSERT_EQ(p.outcome, Outcome::kRejected);
  EXPECT_EQ(p.rejection.status, 400);
  EXPECT_THAT(Reason(p.rejection), HasSubstr("MALFORMED_REQUEST"));

  p = ParseHttpRequest("GET /v1/x?a=%zz HTTP/1.1\r\n\r\n", HttpLimits{});
  ASSERT_EQ(p.outcome, Outcome::kRejected);
  EXPECT_EQ(p.rejection.status, 400);
  EXPECT_THAT(Reason(p.rejection), HasSubstr("INVALID_QUERY_PARAMETER"));
}

TEST(HttpRequestReader, PartialRequestsAreIncomplete) {
  EXPECT_EQ(ParseHttpRequest("GET /v1/health HTTP/1.1\r\n", HttpLimits{}).outcome,
            Outcome::kIncomplete);
  EXPECT_EQ(
      ParseHttpRequest("POST /v1/x HTTP/1.1\r\nContent-Length: 5\r\n\r\nab", HttpLimits{}).outcome,
      Outcome::kIncomplete);
  EXPECT_EQ(ParseHttpRequest("", HttpLimits{}).outcome, Outcome::kIncomplete);
}

TEST(ConnectionLimits, PerIpAndTotal) {
  ConnectionLimits limits(ConnectionLimitOptions{3, 2, 0});
  using R = ConnectionLimits::Refusal;
  EXPECT_EQ(limits.OpenConnection("a"), R::kNone);
  EXPECT_EQ(limits.OpenConnection("a"), R::kNone);
  EXPECT_EQ(limits.OpenConnection("a"), R::kIpFull);
  EXPECT_EQ(limits.OpenConnection("b"), R::kNone);
  EXPECT_EQ(limits.OpenConnection("c"), R::kServerFull);
  EXPECT_EQ(limits.connections(), 3);
  limits.CloseConnection("a");
  EXPECT_EQ(limits.connections_from("a"), 1);
  EXPECT_EQ(limits.OpenConnection("c"), R::kNone);
  limits.CloseConnection("never-opened");  // No effect.
  EXPECT_EQ(limits.connections(), 3);
}

TEST(ConnectionLimits, PerKeyConnections) {
  ConnectionLimits limits(ConnectionLimitOptions{0, 0, 2});
  EXPECT_TRUE(limits.BindKey("", "k"));
  EXPECT_TRUE(limits.BindKey("", "k"));
  EXPECT_FALSE(limits.BindKey("", "k"));  // A third connection of k.
  EXPECT_TRUE(limits.BindKey("k", "j"));  // Moving one away frees a place.
  EXPECT_EQ(limits.connections_of_key("k"), 1);
  EXPECT_TRUE(limits.BindKey("", "k"));
  limits.UnbindKey("k");
  EXPECT_EQ(limits.connections_of_key("k"), 1);
}

TEST(InFlightBudget, AFullKeyQueuesWaitersThatGetTheFreedSlotsInOrder) {
  InFlightBudget budget(2);
  std::vector<std::string> called;
  auto waiter = [&](std::string name) { return [&called, name] { called.push_back(name); }; };
  EXPECT_EQ(budget.Acquire("k", waiter("never")), 0u);
  EXPECT_EQ(budget.Acquire("k", waiter("never")), 0u);
  const uint64_t w1 = budget.Acquire("k", waiter("w1"));
  const uint64_t w2 = budget.Acquire("k", waiter("w2"));
  const uint64_t w3 = budget.Acquire("k", waiter("w3"));
  EXPECT_GT(w1, 0u);
  EXPECT_NE(w1, w2);
  EXPECT_NE(w2, w3);
  EXPECT_EQ(budget.Acquire("j", waiter("never")), 0u);  // Other keys are not affected.
  EXPECT_EQ(budget.in_flight("k"), 2);
  EXPECT_EQ(budget.waiting("k"), 3);
  EXPECT_EQ(budget.waiting(), 3);
  EXPECT_EQ(budget.waited_total(), 3);
  EXPECT_TRUE(budget.Cancel(w2));
  EXPECT_FALSE(budget.Cancel(w2));  // Once only.
  budget.Release("k");              // The slot passes to w1 and stays taken.
  EXPECT_EQ(called, std::vector<std::string>{"w1"});
  EXPECT_EQ(budget.in_flight("k"), 2);
  EXPECT_FALSE(budget.Cancel(w1));  // Already called.
  budget.Release("k");
  EXPECT_EQ(called, (std::vector<std::string>{"w1", "w3"}));  // w2 was cancelled: never called.
  EXPECT_EQ(budget.waiting(), 0);
  budget.Release("k");
  budget.Release("k");
  EXPECT_EQ(budget.in_flight("k"), 0);
  budget.Release("k");  // Nothing taken: no effect.
  EXPECT_EQ(budget.in_flight("k"), 0);
  EXPECT_EQ(budget.Acquire("k", waiter("never")), 0u);
  EXPECT_EQ(called.size(), 2u);
}

TEST(InFlightBudget, NoLimitNeverQueues) {
  InFlightBudget budget(0);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(budget.Acquire("k", [] { FAIL(); }), 0u);
  EXPECT_EQ(budget.in_flight("k"), 100);
  EXPECT_EQ(budget.waited_total(), 0);
}

TEST(WorkerPool, BoundedQueueRefusesAndStopRunsWhatWasQueued) {
  WorkerPool pool(1, 2);
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::promise<void> started;
  std::atomic<int> ran{0};
  ASSERT_TRUE(pool.TrySubmit([&] {
    started.set_value();
    released.wait();
    ++ran;
  }));
  started.get_future().wait();  // The only worker is busy; the queue is empty.
  EXPECT_TRUE(pool.TrySubmit([&] { ++ran; }));
  EXPECT_TRUE(pool.TrySubmit([&] { ++ran; }));
  EXPECT_FALSE(pool.TrySubmit([&] { ran += 100; }));  // Queue full: dropped.
  EXPECT_EQ(pool.queued(), 2u);
  release.set_value();
  pool.Stop();
  EXPECT_EQ(ran.load(), 3);
  EXPECT_FALSE(pool.TrySubmit([&] { ++ran; }));  // Stopped.
}

TEST(StrictJson, AcceptsJsonAndRefusesWhatProtobufWouldTake) {
  for (const char* ok : {"{}", " {\"a\":1,\"b\":[1,2,{\"c\":null}],\"d\":\"\\u00e9\\n\"} ", "[]",
                         "\"s\"", "-0.5e+3", "true", "{\"a\":{\"a\":1}}"}) {
    EXPECT_TRUE(CheckStrictJson(ok).ok()) << ok;
  }
  for (const char* bad : {"{\"a\":1,}", "[1,2,]", "{\"a\":1,\"a\":2}",
                          "{\"a\":1,\"\\u0061\":2}",  // The same key, escaped.
                          "{\"a\":1}}", "{'a':1}", "{\"a\":01}", "{\"a\":1.}", "[1 2]", "\"a\nb\"",
                          "{\"a\"}", "", "nul", "{\"a\":\"\\x\"}"}) {
    absl::Status st = CheckStrictJson(bad);
    EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument) << bad;
  }
  EXPECT_THAT(CheckStrictJson("{\"k\":1,\"k\":2}").message(), HasSubstr("duplicate key \"k\""));
  EXPECT_THAT(CheckStrictJson("{\"k\":1,}").message(), HasSubstr("trailing comma"));
  EXPECT_FALSE(CheckStrictJson(std::string(200, '[') + std::string(200, ']')).ok());
  EXPECT_TRUE(CheckStrictJson(std::string(50, '[') + std::string(50, ']')).ok());
}

}  // namespace
}  // namespace hh::rest
