#include "server/tools/local/eval_fleet_commands.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <vector>

#include "CLI/CLI.hpp"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "server/planning/common/time_util.h"
#include "server/planning/hj/solver_presets.h"
#include "server/sim/eval/fleet.h"
#include "server/sim/eval/fleet_report.h"
#include "server/tools/common/cli_errors.h"
#include "server/tools/local/eval_commands.h"

namespace hh::cli {

CLI::App* AddEvalFleetCommand(CLI::App& eval, EvalFleetArgs* a) {
  CLI::App* f = eval.add_subcommand(
      "fleet", "simulate generated fleet missions under each coordination (docs/results.md)");
  f->add_option("--truth", a->truth, "true currents: a synthetic-ocean dir or DATA_DIR[:SOURCE]")
      ->required();
  f->add_option("--forecast", a->forecast,
                "forecasts FC-HC plans on: a synthetic-ocean dir, DATA_DIR[:SOURCE] or persistence")
      ->required();
  f->add_option("--region", a->region, "first-start region LON0,LAT0,LON1,LAT1 (degrees)")
      ->required();
  f->add_option("--start-window", a->start_window, "start times START,END (RFC 3339)")->required();
  f->add_option("--out", a->out, "output directory (resumed if it holds the same run)")->required();
  f->add_option("--missions", a->missions, "number of fleet missions (default 10)");
  f->add_option("--seed", a->seed, "mission seed (default 1)");
  f->add_option("--vessels", a->vessels, "vessels per fleet (default 30)");
  f->add_option("--coordinations", a->coordinations,
                "comma-separated: uncoordinated,reactive,lisic (default all)");
  f->add_option("--settings", a->settings,
                "comma-separated: hc-hc (plan on truth), fc-hc (plan on forecasts); default both");
  f->add_option("--threads", a->threads, "missions simulated in parallel (default 2)");
  f->add_option("--u-max", a->u_max_mps, "vessel speed through water, m/s (default 0.1)");
  f->add_option("--target-radius-deg", a->target_radius_deg, "target radius (default 0.1)");
  f->add_option("--t-max-hours", a->t_max_hours, "T_timeout (default 144)");
  f->add_option("--lead-hours", a->lead_hours,
                "target lead MIN,MAX from the first start; every start must reach it in "
                "MIN..T_timeout on the truth (default 72,144)");
  f->add_option("--min-land-distance-km", a->min_land_distance_km,
                "every start at least this far from land (default 40)");
  f->add_option("--spacing-km", a->spacing_km,
                "MIN,MAX distance of a new start from one placed before, and MIN from all "
                "(default 2,6)");
  f->add_option("--dt-s", a->dt_s, "simulation step (default 600)");
  f->add_option("--forecast-hour-utc", a->forecast_hour_utc,
                "hour of the daily forecast issue (default 0)");
  f->add_option("--forecast-horizon-hours", a->forecast_horizon_hours,
                "horizon of persistence forecasts (default 120)");
  f->add_option("--scheme", a->scheme, "HJ spatial scheme: first|eno2|weno3|weno5 (weno3)");
  f->add_option("--output-interval-s", a->output_interval_s,
                "value function slice interval (default 3600)");
  f->add_option("--hindsight-min-target-cells", a->hindsight_min_target_cells,
                "planning grid of the truth solve: target radius in cells (default 4)");
  f->add_option("--r-com-m", a->r_com_m, "radio range R_com (default 9000)");
  f->add_option("--r-coll-m", a->r_coll_m, "collision distance R_coll (default 100)");
  f->add_option("--epsilon-m", a->epsilon_m, "LISIC hysteresis (default 300)");
  f->add_option("--kappa", a->kappa, "LISIC connected-potential weight (default 2)");
  f->add_option("--rho", a->rho, "LISIC blend offset rho (default: |u_perf|, the seed's)");
  f->add_option("--track-interval-hours", a->track_interval_hours,
                "track samples kept in the journal and GeoJSON (default 3)");
  f->add_flag("--quiet", a->quiet, "no progress on stderr");
  return f;
}

int RunEvalFleet(const EvalFleetArgs& a) {
  auto region = ParseNumberList("--region", a.region, 4);
  if (!region.ok()) return Fail(region.status());
  if (!((*region)[0] < (*region)[2]) || !((*region)[1] < (*region)[3])) {
    return FailMsg(
        absl::StrCat("--region expects LON0,LAT0,LON1,LAT1 with LON0 < LON1 and LAT0 < LAT1, got '",
                     a.region, "'"));
  }
  auto leads = ParseNumberList("--lead-hours", a.lead_hours, 2);
  if (!leads.ok()) return Fail(leads.status());
  auto spacing = ParseNumberList("--spacing-km", a.spacing_km, 2);
  if (!spacing.ok()) return Fail(spacing.status());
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
  if (a.missions < 1) return FailMsg("--missions must be >= 1");
  if (a.vessels < 2 || a.vessels > 1000) return FailMsg("--vessels must be in [2, 1000]");
  if (a.threads < 1 || a.threads > 256) return FailMsg("--threads must be in [1, 256]");
  if (!(a.u_max_mps > 0)) return FailMsg("--u-max must be > 0");
  if (!(a.target_radius_deg > 0)) return FailMsg("--target-radius-deg must be > 0");
  if (!(a.t_max_hours > 0)) return FailMsg("--t-max-hours must be > 0");
  if (!((*leads)[0] > 0 && (*leads)[1] >= (*leads)[0] && (*leads)[1] <= a.t_max_hours)) {
    return FailMsg("--lead-hours needs 0 < MIN <= MAX <= --t-max-hours");
  }
  if (!(a.dt_s > 0) || !(a.output_interval_s > 0) || !(a.track_interval_hours > 0)) {
    return FailMsg("--dt-s, --output-interval-s and --track-interval-hours must be > 0");
  }
  if (!(a.hindsight_min_target_cells > 0 && a.hindsight_min_target_cells <= 50)) {
    return FailMsg("--hindsight-min-target-cells must be in (0, 50]");
  }
  if (a.forecast_hour_utc < 0 || a.forecast_hour_utc > 23) {
    return FailMsg("--forecast-hour-utc must be in [0, 23]");
  }
  eval::FleetEvalRun run;
  for (const std::string& c :
       std::vector<std::string>(absl::StrSplit(a.coordinations, ',', absl::SkipEmpty()))) {
    auto parsed = sim::ParseCoordination(c);
    if (!parsed.ok()) return FailMsg(absl::StrCat("--coordinations: ", parsed.status().message()));
    run.coordinations.push_back(*parsed);
  }
  for (const std::string& s :
       std::vector<std::string>(absl::StrSplit(a.settings, ',', absl::SkipEmpty()))) {
    auto parsed = eval::ParseFleetSetting(s);
    if (!parsed.ok()) return FailMsg(absl::StrCat("--settings: ", parsed.status().message()));
    run.settings.push_back(*parsed);
  }
  if (run.coordinations.empty() || run.settings.empty()) {
    return FailMsg("--coordinations and --settings must not be empty");
  }
  fleet::FlockingOptions& fo = run.sim.flocking;
  fo.r_com_m = a.r_com_m;
  fo.r_coll_m = a.r_coll_m;
  fo.epsilon_m = a.epsilon_m;
  fo.kappa = a.kappa;
  fo.rho = a.rho;
  if (std::isinf(a.rho)) return FailMsg("--rho must be finite");
  if (absl::Status s = fleet::CheckFlockingOptions(fo); !s.ok()) return Fail(s);
  run.sim.reactive.r_com_m = a.r_com_m;
  if (absl::Status s = fleet::CheckReactiveOptions(run.sim.reactive); !s.ok()) {
    return FailMsg(absl::StrCat("--r-com-m: ", s.message()));
  }
  run.spacing_min_m = (*spacing)[0] * 1000;
  run.spacing_max_m = (*spacing)[1] * 1000;
  if (!(run.spacing_min_m > a.r_coll_m) || !(run.spacing_max_m < a.r_com_m) ||
      !(run.spacing_max_m >= run.spacing_min_m)) {
    return FailMsg(
        absl::StrFormat("--spacing-km needs R_coll < MIN <= MAX < R_com (%g m, %g m), got '%s'",
                        a.r_coll_m, a.r_com_m, a.spacing_km));
  }
  const double t_max_s = a.t_max_hours * 3600.0;
  auto sources = LoadEvalSources(a.truth, a.forecast, *w0, *w1, t_max_s, a.forecast_hour_utc,
                                 a.forecast_horizon_hours * 3600.0);
  if (!sources.ok()) return Fail(sources.status());

  eval::evalpb::FleetRunOptions& o = run.options;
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
  o.set_vessels(a.vessels);
  for (auto c : run.coordinations) o.add_coordinations(sim::CoordinationName(c));
  for (auto s : run.settings) o.add_settings(eval::FleetSettingName(s));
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
  o.set_r_com_m(a.r_com_m);
  o.set_r_coll_m(a.r_coll_m);
  o.set_epsilon_m(a.epsilon_m);
  o.set_kappa(a.kappa);
  if (!std::isnan(a.rho)) o.set_rho(a.rho);
  o.set_spacing_min_m(run.spacing_min_m);
  o.set_spacing_max_m(run.spacing_max_m);
  o.set_track_interval_hours(a.track_interval_hours);

  run.truth = sources->truth;
  run.forecasts = sources->forecasts;
  eval::MissionGenOptions& g = run.generation;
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
  if (absl::Status s = eval::CheckStartRegion(run.truth->grid(), g); !s.ok()) {
    return FailMsg(absl::StrCat("--region ", a.region, ": ", s.message()));
  }
  run.vessels = a.vessels;
  run.controller_config.solver = g.solver;
  run.missions = a.missions;
  run.threads = a.threads;
  run.out_dir = a.out;
  run.track_interval_s = a.track_interval_hours * 3600.0;

  std::vector<eval::evalpb::FleetMissionRecord> records;
  auto progress = [&](const eval::Progress& p) {
    if (a.quiet) return;
    const int ran = p.done - p.resumed;
    const double rate = ran > 0 && p.elapsed_s > 0 ? ran / (p.elapsed_s / 60.0) : NAN;
    const double eta = ran > 0 ? p.elapsed_s / ran * (p.total - p.done) : NAN;
    std::fprintf(stderr, "eval fleet: %d/%d missions (%.0f %%)%s%s, %s missions/min, ETA %s\n",
                 p.done, p.total, 100.0 * p.done / p.total,
                 p.resumed ? absl::StrFormat(", %d resumed", p.resumed).c_str() : "",
                 p.skipped ? absl::StrFormat(", skipped %d infeasible", p.skipped).c_str() : "",
                 std::isfinite(rate) ? absl::StrFormat("%.2f", rate).c_str() : "-",
                 ClockText(eta).c_str());
  };
  auto results = eval::RunFleetEval(run, &records, progress);
  if (!results.ok()) return Fail(results.status());
  if (absl::Status s = eval::WriteFleetReports(a.out, *results, records); !s.ok()) return Fail(s);
  std::cout << eval::FleetMarkdownTable(*results);
  std::fprintf(stderr, "wrote %s/{results.json,missions.csv,table.md,tracks.geojson}\n",
               a.out.c_str());
  return 0;
}

}  // namespace hh::cli
