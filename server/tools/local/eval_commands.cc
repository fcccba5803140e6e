#include "server/tools/local/eval_commands.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <utility>
#include <vector>

#include "CLI/CLI.hpp"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "server/ingest/bathy/bathymetry.h"
#include "server/ingest/bathy/coarsen.h"
#include "server/ingest/bathy/data_dir_obstacles.h"
#include "server/planning/common/proto_json.h"
#include "server/planning/common/time_util.h"
#include "server/planning/hj/solver_presets.h"
#include "server/sim/eval/navigation.h"
#include "server/sim/eval/pool.h"
#include "server/sim/eval/report.h"
#include "server/sim/eval/safety.h"
#include "server/sim/eval/sources.h"
#include "server/sim/obstacle_source.h"
#include "server/tools/common/cli_errors.h"
#include "storage/fs_util.h"

namespace hh::cli {

absl::StatusOr<std::vector<double>> ParseNumberList(const std::string& flag,
                                                    const std::string& text, size_t count) {
  std::vector<std::string> parts = absl::StrSplit(text, ',');
  std::vector<double> out;
  for (const std::string& p : parts) {
    double x;
    if (!absl::SimpleAtod(p, &x) || !std::isfinite(x)) {
      out.clear();
      break;
    }
    out.push_back(x);
  }
  if (out.size() != count) {
    return absl::InvalidArgumentError(
        absl::StrCat(flag, " expects ", count, " comma-separated numbers, got '", text, "'"));
  }
  return out;
}

std::string ClockText(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--:--";
  const long t = std::lround(s);
  return absl::StrFormat("%02d:%02d:%02d", t / 3600, (t / 60) % 60, t % 60);
}

absl::StatusOr<EvalSources> LoadEvalSources(const std::string& truth_text,
                                            const std::string& forecast_text, double w0, double w1,
                                            double t_max_s, int forecast_hour_utc,
                                            double horizon_s) {
  auto truth_spec = eval::ParseSourceSpec(truth_text);
  if (!truth_spec.ok()) return truth_spec.status();
  auto fc_spec = eval::ParseSourceSpec(forecast_text);
  if (!fc_spec.ok()) return fc_spec.status();
  // From the issue of the cycle the first start uses (daily at --forecast-hour-utc), so that a
  // persistence forecast issued before the window finds its truth.
  const double hour_s = forecast_hour_utc * 3600.0;
  const double first_issue = std::floor((w0 - hour_s) / 86400.0) * 86400.0 + hour_s;
  EvalSources out;
  auto truth = eval::LoadTruth(*truth_spec, first_issue, w1 + t_max_s);
  if (!truth.ok()) return truth.status();
  out.truth = *truth;
  auto forecasts = eval::OpenForecastSource(*fc_spec, out.truth, horizon_s);
  if (!forecasts.ok()) return forecasts.status();
  out.forecasts = std::shared_ptr<sim::ForecastSource>(*std::move(forecasts));
  return out;
}

namespace {

// The flags eval navigation and eval safety share; the help shows a's defaults.
void AddRunFlags(CLI::App* c, EvalNavigationArgs* a, const std::string& controllers_help) {
  c->add_option("--truth", a->truth, "true currents: a synthetic-ocean dir or DATA_DIR[:SOURCE]")
      ->required();
  c->add_option("--forecast", a->forecast,
                "forecasts the controllers see: a synthetic-ocean dir, DATA_DIR[:SOURCE] or "
                "persistence")
      ->required();
  c->add_option("--start-window", a->start_window, "start times START,END (RFC 3339)")->required();
  c->add_option("--missions", a->missions, "number of missions (default 10)");
  c->add_option("--seed", a->seed, "mission seed (default 1)");
  c->add_option("--controllers", a->controllers, controllers_help);
  c->add_option("--threads", a->threads, "missions simulated in parallel (default 2)");
  c->add_option("--out", a->out, "output directory (resumed if it holds the same run)")->required();
  c->add_option("--u-max", a->u_max_mps, "vessel speed through water, m/s (default 0.1)");
  c->add_option("--target-radius-deg", a->target_radius_deg, "target radius (default 0.1)");
  c->add_option("--t-max-hours", a->t_max_hours,
                absl::StrFormat("mission time limit (default %g)", a->t_max_hours));
  c->add_option("--dt-s", a->dt_s, "simulation step (default 600)");
  c->add_option("--forecast-hour-utc", a->forecast_hour_utc,
                "hour of the daily forecast issue (default 0)");
  c->add_option("--forecast-horizon-hours", a->forecast_horizon_hours,
                "horizon of persistence forecasts (default 120)");
  c->add_option("--scheme", a->scheme, "HJ spatial scheme: first|eno2|weno3|weno5 (weno3)");
  c->add_option("--output-interval-s", a->output_interval_s,
                "value function slice interval (default 3600)");
  c->add_option("--hindsight-min-target-cells", a->hindsight_min_target_cells,
                "planning grid of the truth solve: target radius in cells (default 4)");
  c->add_flag("--quiet", a->quiet, "no progress on stderr");
}

struct PreparedEval {
  std::vector<std::string> controllers;
  std::shared_ptr<const FlowField> truth;
  std::unique_ptr<sim::ForecastSource> forecasts;
  eval::evalpb::RunOptions options;
  eval::MissionGenOptions generation;
};

// Checks and parses the shared flags, loads the truth and opens the forecasts. 0, or the exit
// code after printing the error.
int PrepareEval(const EvalNavigationArgs& a, const std::string& command, PreparedEval* p) {
  auto region = ParseNumberList("--region", a.region, 4);
  if (!region.ok()) return Fail(region.status());
  if (!((*region)[0] < (*region)[2]) || !((*region)[1] < (*region)[3])) {
    return FailMsg(
        absl::StrCat("--region expects LON0,LAT0,LON1,LAT1 with LON0 < LON1 and LAT0 < "
                     "LAT1, got '",
                     a.region, "'"));
  }
  auto leads = ParseNumberList("--lead-hours", a.lead_hours, 2);
  if (!leads.ok()) return Fail(leads.status());
  std::vector<std::string> window = absl::StrSplit(a.start_window, ',');
  if (window.size() != 2) {
    return FailMsg(
        absl::StrCat("--start-window expects START,END (RFC 3339), got '", a.start_window, "'"));
  }
  auto w0 = ParseRfc3339(window[0]);
  if (!w0.ok()) return Fail(w0.status());
  auto w1 = ParseRfc3339(window[1]);
  if (!w1.ok()) return Fail(w1.status());
  if (*w1 < *w0) return FailMsg("--start-window: END is before START");
  absl::StatusOr<SolverOptions> solver = WithSchemeNames(SolverPreset(), a.scheme, "");
  if (!solver.ok()) return FailMsg(absl::StrCat("--", solver.status().message()));
  auto draw = eval::ParseMissionDraw(a.mission_draw);
  if (!draw.ok()) return FailMsg(absl::StrCat("--mission-draw: ", draw.status().message()));
  if (a.missions < 1) return FailMsg("--missions must be >= 1");
  if (a.threads < 1 || a.threads > 256) return FailMsg("--threads must be in [1, 256]");
  if (!(a.u_max_mps > 0)) return FailMsg("--u-max must be > 0");
  if (!(a.target_radius_deg > 0)) return FailMsg("--target-radius-deg must be > 0");
  if (!(a.t_max_hours > 0)) return FailMsg("--t-max-hours must be > 0");
  if (!((*leads)[0] > 0 && (*leads)[1] >= (*leads)[0] && (*leads)[1] <= a.t_max_hours)) {
    return FailMsg("--lead-hours needs 0 < MIN <= MAX <= --t-max-hours");
  }
  if (!(a.dt_s > 0) || !(a.output_interval_s > 0)) {
    return FailMsg("--dt-s and --output-interval-s must be > 0");
  }
  if (!(a.hindsight_min_target_cells > 0 && a.hindsight_min_target_cells <= 50)) {
    return FailMsg(absl::StrFormat("--hindsight-min-target-cells must be in (0, 50], got %g",
                                   a.hindsight_min_target_cells));
  }
  if (a.forecast_hour_utc < 0 || a.forecast_hour_utc > 23) {
    return FailMsg("--forecast-hour-utc must be in [0, 23]");
  }
  if (!(a.min_land_distance_km >= 0)) return FailMsg("--min-land-distance-km must be >= 0");
  p->controllers = absl::StrSplit(a.controllers, ',', absl::SkipEmpty());
  if (p->controllers.empty()) return FailMsg("--controllers is empty");

  auto truth_spec = eval::ParseSourceSpec(a.truth);
  if (!truth_spec.ok()) return Fail(truth_spec.status());
  auto fc_spec = eval::ParseSourceSpec(a.forecast);
  if (!fc_spec.ok()) return Fail(fc_spec.status());
  const double t_max_s = a.t_max_hours * 3600.0;
  // From the issue of the cycle the first start uses (daily at --forecast-hour-utc), so that a
  // persistence forecast issued before the window finds its truth.
  const double hour_s = a.forecast_hour_utc * 3600.0;
  const double first_issue = std::floor((*w0 - hour_s) / 86400.0) * 86400.0 + hour_s;
  auto truth = eval::LoadTruth(*truth_spec, first_issue, *w1 + t_max_s);
  if (!truth.ok()) return Fail(truth.status());
  auto forecasts = eval::OpenForecastSource(*fc_spec, *truth, a.forecast_horizon_hours * 3600.0);
  if (!forecasts.ok()) return Fail(forecasts.status());
  p->truth = *truth;
  p->forecasts = *std::move(forecasts);

  eval::evalpb::RunOptions& o = p->options;
  o.set_truth(a.truth);
  o.set_forecast(a.forecast);
  o.set_lon0_deg((*region)[0]);
  o.set_lat0_deg((*region)[1]);
  o.set_lon1_deg((*region)[2]);
  o.set_lat1_deg((*region)[3]);
  o.set_window_start(FormatRfc3339(*w0));
  o.set_window_end(FormatRfc3339(*w1));
  o.set_missions(a.missions);
  o.set_seed(a.seed);
  for (const auto& c : p->controllers) o.add_controllers(c);
  o.set_u_max_mps(a.u_max_mps);
  o.set_target_radius_deg(a.target_radius_deg);
  o.set_t_max_hours(a.t_max_hours);
  o.set_lead_min_hours((*leads)[0]);
  o.set_lead_max_hours((*leads)[1]);
  o.set_min_land_distance_km(a.min_land_distance_km);
  o.set_dt_s(a.dt_s);
  o.set_forecast_hour_utc(a.forecast_hour_utc);
  o.set_forecast_horizon_hours(a.forecast_horizon_hours);
  o.set_spatial_scheme(a.scheme);
  o.set_output_interval_s(a.output_interval_s);
  o.set_hindsight_min_target_cells(a.hindsight_min_target_cells);
  if (command == "navigation") o.set_mission_draw(eval::MissionDrawName(*draw));

  eval::MissionGenOptions& g = p->generation;
  g.lon0_deg = o.lon0_deg();
  g.lat0_deg = o.lat0_deg();
  g.lon1_deg = o.lon1_deg();
  g.lat1_deg = o.lat1_deg();
  g.window_start_unix_s = *w0;
  g.window_end_unix_s = *w1;
  g.seed = a.seed;
  g.min_land_distance_km = a.min_land_distance_km;
  g.lead_min_s = (*leads)[0] * 3600.0;
  g.lead_max_s = (*leads)[1] * 3600.0;
  g.target_radius_deg = a.target_radius_deg;
  g.u_max_mps = a.u_max_mps;
  g.t_max_s = t_max_s;
  g.sim.dt_s = a.dt_s;
  g.sim.forecast_hour_utc = a.forecast_hour_utc;
  g.solver = *solver;
  g.solver.output_interval_s = a.output_interval_s;
  g.solver.threads = 1;  // missions run in parallel instead
  g.truth_grid.min_target_cells = a.hindsight_min_target_cells;
  g.draw = *draw;
  if (absl::Status s = eval::CheckStartRegion(p->truth->grid(), g); !s.ok()) {
    return FailMsg(absl::StrCat("--region ", a.region, ": ", s.message()));
  }
  return 0;
}

std::function<void(const eval::Progress&)> ProgressPrinter(const std::string& command, bool quiet) {
  return [command, quiet](const eval::Progress& p) {
    if (quiet) return;
    const int ran = p.done - p.resumed;
    const double rate = ran > 0 && p.elapsed_s > 0 ? ran / (p.elapsed_s / 60.0) : NAN;
    const double eta = ran > 0 ? p.elapsed_s / ran * (p.total - p.done) : NAN;
    std::fprintf(stderr, "eval %s: %d/%d missions (%.0f %%)%s%s, %s missions/min, ETA %s\n",
                 command.c_str(), p.done, p.total, 100.0 * p.done / p.total,
                 p.resumed ? absl::StrFormat(", %d resumed", p.resumed).c_str() : "",
                 p.skipped ? absl::StrFormat(", skipped %d infeasible", p.skipped).c_str() : "",
                 std::isfinite(rate) ? absl::StrFormat("%.1f", rate).c_str() : "-",
                 ClockText(eta).c_str());
  };
}

int WriteAndPrint(const std::string& command, const std::string& out,
                  const eval::evalpb::Results& results,
                  const std::vector<eval::evalpb::MissionRecord>& records, int max_attempts) {
  if (absl::Status s = eval::WriteReports(out, results, records); !s.ok()) return Fail(s);
  std::cout << eval::MarkdownTable(results);
  if (results.skipped_infeasible() > 0) {
    std::fprintf(stderr,
                 "eval %s: %d missions evaluated, skipped %d infeasible (no feasible "
                 "mission in %d draws)\n",
                 command.c_str(), results.missions(), results.skipped_infeasible(), max_attempts);
  }
  std::fprintf(stderr, "wrote %s/{results.json,missions.csv,table.md,tracks.geojson}\n",
               out.c_str());
  return 0;
}

// The bathymetry of eval safety's obstacles: --bathymetry, else the truth data directory's
// imported one.
absl::StatusOr<std::pair<std::string, Bathymetry>> SafetyBathymetry(const EvalSafetyArgs& a) {
  std::string path = a.bathymetry;
  if (path.empty()) {
    auto spec = eval::ParseSourceSpec(a.run.truth);
    if (spec.ok() && spec->kind == eval::SourceSpec::Kind::kCatalog &&
        ImportedMinDepthM(spec->dir)) {
      path = BathymetryDir(spec->dir) + "/bathymetry.nc";
    }
  }
  if (path.empty()) {
    return absl::InvalidArgumentError(
        "eval safety needs obstacles: --bathymetry FILE (ETOPO5, GEBCO or CF), or a truth data "
        "directory with an imported bathymetry (`hitchhike bathymetry import`)");
  }
  auto bathy = ReadBathymetry(path);
  if (!bathy.ok()) return bathy.status();
  return std::make_pair(path, *std::move(bathy));
}

}  // namespace

EvalCommands AddEvalCommands(CLI::App& app, EvalNavigationArgs* a, EvalPoolArgs* pool_args,
                             EvalSafetyArgs* sa) {
  CLI::App* eval = app.add_subcommand("eval", "evaluate heading controllers in closed loop");
  eval->require_subcommand(1);
  CLI::App* nav = eval->add_subcommand(
      "navigation", "simulate generated missions under each controller (docs/results.md)");
  AddRunFlags(nav, a, "comma-separated: mtr,naive,floating,waypoint,classic (default all)");
  nav->add_option("--region", a->region, "start region LON0,LAT0,LON1,LAT1 (degrees)")->required();
  nav->add_option("--lead-hours", a->lead_hours, "target lead range MIN,MAX (default 20,120)");
  nav->add_option("--min-land-distance-km", a->min_land_distance_km,
                  "starts at least this far from land (default 20)");
  nav->add_option("--mission-draw", a->mission_draw,
                  "targets from the true forward reachable set (forward, default) or from the "
                  "ends of constant-control paths (paths)");
  CLI::App* pool = eval->add_subcommand(
      "pool", "pool finished navigation runs (e.g. one per ocean seed) into one table");
  pool->add_option("runs", pool_args->runs, "run directories (each --out of eval navigation)")
      ->required();
  pool->add_option("--out", pool_args->out, "also write DIR/pooled.json and DIR/pooled.md");

  CLI::App* safety = eval->add_subcommand(
      "safety", "the stranding benchmark: missions near obstacles (docs/results.md)");
  EvalNavigationArgs* r = &sa->run;
  AddRunFlags(safety, r,
              "comma-separated: mtr,mtr-no-obstacles,switching,switching-obstacles,floating "
              "(default all)");
  safety->add_option("--region", r->region, "targets and starts LON0,LAT0,LON1,LAT1 (degrees)")
      ->required();
  safety->add_option("--lead-hours", r->lead_hours,
                     "starts this far out on the true backward tube, MIN,MAX hours (default "
                     "120,216)");
  safety->add_option("--min-land-distance-km", r->min_land_distance_km,
                     "starts at least this far from obstacles (default 0)");
  safety->add_option("--bathymetry", sa->bathymetry,
                     "bathymetry file of the obstacles (default: the truth data dir's imported "
                     "one)");
  safety->add_option("--obstacles-min-depth-m", sa->obstacles_min_depth_m,
                     "water shallower than this is an obstacle (default 150)");
  safety->add_option("--target-obstacle-deg", sa->target_obstacle_deg,
                     "targets MIN,MAX degrees from obstacles (default 0.025,3)");
  safety->add_option("--escape-distance-km", sa->escape_distance_km,
                     "switching controllers escape closer than this (default 20)");
  safety->add_option("--risk-members", sa->risk_members,
                     "stranding-risk ensemble members (default 64)");
  safety->add_option("--risk-horizon-hours", sa->risk_horizon_hours,
                     "stranding-risk horizon (default 72)");
  safety->add_option("--risk-error-rmse-mps", sa->risk_error_rmse_mps,
                     "stranding-risk forecast-error RMSE (default 0.2, the API's)");
  return {eval, nav, pool, safety};
}

int RunEvalPool(const EvalPoolArgs& a) {
  auto pooled = eval::PoolRuns(a.runs);
  if (!pooled.ok()) return Fail(pooled.status());
  const std::string md = eval::PoolMarkdown(*pooled);
  if (!a.out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.out, ec);
    if (ec) return FailMsg(absl::StrCat("cannot create ", a.out, ": ", ec.message()));
    std::string json;
    if (absl::Status s = MessageToJson(*pooled, &json, JsonLayout::kIndented); !s.ok()) {
      return Fail(s);
    }
    for (const auto& [name, text] :
         {std::pair<std::string, const std::string*>{"pooled.json", &json}, {"pooled.md", &md}}) {
      if (absl::Status s = storage::WriteFileAtomically(a.out + "/" + name, *text); !s.ok()) {
        return Fail(s);
      }
    }
  }
  std::fwrite(md.data(), 1, md.size(), stdout);
  return 0;
}

int RunEvalNavigation(const EvalNavigationArgs& a) {
  PreparedEval p;
  if (int rc = PrepareEval(a, "navigation", &p); rc != 0) return rc;
  eval::NavigationRun run;
  run.options = p.options;
  run.truth = p.truth;
  run.forecasts = std::shared_ptr<sim::ForecastSource>(std::move(p.forecasts));
  run.generation = p.generation;
  run.controllers = p.controllers;
  run.controller_config.solver = p.generation.solver;
  run.missions = a.missions;
  run.threads = a.threads;
  run.out_dir = a.out;
  std::vector<eval::evalpb::MissionRecord> records;
  auto results = eval::RunNavigation(run, &records, ProgressPrinter("navigation", a.quiet));
  if (!results.ok()) return Fail(results.status());
  return WriteAndPrint("navigation", a.out, *results, records, p.generation.max_attempts);
}

int RunEvalSafety(const EvalSafetyArgs& sa) {
  const EvalNavigationArgs& a = sa.run;
  auto target_deg = ParseNumberList("--target-obstacle-deg", sa.target_obstacle_deg, 2);
  if (!target_deg.ok()) return Fail(target_deg.status());
  if (!((*target_deg)[0] >= 0 && (*target_deg)[1] > (*target_deg)[0])) {
    return FailMsg("--target-obstacle-deg needs 0 <= MIN < MAX");
  }
  if (!(sa.obstacles_min_depth_m >= 0)) return FailMsg("--obstacles-min-depth-m must be >= 0");
  if (!(sa.escape_distance_km >= 0)) return FailMsg("--escape-distance-km must be >= 0");
  if (sa.risk_members < 1 || sa.risk_members > 4096) {
    return FailMsg("--risk-members must be in [1, 4096]");
  }
  if (!(sa.risk_horizon_hours > 0 && sa.risk_horizon_hours <= a.t_max_hours)) {
    return FailMsg("--risk-horizon-hours must be in (0, --t-max-hours]");
  }
  if (!(sa.risk_error_rmse_mps >= 0 && sa.risk_error_rmse_mps <= 5)) {
    return FailMsg("--risk-error-rmse-mps must be in [0, 5]");
  }
  for (const std::string& c :
       std::vector<std::string>(absl::StrSplit(a.controllers, ',', absl::SkipEmpty()))) {
    const auto& known = eval::SafetyControllerNames();
    if (std::find(known.begin(), known.end(), c) == known.end()) {
      return FailMsg(absl::StrCat("--controllers: unknown safety controller \"", c,
                                  "\" (known: ", absl::StrJoin(known, ", "), ")"));
    }
  }
  auto bathy = SafetyBathymetry(sa);
  if (!bathy.ok()) return Fail(bathy.status());
  PreparedEval p;
  if (int rc = PrepareEval(a, "safety", &p); rc != 0) return rc;
  // The truth strands on the obstacles; the planners without obstacles see the forecasts as
  // they are, the others with the same obstacles added.
  FlowField truth = *p.truth;
  const double depth_m = sa.obstacles_min_depth_m;
  const auto bathymetry = std::make_shared<const Bathymetry>(std::move(bathy->second));
  if (absl::Status s = AddBathymetryObstacles(&truth, *bathymetry, depth_m); !s.ok()) {
    return Fail(s);
  }
  eval::SafetyRun run;
  run.options = p.options;
  eval::evalpb::RunOptions& o = run.options;
  o.set_kind("safety");
  o.set_bathymetry(bathy->first);
  o.set_obstacles_min_depth_m(depth_m);
  o.set_target_obstacle_min_deg((*target_deg)[0]);
  o.set_target_obstacle_max_deg((*target_deg)[1]);
  o.set_escape_distance_km(sa.escape_distance_km);
  o.set_risk_members(sa.risk_members);
  o.set_risk_horizon_hours(sa.risk_horizon_hours);
  o.set_risk_error_rmse_mps(sa.risk_error_rmse_mps);
  run.truth = std::make_shared<const FlowField>(std::move(truth));
  run.forecasts = std::shared_ptr<sim::ForecastSource>(std::move(p.forecasts));
  run.obstacle_forecasts = std::make_shared<sim::ObstacleForecastSource>(
      run.forecasts,
      [bathymetry, depth_m](FlowField* f) {
        return AddBathymetryObstacles(f, *bathymetry, depth_m);
      },
      absl::StrFormat("+obstacles<%gm", depth_m));
  run.generation.base = p.generation;
  run.generation.target_obstacle_min_deg = (*target_deg)[0];
  run.generation.target_obstacle_max_deg = (*target_deg)[1];
  run.controllers = p.controllers;
  run.controller_config.solver = p.generation.solver;
  run.escape.escape_distance_m = sa.escape_distance_km * 1000;
  run.risk.members = sa.risk_members;
  run.risk.horizon_s = sa.risk_horizon_hours * 3600;
  run.risk.dt_s = a.dt_s;
  run.risk_error_rmse_mps = sa.risk_error_rmse_mps;
  run.missions = a.missions;
  run.threads = a.threads;
  run.out_dir = a.out;
  std::vector<eval::evalpb::MissionRecord> records;
  auto results = eval::RunSafety(run, &records, ProgressPrinter("safety", a.quiet));
  if (!results.ok()) return Fail(results.status());
  return WriteAndPrint("safety", a.out, *results, records, p.generation.max_attempts);
}

}  // namespace hh::cli
