#include "server/tools/local/commands.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "server/ingest/errors.h"
#include "server/ingest/netcdf/netcdf_currents.h"
#include "server/ingest/netcdf/netcdf_value.h"
#include "server/ingest/reader.h"
#include "server/planning/common/time_util.h"
#include "server/planning/flow/analytic.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/heading.h"
#include "server/planning/hj/mission_solve.h"
#include "server/planning/hj/reach_problem.h"
#include "server/planning/hj/solver.h"
#include "server/planning/hj/solver_presets.h"
#include "server/tools/common/cli_errors.h"
#include "server/tools/local/data_commands.h"

namespace hh::cli {
namespace {

absl::StatusOr<std::vector<double>> ParseNumbers(const std::string& text, size_t count,
                                                 const std::string& flag) {
  std::vector<std::string> parts = absl::StrSplit(text, ',');
  std::vector<double> out;
  for (const std::string& p : parts) {
    double v;
    if (!absl::SimpleAtod(p, &v) || !std::isfinite(v)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s expects %d comma-separated numbers, got '%s'", flag, count, text));
    }
    out.push_back(v);
  }
  if (out.size() != count) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s expects %d comma-separated numbers, got '%s'", flag, count, text));
  }
  return out;
}

std::string JsonNumber(const std::optional<double>& v, int decimals) {
  if (!v.has_value() || !std::isfinite(*v)) return "null";
  return absl::StrFormat("%.*f", decimals, *v);
}

std::string AnswerJson(const PointAnswer& a) {
  std::string arrival =
      a.arrival_unix_s ? absl::StrFormat("\"%s\"", FormatRfc3339(*a.arrival_unix_s)) : "null";
  return absl::StrFormat(
      "{\"ttr_s\": %s, \"reachable\": %s, \"heading_deg\": %s, \"thrust_fraction\": %.3f, "
      "\"arrival_time\": %s, \"closest_approach_m\": %s, \"note\": \"%s\"}",
      JsonNumber(a.ttr_s, 1), a.reachable ? "true" : "false", JsonNumber(a.heading_deg, 3),
      a.thrust_fraction, arrival, JsonNumber(a.closest_approach_m, 1), a.note);
}

}  // namespace

int RunPlan(const PlanArgs& a) {
  auto target = ParseNumbers(a.target, 2, "--target");
  if (!target.ok()) return Fail(target.status());
  if (!(a.target_radius_km > 0)) {
    return FailMsg(
        absl::StrFormat("--target-radius-km must be positive, got %g", a.target_radius_km));
  }
  if (!(a.u_max_mps > 0)) {
    return FailMsg(absl::StrFormat("--u-max must be a positive speed in m/s, got %g", a.u_max_mps));
  }
  if (!(a.horizon_hours > 0)) {
    return FailMsg(absl::StrFormat("--horizon-hours must be positive, got %g", a.horizon_hours));
  }
  if (a.threads < 1 || a.threads > 256) {
    return FailMsg(absl::StrFormat("--threads must be in [1, 256], got %d", a.threads));
  }
  if (!(a.output_interval_minutes > 0)) {
    return FailMsg("--output-interval-minutes must be positive");
  }
  auto start = ParseRfc3339(a.start);
  if (!start.ok()) return Fail(start.status());
  absl::StatusOr<SolverOptions> solver = WithSchemeNames(SolverPreset(), a.scheme, a.time_scheme);
  if (!solver.ok()) return FailMsg(absl::StrCat("--", solver.status().message()));
  if (!(a.cfl > 0 && a.cfl <= 1))
    return FailMsg(absl::StrFormat("--cfl must be in (0, 1], got %g", a.cfl));

  absl::StatusOr<FlowField> flow = absl::InvalidArgumentError(
      "give either --currents FILE... or --data-dir DIR --forecast ID|latest");
  std::string forecast_id;
  if (!a.currents.empty() && !a.data_dir.empty()) {
    return FailMsg("--currents and --data-dir are alternatives; give one");
  }
  if (!a.currents.empty()) {
    absl::StatusOr<ReadOptions> ro = ToReadOptions(a.reader);
    if (!ro.ok()) return Fail(ro.status());
    auto fc = ReadForecast(a.currents, *ro);
    if (!fc.ok()) return Fail(fc.status());
    for (const auto& [k, val] : fc->ingest_meta) {
      std::fprintf(stderr, "note: %s = %s\n", k.c_str(), val.c_str());
    }
    flow = std::move(fc->flow);
    if (a.obstacles_min_depth_m >= 0) {
      return FailMsg("--obstacles-min-depth-m needs --data-dir with an imported bathymetry");
    }
  } else if (!a.data_dir.empty()) {
    auto fc = LoadPlanningForecast(a.data_dir, a.forecast, (*target)[0], (*target)[1], *start,
                                   a.obstacles_min_depth_m, &forecast_id);
    if (!fc.ok()) return Fail(fc.status());
    flow = std::move(fc->flow);
  }
  if (!flow.ok()) return Fail(flow.status());
  if (flow->num_times() == 1) {
    std::fprintf(stderr, "note: the currents have one time step; treating them as steady\n");
  }
  const TargetDisk disk{(*target)[0], (*target)[1], a.target_radius_km * 1000.0};
  PlanningGridOptions grid_opt;
  if (!(a.min_target_cells > 0 && a.min_target_cells <= 50)) {
    return FailMsg(
        absl::StrFormat("--min-target-cells must be in (0, 50], got %g", a.min_target_cells));
  }
  grid_opt.min_target_cells = a.min_target_cells;
  if (!a.operating_area.empty()) {
    auto box = ParseNumbers(a.operating_area, 4, "--operating-area");
    if (!box.ok()) return Fail(box.status());
    grid_opt.operating_area = LonLatBox{(*box)[0], (*box)[2], (*box)[1], (*box)[3]};
  }
  if (a.grid_deg != 0) {
    // Resample only the planning box (the speed bound or the operating area, cut from the
    // forecast's own nodes), not the whole forecast; SolveReach then keeps that box.
    PlanningGridOptions box_only = grid_opt;
    box_only.min_target_cells = 1e-9;  // the forecast's spacing: the cut copies nodes
    auto box = PlanningFlowFor(*flow, disk.lon_deg, disk.lat_deg, disk.radius_m, a.u_max_mps,
                               a.horizon_hours * 3600.0, box_only);
    if (!box.ok()) return Fail(box.status());
    auto resampled = ResampleFlow(box->flow, a.grid_deg);
    if (!resampled.ok()) return Fail(resampled.status());
    flow = std::move(resampled);
  }
  SolverOptions opt = *solver;
  opt.cfl = a.cfl;
  opt.threads = a.threads;
  opt.output_interval_s = a.output_interval_minutes * 60.0;
  opt.forecast_id = forecast_id;
  SolveStats stats;
  auto vf =
      SolveReach(*flow, disk, a.u_max_mps, *start, a.horizon_hours * 3600.0, opt, grid_opt, &stats);
  if (!vf.ok()) return Fail(vf.status());
  std::fprintf(stderr, "planning grid: %s\n", vf->meta().planning_grid.c_str());
  if (absl::Status s = WriteValueNetcdf(*vf, a.out); !s.ok()) return Fail(s);
  size_t reachable = 0, water = 0;
  for (size_t c = 0; c < vf->grid().size(); ++c) {
    if (vf->obstacle()[c]) continue;
    ++water;
    reachable += vf->slice(0)[c] <= 0;
  }
  absl::PrintF(
      "planned %d x %d nodes, %d slices, %s/%s, %d steps in %.2f s (%.1f M cell-stage updates/s); "
      "%.1f%% of the planning box's water reachable from %s; wrote %s\n",
      vf->grid().nlon, vf->grid().nlat, vf->num_slices(), SchemeName(opt.scheme),
      SchemeName(opt.time_scheme), stats.steps, stats.wall_s,
      stats.cell_stage_updates / std::max(1e-9, stats.wall_s) / 1e6,
      water ? 100.0 * reachable / water : 0.0, FormatRfc3339(*start), a.out);
  return 0;
}

int RunQuery(const QueryArgs& a) {
  auto t = ParseRfc3339(a.time);
  if (!t.ok()) return Fail(t.status());
  auto vf = ReadValueNetcdf(a.value);
  if (!vf.ok()) return Fail(vf.status());
  auto ans = QueryPoint(*vf, a.lon, a.lat, *t);
  if (!ans.ok()) return Fail(ans.status());
  if (a.json) {
    std::printf("%s\n", AnswerJson(*ans).c_str());
    return 0;
  }
  if (ans->obstacle) {
    std::printf("(%g, %g) is on land or an obstacle\n", a.lon, a.lat);
  } else if (ans->reachable) {
    std::printf("reachable: time-to-reach %.0f s (%.2f h), arrival %s\n", *ans->ttr_s,
                *ans->ttr_s / 3600.0, FormatRfc3339(*ans->arrival_unix_s).c_str());
  } else {
    std::printf("not reachable by %s: closest approach %.0f m\n",
                FormatRfc3339(vf->t_end()).c_str(), *ans->closest_approach_m);
  }
  if (ans->heading_deg) {
    std::printf("heading %.1f deg true, thrust %.0f%%\n", *ans->heading_deg,
                100 * ans->thrust_fraction);
  } else {
    std::printf("no thrust: %s\n", ans->note.c_str());
  }
  return 0;
}

int RunSynthFlow(const SynthFlowArgs& a) {
  auto region = ParseNumbers(a.region, 4, "--region");
  if (!region.ok()) return Fail(region.status());
  auto start = ParseRfc3339(a.start);
  if (!start.ok()) return Fail(start.status());
  const auto& r = *region;
  if (!(a.resolution_deg > 0)) return FailMsg("--resolution-deg must be positive");
  if (!(a.hours >= 0) || !(a.step_hours > 0)) {
    return FailMsg("--hours must be >= 0 and --step-hours positive");
  }
  const int nlon = static_cast<int>(std::floor((r[2] - r[0]) / a.resolution_deg + 1e-9)) + 1;
  const int nlat = static_cast<int>(std::floor((r[3] - r[1]) / a.resolution_deg + 1e-9)) + 1;
  if (!(r[2] > r[0]) || !(r[3] > r[1])) {
    return FailMsg("--region must be LON0,LAT0,LON1,LAT1 with LON1 > LON0 and LAT1 > LAT0");
  }
  if (static_cast<double>(nlon) * nlat > 2e7)
    return FailMsg("--region/--resolution-deg: grid too large");
  auto grid = LonLatGrid::Create(r[0], r[1], a.resolution_deg, a.resolution_deg, nlon, nlat);
  if (!grid.ok()) return Fail(grid.status());
  const double lon_c = 0.5 * (r[0] + r[2]), lat_c = 0.5 * (r[1] + r[3]);
  AnalyticFlow flow;
  if (a.kind == "zero") {
    flow = ZeroFlow();
  } else if (a.kind == "uniform") {
    flow = a.oscillation_mps != 0
               ? UniformOscillatingFlow(a.u_mps, a.v_mps, a.oscillation_mps, a.oscillation_mps,
                                        a.period_hours * 3600.0, *start)
               : UniformFlow(a.u_mps, a.v_mps);
  } else if (a.kind == "rotation") {
    flow = RigidRotationFlow(lon_c, lat_c, a.omega_rad_per_s);
  } else if (a.kind == "shear") {
    flow = LinearShearFlow(a.shear_per_s, lat_c);
  } else if (a.kind == "double-gyre") {
    flow = DoubleGyreFlow(r[0], r[2], r[1], r[3], a.speed_mps, a.epsilon, a.period_hours * 3600.0,
                          *start);
  } else if (a.kind == "highway") {
    auto band = ParseNumbers(a.band_lat, 2, "--band-lat");
    if (!band.ok()) return Fail(band.status());
    flow = HighwayFlow((*band)[0], (*band)[1], a.u_mps, a.v_mps);
  } else {
    return FailMsg("--kind must be one of double-gyre|uniform|rotation|shear|highway|zero, got '" +
                   a.kind + "'");
  }
  auto field = SampleFlow(flow, *grid, EvenTimes(*start, a.hours * 3600.0, a.step_hours * 3600.0));
  if (!field.ok()) return Fail(field.status());
  if (absl::Status s = WriteCfCurrents(
          *field, a.out,
          {{"title", "Hitchhike analytic flow: " + a.kind}, {"source", "hitchhike synth flow"}});
      !s.ok()) {
    return Fail(s);
  }
  std::printf("wrote %s: %s, %d x %d nodes, %d times\n", a.out.c_str(), a.kind.c_str(), nlon, nlat,
              field->num_times());
  return 0;
}

}  // namespace hh::cli
