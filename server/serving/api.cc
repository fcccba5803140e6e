// Api (api.h): the method table, deadlines and tenancy checks; the RPCs are in api_*.cc by
// family (api_internal.h lists them).
#include "server/serving/api.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <sstream>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/strip.h"
#include "server/serving/api_internal.h"
#include "server/serving/errors.h"
#include "server/serving/names.h"

namespace hh::serving {

namespace v1 = hitchhike::v1;
using api_internal::PermissionDenied;
using google::protobuf::Message;

namespace api_internal {

absl::Status CheckPosition(const char* field, const v1::LonLat& p) {
  if (!Finite(p.lon_deg()) || !Finite(p.lat_deg()) || p.lat_deg() < -90 || p.lat_deg() > 90 ||
      p.lon_deg() < -180 || p.lon_deg() >= 360) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s must have lon_deg in [-180, 360) and lat_deg in [-90, 90], got (%g, %g)", field,
        p.lon_deg(), p.lat_deg()));
  }
  return absl::OkStatus();
}

absl::StatusOr<size_t> PageStart(const std::string& token, size_t total) {
  if (token.empty()) return 0;
  size_t off = 0;
  absl::string_view t = token;
  // Only the exact form Paginate issues: "o" and a decimal offset >= 1 without sign, spaces or
  // leading zeros ("o0", "o+0", "o 1", "o01" are refused).
  const bool canonical =
      absl::ConsumePrefix(&t, "o") && !t.empty() && t.size() <= 19 && t[0] != '0' &&
      std::all_of(t.begin(), t.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
  if (!canonical || !absl::SimpleAtoi(t, &off) || off > total) {
    return absl::InvalidArgumentError("page_token is not one this server issued");
  }
  return off;
}

absl::StatusOr<size_t> PageSize(int requested, int max) {
  if (requested < 0) return absl::InvalidArgumentError("page_size must be >= 0");
  if (requested == 0) return static_cast<size_t>(std::min(100, max));
  return static_cast<size_t>(std::min(requested, max));
}

std::string StagingPath(const std::string& data_dir, const std::string& name) {
  static std::atomic<uint64_t> n{0};
  const std::string dir = data_dir + "/uploads";
  ::mkdir(dir.c_str(), 0755);
  return absl::StrFormat("%s/%d-%d-%s", dir, ::getpid(), n.fetch_add(1), name);
}

absl::StatusOr<std::string> ExportViaFile(
    const std::string& data_dir, const std::string& name,
    const std::function<absl::Status(const std::string&)>& write) {
  const std::string path = StagingPath(data_dir, name);
  absl::Status s = write(path);
  std::string bytes;
  if (s.ok()) {
    std::ifstream f(path, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    bytes = ss.str();
    if (!f) s = absl::InternalError("cannot read back the export " + path);
  }
  ::unlink(path.c_str());
  if (!s.ok()) return s;
  return bytes;
}

absl::Status PermissionDenied(const std::string& name) {
  return absl::PermissionDeniedError(
      absl::StrCat("permission denied on ", EchoValue(name), " (or it does not exist)"));
}

}  // namespace api_internal

namespace {

template <typename Req, typename Resp>
Api::Method Bind(Api* api, absl::Status (Api::*fn)(const Caller&, const Req&, Resp*)) {
  return [api, fn](const Caller& c, const Message& req, Message* resp) {
    return (api->*fn)(c, static_cast<const Req&>(req), static_cast<Resp*>(resp));
  };
}

}  // namespace

Api::Api(Backend* backend, ApiLimits limits)
    : backend_(backend),
      limits_(limits),
      risk_cache_(std::make_unique<RiskCache>(
          static_cast<size_t>(std::max(0, limits.risk_cache_entries)))) {
  const std::string fs = "/hitchhike.v1.ForecastService/";
  methods_[fs + "ListForecasts"] = Bind(this, &Api::ListForecasts);
  methods_[fs + "GetForecast"] = Bind(this, &Api::GetForecast);
  methods_[fs + "ImportForecast"] = Bind(this, &Api::ImportForecast);
  const std::string ms = "/hitchhike.v1.MissionService/";
  methods_[ms + "CreateMission"] = Bind(this, &Api::CreateMission);
  methods_[ms + "GetMission"] = Bind(this, &Api::GetMission);
  methods_[ms + "ListMissions"] = Bind(this, &Api::ListMissions);
  methods_[ms + "DeleteMission"] = [this](const Caller& c, const Message& req, Message* resp) {
    return DeleteMission(c, static_cast<const v1::DeleteMissionRequest&>(req), resp);
  };
  const std::string vs = "/hitchhike.v1.VesselService/";
  methods_[vs + "RegisterVessel"] = Bind(this, &Api::RegisterVessel);
  methods_[vs + "ReportPosition"] = Bind(this, &Api::ReportPosition);
  methods_[vs + "GetVessel"] = Bind(this, &Api::GetVessel);
  methods_[vs + "ListVessels"] = Bind(this, &Api::ListVessels);
  methods_[vs + "DeleteVessel"] = [this](const Caller& c, const Message& req, Message* resp) {
    return DeleteVessel(c, static_cast<const v1::DeleteVesselRequest&>(req), resp);
  };
  methods_[vs + "RetractFix"] = Bind(this, &Api::RetractFix);
  const std::string zs = "/hitchhike.v1.ZoneService/";
  methods_[zs + "CreateZone"] = Bind(this, &Api::CreateZone);
  methods_[zs + "GetZone"] = Bind(this, &Api::GetZone);
  methods_[zs + "ListZones"] = Bind(this, &Api::ListZones);
  methods_[zs + "UpdateZone"] = Bind(this, &Api::UpdateZone);
  methods_[zs + "DeleteZone"] = [this](const Caller& c, const Message& req, Message* resp) {
    return DeleteZone(c, static_cast<const v1::DeleteZoneRequest&>(req), resp);
  };
  const std::string ps = "/hitchhike.v1.PlanningService/";
  methods_[ps + "ComputeHeading"] = Bind(this, &Api::ComputeHeading);
  methods_[ps + "GetTimeToReach"] = Bind(this, &Api::GetTimeToReach);
  methods_[ps + "GetStrandingRisk"] = Bind(this, &Api::GetStrandingRisk);
  methods_[ps + "BatchGetStrandingRisk"] = Bind(this, &Api::BatchGetStrandingRisk);
  methods_[ps + "ExportValue"] = Bind(this, &Api::ExportValue);
  methods_[ps + "ExportRiskMap"] = Bind(this, &Api::ExportRiskMap);
  methods_[ps + "GetHeadingSchedule"] = Bind(this, &Api::GetHeadingSchedule);
  methods_[ps + "CreateWhatIf"] = Bind(this, &Api::CreateWhatIf);
  const std::string maps = "/hitchhike.v1.MapService/";
  methods_[maps + "GetLandOutline"] = Bind(this, &Api::GetLandOutline);
  methods_[maps + "GetCurrentField"] = Bind(this, &Api::GetCurrentField);
  methods_["/hitchhike.v1.SessionService/GetCaller"] = Bind(this, &Api::GetCaller);
  const std::string os = "/hitchhike.v1.OperationsService/";
  methods_[os + "GetOperation"] = Bind(this, &Api::GetOperation);
  methods_[os + "ListOperations"] = Bind(this, &Api::ListOperations);
  methods_[os + "CancelOperation"] = Bind(this, &Api::CancelOperation);
}

absl::Status Api::CheckDeadline(const Caller& c) const {
  if (c.deadline_unix_s > 0 && backend_->Now() > c.deadline_unix_s) {
    return absl::DeadlineExceededError("the request ran past its server-side deadline");
  }
  return absl::OkStatus();
}

const Api::Method* Api::Find(const std::string& full_method) const {
  auto it = methods_.find(full_method);
  return it == methods_.end() ? nullptr : &it->second;
}

std::vector<std::string> Api::MethodNames() const {
  std::vector<std::string> names;
  for (const auto& [name, method] : methods_) names.push_back(name);
  return names;
}

absl::Status Api::CheckOwner(const Caller& c, const std::string& field, const std::string& name,
                             const std::string& collection) const {
  absl::StatusOr<std::string> op;
  if (collection.empty()) {
    op = ParseOperatorName(field, name);
  } else {
    auto child = ParseChildName(field, name, collection);
    if (!child.ok()) return child.status();
    op = child->operator_id;
  }
  if (!op.ok()) return op.status();
  if (*op != c.operator_id) return PermissionDenied(name);
  return absl::OkStatus();
}

}  // namespace hh::serving
