// hh::client::Client: a synchronous gRPC client of hitchhiked.
//
// Contract:
// - Connect() never blocks on the network: an unreachable server shows up as UNAVAILABLE from
//   the first call, with the server address in the message. Connect fails (InvalidArgument) only
//   when no server is known or the TLS CA file cannot be read.
// - options.server / options.api_key, when empty, default to $HITCHHIKE_SERVER /
//   $HITCHHIKE_API_KEY. With an API key, every call sends "authorization: Bearer KEY".
// - Every call has a deadline of options.deadline_s seconds from its start.
// - A failed call returns an absl::Status with the gRPC code and message unchanged (UNAVAILABLE
//   messages are prefixed with the server address); the binary error details (a serialized
//   google.rpc.Status), if any, are kept as the payload kGrpcStatusDetailsTypeUrl.
// - The List* methods follow next_page_token and return every item in one response whose
//   next_page_token is empty.
// - Thread-compatible: one Client may be used from several threads (gRPC stubs are
//   thread-safe), the options are read-only after Connect.
#ifndef HITCHHIKE_CLIENT_CLIENT_H_
#define HITCHHIKE_CLIENT_CLIENT_H_

#include <functional>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "google/protobuf/empty.pb.h"
#include "hitchhike/v1/forecast.grpc.pb.h"
#include "hitchhike/v1/mission.grpc.pb.h"
#include "hitchhike/v1/operations.grpc.pb.h"
#include "hitchhike/v1/planning.grpc.pb.h"
#include "hitchhike/v1/vessel.grpc.pb.h"

namespace grpc {
class Channel;
class Status;
}  // namespace grpc

namespace hh::client {

inline constexpr char kServerEnv[] = "HITCHHIKE_SERVER";
inline constexpr char kApiKeyEnv[] = "HITCHHIKE_API_KEY";
// The absl::Status payload that carries grpc::Status::error_details().
inline constexpr char kGrpcStatusDetailsTypeUrl[] = "type.googleapis.com/google.rpc.Status";

struct ClientOptions {
  std::string server;   // host:port; empty = $HITCHHIKE_SERVER
  std::string api_key;  // empty = $HITCHHIKE_API_KEY (and none sent if that is empty too)
  double deadline_s = 30;
  bool tls = false;
  std::string ca_cert_path;  // PEM roots for TLS; empty = the system roots
};

// Fills empty server / api_key from the environment.
ClientOptions WithEnvironmentDefaults(ClientOptions options);

// Same code and message; error_details() kept as the kGrpcStatusDetailsTypeUrl payload.
absl::Status FromGrpcStatus(const grpc::Status& status);

class Client {
 public:
  static absl::StatusOr<std::unique_ptr<Client>> Connect(const ClientOptions& options);

  const ClientOptions& options() const { return options_; }

  // PlanningService.
  absl::StatusOr<hitchhike::v1::HeadingAnswer> ComputeHeading(
      const hitchhike::v1::ComputeHeadingRequest& request);
  absl::StatusOr<hitchhike::v1::TimeToReachResponse> GetTimeToReach(
      const hitchhike::v1::TimeToReachRequest& request);
  absl::StatusOr<hitchhike::v1::StrandingRisk> GetStrandingRisk(
      const hitchhike::v1::StrandingRiskRequest& request);
  absl::StatusOr<hitchhike::v1::HeadingSchedule> GetHeadingSchedule(
      const hitchhike::v1::HeadingScheduleRequest& request);
  absl::StatusOr<hitchhike::v1::ExportValueResponse> ExportValue(
      const hitchhike::v1::ExportValueRequest& request);
  absl::StatusOr<hitchhike::v1::ExportRiskMapResponse> ExportRiskMap(
      const hitchhike::v1::ExportRiskMapRequest& request);
  // A what-if operation (metadata WhatIfMetadata, response WhatIfResult).
  absl::StatusOr<hitchhike::v1::Operation> CreateWhatIf(
      const hitchhike::v1::CreateWhatIfRequest& request);

  // MissionService. ListMissions returns all pages (page_token of the request is the start).
  absl::StatusOr<hitchhike::v1::Mission> CreateMission(
      const hitchhike::v1::CreateMissionRequest& request);
  absl::StatusOr<hitchhike::v1::Mission> GetMission(const std::string& name);
  absl::StatusOr<hitchhike::v1::ListMissionsResponse> ListMissions(
      const hitchhike::v1::ListMissionsRequest& request);
  absl::Status DeleteMission(const std::string& name);
  // Polls GetMission every poll_interval_s until value_state is READY or FAILED (returned as
  // the mission, not as an error); DEADLINE_EXCEEDED after timeout_s.
  absl::StatusOr<hitchhike::v1::Mission> WaitMission(const std::string& name, double timeout_s,
                                                     double poll_interval_s = 1.0);

  // VesselService. ListVessels returns all pages.
  absl::StatusOr<hitchhike::v1::Vessel> RegisterVessel(
      const hitchhike::v1::RegisterVesselRequest& request);
  absl::StatusOr<hitchhike::v1::ReportPositionResponse> ReportPosition(
      const hitchhike::v1::ReportPositionRequest& request);
  absl::StatusOr<hitchhike::v1::ListVesselsResponse> ListVessels(
      const hitchhike::v1::ListVesselsRequest& request);
  absl::StatusOr<hitchhike::v1::Vessel> GetVessel(const std::string& name);
  absl::Status DeleteVessel(const std::string& name);
  // Removes the vessel's kept fix at exactly `time`; returns the vessel after it.
  absl::StatusOr<hitchhike::v1::Vessel> RetractFix(const std::string& name,
                                                   const google::protobuf::Timestamp& time);

  // ForecastService. ListForecasts returns all pages.
  absl::StatusOr<hitchhike::v1::ListForecastsResponse> ListForecasts(
      const hitchhike::v1::ListForecastsRequest& request);
  absl::StatusOr<hitchhike::v1::Operation> ImportForecast(
      const hitchhike::v1::ImportForecastRequest& request);

  // OperationsService. WaitOperation polls GetOperation every poll_interval_s until done and
  // returns the done operation (which may carry an error); DEADLINE_EXCEEDED after timeout_s.
  absl::StatusOr<hitchhike::v1::Operation> GetOperation(const std::string& name);
  absl::StatusOr<hitchhike::v1::Operation> WaitOperation(const std::string& name, double timeout_s,
                                                         double poll_interval_s = 1.0);
  // Like WaitOperation, calling on_poll with every operation polled (the last one included).
  absl::StatusOr<hitchhike::v1::Operation> WaitOperation(
      const std::string& name, double timeout_s, double poll_interval_s,
      const std::function<void(const hitchhike::v1::Operation&)>& on_poll);
  absl::StatusOr<hitchhike::v1::Operation> CancelOperation(const std::string& name);

 private:
  Client(ClientOptions options, std::shared_ptr<grpc::Channel> channel);

  // Runs one unary call with the bearer key and deadline.
  template <typename Response, typename Fn>
  absl::StatusOr<Response> Call(Fn&& fn);

  ClientOptions options_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<hitchhike::v1::PlanningService::Stub> planning_;
  std::unique_ptr<hitchhike::v1::MissionService::Stub> missions_;
  std::unique_ptr<hitchhike::v1::VesselService::Stub> vessels_;
  std::unique_ptr<hitchhike::v1::ForecastService::Stub> forecasts_;
  std::unique_ptr<hitchhike::v1::OperationsService::Stub> operations_;
};

}  // namespace hh::client

#endif  // HITCHHIKE_CLIENT_CLIENT_H_
