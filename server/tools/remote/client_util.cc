#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/time_util.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/time/time.h"
#include "client/client.h"
#include "google/rpc/status.pb.h"
#include "server/tools/common/cli_errors.h"
#include "server/tools/remote/commands_internal.h"
#include "server/tools/remote/rpc_output.h"

namespace hh::cli {
namespace v1 = ::hitchhike::v1;
using google::protobuf::Timestamp;

// ---- Parsing ----

absl::Status ParseTime(const std::string& flag, const std::string& text, Timestamp* out) {
  absl::Time t;
  std::string err;
  if (!absl::ParseTime(absl::RFC3339_full, text, &t, &err)) {
    return absl::InvalidArgumentError(absl::StrCat(flag, " '", text,
                                                   "' is not an RFC 3339 time such as "
                                                   "2024-01-01T00:00:00Z (",
                                                   err, ")"));
  }
  const int64_t s = absl::ToUnixSeconds(t);
  out->set_seconds(s);
  out->set_nanos(static_cast<int32_t>((t - absl::FromUnixSeconds(s)) / absl::Nanoseconds(1)));
  return absl::OkStatus();
}

absl::Status ParseLonLat(const std::string& flag, const std::string& text, v1::LonLat* out) {
  std::vector<std::string> parts = absl::StrSplit(text, ',');
  double lon = 0, lat = 0;
  if (parts.size() != 2 || !absl::SimpleAtod(parts[0], &lon) || !absl::SimpleAtod(parts[1], &lat) ||
      !std::isfinite(lon) || !std::isfinite(lat)) {
    return absl::InvalidArgumentError(absl::StrCat(flag, " must be LON,LAT in degrees"));
  }
  out->set_lon_deg(lon);
  out->set_lat_deg(lat);
  return absl::OkStatus();
}

// "OP" or "operators/OP" -> "operators/OP".
std::string OperatorParent(const std::string& op) {
  return op.rfind("operators/", 0) == 0 ? op : absl::StrCat("operators/", op);
}

// Fills position and time from the point flags, which are all required (`what` names the mode).
absl::Status FillPoint(const PointArgs& p, const std::string& what, v1::LonLat* position,
                       Timestamp* time) {
  if (std::isnan(p.lon_deg) || std::isnan(p.lat_deg) || p.time.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(what, " needs --lon, --lat and --time"));
  }
  if (!std::isfinite(p.lon_deg) || !std::isfinite(p.lat_deg)) {
    return absl::InvalidArgumentError("--lon and --lat must be finite");
  }
  position->set_lon_deg(p.lon_deg);
  position->set_lat_deg(p.lat_deg);
  return ParseTime("--time", p.time, time);
}

absl::StatusOr<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot read ", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

absl::Status WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) return absl::PermissionDeniedError(absl::StrCat("cannot write ", path));
  return absl::OkStatus();
}

// ---- Output ----

std::string TimeText(const Timestamp& t) {
  if (t.seconds() == 0 && t.nanos() == 0) return "-";
  return google::protobuf::util::TimeUtil::ToString(t);
}

std::string HoursText(double s) { return absl::StrFormat("%.2f h", s / 3600); }

std::string ProvenanceText(const v1::Provenance& p) {
  std::string s = absl::StrFormat("forecast %s (issued %s), value v%d computed %s (age %.0f s)",
                                  p.forecast_id(), TimeText(p.forecast_issue_time()),
                                  p.value_version(), TimeText(p.computed_time()), p.age_s());
  if (p.stale()) absl::StrAppend(&s, ", STALE: ", p.stale_reason());
  return s;
}

std::string AnswerText(const v1::HeadingAnswer& a) {
  std::string s =
      absl::StrFormat("heading %.1f deg, thrust %.2f", a.heading_deg(), a.thrust_fraction());
  if (a.in_target()) {
    absl::StrAppend(&s, ", in target");
  } else if (a.reachable()) {
    absl::StrAppend(&s, ", ttr ", HoursText(a.ttr_s()), ", arrival ", TimeText(a.arrival_time()));
  } else {
    absl::StrAppend(
        &s, absl::StrFormat(", unreachable (closest approach %.0f m)", a.closest_approach_m()));
  }
  if (!a.note().empty()) absl::StrAppend(&s, " [", a.note(), "]");
  return s;
}

void PrintMissionLine(const v1::Mission& m) {
  std::printf("%s  %s v%lld  target %.4f,%.4f r=%.0f m  u_max %.2f m/s%s%s\n", m.name().c_str(),
              v1::Mission::ValueState_Name(m.value_state()).c_str(),
              static_cast<long long>(m.value_version()), m.target().lon_deg(), m.target().lat_deg(),
              m.target_radius_m(), m.u_max_mps(),
              m.value_error().empty() ? "" : "  error: ", m.value_error().c_str());
}

void PrintVesselLine(const v1::Vessel& v) {
  std::string s = absl::StrFormat("%s  mission %s  sbd %u", v.name(), v.mission(), v.sbd_handle());
  if (v.has_last_position()) {
    absl::StrAppend(&s,
                    absl::StrFormat("  at %.4f,%.4f %s", v.last_position().lon_deg(),
                                    v.last_position().lat_deg(), TimeText(v.last_position_time())));
  }
  if (!v.plan_note().empty()) {
    absl::StrAppend(&s, "  (", v.plan_note(), ")");
  } else if (v.has_last_position()) {
    absl::StrAppend(
        &s, absl::StrFormat("  heading %.1f deg thrust %.2f", v.heading_deg(), v.thrust_fraction()),
        v.reachable() ? absl::StrCat(" ttr ", HoursText(v.ttr_s())) : " unreachable");
  }
  std::printf("%s\n", s.c_str());
}

void PrintForecastLine(const v1::Forecast& f) {
  std::printf("%s  %s  issued %s  %s .. %s  %dx%dx%d\n", f.forecast_id().c_str(),
              f.source().c_str(), TimeText(f.issue_time()).c_str(),
              TimeText(f.start_time()).c_str(), TimeText(f.end_time()).c_str(), f.nlon(), f.nlat(),
              f.num_times());
}

// ---- Commands ----

absl::StatusOr<std::unique_ptr<client::Client>> Connect(const ClientCommandsState& st) {
  client::ClientOptions o;
  o.server = st.server;
  o.api_key = st.api_key;
  o.deadline_s = st.deadline_s;
  o.tls = st.tls;
  o.ca_cert_path = st.ca_cert_path;
  return client::Client::Connect(o);
}

}  // namespace hh::cli
