#include "server/tools/local/whatif_commands.h"

#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/time_util.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/client.h"
#include "server/ingest/bathy/data_dir_obstacles.h"
#include "server/serving/whatif.h"
#include "server/tools/common/cli_errors.h"
#include "server/tools/remote/rpc_output.h"
#include "storage/catalog.h"

namespace hh::cli {
namespace v1 = ::hitchhike::v1;

namespace {

struct WhatIfArgs {
  CLI::App* app = nullptr;
  CLI::App* command = nullptr;
  std::string server, api_key, mission, controller = "mtr", data_dir, mission_target;
  std::vector<std::string> starts;
  double u_max_mps = 0, t_max_hours = 150, dt_s = 600, error_rmse_mps = 0;
  double deadline_s = 30, timeout_s = 3600, poll_interval_s = 1;
  double obstacles_min_depth_m = -1;
  int members = 0;
  uint64_t seed = 0;
  bool wait = false, json = false;
};

absl::Status ParseStart(const std::string& text, v1::WhatIfStart* out) {
  std::vector<std::string> p = absl::StrSplit(text, absl::MaxSplits(',', 2));
  double lon = 0, lat = 0;
  if (p.size() < 2 || !absl::SimpleAtod(p[0], &lon) || !absl::SimpleAtod(p[1], &lat) ||
      !std::isfinite(lon) || !std::isfinite(lat)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--start must be LON,LAT[,RFC3339] in degrees, got '", text, "'"));
  }
  out->set_lon_deg(lon);
  out->set_lat_deg(lat);
  if (p.size() == 3) {
    absl::Time t;
    std::string err;
    if (!absl::ParseTime(absl::RFC3339_full, p[2], &t, &err)) {
      return absl::InvalidArgumentError(
          absl::StrCat("--start time '", p[2],
                       "' is not an RFC 3339 time such as 2024-01-01T00:00:00Z (", err, ")"));
    }
    const int64_t s = absl::ToUnixSeconds(t);
    out->mutable_start_time()->set_seconds(s);
    out->mutable_start_time()->set_nanos(
        static_cast<int32_t>((t - absl::FromUnixSeconds(s)) / absl::Nanoseconds(1)));
  }
  return absl::OkStatus();
}

absl::StatusOr<v1::CreateWhatIfRequest> BuildRequest(const WhatIfArgs& a) {
  v1::CreateWhatIfRequest r;
  r.set_mission(a.mission);
  for (const std::string& s : a.starts) {
    if (absl::Status st = ParseStart(s, r.add_starts()); !st.ok()) return st;
  }
  if (r.starts().empty()) return absl::InvalidArgumentError("whatif needs at least one --start");
  r.set_controller(a.controller);
  r.set_u_max_mps(a.u_max_mps);
  r.set_t_max_hours(a.t_max_hours);
  r.set_dt_s(a.dt_s);
  r.mutable_ensemble()->set_members(a.members);
  r.mutable_ensemble()->set_error_rmse_mps(a.error_rmse_mps);
  r.mutable_ensemble()->set_seed(a.seed);
  return r;
}

std::string TimeText(const google::protobuf::Timestamp& t) {
  if (t.seconds() == 0 && t.nanos() == 0) return "-";
  return absl::FormatTime("%Y-%m-%dT%H:%M:%SZ", absl::FromUnixSeconds(t.seconds()),
                          absl::UTCTimeZone());
}

int PrintResult(const v1::WhatIfResult& r, bool json) {
  if (json) return PrintJson(r);
  std::printf(
      "what-if %s: %d runs, %d succeeded (%.0f%%), controller %s, u_max %.3g m/s, truth %s%s\n",
      r.mission().empty() ? "(local)" : r.mission().c_str(), r.summary().runs(),
      r.summary().successes(), 100 * r.summary().success_fraction(), r.controller().c_str(),
      r.u_max_mps(), r.truth_forecast_id().c_str(),
      r.truth_steady() ? " (one time step, held steady)" : "");
  std::printf("%-6s %-7s %-14s %-21s %9s %14s\n", "start", "member", "status", "arrival", "hours",
              "min_dist_m");
  for (const v1::WhatIfRun& run : r.runs()) {
    std::printf("%-6d %-7d %-14s %-21s %9.2f %14.0f\n", run.start_index(), run.member(),
                run.status().c_str(), TimeText(run.arrival_time()).c_str(), run.duration_hours(),
                run.min_distance_m());
  }
  return 0;
}

void PrintProgress(double percent, int done, int total) {
  std::fprintf(stderr, "whatif: %5.1f%% (%d/%d runs)\n", percent, done, total);
  std::fflush(stderr);
}

std::string Global(const CLI::App* app, const char* name, const std::string& mine) {
  if (!mine.empty()) return mine;
  const CLI::Option* o = app->get_option_no_throw(name);
  if (o == nullptr || o->count() == 0) return "";
  return o->as<std::string>();
}

int RunRemote(const WhatIfArgs& a, const v1::CreateWhatIfRequest& req) {
  if (a.mission.empty()) return FailMsg("whatif on a server needs --mission NAME");
  if (a.wait && !(a.timeout_s > 0)) return FailMsg("--timeout-s must be > 0");
  client::ClientOptions o;
  o.server = Global(a.app, "--server", a.server);
  o.api_key = Global(a.app, "--api-key", a.api_key);
  o.deadline_s = a.deadline_s;
  auto c = client::Client::Connect(o);
  if (!c.ok()) return Fail(c.status());
  absl::StatusOr<v1::Operation> op = (*c)->CreateWhatIf(req);
  if (!op.ok()) return FailRpc(op.status());
  if (!a.wait) {
    if (a.json) return PrintJson(*op);
    std::printf("%s\n", op->name().c_str());
    return 0;
  }
  double last = -1;
  op = (*c)->WaitOperation(op->name(), a.timeout_s, a.poll_interval_s, [&](const v1::Operation& p) {
    v1::WhatIfMetadata md;
    if (!p.metadata().UnpackTo(&md)) return;
    if (md.progress_percent() != last) {
      last = md.progress_percent();
      PrintProgress(md.progress_percent(), md.runs_done(), md.runs_total());
    }
  });
  if (!op.ok()) return FailRpc(op.status());
  if (op->has_error()) {
    return FailRpc(
        absl::Status(static_cast<absl::StatusCode>(op->error().code()), op->error().message()));
  }
  v1::WhatIfResult r;
  if (!op->response().UnpackTo(&r)) {
    return FailRpc(
        absl::InternalError(absl::StrCat("operation ", op->name(), " has no WhatIfResult")));
  }
  return PrintResult(r, a.json);
}

int RunLocal(const WhatIfArgs& a, const v1::CreateWhatIfRequest& req) {
  std::vector<std::string> p = absl::StrSplit(a.mission_target, ',');
  double lon = 0, lat = 0, radius = 0;
  if (p.size() != 3 || !absl::SimpleAtod(p[0], &lon) || !absl::SimpleAtod(p[1], &lat) ||
      !absl::SimpleAtod(p[2], &radius) || !(radius > 0)) {
    return FailMsg("--mission-target must be LON,LAT,RADIUS_M (degrees, metres > 0)");
  }
  auto catalog = storage::Catalog::Open(a.data_dir);
  if (!catalog.ok()) return Fail(catalog.status());
  serving::WhatIfCatalog wc;
  wc.entries = (*catalog)->snapshot()->entries();
  std::map<std::string, std::shared_ptr<const FlowField>> cache;
  storage::Catalog* cat = catalog->get();
  wc.load = [&](const std::string& id) -> absl::StatusOr<std::shared_ptr<const FlowField>> {
    if (auto it = cache.find(id); it != cache.end()) return it->second;
    auto fc = cat->LoadForecast(id);
    if (!fc.ok()) return fc.status();
    if (absl::Status s = ApplyDataDirObstacles(a.data_dir, a.obstacles_min_depth_m, &fc->flow);
        !s.ok()) {
      return s;
    }
    auto flow = std::make_shared<const FlowField>(std::move(fc->flow));
    cache[id] = flow;
    return flow;
  };
  const serving::WhatIfTarget target{a.mission, lon, lat, radius, a.u_max_mps};
  const double now = absl::ToDoubleSeconds(absl::Now() - absl::UnixEpoch());
  auto plan = serving::PrepareWhatIf(req, target, wc, serving::WhatIfLimits{}, now);
  if (!plan.ok()) return FailRpc(plan.status());
  const int total = plan->runs_total();
  int last_done = -1;
  auto r = serving::RunWhatIf(*plan, nullptr, [&](int done, double) {
    if (done != last_done) {
      last_done = done;
      PrintProgress(100.0 * done / total, done, total);
    }
  });
  if (!r.ok()) return FailRpc(r.status());
  return PrintResult(*r, a.json);
}

int Run(const WhatIfArgs& a) {
  auto req = BuildRequest(a);
  if (!req.ok()) return Fail(req.status());
  if (!a.data_dir.empty()) {
    if (!a.server.empty()) return FailMsg("whatif takes --data-dir (local) or --server, not both");
    if (a.mission_target.empty()) {
      return FailMsg("whatif --data-dir needs --mission-target LON,LAT,RADIUS_M and --u-max");
    }
    return RunLocal(a, *req);
  }
  if (!a.mission_target.empty()) return FailMsg("--mission-target goes with --data-dir");
  return RunRemote(a, *req);
}

}  // namespace

void RegisterWhatIfCommand(CLI::App& app) {
  static WhatIfArgs a;
  a.app = &app;
  CLI::App* w = app.add_subcommand(
      "whatif", "simulate vessels from given starts (on --server, or offline on --data-dir)");
  a.command = w;
  w->add_option("--server", a.server, "hitchhiked gRPC address HOST:PORT");
  w->add_option("--api-key", a.api_key, "API key sent as a bearer token");
  w->add_option("--deadline-s", a.deadline_s, "deadline of each call in seconds (default 30)");
  w->add_option("--mission", a.mission, "mission operators/OP/missions/M (on a server)");
  w->add_option("--data-dir", a.data_dir, "run offline on this data directory's catalogue");
  w->add_option("--mission-target", a.mission_target, "offline: target LON,LAT,RADIUS_M");
  w->add_option("--obstacles-min-depth-m", a.obstacles_min_depth_m,
                "offline: obstacles where shallower (<0: the imported setting, as the server)");
  w->add_option("--start", a.starts, "start LON,LAT[,RFC3339] (repeatable; default time now)");
  w->add_option("--controller", a.controller, "mtr|naive|floating|waypoint|classic (default mtr)");
  w->add_option("--u-max", a.u_max_mps, "thrust speed in m/s (0: the mission's)");
  w->add_option("--t-max-hours", a.t_max_hours, "time limit per run (default 150)");
  w->add_option("--dt-s", a.dt_s, "integration step in s (default 600)");
  w->add_option("--members", a.members, "forecast-error ensemble members (0: none)");
  w->add_option("--error-rmse-mps", a.error_rmse_mps, "ensemble perturbation RMSE in m/s");
  w->add_option("--seed", a.seed, "ensemble seed");
  w->add_flag("--wait", a.wait, "wait for the result (progress on stderr)");
  w->add_option("--timeout-s", a.timeout_s, "--wait limit in s (default 3600)");
  w->add_option("--poll-interval-s", a.poll_interval_s, "--wait poll spacing (default 1)");
  w->add_flag("--json", a.json, "print the answer as JSON");
  w->callback([w] {
    // With --help CLI11 prints the usage after the callbacks.
    for (const CLI::App* c :
         {static_cast<const CLI::App*>(w), static_cast<const CLI::App*>(a.app)}) {
      if (c->get_help_ptr() != nullptr && c->get_help_ptr()->count() > 0) return;
    }
    const int rc = Run(a);
    std::fflush(stdout);
    std::exit(rc);
  });
}

}  // namespace hh::cli
