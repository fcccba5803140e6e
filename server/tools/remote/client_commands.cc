#include "server/tools/remote/client_commands.h"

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
#include "server/tools/remote/rpc_output.h"

namespace hh::cli {
namespace v1 = ::hitchhike::v1;
using google::protobuf::Timestamp;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A mission, position and time (heading, ttr, schedule).
struct PointArgs {
  std::string mission;
  double lon_deg = kNaN;
  double lat_deg = kNaN;
  std::string time;
};

}  // namespace

struct ClientCommandsState {
  // Global options.
  std::string server, api_key, ca_cert_path;
  double deadline_s = 30;
  bool tls = false;
  bool json = false;  // every client subcommand binds its --json here

  CLI::App* forecasts = nullptr;
  std::string import_file, import_inbox_file, import_source, import_u_var, import_v_var;
  bool import_wait = false;
  double import_timeout_s = 1800;
  double poll_interval_s = 2;

  CLI::App* heading = nullptr;
  PointArgs heading_point;
  std::string heading_vessel;

  CLI::App* ttr = nullptr;
  PointArgs ttr_point;
  std::string window_start, window_end;
  double window_step_s = 0;

  CLI::App* schedule = nullptr;
  PointArgs schedule_point;
  std::string schedule_vessel, fallback, sbd_out;
  double horizon_hours = 0, step_s = 0;

  CLI::App* missions_create = nullptr;
  std::string operator_id, mission_id, target, objective = "navigation", start_window_start,
                                               start_window_end;
  double target_radius_m = kNaN, u_max_mps = kNaN;
  bool wait = false;
  double timeout_s = 1800;
  CLI::App* missions_list = nullptr;
  CLI::App* missions_get = nullptr;
  CLI::App* missions_delete = nullptr;
  std::string name;  // positional NAME of get/delete

  CLI::App* vessels_register = nullptr;
  std::string vessel_id, vessel_mission;
  double vessel_u_max_mps = 0;
  CLI::App* vessels_report = nullptr;
  std::string report_vessel, report_time, sbd_file;
  double report_lon_deg = kNaN, report_lat_deg = kNaN, sog_mps = kNaN;
  CLI::App* vessels_list = nullptr;
  CLI::App* vessels_get = nullptr;

  CLI::App* export_value = nullptr;
  std::string export_mission, export_format, export_out, export_time;
  double isochrone_hours = 0;
};

ClientCommands::ClientCommands() = default;
ClientCommands::ClientCommands(ClientCommands&&) noexcept = default;
ClientCommands::~ClientCommands() = default;

namespace {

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

// Connects and runs `fn(client)`, which returns the exit code.
template <typename Fn>
int WithClient(const ClientCommandsState& st, Fn&& fn) {
  absl::StatusOr<std::unique_ptr<client::Client>> c = Connect(st);
  if (!c.ok()) return Fail(c.status());
  return fn(**c);
}

int RunHeading(const ClientCommandsState& st) {
  v1::ComputeHeadingRequest req;
  const PointArgs& p = st.heading_point;
  if (p.mission.empty() == st.heading_vessel.empty()) {
    return FailMsg("heading needs exactly one of --mission or --vessel");
  }
  if (!p.mission.empty()) {
    req.set_mission(p.mission);
    if (absl::Status s =
            FillPoint(p, "heading --mission", req.mutable_position(), req.mutable_time());
        !s.ok()) {
      return Fail(s);
    }
  } else {
    if (!std::isnan(p.lon_deg) || !std::isnan(p.lat_deg)) {
      return FailMsg("heading --vessel takes no --lon/--lat (it uses the last reported fix)");
    }
    req.set_vessel(st.heading_vessel);
    if (!p.time.empty()) {
      if (absl::Status s = ParseTime("--time", p.time, req.mutable_time()); !s.ok()) {
        return Fail(s);
      }
    }
  }
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::HeadingAnswer> a = c.ComputeHeading(req);
    if (!a.ok()) return FailRpc(a.status());
    if (st.json) return PrintJson(*a);
    std::printf("%s\n%s\n", AnswerText(*a).c_str(), ProvenanceText(a->provenance()).c_str());
    return 0;
  });
}

int RunTtr(const ClientCommandsState& st) {
  v1::TimeToReachRequest req;
  const PointArgs& p = st.ttr_point;
  if (p.mission.empty()) return FailMsg("ttr needs --mission");
  req.set_mission(p.mission);
  if (absl::Status s = FillPoint(p, "ttr", req.mutable_position(), req.mutable_time()); !s.ok()) {
    return Fail(s);
  }
  if (!st.window_start.empty()) {
    if (absl::Status s = ParseTime("--window-start", st.window_start, req.mutable_window_start());
        !s.ok()) {
      return Fail(s);
    }
  }
  if (!st.window_end.empty()) {
    if (absl::Status s = ParseTime("--window-end", st.window_end, req.mutable_window_end());
        !s.ok()) {
      return Fail(s);
    }
  }
  if (!(st.window_step_s >= 0)) return FailMsg("--window-step-s must be >= 0");
  req.set_window_step_s(st.window_step_s);
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::TimeToReachResponse> r = c.GetTimeToReach(req);
    if (!r.ok()) return FailRpc(r.status());
    if (st.json) return PrintJson(*r);
    std::printf("%s\n%s\n", AnswerText(r->answer()).c_str(),
                ProvenanceText(r->provenance()).c_str());
    if (r->window_size() > 0) std::printf("%-24s %10s  %s\n", "start", "ttr_h", "arrival");
    for (const v1::TtrSample& w : r->window()) {
      std::printf("%-24s %10s  %s\n", TimeText(w.start_time()).c_str(),
                  w.reachable() ? absl::StrFormat("%.2f", w.ttr_s() / 3600).c_str() : "-",
                  w.reachable() ? TimeText(w.arrival_time()).c_str() : "unreachable");
    }
    return 0;
  });
}

int RunSchedule(const ClientCommandsState& st) {
  v1::HeadingScheduleRequest req;
  const PointArgs& p = st.schedule_point;
  if (p.mission.empty() == st.schedule_vessel.empty()) {
    return FailMsg("schedule needs exactly one of --vessel or --mission");
  }
  if (!p.mission.empty()) {
    req.set_mission(p.mission);
    if (absl::Status s =
            FillPoint(p, "schedule --mission", req.mutable_position(), req.mutable_time());
        !s.ok()) {
      return Fail(s);
    }
  } else {
    req.set_vessel(st.schedule_vessel);
    if (!p.time.empty()) {
      if (absl::Status s = ParseTime("--time", p.time, req.mutable_time()); !s.ok()) {
        return Fail(s);
      }
    }
  }
  if (!(st.horizon_hours >= 0) || !(st.step_s >= 0)) {
    return FailMsg("--horizon-hours and --step-s must be >= 0");
  }
  req.set_horizon_s(st.horizon_hours * 3600);
  req.set_step_s(st.step_s);
  if (st.fallback == "hold") {
    req.set_fallback(v1::HeadingScheduleRequest::HOLD_HEADING);
  } else if (st.fallback == "drift") {
    req.set_fallback(v1::HeadingScheduleRequest::DRIFT);
  } else if (!st.fallback.empty()) {
    return FailMsg("--fallback must be hold or drift");
  }
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::HeadingSchedule> r = c.GetHeadingSchedule(req);
    if (!r.ok()) return FailRpc(r.status());
    if (!st.sbd_out.empty()) {
      if (absl::Status s = WriteFile(st.sbd_out, r->sbd_message()); !s.ok()) return Fail(s);
    }
    if (st.json) return PrintJson(*r);
    std::printf("%-24s %8s %7s %10s %10s\n", "time", "heading", "thrust", "lon", "lat");
    for (const v1::ScheduleStep& s : r->steps()) {
      std::printf("%-24s %8.1f %7.2f %10.4f %10.4f\n", TimeText(s.time()).c_str(), s.heading_deg(),
                  s.thrust_fraction(), s.predicted_position().lon_deg(),
                  s.predicted_position().lat_deg());
    }
    std::printf("expires %s, then %s; %s; sequence %u\n%s\n", TimeText(r->expiry_time()).c_str(),
                v1::HeadingScheduleRequest::Fallback_Name(r->fallback()).c_str(),
                r->reachable() ? ("ttr " + HoursText(r->ttr_s())).c_str() : "unreachable",
                r->sequence(), ProvenanceText(r->provenance()).c_str());
    if (!st.sbd_out.empty()) {
      std::printf("wrote %zu SBD bytes to %s\n", r->sbd_message().size(), st.sbd_out.c_str());
    }
    return 0;
  });
}

int RunMissionsCreate(const ClientCommandsState& st) {
  v1::CreateMissionRequest req;
  if (st.operator_id.empty() || st.mission_id.empty()) {
    return FailMsg("missions create needs --operator and --id");
  }
  req.set_parent(OperatorParent(st.operator_id));
  req.set_mission_id(st.mission_id);
  if (absl::Status s = ParseLonLat("--target", st.target, req.mutable_target()); !s.ok()) {
    return Fail(s);
  }
  if (!(st.target_radius_m > 0) || !std::isfinite(st.target_radius_m)) {
    return FailMsg("--target-radius-m must be > 0");
  }
  if (!(st.u_max_mps > 0) || !std::isfinite(st.u_max_mps)) return FailMsg("--u-max must be > 0");
  req.set_target_radius_m(st.target_radius_m);
  req.set_u_max_mps(st.u_max_mps);
  if (st.objective == "navigation") {
    req.set_objective(v1::Mission::NAVIGATION);
  } else if (st.objective == "growth") {
    req.set_objective(v1::Mission::GROWTH);
  } else {
    return FailMsg("--objective must be navigation or growth");
  }
  if (!st.start_window_start.empty()) {
    if (absl::Status s = ParseTime("--start-window-start", st.start_window_start,
                                   req.mutable_start_window_start());
        !s.ok()) {
      return Fail(s);
    }
  }
  if (!st.start_window_end.empty()) {
    if (absl::Status s =
            ParseTime("--start-window-end", st.start_window_end, req.mutable_start_window_end());
        !s.ok()) {
      return Fail(s);
    }
  }
  if (st.wait && !(st.timeout_s > 0)) return FailMsg("--timeout-s must be > 0");
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::Mission> m = c.CreateMission(req);
    if (!m.ok()) return FailRpc(m.status());
    if (st.wait) {
      m = c.WaitMission(m->name(), st.timeout_s, st.poll_interval_s);
      if (!m.ok()) return FailRpc(m.status());
    }
    const int rc = st.json ? PrintJson(*m) : (PrintMissionLine(*m), 0);
    if (rc != 0) return rc;
    if (st.wait && m->value_state() == v1::Mission::FAILED) {
      return FailRpc(absl::InternalError(
          absl::StrCat("the value-function solve of ", m->name(), " failed: ", m->value_error())));
    }
    return 0;
  });
}

int RunMissionsList(const ClientCommandsState& st) {
  if (st.operator_id.empty()) return FailMsg("missions list needs --operator");
  v1::ListMissionsRequest req;
  req.set_parent(OperatorParent(st.operator_id));
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::ListMissionsResponse> r = c.ListMissions(req);
    if (!r.ok()) return FailRpc(r.status());
    if (st.json) return PrintJson(*r);
    for (const v1::Mission& m : r->missions()) PrintMissionLine(m);
    if (r->missions().empty()) std::printf("no missions in %s\n", req.parent().c_str());
    return 0;
  });
}

int RunMissionsGet(const ClientCommandsState& st) {
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::Mission> m = c.GetMission(st.name);
    if (!m.ok()) return FailRpc(m.status());
    if (st.json) return PrintJson(*m);
    PrintMissionLine(*m);
    if (m->has_value_provenance())
      std::printf("%s\n", ProvenanceText(m->value_provenance()).c_str());
    return 0;
  });
}

int RunMissionsDelete(const ClientCommandsState& st) {
  return WithClient(st, [&](client::Client& c) {
    if (absl::Status s = c.DeleteMission(st.name); !s.ok()) return FailRpc(s);
    if (st.json) return PrintJson(google::protobuf::Empty());
    std::printf("deleted %s\n", st.name.c_str());
    return 0;
  });
}

int RunVesselsRegister(const ClientCommandsState& st) {
  if (st.operator_id.empty() || st.vessel_id.empty() || st.vessel_mission.empty()) {
    return FailMsg("vessels register needs --operator, --id and --mission");
  }
  if (!(st.vessel_u_max_mps >= 0)) return FailMsg("--u-max must be >= 0");
  v1::RegisterVesselRequest req;
  req.set_parent(OperatorParent(st.operator_id));
  req.set_vessel_id(st.vessel_id);
  req.set_mission(st.vessel_mission);
  req.set_u_max_mps(st.vessel_u_max_mps);
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::Vessel> v = c.RegisterVessel(req);
    if (!v.ok()) return FailRpc(v.status());
    if (st.json) return PrintJson(*v);
    PrintVesselLine(*v);
    return 0;
  });
}

int RunVesselsReport(const ClientCommandsState& st) {
  v1::ReportPositionRequest req;
  if (!st.sbd_file.empty()) {
    if (!st.report_vessel.empty() || !std::isnan(st.report_lon_deg) ||
        !std::isnan(st.report_lat_deg) || !st.report_time.empty()) {
      return FailMsg("vessels report takes either --sbd-file or --vessel/--lon/--lat/--time");
    }
    if (st.operator_id.empty()) return FailMsg("vessels report --sbd-file needs --operator");
    absl::StatusOr<std::string> bytes = ReadFile(st.sbd_file);
    if (!bytes.ok()) return Fail(bytes.status());
    req.set_sbd_message(*bytes);
    req.set_parent(OperatorParent(st.operator_id));
  } else {
    if (st.report_vessel.empty()) return FailMsg("vessels report needs --vessel or --sbd-file");
    req.set_name(st.report_vessel);
    PointArgs p{"", st.report_lon_deg, st.report_lat_deg, st.report_time};
    if (absl::Status s = FillPoint(p, "vessels report", req.mutable_position(), req.mutable_time());
        !s.ok()) {
      return Fail(s);
    }
    if (!std::isnan(st.sog_mps)) req.set_sog_mps(st.sog_mps);
  }
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::ReportPositionResponse> r = c.ReportPosition(req);
    if (!r.ok()) return FailRpc(r.status());
    if (st.json) return PrintJson(*r);
    std::printf("%d fix(es) accepted%s\n", r->fixes_accepted(),
                r->duplicate() ? " (duplicate, nothing stored)" : "");
    PrintVesselLine(r->vessel());
    return 0;
  });
}

int RunVesselsList(const ClientCommandsState& st) {
  if (st.operator_id.empty()) return FailMsg("vessels list needs --operator");
  v1::ListVesselsRequest req;
  req.set_parent(OperatorParent(st.operator_id));
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::ListVesselsResponse> r = c.ListVessels(req);
    if (!r.ok()) return FailRpc(r.status());
    if (st.json) return PrintJson(*r);
    for (const v1::Vessel& v : r->vessels()) PrintVesselLine(v);
    if (r->vessels().empty()) std::printf("no vessels in %s\n", req.parent().c_str());
    return 0;
  });
}

int RunVesselsGet(const ClientCommandsState& st) {
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::Vessel> v = c.GetVessel(st.name);
    if (!v.ok()) return FailRpc(v.status());
    if (st.json) return PrintJson(*v);
    PrintVesselLine(*v);
    return 0;
  });
}

int RunExport(const ClientCommandsState& st) {
  v1::ExportValueRequest req;
  if (st.export_mission.empty() || st.export_out.empty()) {
    return FailMsg("export needs --mission and --out");
  }
  req.set_mission(st.export_mission);
  if (st.export_format == "netcdf") {
    req.set_format(v1::ExportValueRequest::NETCDF);
  } else if (st.export_format == "geojson") {
    req.set_format(v1::ExportValueRequest::GEOJSON);
  } else {
    return FailMsg("--format must be netcdf or geojson");
  }
  if (!st.export_time.empty()) {
    if (absl::Status s = ParseTime("--time", st.export_time, req.mutable_time()); !s.ok()) {
      return Fail(s);
    }
  }
  if (!(st.isochrone_hours >= 0)) return FailMsg("--isochrone-hours must be >= 0");
  req.set_isochrone_interval_s(st.isochrone_hours * 3600);
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::ExportValueResponse> r = c.ExportValue(req);
    if (!r.ok()) return FailRpc(r.status());
    if (absl::Status s = WriteFile(st.export_out, r->data()); !s.ok()) return Fail(s);
    const size_t bytes = r->data().size();
    if (st.json) {
      r->clear_data();  // written to --out; the JSON would carry it base64-encoded
      return PrintJson(*r);
    }
    std::printf("wrote %zu bytes (%s) to %s\n%s\n", bytes, r->content_type().c_str(),
                st.export_out.c_str(), ProvenanceText(r->provenance()).c_str());
    return 0;
  });
}

int RunRemoteForecastsList(const ClientCommandsState& st, bool json) {
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::ListForecastsResponse> r = c.ListForecasts(v1::ListForecastsRequest());
    if (!r.ok()) return FailRpc(r.status());
    if (json) return PrintJson(*r);
    for (const v1::Forecast& f : r->forecasts()) PrintForecastLine(f);
    if (r->forecasts().empty()) std::printf("no forecasts on %s\n", c.options().server.c_str());
    return 0;
  });
}

int RunForecastsImport(const ClientCommandsState& st, const ForecastsArgs& fca) {
  v1::ImportForecastRequest req;
  const std::string file = st.import_file.empty() ? fca.id : st.import_file;
  if (file.empty() == st.import_inbox_file.empty()) {
    return FailMsg("forecasts import needs exactly one of --file FILE or --inbox-file NAME");
  }
  if (!file.empty()) {
    absl::StatusOr<std::string> bytes = ReadFile(file);
    if (!bytes.ok()) return Fail(bytes.status());
    req.set_content(*std::move(bytes));
    req.set_filename(std::filesystem::path(file).filename().string());
  } else {
    req.set_inbox_file(st.import_inbox_file);
  }
  req.set_source(st.import_source);
  req.set_u_var(st.import_u_var);
  req.set_v_var(st.import_v_var);
  if (st.import_wait && !(st.import_timeout_s > 0)) return FailMsg("--timeout-s must be > 0");
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::Operation> op = c.ImportForecast(req);
    if (!op.ok()) return FailRpc(op.status());
    if (!st.import_wait) {
      if (fca.json) return PrintJson(*op);
      std::printf("import %s: %s\n", op->done() ? "done" : "started", op->name().c_str());
      return 0;
    }
    if (!op->done()) {
      op = c.WaitOperation(op->name(), st.import_timeout_s, st.poll_interval_s);
      if (!op.ok()) return FailRpc(op.status());
    }
    if (op->has_error()) {
      return FailRpc(
          absl::Status(static_cast<absl::StatusCode>(op->error().code()), op->error().message()));
    }
    v1::ImportForecastResponse r;
    if (!op->response().UnpackTo(&r)) {
      return FailRpc(absl::InternalError(
          absl::StrCat("operation ", op->name(), " has no ImportForecastResponse")));
    }
    if (fca.json) return PrintJson(r);
    PrintForecastLine(r.forecast());
    if (r.already_present()) std::printf("(already catalogued; nothing new stored)\n");
    return 0;
  });
}

// ---- Registration ----

void AddPoint(CLI::App* c, PointArgs& p) {
  c->add_option("--mission", p.mission, "mission name operators/OP/missions/M");
  c->add_option("--lon", p.lon_deg, "longitude, degrees");
  c->add_option("--lat", p.lat_deg, "latitude, degrees");
  c->add_option("--time", p.time, "time, RFC 3339 UTC");
}

}  // namespace

ClientCommands RegisterClientCommands(CLI::App& app, CLI::App* forecasts) {
  ClientCommands cmds;
  cmds.state = std::make_unique<ClientCommandsState>();
  ClientCommandsState& st = *cmds.state;

  app.add_option("--server", st.server, "hitchhiked gRPC address HOST:PORT")
      ->envname(client::kServerEnv);
  app.add_option("--api-key", st.api_key, "API key sent as a bearer token")
      ->envname(client::kApiKeyEnv);
  app.add_option("--deadline-s", st.deadline_s, "deadline of each call in seconds (default 30)");
  app.add_flag("--tls", st.tls, "use TLS to the server");
  app.add_option("--ca-cert", st.ca_cert_path, "PEM CA bundle for --tls");

  auto json = [&st](CLI::App* c) { c->add_flag("--json", st.json, "print the answer as JSON"); };

  st.heading = app.add_subcommand("heading", "heading and time-to-reach from the server");
  AddPoint(st.heading, st.heading_point);
  st.heading->add_option("--vessel", st.heading_vessel, "vessel operators/OP/vessels/V");
  json(st.heading);

  st.ttr = app.add_subcommand("ttr", "time-to-reach, optionally over a start-time window");
  AddPoint(st.ttr, st.ttr_point);
  st.ttr->add_option("--window-start", st.window_start, "first start time, RFC 3339");
  st.ttr->add_option("--window-end", st.window_end, "last start time, RFC 3339");
  st.ttr->add_option("--window-step-s", st.window_step_s, "start spacing in s (default 3600)");
  json(st.ttr);

  st.schedule = app.add_subcommand("schedule", "a heading schedule (and its SBD message)");
  AddPoint(st.schedule, st.schedule_point);
  st.schedule->add_option("--vessel", st.schedule_vessel, "vessel operators/OP/vessels/V");
  st.schedule->add_option("--horizon-hours", st.horizon_hours, "schedule length (default 24)");
  st.schedule->add_option("--step-s", st.step_s, "step in seconds (default 1800)");
  st.schedule->add_option("--fallback", st.fallback, "hold|drift after expiry");
  st.schedule->add_option("--sbd-out", st.sbd_out, "write the SBD message bytes here");
  json(st.schedule);

  CLI::App* missions = app.add_subcommand("missions", "missions on the server");
  missions->require_subcommand(1);
  st.missions_create = missions->add_subcommand("create", "create a navigation mission");
  st.missions_create->add_option("--operator", st.operator_id, "operator id")->required();
  st.missions_create->add_option("--id", st.mission_id, "mission id")->required();
  st.missions_create->add_option("--target", st.target, "target centre LON,LAT")->required();
  st.missions_create->add_option("--target-radius-m", st.target_radius_m, "target radius, m")
      ->required();
  st.missions_create->add_option("--u-max", st.u_max_mps, "maximum thrust speed, m/s")->required();
  st.missions_create->add_option("--objective", st.objective, "navigation (default)");
  st.missions_create->add_option("--start-window-start", st.start_window_start, "RFC 3339");
  st.missions_create->add_option("--start-window-end", st.start_window_end, "RFC 3339");
  st.missions_create->add_flag("--wait", st.wait, "wait until the value function is READY");
  st.missions_create->add_option("--timeout-s", st.timeout_s, "--wait limit (default 1800)");
  st.missions_create->add_option("--poll-interval-s", st.poll_interval_s, "default 2");
  json(st.missions_create);
  st.missions_list = missions->add_subcommand("list", "list the missions of an operator");
  st.missions_list->add_option("--operator", st.operator_id, "operator id")->required();
  json(st.missions_list);
  st.missions_get = missions->add_subcommand("get", "show one mission");
  st.missions_get->add_option("name", st.name, "operators/OP/missions/M")->required();
  json(st.missions_get);
  st.missions_delete = missions->add_subcommand("delete", "delete a mission");
  st.missions_delete->add_option("name", st.name, "operators/OP/missions/M")->required();
  json(st.missions_delete);

  CLI::App* vessels = app.add_subcommand("vessels", "vessels on the server");
  vessels->require_subcommand(1);
  st.vessels_register = vessels->add_subcommand("register", "register a vessel on a mission");
  st.vessels_register->add_option("--operator", st.operator_id, "operator id")->required();
  st.vessels_register->add_option("--id", st.vessel_id, "vessel id")->required();
  st.vessels_register->add_option("--mission", st.vessel_mission, "operators/OP/missions/M")
      ->required();
  st.vessels_register->add_option("--u-max", st.vessel_u_max_mps, "m/s (default: the mission's)");
  json(st.vessels_register);
  st.vessels_report = vessels->add_subcommand("report", "report a position fix");
  st.vessels_report->add_option("--vessel", st.report_vessel, "operators/OP/vessels/V");
  st.vessels_report->add_option("--lon", st.report_lon_deg, "longitude, degrees");
  st.vessels_report->add_option("--lat", st.report_lat_deg, "latitude, degrees");
  st.vessels_report->add_option("--time", st.report_time, "fix time, RFC 3339 UTC");
  st.vessels_report->add_option("--sog-mps", st.sog_mps, "speed over ground, m/s");
  st.vessels_report->add_option("--sbd-file", st.sbd_file, "an SBD position report instead");
  st.vessels_report->add_option("--operator", st.operator_id, "operator id (with --sbd-file)");
  json(st.vessels_report);
  st.vessels_list = vessels->add_subcommand("list", "list the vessels of an operator");
  st.vessels_list->add_option("--operator", st.operator_id, "operator id")->required();
  json(st.vessels_list);
  st.vessels_get = vessels->add_subcommand("get", "show one vessel and its current plan");
  st.vessels_get->add_option("name", st.name, "operators/OP/vessels/V")->required();
  json(st.vessels_get);

  st.export_value = app.add_subcommand("export", "export a mission's value function");
  st.export_value->add_option("--mission", st.export_mission, "operators/OP/missions/M")
      ->required();
  st.export_value->add_option("--format", st.export_format, "netcdf|geojson")->required();
  st.export_value->add_option("--out", st.export_out, "output file")->required();
  st.export_value->add_option("--time", st.export_time, "geojson: TTR map start, RFC 3339");
  st.export_value->add_option("--isochrone-hours", st.isochrone_hours, "geojson (default 6)");
  json(st.export_value);

  st.forecasts = forecasts;
  if (forecasts != nullptr) {
    forecasts->add_option("--file", st.import_file, "import: upload this NetCDF file");
    forecasts->add_option("--inbox-file", st.import_inbox_file, "import: a name in DATA/inbox/");
    forecasts->add_option("--source", st.import_source, "import: hycom|cmems|cf (default detect)");
    forecasts->add_option("--u-var", st.import_u_var, "import: eastward current variable");
    forecasts->add_option("--v-var", st.import_v_var, "import: northward current variable");
    forecasts->add_flag("--wait", st.import_wait, "import: wait for the operation to finish");
    forecasts->add_option("--timeout-s", st.import_timeout_s, "--wait limit (default 1800)");
    forecasts->add_option("--poll-interval-s", st.poll_interval_s, "--wait poll (default 2)");
  }
  return cmds;
}

std::optional<int> RunClientCommands(const ClientCommands& commands,
                                     const ForecastsArgs& forecasts) {
  const ClientCommandsState& st = *commands.state;
  if (st.heading->parsed()) return RunHeading(st);
  if (st.ttr->parsed()) return RunTtr(st);
  if (st.schedule->parsed()) return RunSchedule(st);
  if (st.missions_create->parsed()) return RunMissionsCreate(st);
  if (st.missions_list->parsed()) return RunMissionsList(st);
  if (st.missions_get->parsed()) return RunMissionsGet(st);
  if (st.missions_delete->parsed()) return RunMissionsDelete(st);
  if (st.vessels_register->parsed()) return RunVesselsRegister(st);
  if (st.vessels_report->parsed()) return RunVesselsReport(st);
  if (st.vessels_list->parsed()) return RunVesselsList(st);
  if (st.vessels_get->parsed()) return RunVesselsGet(st);
  if (st.export_value->parsed()) return RunExport(st);
  if (st.forecasts != nullptr && st.forecasts->parsed()) {
    if (forecasts.action == "import") return RunForecastsImport(st, forecasts);
    const bool have_server =
        !client::WithEnvironmentDefaults(client::ClientOptions{st.server, "", 30, false, ""})
             .server.empty();
    if (forecasts.action == "list" && forecasts.data_dir.empty() && have_server) {
      return RunRemoteForecastsList(st, forecasts.json);
    }
  }
  return std::nullopt;
}

}  // namespace hh::cli
