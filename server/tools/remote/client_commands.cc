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
#include "server/tools/remote/commands_internal.h"
#include "server/tools/remote/rpc_output.h"

namespace hh::cli {
namespace v1 = ::hitchhike::v1;

ClientCommands::ClientCommands() = default;
ClientCommands::ClientCommands(ClientCommands&&) noexcept = default;
ClientCommands::~ClientCommands() = default;

namespace {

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

  st.risk = app.add_subcommand("risk", "stranding risk of a vessel, or of a mission's position");
  AddPoint(st.risk, st.risk_point);
  st.risk->add_option("--vessel", st.risk_vessel, "vessel operators/OP/vessels/V");
  st.risk->add_option("--policy", st.risk_policy, "closed-loop (default) or floating");
  st.risk->add_option("--horizon-hours", st.risk_horizon_hours, "horizon (default 72)");
  st.risk->add_option("--members", st.risk_members, "ensemble members (default 64)");
  st.risk->add_option("--source", st.risk_source,
                      "floating: auto (the regional map when it covers the query, default), "
                      "ensemble or map");
  json(st.risk);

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
  st.missions_create->add_option(
      "--min-depth-m", st.min_depth_m,
      "water shallower than this is an obstacle (0 = land only; default: the server's)");
  st.missions_create->add_option("--safety-margin-km", st.safety_margin_km,
                                 "nodes this close to an obstacle are obstacles (default 0)");
  st.missions_create->add_option("--zone", st.zones,
                                 "a forbidden zone operators/OP/zones/Z to avoid (repeatable)");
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
  st.vessels_delete = vessels->add_subcommand("delete", "delete a vessel and its fixes");
  st.vessels_delete->add_option("name", st.name, "operators/OP/vessels/V")->required();
  json(st.vessels_delete);
  st.vessels_retract =
      vessels->add_subcommand("retract-fix", "remove one bad fix (the vessel falls back)");
  st.vessels_retract->add_option("name", st.name, "operators/OP/vessels/V")->required();
  st.vessels_retract->add_option("--time", st.retract_time, "the fix's time, RFC 3339 UTC")
      ->required();
  json(st.vessels_retract);

  st.export_value = app.add_subcommand("export", "export a mission's value function");
  st.export_value->add_option("--mission", st.export_mission, "operators/OP/missions/M")
      ->required();
  st.export_value->add_option("--format", st.export_format, "netcdf|geojson")->required();
  st.export_value->add_option("--out", st.export_out, "output file")->required();
  st.export_value->add_option("--time", st.export_time, "geojson: TTR map start, RFC 3339");
  st.export_value->add_option("--isochrone-hours", st.isochrone_hours, "geojson (default 6)");
  json(st.export_value);

  st.risk_map = app.add_subcommand("risk-map", "export a mission's regional stranding-risk map");
  st.risk_map->add_option("--mission", st.risk_map_mission, "operators/OP/missions/M")->required();
  st.risk_map->add_option("--format", st.risk_map_format, "netcdf|geojson")->required();
  st.risk_map->add_option("--out", st.risk_map_out, "output file")->required();
  st.risk_map->add_option("--time", st.risk_map_time, "geojson: drift start, RFC 3339");
  st.risk_map->add_option("--horizon-hours", st.risk_map_horizon_hours,
                          "geojson: one of the map's horizons (default 72)");
  st.risk_map
      ->add_option("--levels", st.risk_map_levels,
                   "geojson: probability levels (default 0.01,0.05,0.2,0.5)")
      ->delimiter(',');
  json(st.risk_map);

  st.forecasts = forecasts;
  if (forecasts != nullptr) {
    forecasts->add_option("--file", st.import_file, "import: upload this NetCDF file");
    forecasts->add_option("--inbox-file", st.import_inbox_file, "import: a name in DATA/inbox/");
    forecasts->add_option("--source", st.import_source, "import: hycom|cmems|cf (default detect)");
    forecasts->add_option("--u-var", st.import_u_var, "import: eastward current variable");
    forecasts->add_option("--v-var", st.import_v_var, "import: northward current variable");
    forecasts->add_option("--option", st.import_options,
                          "import: reader option NAME=VALUE (repeatable; the ingest flag names "
                          "without --, e.g. vector-frame=grid; with --file, v-file/mesh/mask "
                          "naming local files upload them)");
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
  if (st.risk->parsed()) return RunRisk(st);
  if (st.missions_create->parsed()) return RunMissionsCreate(st);
  if (st.missions_list->parsed()) return RunMissionsList(st);
  if (st.missions_get->parsed()) return RunMissionsGet(st);
  if (st.missions_delete->parsed()) return RunMissionsDelete(st);
  if (st.vessels_register->parsed()) return RunVesselsRegister(st);
  if (st.vessels_report->parsed()) return RunVesselsReport(st);
  if (st.vessels_list->parsed()) return RunVesselsList(st);
  if (st.vessels_get->parsed()) return RunVesselsGet(st);
  if (st.vessels_delete->parsed()) return RunVesselsDelete(st);
  if (st.vessels_retract->parsed()) return RunVesselsRetract(st);
  if (st.export_value->parsed()) return RunExport(st);
  if (st.risk_map->parsed()) return RunRiskMap(st);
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
