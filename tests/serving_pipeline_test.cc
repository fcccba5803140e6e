// Pipeline (auth -> concurrency budget -> rate limit -> Api) on a real Backend and KeyStore: a
// key over its in-flight budget gets RESOURCE_EXHAUSTED with RetryInfo while another key's call
// goes through, the budget frees when a call returns, and errors leave bounded.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "server/serving/errors.h"
#include "server/serving/pipeline.h"
#include "tests/temp_dir.h"
#include "tests/test_util.h"

namespace hh::serving {
namespace {

namespace v1 = hitchhike::v1;
using test::kT0;

// Holds every call of the backend clock while closed (and counts the callers held), so a test
// can keep a request in flight without timing.
class Gate {
 public:
  void Close() {
    std::lock_guard<std::mutex> l(mu_);
    closed_ = true;
  }
  void Open() {
    std::lock_guard<std::mutex> l(mu_);
    closed_ = false;
    cv_.notify_all();
  }
  void PassOrWait() {
    std::unique_lock<std::mutex> l(mu_);
    if (!closed_) return;
    ++waiting_;
    cv_.notify_all();
    cv_.wait_for(l, std::chrono::seconds(30), [&] { return !closed_; });
    --waiting_;
  }
  // Waits (at most 30 s) until n callers are held.
  bool AwaitWaiting(int n) {
    std::unique_lock<std::mutex> l(mu_);
    return cv_.wait_for(l, std::chrono::seconds(30), [&] { return waiting_ >= n; });
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  bool closed_ = false;
  int waiting_ = 0;
};

class PipelineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::FreshTestDir("pipeline");
    BackendOptions o;
    o.data_dir = dir_ + "/data";
    o.now = [this] {
      gate_.PassOrWait();
      return kT0;
    };
    auto b = Backend::Open(o);
    ASSERT_TRUE(b.ok()) << b.status();
    backend_ = *std::move(b);
    api_ = std::make_unique<Api>(backend_.get(), ApiLimits{});
    auto ks = auth::KeyStore::Open(dir_ + "/data");
    ASSERT_TRUE(ks.ok()) << ks.status();
    keys_ = *std::move(ks);
    auto k1 = keys_->CreateKey("acme", false);
    auto k2 = keys_->CreateKey("other", false);
    ASSERT_TRUE(k1.ok() && k2.ok());
    acme_ = "Bearer " + *k1;
    other_ = "Bearer " + *k2;
    auth::RateLimiterConfig rc;
    rc.query = {0, 1};  // unlimited rate: only the budget limits
    rc.max_in_flight = 1;
    limiter_ = std::make_unique<auth::RateLimiter>(rc);
    pipeline_ = std::make_unique<Pipeline>(api_.get(), keys_.get(), limiter_.get(), &metrics_,
                                           [] { return kT0; });
  }

  absl::Status List(const std::string& auth, const std::string& op) {
    v1::ListMissionsRequest r;
    r.set_parent("operators/" + op);
    v1::ListMissionsResponse resp;
    return pipeline_->Call(Transport::kHttp, "/hitchhike.v1.MissionService/ListMissions", auth, r,
                           &resp);
  }

  std::string dir_;
  Gate gate_;
  std::unique_ptr<Backend> backend_;
  std::unique_ptr<Api> api_;
  std::unique_ptr<auth::KeyStore> keys_;
  std::unique_ptr<auth::RateLimiter> limiter_;
  metrics::Registry metrics_;
  std::unique_ptr<Pipeline> pipeline_;
  std::string acme_, other_;
};

TEST_F(PipelineTest, AKeyOverItsConcurrencyBudgetIsRefusedAndOtherKeysAreNot) {
  ASSERT_TRUE(List(acme_, "acme").ok());
  gate_.Close();
  absl::Status held;
  std::thread t([&] { held = List(acme_, "acme"); });
  ASSERT_TRUE(gate_.AwaitWaiting(1));  // acme's call is in flight, holding its one slot
  const absl::Status over = List(acme_, "acme");
  EXPECT_EQ(over.code(), absl::StatusCode::kResourceExhausted) << over;
  EXPECT_NE(over.message().find("calls in flight"), std::string::npos) << over;
  ASSERT_TRUE(GetRetryAfterSeconds(over).has_value());
  EXPECT_EQ(*GetRetryAfterSeconds(over), 1.0);
  ASSERT_TRUE(GetErrorInfo(over).has_value());
  EXPECT_EQ(GetErrorInfo(over)->reason(), "TOO_MANY_CALLS_IN_FLIGHT");
  // Another key is not affected: its call gets through (and is held by the gate as well).
  absl::Status other_status;
  std::thread t2([&] { other_status = List(other_, "other"); });
  ASSERT_TRUE(gate_.AwaitWaiting(2));
  gate_.Open();
  t.join();
  t2.join();
  EXPECT_TRUE(held.ok()) << held;
  EXPECT_TRUE(other_status.ok()) << other_status;
  // The slot was given back.
  EXPECT_EQ(limiter_->InFlight(keys_->Authenticate(acme_.substr(7))->key_id), 0);
  EXPECT_TRUE(List(acme_, "acme").ok());
}

TEST_F(PipelineTest, ErrorsLeaveBounded) {
  v1::GetMissionRequest r;
  r.set_name(std::string(100000, 'n'));
  v1::Mission m;
  const absl::Status s =
      pipeline_->Call(Transport::kGrpc, "/hitchhike.v1.MissionService/GetMission", acme_, r, &m);
  EXPECT_TRUE(absl::IsInvalidArgument(s)) << s.code();
  EXPECT_LE(s.message().size(), kMaxErrorMessageBytes + 32);
}

TEST(ErrorsTest, EchoValueCutsAtAUtf8BoundaryAndBoundForClientsKeepsPayloads) {
  EXPECT_EQ(EchoValue("short"), "short");
  const std::string e = EchoValue(std::string(300, 'a'));
  // absl::StrCat, not std::string + const char*: GCC 12's -Warray-bounds misfires on the inlined
  // operator+ (see tests/cli_util.h).
  EXPECT_EQ(e, absl::StrCat(std::string(256, 'a'), "... (300 bytes)"));
  // "é" is 2 bytes: 255 'a' + "é" would split at byte 256.
  const std::string u =
      EchoValue(absl::StrCat(std::string(255, 'a'), "\xc3\xa9", std::string(10, 'b')));
  EXPECT_EQ(u.substr(0, 255), std::string(255, 'a'));
  EXPECT_EQ(u.substr(255, 3), "...");
  absl::Status s =
      WithRetryAfter(WithErrorInfo(absl::InvalidArgumentError(std::string(5000, 'm')), "R",
                                   {{"field", std::string(1000, 'f')}, {"short", "ok"}}),
                     2);
  const absl::Status b = BoundForClients(s);
  EXPECT_EQ(b.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_LE(b.message().size(), kMaxErrorMessageBytes + 32);
  ASSERT_TRUE(GetErrorInfo(b).has_value());
  EXPECT_EQ(GetErrorInfo(b)->reason(), "R");
  EXPECT_LE(GetErrorInfo(b)->metadata().at("field").size(), kMaxEchoBytes + 32);
  EXPECT_EQ(GetErrorInfo(b)->metadata().at("short"), "ok");
  EXPECT_EQ(GetRetryAfterSeconds(b), 2.0);
}

}  // namespace
}  // namespace hh::serving
