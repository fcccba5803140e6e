// Tests of hh_client and the `hitchhike` client subcommands against an in-process fake
// hitchhiked: a gRPC server on 127.0.0.1:0 with canned answers that checks the bearer key.
#include "client/client.h"

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/time_util.h>
#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/cord.h"
#include "absl/types/optional.h"
#include "google/rpc/status.pb.h"
#include "gtest/gtest.h"
#include "tests/cli_util.h"
#include "tests/wait_util.h"

namespace hh {
namespace {

namespace v1 = ::hitchhike::v1;
using ::google::protobuf::util::TimeUtil;

constexpr char kKey[] = "test-key";
constexpr char kMissing[] = "operators/acme/missions/missing";
constexpr char kSlow[] = "operators/acme/missions/slow";

// Records what the fake saw; shared by the services.
struct Seen {
  std::mutex mu;
  std::vector<std::string> authorization;
  std::vector<std::string> page_tokens;
  int get_operation_calls = 0;
  std::vector<std::string> import_filenames;
  std::vector<double> deadline_left_s;  // what the slow call had left of its deadline on arrival
};

grpc::Status CheckAuth(grpc::ServerContext* ctx, Seen* seen) {
  std::string auth;
  auto it = ctx->client_metadata().find("authorization");
  if (it != ctx->client_metadata().end()) auth.assign(it->second.data(), it->second.size());
  {
    std::lock_guard<std::mutex> l(seen->mu);
    seen->authorization.push_back(auth);
  }
  if (auth != std::string("Bearer ") + kKey) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "missing or unknown API key");
  }
  return grpc::Status::OK;
}

grpc::Status NotFound(const std::string& name) {
  google::rpc::Status details;
  details.set_code(grpc::StatusCode::NOT_FOUND);
  details.set_message("mission " + name + " not found");
  return grpc::Status(grpc::StatusCode::NOT_FOUND, details.message(), details.SerializeAsString());
}

// Page token "" -> items 0,1 + "p2"; "p2" -> 2,3 + "p3"; "p3" -> 4 + "".
std::vector<int> Page(const std::string& token, std::string* next) {
  if (token.empty()) {
    *next = "p2";
    return {0, 1};
  }
  if (token == "p2") {
    *next = "p3";
    return {2, 3};
  }
  next->clear();
  return {4};
}

class FakePlanning final : public v1::PlanningService::Service {
 public:
  explicit FakePlanning(Seen* seen) : seen_(seen) {}
  grpc::Status ComputeHeading(grpc::ServerContext* ctx, const v1::ComputeHeadingRequest* req,
                              v1::HeadingAnswer* a) override {
    if (grpc::Status s = CheckAuth(ctx, seen_); !s.ok()) return s;
    if (req->mission() == kMissing) return NotFound(req->mission());
    if (req->mission() == kSlow) {
      {
        std::lock_guard<std::mutex> l(seen_->mu);
        seen_->deadline_left_s.push_back(
            std::chrono::duration<double>(ctx->deadline() - std::chrono::system_clock::now())
                .count());
      }
      // Answers only when the caller has given up (its deadline), or after 10 s.
      test::WaitUntil([&] { return ctx->IsCancelled(); }, "the slow call's deadline",
                      std::chrono::seconds(10));
    }
    a->set_heading_deg(req->position().lon_deg() < 0 ? 90 : 270);
    a->set_thrust_fraction(0.5);
    a->set_ttr_s(3600);
    a->set_reachable(true);
    *a->mutable_arrival_time() = req->time() + TimeUtil::SecondsToDuration(3600);
    a->set_closest_approach_m(0);
    v1::Provenance* p = a->mutable_provenance();
    p->set_forecast_id("fc-synth-20240101T0000Z-00000001");
    *p->mutable_forecast_issue_time() = TimeUtil::SecondsToTimestamp(1704067200);
    p->set_value_version(3);
    *p->mutable_computed_time() = TimeUtil::SecondsToTimestamp(1704070800);
    p->set_age_s(120);
    p->set_stale(false);
    return grpc::Status::OK;
  }
  grpc::Status GetHeadingSchedule(grpc::ServerContext* ctx, const v1::HeadingScheduleRequest*,
                                  v1::HeadingSchedule* r) override {
    if (grpc::Status s = CheckAuth(ctx, seen_); !s.ok()) return s;
    r->add_steps()->set_heading_deg(45);
    r->set_sbd_message(std::string("\x01\x02\x00\xff", 4));
    return grpc::Status::OK;
  }

 private:
  Seen* seen_;
};

class FakeMissions final : public v1::MissionService::Service {
 public:
  explicit FakeMissions(Seen* seen) : seen_(seen) {}
  grpc::Status ListMissions(grpc::ServerContext* ctx, const v1::ListMissionsRequest* req,
                            v1::ListMissionsResponse* r) override {
    if (grpc::Status s = CheckAuth(ctx, seen_); !s.ok()) return s;
    {
      std::lock_guard<std::mutex> l(seen_->mu);
      seen_->page_tokens.push_back(req->page_token());
    }
    std::string next;
    for (int i : Page(req->page_token(), &next)) {
      r->add_missions()->set_name(req->parent() + "/missions/m" + std::to_string(i));
    }
    r->set_next_page_token(next);
    return grpc::Status::OK;
  }
  grpc::Status GetMission(grpc::ServerContext* ctx, const v1::GetMissionRequest* req,
                          v1::Mission* m) override {
    if (grpc::Status s = CheckAuth(ctx, seen_); !s.ok()) return s;
    if (req->name() == kMissing) return NotFound(req->name());
    m->set_name(req->name());
    m->set_value_state(v1::Mission::READY);
    return grpc::Status::OK;
  }

 private:
  Seen* seen_;
};

class FakeForecasts final : public v1::ForecastService::Service {
 public:
  explicit FakeForecasts(Seen* seen) : seen_(seen) {}
  grpc::Status ListForecasts(grpc::ServerContext* ctx, const v1::ListForecastsRequest* req,
                             v1::ListForecastsResponse* r) override {
    if (grpc::Status s = CheckAuth(ctx, seen_); !s.ok()) return s;
    std::string next;
    for (int i : Page(req->page_token(), &next)) {
      r->add_forecasts()->set_forecast_id("fc-" + std::to_string(i));
    }
    r->set_next_page_token(next);
    return grpc::Status::OK;
  }
  grpc::Status ImportForecast(grpc::ServerContext* ctx, const v1::ImportForecastRequest* req,
                              v1::Operation* op) override {
    if (grpc::Status s = CheckAuth(ctx, seen_); !s.ok()) return s;
    if (req->content().empty() && req->inbox_file().empty()) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "no content");
    }
    {
      std::lock_guard<std::mutex> l(seen_->mu);
      seen_->import_filenames.push_back(req->filename());
    }
    op->set_name("operations/import-1");
    return grpc::Status::OK;
  }

 private:
  Seen* seen_;
};

// Done on the third GetOperation.
class FakeOperations final : public v1::OperationsService::Service {
 public:
  explicit FakeOperations(Seen* seen) : seen_(seen) {}
  grpc::Status GetOperation(grpc::ServerContext* ctx, const v1::GetOperationRequest* req,
                            v1::Operation* op) override {
    if (grpc::Status s = CheckAuth(ctx, seen_); !s.ok()) return s;
    int calls;
    {
      std::lock_guard<std::mutex> l(seen_->mu);
      calls = ++seen_->get_operation_calls;
    }
    op->set_name(req->name());
    if (calls >= 3) {
      op->set_done(true);
      v1::ImportForecastResponse r;
      r.mutable_forecast()->set_forecast_id("fc-imported");
      op->mutable_response()->PackFrom(r);
    }
    return grpc::Status::OK;
  }

 private:
  Seen* seen_;
};

class FakeServer {
 public:
  FakeServer() : planning_(&seen), missions_(&seen), forecasts_(&seen), operations_(&seen) {
    grpc::ServerBuilder b;
    b.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port_);
    b.RegisterService(&planning_);
    b.RegisterService(&missions_);
    b.RegisterService(&forecasts_);
    b.RegisterService(&operations_);
    server_ = b.BuildAndStart();
  }
  ~FakeServer() { server_->Shutdown(std::chrono::system_clock::now()); }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  bool ok() const { return server_ != nullptr && port_ > 0; }

  Seen seen;

 private:
  FakePlanning planning_;
  FakeMissions missions_;
  FakeForecasts forecasts_;
  FakeOperations operations_;
  int port_ = 0;
  std::unique_ptr<grpc::Server> server_;
};

v1::ComputeHeadingRequest HeadingRequest(const std::string& mission) {
  v1::ComputeHeadingRequest req;
  req.set_mission(mission);
  req.mutable_position()->set_lon_deg(-60.5);
  req.mutable_position()->set_lat_deg(30.25);
  *req.mutable_time() = TimeUtil::SecondsToTimestamp(1704067200);
  return req;
}

class ClientTest : public ::testing::Test {
 protected:
  void SetUp() override {
    unsetenv(client::kServerEnv);
    unsetenv(client::kApiKeyEnv);
    ASSERT_TRUE(fake_.ok());
  }
  std::unique_ptr<client::Client> Connect(const std::string& key = kKey, double deadline_s = 10) {
    client::ClientOptions o;
    o.server = fake_.address();
    o.api_key = key;
    o.deadline_s = deadline_s;
    absl::StatusOr<std::unique_ptr<client::Client>> c = client::Client::Connect(o);
    EXPECT_TRUE(c.ok()) << c.status();
    return c.ok() ? *std::move(c) : nullptr;
  }
  FakeServer fake_;
};

TEST_F(ClientTest, SendsBearerKey) {
  auto c = Connect();
  ASSERT_NE(c, nullptr);
  absl::StatusOr<v1::HeadingAnswer> a = c->ComputeHeading(HeadingRequest("operators/acme/m/x"));
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->heading_deg(), 90);
  EXPECT_EQ(a->arrival_time().seconds(), 1704067200 + 3600);
  std::lock_guard<std::mutex> l(fake_.seen.mu);
  ASSERT_EQ(fake_.seen.authorization.size(), 1u);
  EXPECT_EQ(fake_.seen.authorization[0], "Bearer test-key");
}

TEST_F(ClientTest, WrongKeyIsUnauthenticated) {
  auto c = Connect("wrong");
  ASSERT_NE(c, nullptr);
  absl::StatusOr<v1::HeadingAnswer> a = c->ComputeHeading(HeadingRequest("operators/acme/m/x"));
  EXPECT_EQ(a.status().code(), absl::StatusCode::kUnauthenticated) << a.status();
  EXPECT_EQ(a.status().message(), "missing or unknown API key");
}

TEST_F(ClientTest, NotFoundKeepsCodeMessageAndDetails) {
  auto c = Connect();
  ASSERT_NE(c, nullptr);
  absl::StatusOr<v1::HeadingAnswer> a = c->ComputeHeading(HeadingRequest(kMissing));
  ASSERT_EQ(a.status().code(), absl::StatusCode::kNotFound) << a.status();
  EXPECT_EQ(a.status().message(), std::string("mission ") + kMissing + " not found");
  absl::optional<absl::Cord> details = a.status().GetPayload(client::kGrpcStatusDetailsTypeUrl);
  ASSERT_TRUE(details.has_value());
  google::rpc::Status rpc;
  ASSERT_TRUE(rpc.ParseFromString(std::string(*details)));
  EXPECT_EQ(rpc.code(), grpc::StatusCode::NOT_FOUND);

  EXPECT_EQ(c->GetMission(kMissing).status().code(), absl::StatusCode::kNotFound);
}

TEST_F(ClientTest, ListsFollowEveryPage) {
  auto c = Connect();
  ASSERT_NE(c, nullptr);
  v1::ListMissionsRequest req;
  req.set_parent("operators/acme");
  absl::StatusOr<v1::ListMissionsResponse> r = c->ListMissions(req);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->missions_size(), 5);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(r->missions(i).name(), "operators/acme/missions/m" + std::to_string(i));
  }
  EXPECT_TRUE(r->next_page_token().empty());
  {
    std::lock_guard<std::mutex> l(fake_.seen.mu);
    EXPECT_EQ(fake_.seen.page_tokens, (std::vector<std::string>{"", "p2", "p3"}));
  }
  absl::StatusOr<v1::ListForecastsResponse> f = c->ListForecasts(v1::ListForecastsRequest());
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->forecasts_size(), 5);
  EXPECT_EQ(f->forecasts(4).forecast_id(), "fc-4");
}

TEST_F(ClientTest, DeadlineExceeded) {
  auto c = Connect(kKey, 0.2);
  ASSERT_NE(c, nullptr);
  absl::StatusOr<v1::HeadingAnswer> a = c->ComputeHeading(HeadingRequest(kSlow));
  EXPECT_EQ(a.status().code(), absl::StatusCode::kDeadlineExceeded) << a.status();
  // The call carried the client's 0.2 s deadline (not a default): what the server saw left of
  // it can only be less (plus the wire format's rounding). On a very loaded machine the deadline
  // may pass before the handler runs at all, which only a short deadline can do.
  std::lock_guard<std::mutex> l(fake_.seen.mu);
  EXPECT_LE(fake_.seen.deadline_left_s.size(), 1u);
  for (double left : fake_.seen.deadline_left_s) EXPECT_LE(left, 0.25);
}

TEST_F(ClientTest, WaitOperationPollsUntilDone) {
  auto c = Connect();
  ASSERT_NE(c, nullptr);
  v1::ImportForecastRequest req;
  req.set_content("CDF\x01");
  absl::StatusOr<v1::Operation> op = c->ImportForecast(req);
  ASSERT_TRUE(op.ok()) << op.status();
  EXPECT_FALSE(op->done());
  absl::StatusOr<v1::Operation> done = c->WaitOperation(op->name(), 10, 0.01);
  ASSERT_TRUE(done.ok()) << done.status();
  EXPECT_TRUE(done->done());
  v1::ImportForecastResponse r;
  ASSERT_TRUE(done->response().UnpackTo(&r));
  EXPECT_EQ(r.forecast().forecast_id(), "fc-imported");
  std::lock_guard<std::mutex> l(fake_.seen.mu);
  EXPECT_EQ(fake_.seen.get_operation_calls, 3);
}

TEST_F(ClientTest, WaitOperationTimesOut) {
  auto c = Connect();
  ASSERT_NE(c, nullptr);
  // The fake is done only on the third poll; a timeout shorter than one interval stops first.
  absl::StatusOr<v1::Operation> op = c->WaitOperation("operations/x", 0.05, 0.1);
  EXPECT_EQ(op.status().code(), absl::StatusCode::kDeadlineExceeded) << op.status();
}

TEST_F(ClientTest, ServerAndKeyFromEnvironment) {
  client::ClientOptions none;
  EXPECT_EQ(client::Client::Connect(none).status().code(), absl::StatusCode::kInvalidArgument);
  setenv(client::kServerEnv, fake_.address().c_str(), 1);
  setenv(client::kApiKeyEnv, kKey, 1);
  absl::StatusOr<std::unique_ptr<client::Client>> c = client::Client::Connect(none);
  unsetenv(client::kServerEnv);
  unsetenv(client::kApiKeyEnv);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_TRUE((*c)->ComputeHeading(HeadingRequest("operators/acme/m/x")).ok());
}

TEST_F(ClientTest, UnreachableServerIsUnavailableAndNamesTheAddress) {
  client::ClientOptions o;
  o.server = "127.0.0.1:1";
  o.api_key = kKey;
  o.deadline_s = 5;
  absl::StatusOr<std::unique_ptr<client::Client>> c = client::Client::Connect(o);
  ASSERT_TRUE(c.ok()) << c.status();
  absl::StatusOr<v1::HeadingAnswer> a = (*c)->ComputeHeading(HeadingRequest("operators/a/m/b"));
  EXPECT_EQ(a.status().code(), absl::StatusCode::kUnavailable) << a.status();
  EXPECT_NE(a.status().message().find("127.0.0.1:1"), std::string::npos) << a.status();
}

// ---- The `hitchhike` binary against the fake ----

class ClientCliTest : public test::CliFixture {
 protected:
  void SetUp() override {
    unsetenv(client::kServerEnv);
    unsetenv(client::kApiKeyEnv);
    CliFixture::SetUp();
    ASSERT_TRUE(fake_.ok());
  }
  std::vector<std::string> Remote(std::vector<std::string> args) {
    args.insert(args.begin(), {"--server", fake_.address(), "--api-key", kKey});
    return args;
  }
  // Exit `code`, nothing on stdout, exactly one "error: " line on stderr containing `needle`.
  void ExpectError(const std::vector<std::string>& args, int code, const std::string& needle) {
    test::RunResult r = Run(args);
    ASSERT_TRUE(r.exited) << r.command << " crashed, signal " << r.signal;
    EXPECT_EQ(r.exit_code, code) << r.command << "\nstdout: " << r.out << "\nstderr: " << r.err;
    EXPECT_EQ(r.out, "") << r.command;
    const std::vector<std::string> lines = test::NonEmptyLines(r.err);
    ASSERT_EQ(lines.size(), 1u) << r.command << "\nstderr: " << r.err;
    EXPECT_EQ(lines[0].rfind("error: ", 0), 0u) << lines[0];
    EXPECT_NE(lines[0].find(needle), std::string::npos) << lines[0];
  }
  FakeServer fake_;
};

const std::vector<std::string> kHeadingArgs = {"heading", "--mission", "operators/acme/missions/m1",
                                               "--lon",   "-60.5",     "--lat",
                                               "30.25",   "--time",    "2024-01-01T00:00:00Z"};

TEST_F(ClientCliTest, HeadingJsonHasTheContractKeys) {
  std::vector<std::string> args = Remote(kHeadingArgs);
  args.push_back("--json");
  test::RunResult r = RunOk(args);
  const std::vector<std::string> lines = test::NonEmptyLines(r.out);
  ASSERT_EQ(lines.size(), 1u) << r.out;
  v1::HeadingAnswer a;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(lines[0], &a).ok()) << lines[0];
  EXPECT_EQ(a.heading_deg(), 90);
  EXPECT_EQ(TimeUtil::ToString(a.arrival_time()), "2024-01-01T01:00:00Z");
  EXPECT_EQ(a.provenance().value_version(), 3);

  google::protobuf::Struct obj;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(lines[0], &obj).ok());
  for (const char* k : {"heading_deg", "thrust_fraction", "ttr_s", "reachable", "arrival_time",
                        "closest_approach_m", "provenance"}) {
    EXPECT_TRUE(obj.fields().count(k) > 0) << k << " missing in " << lines[0];
  }
  const google::protobuf::Struct& prov = obj.fields().at("provenance").struct_value();
  for (const char* k :
       {"forecast_id", "forecast_issue_time", "value_version", "computed_time", "age_s", "stale"}) {
    EXPECT_TRUE(prov.fields().count(k) > 0) << "provenance." << k << " missing in " << lines[0];
  }
  EXPECT_EQ(obj.fields().at("arrival_time").string_value(), "2024-01-01T01:00:00Z");
}

TEST_F(ClientCliTest, HeadingHumanReadable) {
  test::RunResult r = RunOk(Remote(kHeadingArgs));
  EXPECT_NE(r.out.find("heading 90.0 deg"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("fc-synth-20240101T0000Z-00000001"), std::string::npos) << r.out;
}

TEST_F(ClientCliTest, ServerAndKeyFromEnvironment) {
  setenv(client::kServerEnv, fake_.address().c_str(), 1);
  setenv(client::kApiKeyEnv, kKey, 1);
  test::RunResult r = Run(kHeadingArgs);
  unsetenv(client::kServerEnv);
  unsetenv(client::kApiKeyEnv);
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST_F(ClientCliTest, BadTimeIsExit2WithOneErrorLine) {
  std::vector<std::string> args = Remote(kHeadingArgs);
  args.back() = "2024-01-01 00:00";
  ExpectError(args, 2, "--time");
  args.back() = "1704067200";
  ExpectError(args, 2, "RFC 3339");
  std::lock_guard<std::mutex> l(fake_.seen.mu);
  EXPECT_TRUE(fake_.seen.authorization.empty()) << "a bad time must not reach the server";
}

TEST_F(ClientCliTest, ServerErrorsCarryTheCodeName) {
  std::vector<std::string> args = Remote(kHeadingArgs);
  args[6] = kMissing;
  ExpectError(args, 2, std::string("error: NOT_FOUND: mission ") + kMissing + " not found");
  ExpectError(Remote({"missions", "get", kMissing}), 2, "NOT_FOUND");
  std::vector<std::string> bad_key = kHeadingArgs;
  bad_key.insert(bad_key.begin(), {"--server", fake_.address(), "--api-key", "nope"});
  ExpectError(bad_key, 2, "error: UNAUTHENTICATED: ");
}

TEST_F(ClientCliTest, UnreachableServerIsExit1NamingTheAddress) {
  std::vector<std::string> args = kHeadingArgs;
  args.insert(args.begin(), {"--server", "127.0.0.1:1", "--api-key", kKey});
  ExpectError(args, 1, "127.0.0.1:1");
  ExpectError(args, 1, "UNAVAILABLE");
}

TEST_F(ClientCliTest, ListsAllPages) {
  test::RunResult r = RunOk(Remote({"missions", "list", "--operator", "acme", "--json"}));
  v1::ListMissionsResponse m;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(r.out, &m).ok()) << r.out;
  EXPECT_EQ(m.missions_size(), 5);

  r = RunOk(Remote({"forecasts", "list", "--json"}));
  v1::ListForecastsResponse f;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(r.out, &f).ok()) << r.out;
  EXPECT_EQ(f.forecasts_size(), 5);
}

TEST_F(ClientCliTest, ScheduleWritesSbdBytes) {
  const std::string sbd = Path("schedule.sbd");
  RunOk(Remote({"schedule", "--vessel", "operators/acme/vessels/v1", "--fallback", "drift",
                "--sbd-out", sbd, "--json"}));
  EXPECT_EQ(test::ReadWhole(sbd), std::string("\x01\x02\x00\xff", 4));
  ExpectError(Remote({"schedule", "--vessel", "operators/acme/vessels/v1", "--fallback", "x"}), 2,
              "--fallback");
}

TEST_F(ClientCliTest, ForecastsImportWaits) {
  const std::string file = Path("cycle.nc");
  { std::ofstream(file) << "CDF\x01 not really"; }
  test::RunResult r = RunOk(Remote(
      {"forecasts", "import", "--file", file, "--wait", "--poll-interval-s", "0.01", "--json"}));
  v1::ImportForecastResponse resp;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(r.out, &resp).ok()) << r.out;
  EXPECT_EQ(resp.forecast().forecast_id(), "fc-imported");
  // A name the server would refuse (docs/api.md: [A-Za-z0-9._+-], no leading dot) is made to fit.
  const std::string odd = Path(".my cycle (1).nc");
  { std::ofstream(odd) << "CDF\x01 not really"; }
  RunOk(Remote({"forecasts", "import", "--file", odd}));
  std::lock_guard<std::mutex> l(fake_.seen.mu);
  ASSERT_EQ(fake_.seen.import_filenames.size(), 2u);
  EXPECT_EQ(fake_.seen.import_filenames[0], "cycle.nc");
  EXPECT_EQ(fake_.seen.import_filenames[1], "my_cycle__1_.nc");
}

TEST_F(ClientCliTest, LocalForecastsListStillWorks) {
  const std::string d = Path("data");
  std::filesystem::create_directories(d);
  test::RunResult r = RunOk({"forecasts", "list", "--data-dir", d, "--json"});
  EXPECT_NE(r.out.find("\"forecasts\""), std::string::npos) << r.out;
  // --data-dir wins over --server (which is unreachable here, so a remote call would fail).
  RunOk({"--server", "127.0.0.1:1", "forecasts", "list", "--data-dir", d});
  // Neither: a clear user error.
  ExpectError({"forecasts", "list"}, 2, "--data-dir");
}

}  // namespace
}  // namespace hh
