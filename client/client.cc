#include "client/client.h"

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>
#include <utility>

#include "absl/strings/cord.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace hh::client {
namespace v1 = ::hitchhike::v1;

namespace {

// A server that keeps returning a page token would loop forever otherwise.
constexpr int kMaxPages = 100000;

std::string EnvOr(const std::string& value, const char* env) {
  if (!value.empty()) return value;
  const char* e = std::getenv(env);
  return e == nullptr ? "" : std::string(e);
}

std::chrono::system_clock::time_point DeadlineAfter(double seconds) {
  return std::chrono::system_clock::now() +
         std::chrono::duration_cast<std::chrono::system_clock::duration>(
             std::chrono::duration<double>(seconds));
}

void SleepSeconds(double s) {
  std::this_thread::sleep_for(std::chrono::duration<double>(s > 0 ? s : 0));
}

// Fetches every page: `page(token)` returns one response; `merge(all, page)` appends its items.
template <typename Response, typename PageFn, typename MergeFn>
absl::StatusOr<Response> AllPages(std::string token, PageFn&& page, MergeFn&& merge) {
  Response all;
  for (int n = 0; n < kMaxPages; ++n) {
    absl::StatusOr<Response> r = page(token);
    if (!r.ok()) return r.status();
    merge(all, *r);
    if (r->next_page_token().empty()) return all;
    if (r->next_page_token() == token) {
      return absl::InternalError(
          absl::StrCat("server returned the same page token twice: ", token));
    }
    token = r->next_page_token();
  }
  return absl::InternalError(absl::StrCat("more than ", kMaxPages, " pages"));
}

}  // namespace

ClientOptions WithEnvironmentDefaults(ClientOptions options) {
  options.server = EnvOr(options.server, kServerEnv);
  options.api_key = EnvOr(options.api_key, kApiKeyEnv);
  return options;
}

absl::Status FromGrpcStatus(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  absl::Status s(static_cast<absl::StatusCode>(status.error_code()), status.error_message());
  if (!status.error_details().empty()) {
    s.SetPayload(kGrpcStatusDetailsTypeUrl, absl::Cord(status.error_details()));
  }
  return s;
}

absl::StatusOr<std::unique_ptr<Client>> Client::Connect(const ClientOptions& given) {
  ClientOptions options = WithEnvironmentDefaults(given);
  if (options.server.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("no server given: pass --server HOST:PORT or set ", kServerEnv));
  }
  if (!(options.deadline_s > 0) || !std::isfinite(options.deadline_s)) {
    return absl::InvalidArgumentError("the deadline must be a positive number of seconds");
  }
  std::shared_ptr<grpc::ChannelCredentials> creds;
  if (options.tls) {
    grpc::SslCredentialsOptions ssl;
    if (!options.ca_cert_path.empty()) {
      std::ifstream in(options.ca_cert_path, std::ios::binary);
      if (!in) {
        return absl::InvalidArgumentError(
            absl::StrCat("cannot read the CA certificate file ", options.ca_cert_path));
      }
      std::stringstream ss;
      ss << in.rdbuf();
      ssl.pem_root_certs = ss.str();
    }
    creds = grpc::SslCredentials(ssl);
  } else {
    creds = grpc::InsecureChannelCredentials();
  }
  // Exports (a whole value function as NetCDF) are far larger than gRPC's 4 MB default.
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(512 << 20);
  args.SetMaxSendMessageSize(512 << 20);
  std::shared_ptr<grpc::Channel> channel = grpc::CreateCustomChannel(options.server, creds, args);
  if (channel == nullptr) {
    return absl::InvalidArgumentError(absl::StrCat("cannot open a channel to ", options.server));
  }
  return std::unique_ptr<Client>(new Client(std::move(options), std::move(channel)));
}

Client::Client(ClientOptions options, std::shared_ptr<grpc::Channel> channel)
    : options_(std::move(options)),
      channel_(std::move(channel)),
      planning_(v1::PlanningService::NewStub(channel_)),
      missions_(v1::MissionService::NewStub(channel_)),
      vessels_(v1::VesselService::NewStub(channel_)),
      forecasts_(v1::ForecastService::NewStub(channel_)),
      operations_(v1::OperationsService::NewStub(channel_)) {}

template <typename Response, typename Fn>
absl::StatusOr<Response> Client::Call(Fn&& fn) {
  grpc::ClientContext context;
  if (!options_.api_key.empty()) {
    context.AddMetadata("authorization", absl::StrCat("Bearer ", options_.api_key));
  }
  context.set_deadline(DeadlineAfter(options_.deadline_s));
  Response response;
  const grpc::Status status = fn(&context, &response);
  if (status.ok()) return response;
  absl::Status s = FromGrpcStatus(status);
  if (s.code() == absl::StatusCode::kUnavailable) {
    absl::Status prefixed(s.code(),
                          absl::StrCat("server ", options_.server, " unavailable: ", s.message()));
    s.ForEachPayload([&](absl::string_view url, const absl::Cord& payload) {
      prefixed.SetPayload(url, payload);
    });
    return prefixed;
  }
  return s;
}

absl::StatusOr<v1::HeadingAnswer> Client::ComputeHeading(const v1::ComputeHeadingRequest& req) {
  return Call<v1::HeadingAnswer>([&](grpc::ClientContext* c, v1::HeadingAnswer* r) {
    return planning_->ComputeHeading(c, req, r);
  });
}

absl::StatusOr<v1::TimeToReachResponse> Client::GetTimeToReach(const v1::TimeToReachRequest& req) {
  return Call<v1::TimeToReachResponse>([&](grpc::ClientContext* c, v1::TimeToReachResponse* r) {
    return planning_->GetTimeToReach(c, req, r);
  });
}

absl::StatusOr<v1::StrandingRisk> Client::GetStrandingRisk(const v1::StrandingRiskRequest& req) {
  return Call<v1::StrandingRisk>([&](grpc::ClientContext* c, v1::StrandingRisk* r) {
    return planning_->GetStrandingRisk(c, req, r);
  });
}

absl::StatusOr<v1::HeadingSchedule> Client::GetHeadingSchedule(
    const v1::HeadingScheduleRequest& req) {
  return Call<v1::HeadingSchedule>([&](grpc::ClientContext* c, v1::HeadingSchedule* r) {
    return planning_->GetHeadingSchedule(c, req, r);
  });
}

absl::StatusOr<v1::ExportValueResponse> Client::ExportValue(const v1::ExportValueRequest& req) {
  return Call<v1::ExportValueResponse>([&](grpc::ClientContext* c, v1::ExportValueResponse* r) {
    return planning_->ExportValue(c, req, r);
  });
}

absl::StatusOr<v1::ExportRiskMapResponse> Client::ExportRiskMap(
    const v1::ExportRiskMapRequest& req) {
  return Call<v1::ExportRiskMapResponse>([&](grpc::ClientContext* c, v1::ExportRiskMapResponse* r) {
    return planning_->ExportRiskMap(c, req, r);
  });
}

absl::StatusOr<v1::Operation> Client::CreateWhatIf(const v1::CreateWhatIfRequest& req) {
  return Call<v1::Operation>(
      [&](grpc::ClientContext* c, v1::Operation* r) { return planning_->CreateWhatIf(c, req, r); });
}

absl::StatusOr<v1::Mission> Client::CreateMission(const v1::CreateMissionRequest& req) {
  return Call<v1::Mission>(
      [&](grpc::ClientContext* c, v1::Mission* r) { return missions_->CreateMission(c, req, r); });
}

absl::StatusOr<v1::Mission> Client::GetMission(const std::string& name) {
  v1::GetMissionRequest req;
  req.set_name(name);
  return Call<v1::Mission>(
      [&](grpc::ClientContext* c, v1::Mission* r) { return missions_->GetMission(c, req, r); });
}

absl::StatusOr<v1::ListMissionsResponse> Client::ListMissions(const v1::ListMissionsRequest& req) {
  return AllPages<v1::ListMissionsResponse>(
      req.page_token(),
      [&](const std::string& token) {
        v1::ListMissionsRequest page = req;
        page.set_page_token(token);
        return Call<v1::ListMissionsResponse>(
            [&](grpc::ClientContext* c, v1::ListMissionsResponse* r) {
              return missions_->ListMissions(c, page, r);
            });
      },
      [](v1::ListMissionsResponse& all, const v1::ListMissionsResponse& p) {
        all.mutable_missions()->MergeFrom(p.missions());
      });
}

absl::Status Client::DeleteMission(const std::string& name) {
  v1::DeleteMissionRequest req;
  req.set_name(name);
  return Call<google::protobuf::Empty>([&](grpc::ClientContext* c, google::protobuf::Empty* r) {
           return missions_->DeleteMission(c, req, r);
         })
      .status();
}

absl::StatusOr<v1::Mission> Client::WaitMission(const std::string& name, double timeout_s,
                                                double poll_interval_s) {
  const absl::Time end = absl::Now() + absl::Seconds(timeout_s);
  while (true) {
    absl::StatusOr<v1::Mission> m = GetMission(name);
    if (!m.ok()) return m.status();
    if (m->value_state() == v1::Mission::READY || m->value_state() == v1::Mission::FAILED) {
      return m;
    }
    if (absl::Now() + absl::Seconds(poll_interval_s) > end) {
      return absl::DeadlineExceededError(absl::StrCat(
          "mission ", name, " has no value function after ", timeout_s, " s (still pending)"));
    }
    SleepSeconds(poll_interval_s);
  }
}

absl::StatusOr<v1::Vessel> Client::RegisterVessel(const v1::RegisterVesselRequest& req) {
  return Call<v1::Vessel>(
      [&](grpc::ClientContext* c, v1::Vessel* r) { return vessels_->RegisterVessel(c, req, r); });
}

absl::StatusOr<v1::ReportPositionResponse> Client::ReportPosition(
    const v1::ReportPositionRequest& req) {
  return Call<v1::ReportPositionResponse>(
      [&](grpc::ClientContext* c, v1::ReportPositionResponse* r) {
        return vessels_->ReportPosition(c, req, r);
      });
}

absl::StatusOr<v1::ListVesselsResponse> Client::ListVessels(const v1::ListVesselsRequest& req) {
  return AllPages<v1::ListVesselsResponse>(
      req.page_token(),
      [&](const std::string& token) {
        v1::ListVesselsRequest page = req;
        page.set_page_token(token);
        return Call<v1::ListVesselsResponse>(
            [&](grpc::ClientContext* c, v1::ListVesselsResponse* r) {
              return vessels_->ListVessels(c, page, r);
            });
      },
      [](v1::ListVesselsResponse& all, const v1::ListVesselsResponse& p) {
        all.mutable_vessels()->MergeFrom(p.vessels());
      });
}

absl::StatusOr<v1::Vessel> Client::GetVessel(const std::string& name) {
  v1::GetVesselRequest req;
  req.set_name(name);
  return Call<v1::Vessel>(
      [&](grpc::ClientContext* c, v1::Vessel* r) { return vessels_->GetVessel(c, req, r); });
}

absl::Status Client::DeleteVessel(const std::string& name) {
  v1::DeleteVesselRequest req;
  req.set_name(name);
  return Call<google::protobuf::Empty>([&](grpc::ClientContext* c, google::protobuf::Empty* r) {
           return vessels_->DeleteVessel(c, req, r);
         })
      .status();
}

absl::StatusOr<v1::Vessel> Client::RetractFix(const std::string& name,
                                              const google::protobuf::Timestamp& time) {
  v1::RetractFixRequest req;
  req.set_name(name);
  *req.mutable_time() = time;
  return Call<v1::Vessel>(
      [&](grpc::ClientContext* c, v1::Vessel* r) { return vessels_->RetractFix(c, req, r); });
}

absl::StatusOr<v1::ListForecastsResponse> Client::ListForecasts(
    const v1::ListForecastsRequest& req) {
  return AllPages<v1::ListForecastsResponse>(
      req.page_token(),
      [&](const std::string& token) {
        v1::ListForecastsRequest page = req;
        page.set_page_token(token);
        return Call<v1::ListForecastsResponse>(
            [&](grpc::ClientContext* c, v1::ListForecastsResponse* r) {
              return forecasts_->ListForecasts(c, page, r);
            });
      },
      [](v1::ListForecastsResponse& all, const v1::ListForecastsResponse& p) {
        all.mutable_forecasts()->MergeFrom(p.forecasts());
      });
}

absl::StatusOr<v1::Operation> Client::ImportForecast(const v1::ImportForecastRequest& req) {
  return Call<v1::Operation>([&](grpc::ClientContext* c, v1::Operation* r) {
    return forecasts_->ImportForecast(c, req, r);
  });
}

absl::StatusOr<v1::Operation> Client::GetOperation(const std::string& name) {
  v1::GetOperationRequest req;
  req.set_name(name);
  return Call<v1::Operation>([&](grpc::ClientContext* c, v1::Operation* r) {
    return operations_->GetOperation(c, req, r);
  });
}

absl::StatusOr<v1::Operation> Client::WaitOperation(const std::string& name, double timeout_s,
                                                    double poll_interval_s) {
  return WaitOperation(name, timeout_s, poll_interval_s, nullptr);
}

absl::StatusOr<v1::Operation> Client::CancelOperation(const std::string& name) {
  v1::CancelOperationRequest req;
  req.set_name(name);
  return Call<v1::Operation>([&](grpc::ClientContext* c, v1::Operation* r) {
    return operations_->CancelOperation(c, req, r);
  });
}

absl::StatusOr<v1::Operation> Client::WaitOperation(
    const std::string& name, double timeout_s, double poll_interval_s,
    const std::function<void(const v1::Operation&)>& on_poll) {
  const absl::Time end = absl::Now() + absl::Seconds(timeout_s);
  while (true) {
    absl::StatusOr<v1::Operation> op = GetOperation(name);
    if (op.ok() && on_poll) on_poll(*op);
    if (!op.ok() || op->done()) return op;
    if (absl::Now() + absl::Seconds(poll_interval_s) > end) {
      return absl::DeadlineExceededError(
          absl::StrCat("operation ", name, " not done after ", timeout_s, " s"));
    }
    SleepSeconds(poll_interval_s);
  }
}

}  // namespace hh::client
