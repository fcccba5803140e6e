// End-to-end tenancy and gRPC request hygiene on a real hitchhiked (fixture:
// server_e2e_fixture.h): every cross-tenant case of tests/tenancy_cases.h, both ways between
// "acme" and "acme2", over gRPC (raw bytes on the method's path) and over REST (the request
// built from the method's google.api.http annotation, so a new RPC is covered as soon as it has
// a case); plus garbage request bytes, two authorization entries and a 10 KB name over gRPC.
#include <google/protobuf/descriptor.h>
#include <google/protobuf/util/json_util.h>
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <ctime>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "google/api/annotations.pb.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "hitchhike/v1/mission.pb.h"
#include "hitchhike/v1/operations.pb.h"
#include "hitchhike/v1/vessel.pb.h"
#include "server/planning/common/time_util.h"
#include "tests/server_e2e_fixture.h"
#include "tests/server_util.h"
#include "tests/tenancy_cases.h"

namespace hh::test {
namespace {

namespace pb = google::protobuf;
namespace v1 = ::hitchhike::v1;

struct RawResult {
  grpc::Status status;
  std::string bytes;
};

// One unary call of `method` with `request` as the raw message bytes and the given metadata.
RawResult RawCall(const std::shared_ptr<grpc::Channel>& channel, const std::string& method,
                  const std::string& request,
                  const std::vector<std::pair<std::string, std::string>>& metadata) {
  grpc::GenericStub stub(channel);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  for (const auto& [k, v] : metadata) ctx.AddMetadata(k, v);
  grpc::CompletionQueue cq;
  grpc::Slice slice(request);
  grpc::ByteBuffer req(&slice, 1), resp;
  auto call = stub.PrepareUnaryCall(&ctx, method, req, &cq);
  call->StartCall();
  RawResult out;
  int tag = 1;
  call->Finish(&resp, &out.status, &tag);
  void* got = nullptr;
  bool ok = false;
  if (cq.AsyncNext(&got, &ok, std::chrono::system_clock::now() + std::chrono::seconds(40)) !=
      grpc::CompletionQueue::GOT_EVENT) {
    out.status = grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED, "test: no completion");
  }
  std::vector<grpc::Slice> slices;
  if (out.status.ok() && resp.Dump(&slices).ok()) {
    for (const auto& s : slices)
      out.bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  }
  cq.Shutdown();
  while (cq.Next(&got, &ok)) {
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> Auth(const std::string& key) {
  return {{"authorization", "Bearer " + key}};
}

const pb::MethodDescriptor* MethodOf(const std::string& full) {
  const size_t slash = full.rfind('/');
  return pb::DescriptorPool::generated_pool()->FindMethodByName(full.substr(1, slash - 1) + "." +
                                                                full.substr(slash + 1));
}

std::string QueryEscape(const std::string& v) {
  std::string out;
  for (unsigned char c : v) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~' || c == '/') {
      out += static_cast<char>(c);
    } else {
      out += absl::StrFormat("%%%02X", c);
    }
  }
  return out;
}

struct RestRequest {
  std::string verb, path, body;
};

// The REST request for `msg` from the method's google.api.http rule: the first binding whose
// path fields are all set; those fields go into the path, the rest into the JSON body (body
// "*") or the query string.
bool BuildRest(const pb::MethodDescriptor* md, const pb::Message& msg, RestRequest* out) {
  const google::api::HttpRule& top = md->options().GetExtension(google::api::http);
  std::vector<const google::api::HttpRule*> rules = {&top};
  for (const auto& b : top.additional_bindings()) rules.push_back(&b);
  static const std::regex var(R"(\{([a-z_.]+)(=[^}]*)?\})");
  for (const google::api::HttpRule* r : rules) {
    std::string verb, tmpl;
    if (!r->get().empty()) verb = "GET", tmpl = r->get();
    if (!r->post().empty()) verb = "POST", tmpl = r->post();
    if (!r->patch().empty()) verb = "PATCH", tmpl = r->patch();
    if (!r->delete_().empty()) verb = "DELETE", tmpl = r->delete_();
    if (verb.empty()) continue;
    std::unique_ptr<pb::Message> rest(msg.New());
    rest->CopyFrom(msg);
    std::string path;
    bool complete = true;
    auto begin = std::sregex_iterator(tmpl.begin(), tmpl.end(), var);
    size_t last = 0;
    for (auto it = begin; it != std::sregex_iterator(); ++it) {
      // A dotted path ("zone.name") walks singular message fields.
      const std::vector<std::string> parts = absl::StrSplit((*it)[1].str(), '.');
      pb::Message* at = rest.get();
      const pb::FieldDescriptor* f = nullptr;
      for (size_t k = 0; k < parts.size() && at != nullptr; ++k) {
        f = at->GetDescriptor()->FindFieldByName(parts[k]);
        if (f == nullptr) break;
        if (k + 1 < parts.size()) at = at->GetReflection()->MutableMessage(at, f);
      }
      const std::string value = f && at ? at->GetReflection()->GetString(*at, f) : "";
      if (value.empty()) complete = false;
      path += tmpl.substr(last, it->position() - last) + value;
      last = it->position() + it->length();
      if (f && at) at->GetReflection()->ClearField(at, f);
    }
    path += tmpl.substr(last);
    if (!complete) continue;
    out->verb = verb;
    out->path = path;
    pb::util::JsonPrintOptions o;
    o.preserve_proto_field_names = true;
    const pb::FieldDescriptor* body_field = r->body().empty() || r->body() == "*"
                                                ? nullptr
                                                : rest->GetDescriptor()->FindFieldByName(r->body());
    if (r->body() == "*") {
      (void)pb::util::MessageToJsonString(*rest, &out->body, o);
    } else {
      if (body_field != nullptr) {
        (void)pb::util::MessageToJsonString(rest->GetReflection()->GetMessage(*rest, body_field),
                                            &out->body, o);
        rest->GetReflection()->ClearField(rest.get(), body_field);
      }
      std::vector<const pb::FieldDescriptor*> set;
      rest->GetReflection()->ListFields(*rest, &set);
      std::string q;
      for (const pb::FieldDescriptor* f : set) {
        if (f->type() != pb::FieldDescriptor::TYPE_STRING || f->is_repeated()) return false;
        absl::StrAppend(&q, q.empty() ? "?" : "&", f->name(), "=",
                        QueryEscape(rest->GetReflection()->GetString(*rest, f)));
      }
      out->path += q;
    }
    return true;
  }
  return false;
}

class TenancyE2eTest : public ServerE2eTest {
 protected:
  void SetUp() override {
    ServerE2eTest::SetUp();
    acme2_ = MakeKey("acme2", false);
    ASSERT_FALSE(acme2_.empty());
  }

  // m1 (READY on the GOFS sample) and v1 with a fix, for acme (admin, imports) and acme2.
  void Populate() {
    ASSERT_NO_FATAL_FAILURE(StartServer());
    ASSERT_NO_FATAL_FAILURE(ImportGofs());
    for (const auto& [op, key] : Operators()) {
      const std::string p = "/v1/operators/" + op;
      RestResult r = Rest("POST", p + "/missions", key, kMissionBody);
      ASSERT_EQ(r.status, 200) << r.body;
      r = Rest("POST", p + "/zones?zone_id=z1", key,
               absl::StrCat(R"({"geometry":)", test::kTenancyZoneJson, "}"));
      ASSERT_EQ(r.status, 200) << r.body;
      r = Rest("POST", p + "/vessels", key,
               absl::StrCat(R"({"vessel_id":"v1","mission":"operators/)", op, R"(/missions/m1"})"));
      ASSERT_EQ(r.status, 200) << r.body;
      v1::Vessel v;
      ASSERT_TRUE(ParseJson(r.body, &v));
      handles_[op] = v.sbd_handle();
    }
    (void)WaitReady();
    // A fix an hour old, and each operator's solve operation.
    fix_time_s_ = std::floor(static_cast<double>(std::time(nullptr)) - 3600);
    for (const auto& [op, key] : Operators()) {
      RestResult r = Rest("POST", "/v1/operators/" + op + "/vessels/v1:reportPosition", key,
                          absl::StrCat(R"({"position":{"lon_deg":-125.5,"lat_deg":47.5},"time":")",
                                       FormatRfc3339(fix_time_s_ - 60), R"("})"));
      ASSERT_EQ(r.status, 200) << r.body;
      r = Rest("GET", "/v1/operations?mission=operators/" + op + "/missions/m1", key);
      ASSERT_EQ(r.status, 200) << r.body;
      v1::ListOperationsResponse ops;
      ASSERT_TRUE(ParseJson(r.body, &ops)) << r.body;
      ASSERT_GT(ops.operations_size(), 0) << r.body;
      operations_[op] = ops.operations(0).name();
    }
  }

  std::vector<std::pair<std::string, std::string>> Operators() const {
    return {{"acme", acme_}, {"acme2", acme2_}};
  }

  RestResult Rest(const std::string& method, const std::string& path, const std::string& key,
                  const std::string& body = "") {
    return RestCall(server_->http_port(), method, path, key, body);
  }

  std::string State(const std::string& op, const std::string& key) {
    RestResult m = Rest("GET", "/v1/operators/" + op + "/missions", key);
    RestResult v = Rest("GET", "/v1/operators/" + op + "/vessels", key);
    v1::ListMissionsResponse missions;
    v1::ListVesselsResponse vessels;
    EXPECT_TRUE(ParseJson(m.body, &missions)) << m.body;
    EXPECT_TRUE(ParseJson(v.body, &vessels)) << v.body;
    std::string s;
    for (const auto& x : missions.missions()) s += x.name() + ";";
    for (const auto& x : vessels.vessels()) {
      s += x.name() + "@" + x.last_position_time().ShortDebugString() +
           x.last_position().ShortDebugString() + ";";
    }
    return s;
  }

  void AttackAll(const std::string& attacker, const std::string& attacker_key,
                 const std::string& victim, const std::string& victim_key) {
    TenancyNames n;
    n.victim = victim;
    n.attacker = attacker;
    n.victim_sbd_handle = handles_[victim];
    n.victim_operation = operations_[victim];
    n.fix_time_unix_s = fix_time_s_;
    const std::string before = State(victim, victim_key);
    ASSERT_NE(before.find("vessels/v1@"), std::string::npos) << before;
    auto channel = MakeChannel(server_->grpc_target());
    std::set<std::string> covered;
    for (const CrossTenantCase& tc : CrossTenantCases(n)) {
      covered.insert(tc.method);
      const std::string label =
          absl::StrCat(attacker, " -> ", victim, ": ", tc.method, " (", tc.what, ")");
      const RawResult g =
          RawCall(channel, tc.method, tc.request->SerializeAsString(), Auth(attacker_key));
      EXPECT_EQ(g.status.error_code(), grpc::StatusCode::PERMISSION_DENIED)
          << "gRPC " << label << ": " << g.status.error_message();
      const pb::MethodDescriptor* md = MethodOf(tc.method);
      ASSERT_NE(md, nullptr) << tc.method;
      RestRequest rr;
      ASSERT_TRUE(BuildRest(md, *tc.request, &rr)) << "no REST binding for " << label;
      const RestResult r = Rest(rr.verb, rr.path, attacker_key, rr.body);
      EXPECT_EQ(r.status, 403) << "REST " << label << ": " << rr.verb << " " << rr.path << " "
                               << rr.body << " -> " << r.body;
    }
    EXPECT_EQ(State(victim, victim_key), before);
    // Every RPC of the served protos names its tenancy case or its exemption.
    const auto exempt = TenancyExempt();
    for (const pb::FileDescriptor* f :
         {v1::Mission::descriptor()->file(), v1::Vessel::descriptor()->file(),
          v1::Operation::descriptor()->file(), v1::HeadingAnswer::descriptor()->file(),
          v1::Forecast::descriptor()->file()}) {
      for (int s = 0; s < f->service_count(); ++s) {
        for (int m = 0; m < f->service(s)->method_count(); ++m) {
          const std::string full =
              absl::StrCat("/", f->service(s)->full_name(), "/", f->service(s)->method(m)->name());
          EXPECT_TRUE(covered.count(full) || exempt.count(full))
              << full << " has no cross-tenant case in tests/tenancy_cases.h";
        }
      }
    }
  }

  std::string acme2_;
  std::map<std::string, uint32_t> handles_;
  std::map<std::string, std::string> operations_;
  double fix_time_s_ = 0;
};

TEST_F(TenancyE2eTest, EveryResourceRpcRefusesTheOtherTenantOnRestAndGrpc) {
  ASSERT_NO_FATAL_FAILURE(Populate());
  ASSERT_NO_FATAL_FAILURE(AttackAll("acme2", acme2_, "acme", acme_));
  ASSERT_NO_FATAL_FAILURE(AttackAll("acme", acme_, "acme2", acme2_));
}

TEST_F(TenancyE2eTest, GrpcRequestHygiene) {
  ASSERT_NO_FATAL_FAILURE(StartServer());
  auto channel = MakeChannel(server_->grpc_target());
  const std::string list = "/hitchhike.v1.MissionService/ListMissions";
  v1::ListMissionsRequest ok_req;
  ok_req.set_parent("operators/acme");
  EXPECT_TRUE(RawCall(channel, list, ok_req.SerializeAsString(), Auth(acme_)).status.ok());
  // Bytes that are not a ListMissionsRequest (a truncated varint field).
  RawResult g = RawCall(channel, list, std::string("\x0a\xff\xff\xff", 4), Auth(acme_));
  EXPECT_EQ(g.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(g.status.error_message(), "request is not a valid hitchhike.v1.ListMissionsRequest");
  // Two authorization entries (even two valid ones): UNAUTHENTICATED.
  g = RawCall(channel, list, ok_req.SerializeAsString(),
              {{"authorization", "Bearer " + acme_}, {"authorization", "Bearer " + other_}});
  EXPECT_EQ(g.status.error_code(), grpc::StatusCode::UNAUTHENTICATED) << g.status.error_message();
  EXPECT_NE(g.status.error_message().find("authorization"), std::string::npos);
  // A 10 KB name: INVALID_ARGUMENT the client can read, with a short message.
  v1::GetMissionRequest big;
  big.set_name("operators/acme/missions/" + std::string(10000, 'x'));
  g = RawCall(channel, "/hitchhike.v1.MissionService/GetMission", big.SerializeAsString(),
              Auth(acme_));
  EXPECT_EQ(g.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << g.status.error_message();
  EXPECT_LT(g.status.error_message().size(), 600u);
  google::rpc::Status details;
  ASSERT_TRUE(details.ParseFromString(g.status.error_details()));
  EXPECT_EQ(details.code(), static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));
  // New RPCs are served over gRPC (raw services come from the descriptors).
  v1::DeleteVesselRequest del;
  del.set_name("operators/acme/vessels/nope");
  g = RawCall(channel, "/hitchhike.v1.VesselService/DeleteVessel", del.SerializeAsString(),
              Auth(acme_));
  EXPECT_EQ(g.status.error_code(), grpc::StatusCode::NOT_FOUND) << g.status.error_message();
}

TEST_F(TenancyE2eTest, RestRejectsForgedPageTokensAndHugeEchoes) {
  ASSERT_NO_FATAL_FAILURE(StartServer());
  for (const char* token : {"o0", "o%2B0", "o01"}) {
    RestResult r =
        Rest("GET", absl::StrCat("/v1/operators/acme/missions?page_token=", token), acme_);
    ExpectRestError(r, 400, "INVALID_ARGUMENT");
  }
  const std::string body = absl::StrCat(R"({"mission_id":")", std::string(1 << 20, 'a'),
                                        R"(","target":{"lon_deg":-125.3,"lat_deg":47.6}})");
  RestResult r = Rest("POST", "/v1/operators/acme/missions", acme_, body);
  ExpectRestError(r, 400, "INVALID_ARGUMENT");
  EXPECT_LT(r.body.size(), 2000u) << r.body.substr(0, 300);
}

// The new vessel RPCs end to end: REST reports, the CLI (gRPC client) retracts and deletes.
TEST_F(TenancyE2eTest, RetractAndDeleteAVesselThroughTheCliAndRest) {
  ASSERT_NO_FATAL_FAILURE(StartServer());
  RestResult r = Rest("POST", "/v1/operators/acme/missions", acme_, kMissionBody);
  ASSERT_EQ(r.status, 200) << r.body;
  r = Rest("POST", "/v1/operators/acme/vessels", acme_,
           R"({"vessel_id":"v1","mission":"operators/acme/missions/m1"})");
  ASSERT_EQ(r.status, 200) << r.body;
  const double t = std::floor(static_cast<double>(std::time(nullptr)) - 3600);
  for (double dt : {0.0, 60.0}) {
    r = Rest("POST", "/v1/operators/acme/vessels/v1:reportPosition", acme_,
             absl::StrCat(R"({"position":{"lon_deg":-125.5,"lat_deg":)", 47.5 + dt / 600,
                          R"(},"time":")", FormatRfc3339(t + dt), R"("})"));
    ASSERT_EQ(r.status, 200) << r.body;
  }
  // A fix an hour ahead is refused over REST.
  r = Rest("POST", "/v1/operators/acme/vessels/v1:reportPosition", acme_,
           absl::StrCat(R"({"position":{"lon_deg":-125.5,"lat_deg":47.5},"time":")",
                        FormatRfc3339(t + 2 * 3600.0), R"("})"));
  ExpectRestError(r, 400, "INVALID_ARGUMENT");
  const std::vector<std::string> cli = {"--server", server_->grpc_target(), "--api-key", acme_};
  auto with = [&](std::vector<std::string> args) {
    std::vector<std::string> all = cli;
    all.insert(all.end(), args.begin(), args.end());
    return all;
  };
  RunResult rr = RunOk(with({"vessels", "retract-fix", "operators/acme/vessels/v1", "--time",
                             FormatRfc3339(t + 60), "--json"}));
  v1::Vessel v;
  ASSERT_TRUE(ParseJson(rr.out, &v)) << rr.out;
  EXPECT_EQ(v.last_position_time().seconds(), static_cast<int64_t>(t));
  EXPECT_EQ(v.recent_fixes_size(), 1);
  // Retracting it again: NOT_FOUND (exit 2).
  EXPECT_EQ(Run(with({"vessels", "retract-fix", "operators/acme/vessels/v1", "--time",
                      FormatRfc3339(t + 60)}))
                .exit_code,
            2);
  RunOk(with({"vessels", "delete", "operators/acme/vessels/v1"}));
  ExpectRestError(Rest("GET", "/v1/operators/acme/vessels/v1", acme_), 404, "NOT_FOUND");
  ExpectRestError(Rest("DELETE", "/v1/operators/acme/vessels/v1", acme_), 404, "NOT_FOUND");
}

}  // namespace
}  // namespace hh::test
