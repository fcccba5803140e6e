// `hitchhike`: the offline command-line tool (plan, query, synth flow, demo).
// Flag names are a contract: external scripts depend on them (docs/cli.md).
#include <CLI/CLI.hpp>
#include <cstdio>

#include "server/cli/commands.h"

int main(int argc, char** argv) {
  using hh::cli::DemoArgs;
  using hh::cli::PlanArgs;
  using hh::cli::QueryArgs;
  using hh::cli::SynthFlowArgs;
  CLI::App app{"hitchhike: plans for underactuated vessels riding ocean currents"};
  app.require_subcommand(1);

  PlanArgs plan;
  CLI::App* p = app.add_subcommand("plan", "solve multi-time reachability to a target");
  p->add_option("--currents", plan.currents, "CF NetCDF currents file (repeatable)")->required();
  p->add_option("--target", plan.target, "target centre LON,LAT in degrees")->required();
  p->add_option("--target-radius-km", plan.target_radius_km, "target radius in km")->required();
  p->add_option("--u-max", plan.u_max_mps, "maximum thrust speed in m/s")->required();
  p->add_option("--start", plan.start, "start time, RFC 3339 UTC")->required();
  p->add_option("--horizon-hours", plan.horizon_hours, "planning horizon in hours")->required();
  p->add_option("--grid-deg", plan.grid_deg, "resample to this grid spacing (degrees)");
  p->add_option("--scheme", plan.scheme, "first|eno2|weno3|weno5 (default weno5)");
  p->add_option("--time-scheme", plan.time_scheme, "rk1|rk2|rk3 (default rk3)");
  p->add_option("--cfl", plan.cfl, "CFL number in (0, 1] (default 0.75)");
  p->add_option("--threads", plan.threads, "solver threads (default 1)");
  p->add_option("--output-interval-minutes", plan.output_interval_minutes,
                "spacing of stored value slices (default 60)");
  p->add_option("--u-var", plan.u_var, "name of the eastward current variable");
  p->add_option("--v-var", plan.v_var, "name of the northward current variable");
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

  DemoArgs demo;
  CLI::App* d = app.add_subcommand("demo", "plan a demo mission on an analytic double gyre");
  d->add_option("--threads", demo.threads, "solver threads (default 2)");
  d->add_option("--out-dir", demo.out_dir, "keep the demo's files here");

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
  return 2;
}
