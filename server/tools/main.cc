// `hitchhike`: the offline command-line tool (plan, query, synth flow, demo), and the client of
// hitchhiked (heading, ttr, schedule, missions, vessels, export, forecasts import: see
// client_commands.h). Flag names are a contract: external scripts depend on them (docs/cli.md).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>

#include "server/tools/common/cli_errors.h"
#include "server/tools/local/admin_commands.h"
#include "server/tools/local/commands.h"
#include "server/tools/local/data_commands.h"
#include "server/tools/local/eval_commands.h"
#include "server/tools/local/eval_fleet_commands.h"
#include "server/tools/local/synth_commands.h"
#include "server/tools/local/whatif_commands.h"
#include "server/tools/remote/client_commands.h"

int main(int argc, char** argv) {
  using hh::cli::DemoArgs;
  using hh::cli::PlanArgs;
  using hh::cli::QueryArgs;
  using hh::cli::SynthFlowArgs;
  CLI::App app{"hitchhike: plans for underactuated vessels riding ocean currents"};
  app.require_subcommand(1);

  PlanArgs plan;
  CLI::App* p = app.add_subcommand("plan", "solve multi-time reachability to a target");
  p->add_option("--currents", plan.currents, "CF NetCDF currents file (repeatable)");
  p->add_option("--data-dir", plan.data_dir, "plan on a catalogued forecast instead");
  p->add_option("--forecast", plan.forecast, "forecast id, or latest (with --data-dir)");
  p->add_option("--obstacles-min-depth-m", plan.obstacles_min_depth_m,
                "obstacles where shallower than this (needs an imported bathymetry)");
  p->add_option("--target", plan.target, "target centre LON,LAT in degrees")->required();
  p->add_option("--target-radius-km", plan.target_radius_km, "target radius in km")->required();
  p->add_option("--u-max", plan.u_max_mps, "maximum thrust speed in m/s")->required();
  p->add_option("--start", plan.start, "start time, RFC 3339 UTC")->required();
  p->add_option("--horizon-hours", plan.horizon_hours, "planning horizon in hours")->required();
  p->add_option("--grid-deg", plan.grid_deg, "resample to this grid spacing (degrees)");
  p->add_option("--min-target-cells", plan.min_target_cells,
                "refine the planning grid until the target radius spans this many cells "
                "(default 2)");
  p->add_option("--operating-area", plan.operating_area,
                "plan inside LON0,LAT0,LON1,LAT1 only (default: the box the speed bound allows)");
  p->add_option("--scheme", plan.scheme, "first|eno2|weno3|weno5 (default weno3)");
  p->add_option("--time-scheme", plan.time_scheme, "rk1|rk2|rk3 (default rk3)");
  p->add_option("--cfl", plan.cfl, "CFL number in (0, 1] (default 0.75)");
  p->add_option("--threads", plan.threads, "solver threads (default 1)");
  p->add_option("--output-interval-minutes", plan.output_interval_minutes,
                "spacing of stored value slices (default 60)");
  hh::cli::AddReaderFlags(p, &plan.reader, "--currents: ");
  p->add_option("--out", plan.out, "output value-function NetCDF")->required();

  QueryArgs query;
  CLI::App* q = app.add_subcommand("query", "heading and time-to-reach at a point");
  q->add_option("--value", query.value, "value-function NetCDF from `plan`")->required();
  q->add_option("--lon", query.lon, "longitude, degrees")->required();
  q->add_option("--lat", query.lat, "latitude, degrees")->required();
  q->add_option("--time", query.time, "time, RFC 3339 UTC")->required();
  q->add_flag("--json", query.json, "print one JSON object");

  CLI::App* synth = app.add_subcommand("synth", "write synthetic inputs");
  synth->require_subcommand(1);
  SynthFlowArgs sf;
  CLI::App* s = synth->add_subcommand("flow", "analytic current field as CF NetCDF");
  s->add_option("--kind", sf.kind, "double-gyre|uniform|rotation|shear|highway|zero")->required();
  s->add_option("--region", sf.region, "LON0,LAT0,LON1,LAT1 (default -1,-1,1,1)");
  s->add_option("--resolution-deg", sf.resolution_deg, "grid spacing (default 0.02)");
  s->add_option("--start", sf.start, "first time, RFC 3339");
  s->add_option("--hours", sf.hours, "time span in hours (default 48)");
  s->add_option("--step-hours", sf.step_hours, "time step in hours (default 3)");
  s->add_option("--u-mps", sf.u_mps, "uniform/highway eastward speed");
  s->add_option("--v-mps", sf.v_mps, "uniform/highway northward speed");
  s->add_option("--oscillation-mps", sf.oscillation_mps, "uniform: sinusoidal amplitude");
  s->add_option("--period-hours", sf.period_hours, "oscillation / gyre period");
  s->add_option("--speed-mps", sf.speed_mps, "double-gyre peak speed");
  s->add_option("--epsilon", sf.epsilon, "double-gyre oscillation amplitude (0 = steady)");
  s->add_option("--omega-rad-s", sf.omega_rad_per_s, "rotation rate (counter-clockwise > 0)");
  s->add_option("--shear-per-s", sf.shear_per_s, "shear rate k in u = k*y");
  s->add_option("--band-lat", sf.band_lat, "highway latitude band LAT0,LAT1");
  s->add_option("--out", sf.out, "output NetCDF")->required();

  hh::cli::IngestArgs ingest;
  CLI::App* in = app.add_subcommand("ingest", "read, validate and catalogue forecast files");
  in->add_option("files", ingest.files, "NetCDF files of one forecast cycle")->required();
  in->add_option("--data-dir", ingest.data_dir, "data directory")->required();
  hh::cli::AddReaderFlags(in, &ingest.reader, "", /*ingest=*/true);
  in->add_flag("--json", ingest.json, "print JSON");

  hh::cli::ForecastsArgs fca;
  CLI::App* fc = app.add_subcommand(
      "forecasts", "list, show or delete catalogued forecasts (list, import: on --server)");
  fc->add_option("action", fca.action, "list|show|delete, or import (on --server)")->required();
  fc->add_option("id", fca.id, "forecast id (show, delete)");
  fc->add_option("--data-dir", fca.data_dir, "data directory (list: else --server)");
  fc->add_flag("--json", fca.json, "print JSON");

  hh::cli::InboxArgs inbox;
  CLI::App* inb = app.add_subcommand("inbox", "ingest every cycle dropped into DATA/inbox/");
  inb->add_option("--data-dir", inbox.data_dir, "data directory")->required();
  inb->add_option("--min-age-s", inbox.min_age_s, "leave entries younger than this (default 10)");
  inb->add_flag("--json", inbox.json, "print JSON");

  hh::cli::BathymetryImportArgs bia;
  CLI::App* bathy = app.add_subcommand("bathymetry", "bathymetry and obstacles");
  bathy->require_subcommand(1);
  CLI::App* bimp = bathy->add_subcommand("import", "store a bathymetry for obstacle masks");
  bimp->add_option("file", bia.file, "ETOPO5, GEBCO or CF elevation/depth NetCDF")->required();
  bimp->add_option("--data-dir", bia.data_dir, "data directory")->required();
  bimp->add_option("--min-depth-m", bia.min_depth_m, "obstacle depth threshold (default 150)");

  hh::cli::SynthOceanArgs so;
  CLI::App* socean = synth->add_subcommand("ocean", "realistic synthetic truth and forecasts");
  socean->add_option("--region", so.region, "LON0,LAT0,LON1,LAT1");
  socean->add_option("--start", so.start, "first day, RFC 3339 (00Z)");
  socean->add_option("--days", so.days, "number of days (default 6)");
  socean->add_option("--resolution-deg", so.resolution_deg, "grid spacing (default 0.0833)");
  socean->add_option("--bathymetry", so.bathymetry, "land from this bathymetry (elevation >= 0)");
  socean->add_option("--format", so.format, "hycom|cmems (default hycom)");
  socean->add_option("--seed", so.seed, "random seed (default 1)");
  socean->add_option("--error-scale", so.error_scale,
                     "multiplies the forecast errors (default 1; 0 = forecasts are the truth)");
  socean->add_option("--error-free-hours", so.error_free_hours,
                     "forecasts equal the truth for leads below this (default 0)");
  socean->add_option("--out-dir", so.out_dir, "output directory")->required();

  hh::cli::ForecastErrorArgs fe;
  CLI::App* ferr = app.add_subcommand("forecast-error", "forecast RMSE and vector correlation");
  ferr->add_option("--truth", fe.truth, "hindcast files (merged in time)")->required();
  ferr->add_option("--forecast", fe.forecast, "forecast files, one forecast each")->required();
  ferr->add_flag("--json", fe.json, "print JSON");

  DemoArgs demo;
  CLI::App* d = app.add_subcommand("demo", "plan a demo mission on an analytic double gyre");
  d->add_option("--threads", demo.threads, "solver threads (default 2)");
  d->add_option("--out-dir", demo.out_dir, "keep the demo's files here");

  hh::cli::AdminCreateKeyArgs ack;
  CLI::App* admin = app.add_subcommand("admin", "administration of a data directory");
  admin->require_subcommand(1);
  CLI::App* ck = admin->add_subcommand("create-key", "create an API key, printed once");
  ck->add_option("--data-dir", ack.data_dir, "data directory")->required();
  ck->add_option("--operator", ack.operator_id, "operator id")->required();
  ck->add_flag("--admin", ack.admin, "the key may also import forecasts (admin role)");

  hh::cli::EvalNavigationArgs ena;
  hh::cli::EvalPoolArgs epa;
  hh::cli::EvalSafetyArgs esa;
  const hh::cli::EvalCommands evalc = hh::cli::AddEvalCommands(app, &ena, &epa, &esa);
  hh::cli::EvalFleetArgs efa;
  CLI::App* eval_fleet = hh::cli::AddEvalFleetCommand(*evalc.eval, &efa);

  const hh::cli::ClientCommands client = hh::cli::RegisterClientCommands(app, fc);
  hh::cli::RegisterWhatIfCommand(app);  // runs from its own callback (whatif_commands.h)

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  if (p->parsed()) return hh::cli::RunPlan(plan);
  if (q->parsed()) return hh::cli::RunQuery(query);
  if (s->parsed()) return hh::cli::RunSynthFlow(sf);
  if (d->parsed()) return hh::cli::RunDemo(demo);
  if (in->parsed()) return hh::cli::RunIngest(ingest);
  if (socean->parsed()) return hh::cli::RunSynthOcean(so);
  if (ferr->parsed()) return hh::cli::RunForecastError(fe);
  if (ck->parsed()) return hh::cli::RunAdminCreateKey(ack);
  if (evalc.navigation->parsed()) return hh::cli::RunEvalNavigation(ena);
  if (evalc.pool->parsed()) return hh::cli::RunEvalPool(epa);
  if (eval_fleet->parsed()) return hh::cli::RunEvalFleet(efa);
  if (evalc.safety->parsed()) return hh::cli::RunEvalSafety(esa);
  if (std::optional<int> rc = hh::cli::RunClientCommands(client, fca)) return *rc;
  if (fc->parsed()) {
    if (fca.data_dir.empty()) return hh::cli::FailMsg("--data-dir is required");
    return hh::cli::RunForecasts(fca);
  }
  if (inb->parsed()) return hh::cli::RunInbox(inbox);
  if (bimp->parsed()) return hh::cli::RunBathymetryImport(bia);
  return 2;
}
