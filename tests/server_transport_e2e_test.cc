// End-to-end tests of the hitchhiked daemon's transports (fixture: server_e2e_fixture.h): TLS on
// both ports, the standard gRPC health and reflection services, and the hitchhike client
// subcommands against the server.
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
#include <vector>

#include "absl/strings/str_cat.h"
#include "hitchhike/v1/forecast.grpc.pb.h"
#include "hitchhike/v1/mission.pb.h"
#include "hitchhike/v1/planning.grpc.pb.h"
#include "hitchhike/v1/vessel.pb.h"
#include "server/serving/wire/sbd.h"
#include "tests/cli_util.h"
#include "tests/server_e2e_fixture.h"
#include "tests/server_util.h"
#include "tests/temp_dir.h"

namespace hh::test {
namespace {

namespace v1 = ::hitchhike::v1;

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
