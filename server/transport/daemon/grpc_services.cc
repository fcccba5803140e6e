#include "server/transport/daemon/grpc_services.h"

#include "hitchhike/v1/forecast.grpc.pb.h"
#include "hitchhike/v1/mission.grpc.pb.h"
#include "hitchhike/v1/operations.grpc.pb.h"
#include "hitchhike/v1/planning.grpc.pb.h"
#include "hitchhike/v1/vessel.grpc.pb.h"
#include "server/serving/errors.h"

namespace hh::daemon {

namespace v1 = hitchhike::v1;

grpc::Status ToGrpcStatus(const absl::Status& s) {
  if (s.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(s.code()), std::string(s.message()),
                      ToRpcStatus(s).SerializeAsString());
}

namespace {

using Ptr = const std::atomic<serving::Pipeline*>*;

grpc::ServerUnaryReactor* Run(Ptr p, grpc::CallbackServerContext* ctx, const char* method,
                              const google::protobuf::Message* req,
                              google::protobuf::Message* resp) {
  auto* reactor = ctx->DefaultReactor();
  serving::Pipeline* pipeline = p->load(std::memory_order_acquire);
  if (pipeline == nullptr) {
    reactor->Finish(grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                 "the server is loading its snapshots; retry shortly"));
    return reactor;
  }
  std::string_view auth;
  const auto& md = ctx->client_metadata();
  if (auto it = md.find("authorization"); it != md.end()) {
    auth = std::string_view(it->second.data(), it->second.size());
  }
  reactor->Finish(
      ToGrpcStatus(pipeline->Call(serving::Transport::kGrpc, method, auth, *req, resp)));
  return reactor;
}

#define HH_METHOD(SERVICE, METHOD, REQ, RESP)                                                    \
  grpc::ServerUnaryReactor* METHOD(grpc::CallbackServerContext* ctx, const REQ* req, RESP* resp) \
      override {                                                                                 \
    return Run(p_, ctx, "/hitchhike.v1." #SERVICE "/" #METHOD, req, resp);                       \
  }

class Forecasts final : public v1::ForecastService::CallbackService {
 public:
  explicit Forecasts(Ptr p) : p_(p) {}
  HH_METHOD(ForecastService, ListForecasts, v1::ListForecastsRequest, v1::ListForecastsResponse)
  HH_METHOD(ForecastService, GetForecast, v1::GetForecastRequest, v1::Forecast)
  HH_METHOD(ForecastService, ImportForecast, v1::ImportForecastRequest, v1::Operation)

 private:
  Ptr p_;
};

class Missions final : public v1::MissionService::CallbackService {
 public:
  explicit Missions(Ptr p) : p_(p) {}
  HH_METHOD(MissionService, CreateMission, v1::CreateMissionRequest, v1::Mission)
  HH_METHOD(MissionService, GetMission, v1::GetMissionRequest, v1::Mission)
  HH_METHOD(MissionService, ListMissions, v1::ListMissionsRequest, v1::ListMissionsResponse)
  HH_METHOD(MissionService, DeleteMission, v1::DeleteMissionRequest, google::protobuf::Empty)

 private:
  Ptr p_;
};

class Vessels final : public v1::VesselService::CallbackService {
 public:
  explicit Vessels(Ptr p) : p_(p) {}
  HH_METHOD(VesselService, RegisterVessel, v1::RegisterVesselRequest, v1::Vessel)
  HH_METHOD(VesselService, ReportPosition, v1::ReportPositionRequest, v1::ReportPositionResponse)
  HH_METHOD(VesselService, GetVessel, v1::GetVesselRequest, v1::Vessel)
  HH_METHOD(VesselService, ListVessels, v1::ListVesselsRequest, v1::ListVesselsResponse)

 private:
  Ptr p_;
};

class Planning final : public v1::PlanningService::CallbackService {
 public:
  explicit Planning(Ptr p) : p_(p) {}
  HH_METHOD(PlanningService, ComputeHeading, v1::ComputeHeadingRequest, v1::HeadingAnswer)
  HH_METHOD(PlanningService, GetTimeToReach, v1::TimeToReachRequest, v1::TimeToReachResponse)
  HH_METHOD(PlanningService, ExportValue, v1::ExportValueRequest, v1::ExportValueResponse)
  HH_METHOD(PlanningService, GetHeadingSchedule, v1::HeadingScheduleRequest, v1::HeadingSchedule)
  HH_METHOD(PlanningService, CreateWhatIf, v1::CreateWhatIfRequest, v1::Operation)

 private:
  Ptr p_;
};

class Operations final : public v1::OperationsService::CallbackService {
 public:
  explicit Operations(Ptr p) : p_(p) {}
  HH_METHOD(OperationsService, GetOperation, v1::GetOperationRequest, v1::Operation)
  HH_METHOD(OperationsService, ListOperations, v1::ListOperationsRequest,
            v1::ListOperationsResponse)
  HH_METHOD(OperationsService, CancelOperation, v1::CancelOperationRequest, v1::Operation)

 private:
  Ptr p_;
};

#undef HH_METHOD

}  // namespace

GrpcServices::GrpcServices(Ptr p) {
  services_.push_back(std::make_unique<Forecasts>(p));
  services_.push_back(std::make_unique<Missions>(p));
  services_.push_back(std::make_unique<Vessels>(p));
  services_.push_back(std::make_unique<Planning>(p));
  services_.push_back(std::make_unique<Operations>(p));
}

GrpcServices::~GrpcServices() = default;

void GrpcServices::RegisterOn(grpc::ServerBuilder& builder) {
  for (auto& s : services_) builder.RegisterService(s.get());
}

}  // namespace hh::daemon
