// Internal to server/tools/remote: the bound flag values of the client subcommands and the
// helpers their files share (parsing flags into API messages, one-line text output, connecting).
// The commands themselves: query_commands.cc (heading, ttr, schedule, export, risk-map),
// resource_commands.cc (missions, vessels, forecasts), client_commands.cc (registration).
#ifndef HITCHHIKE_SERVER_TOOLS_REMOTE_COMMANDS_INTERNAL_H_
#define HITCHHIKE_SERVER_TOOLS_REMOTE_COMMANDS_INTERNAL_H_

#include <google/protobuf/timestamp.pb.h>

#include <CLI/CLI.hpp>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "client/client.h"
#include "hitchhike/v1/planning.pb.h"
#include "server/tools/common/cli_errors.h"
#include "server/tools/common/forecasts_args.h"

namespace hh::cli {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A mission, position and time (heading, ttr, schedule).
// A mission, position and time (heading, ttr, schedule).
struct PointArgs {
  std::string mission;
  double lon_deg = kNaN;
  double lat_deg = kNaN;
  std::string time;
};

struct ClientCommandsState {
  // Global options.
  std::string server, api_key, ca_cert_path;
  double deadline_s = 30;
  bool tls = false;
  bool json = false;  // every client subcommand binds its --json here

  CLI::App* forecasts = nullptr;
  std::string import_file, import_inbox_file, import_source, import_u_var, import_v_var;
  // --option NAME=VALUE (reader options, docs/data.md); a file option naming a local file with
  // --file uploads it as an extra file.
  std::vector<std::string> import_options;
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

  CLI::App* risk = nullptr;
  PointArgs risk_point;
  std::string risk_vessel, risk_policy = "closed-loop", risk_source = "auto";
  double risk_horizon_hours = 0;
  int risk_members = 0;

  CLI::App* missions_create = nullptr;
  std::string operator_id, mission_id, target, objective = "navigation", start_window_start,
                                               start_window_end;
  double target_radius_m = kNaN, u_max_mps = kNaN;
  double min_depth_m = kNaN;  // NaN: the server's default
  double safety_margin_km = 0;
  std::vector<std::string> zones;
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
  CLI::App* vessels_delete = nullptr;
  CLI::App* vessels_retract = nullptr;
  std::string retract_time;

  CLI::App* export_value = nullptr;
  std::string export_mission, export_format, export_out, export_time;
  double isochrone_hours = 0;

  CLI::App* risk_map = nullptr;
  std::string risk_map_mission, risk_map_format, risk_map_out, risk_map_time;
  double risk_map_horizon_hours = 0;
  std::vector<double> risk_map_levels;
};

// ---- Parsing (client_util.cc) ----
absl::Status ParseTime(const std::string& flag, const std::string& text,
                       google::protobuf::Timestamp* out);
absl::Status ParseLonLat(const std::string& flag, const std::string& text,
                         hitchhike::v1::LonLat* out);
std::string OperatorParent(const std::string& op);
absl::Status FillPoint(const PointArgs& p, const std::string& what, hitchhike::v1::LonLat* position,
                       google::protobuf::Timestamp* time);
absl::StatusOr<std::string> ReadFile(const std::string& path);
absl::Status WriteFile(const std::string& path, const std::string& bytes);

// ---- Output (client_util.cc) ----
std::string TimeText(const google::protobuf::Timestamp& t);
std::string HoursText(double s);
std::string ProvenanceText(const hitchhike::v1::Provenance& p);
std::string AnswerText(const hitchhike::v1::HeadingAnswer& a);
void PrintMissionLine(const hitchhike::v1::Mission& m);
void PrintVesselLine(const hitchhike::v1::Vessel& v);
void PrintForecastLine(const hitchhike::v1::Forecast& f);

absl::StatusOr<std::unique_ptr<client::Client>> Connect(const ClientCommandsState& st);

// Connects and runs `fn(client)`, which returns the exit code.
template <typename Fn>
int WithClient(const ClientCommandsState& st, Fn&& fn) {
  absl::StatusOr<std::unique_ptr<client::Client>> c = Connect(st);
  if (!c.ok()) return Fail(c.status());
  return fn(**c);
}

// ---- Commands: each returns the exit code (client_commands.h) ----
int RunHeading(const ClientCommandsState& st);
int RunTtr(const ClientCommandsState& st);
int RunSchedule(const ClientCommandsState& st);
int RunRisk(const ClientCommandsState& st);
int RunExport(const ClientCommandsState& st);
int RunRiskMap(const ClientCommandsState& st);
int RunMissionsCreate(const ClientCommandsState& st);
int RunMissionsList(const ClientCommandsState& st);
int RunMissionsGet(const ClientCommandsState& st);
int RunMissionsDelete(const ClientCommandsState& st);
int RunVesselsRegister(const ClientCommandsState& st);
int RunVesselsReport(const ClientCommandsState& st);
int RunVesselsList(const ClientCommandsState& st);
int RunVesselsGet(const ClientCommandsState& st);
int RunVesselsDelete(const ClientCommandsState& st);
int RunVesselsRetract(const ClientCommandsState& st);
int RunRemoteForecastsList(const ClientCommandsState& st, bool json);
int RunForecastsImport(const ClientCommandsState& st, const ForecastsArgs& fca);

}  // namespace hh::cli

#endif  // HITCHHIKE_SERVER_TOOLS_REMOTE_COMMANDS_INTERNAL_H_
