#include "server/sim/eval/fleet.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "absl/strings/str_cat.h"
#include "server/ingest/bathy/distance.h"
#include "server/planning/common/time_util.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/heading.h"
#include "server/sim/eval/metrics.h"
#include "server/sim/eval/navigation.h"
#include "server/sim/stats.h"

namespace hh::eval {
namespace {

constexpr int kDrawsPerVessel = 200;
const double kNaN = std::nan("");

evalpb::FleetRun ToFleetRun(FleetSetting setting, sim::Coordination c, const sim::FleetSimResult& r,
                            double start_unix_s, double track_interval_s) {
  evalpb::FleetRun run;
  run.set_setting(FleetSettingName(setting));
  run.set_coordination(sim::CoordinationName(c));
  run.set_collision(r.collision);
  run.set_disconnected(r.disconnected);
  run.set_lambda2_min(r.lambda2_min);
  run.set_ipm(r.ipm);
  run.set_d_min_m(r.d_min_m);
  run.set_min_pair_m(r.min_pair_m);
  run.set_arrived(r.arrived);
  run.set_lost(r.lost);
  run.set_end_hours((r.end_unix_s - start_unix_s) / 3600.0);
  double c1 = 0;
  int steps = 0;
  for (const sim::FleetStep& s : r.steps) {
    if (s.active == 0) continue;
    c1 += s.mean_c1;
    ++steps;
  }
  run.set_mean_c1(steps > 0 ? c1 / steps : 0.0);
  for (const sim::Result& v : r.vessels) {
    evalpb::FleetVesselRun* vr = run.add_vessels();
    vr->set_status(sim::StatusName(v.status));
    const sim::RunOutline outline = sim::OutlineRun(v, track_interval_s);
    vr->set_travel_time_hours((outline.end_unix_s - start_unix_s) / 3600.0);
    vr->set_min_distance_m(v.min_distance_m);
    for (const sim::TrackSample& s : outline.track) {
      vr->add_hours(static_cast<float>((s.t_unix_s - start_unix_s) / 3600.0));
      vr->add_lon_deg(static_cast<float>(s.lon_deg));
      vr->add_lat_deg(static_cast<float>(s.lat_deg));
    }
  }
  return run;
}

absl::StatusOr<evalpb::FleetMissionRecord> EvaluateFleetMission(
    const FleetEvalRun& run, const std::vector<size_t>& start_nodes, int index) {
  evalpb::FleetMissionRecord rec;
  rec.set_index(index);
  auto gm = GenerateMission(*run.truth, start_nodes, run.generation, index);
  if (IsInfeasibleMission(gm.status())) {
    rec.set_infeasible(true);
    rec.set_attempts(run.generation.max_attempts);
    return rec;
  }
  if (!gm.ok()) return gm.status();
  const sim::Mission& m = gm->mission;
  const MissionGenOptions& g = run.generation;
  const ValueFunction& vf = *gm->truth_value;
  std::map<std::pair<double, double>, double> ttr_of;
  auto accept = [&](double lon, double lat) {
    if (!run.truth->grid().Contains(lon, lat) || run.truth->IsLandAt(lon, lat)) return false;
    if (g.min_land_distance_km > 0 &&
        DistanceToObstacleKm(run.truth->grid(), run.truth->land_mask(), lon, lat) <
            g.min_land_distance_km) {
      return false;
    }
    auto q = QueryPoint(vf, lon, lat, m.start_unix_s);
    if (!q.ok() || !q->reachable || !q->ttr_s) return false;
    if (*q->ttr_s < g.lead_min_s || *q->ttr_s > g.t_max_s) return false;
    ttr_of[{lon, lat}] = *q->ttr_s;
    return true;
  };
  synth::Rng rng(synth::MixSeed(g.seed ^ kFleetStream, static_cast<uint64_t>(index)));
  if (!accept(m.start_lon_deg, m.start_lat_deg)) {
    rec.set_infeasible(true);
    rec.set_attempts(gm->attempts);
    return rec;
  }
  auto starts = DrawFleetStarts({m.start_lon_deg, m.start_lat_deg}, run.vessels, run.spacing_min_m,
                                run.spacing_max_m, accept, rng);
  if (absl::IsFailedPrecondition(starts.status())) {
    rec.set_infeasible(true);
    rec.set_attempts(gm->attempts);
    return rec;
  }
  if (!starts.ok()) return starts.status();
  rec.set_start_time(FormatRfc3339(m.start_unix_s));
  rec.set_target_lon_deg(m.target.lon_deg);
  rec.set_target_lat_deg(m.target.lat_deg);
  rec.set_target_radius_m(m.target.radius_m);
  rec.set_u_max_mps(m.u_max_mps);
  rec.set_t_max_hours(m.t_max_s / 3600.0);
  rec.set_lead_hours(gm->lead_s / 3600.0);
  rec.set_attempts(gm->attempts);
  std::vector<sim::Mission> missions;
  for (const sim::LonLat& p : *starts) {
    rec.add_start_lon_deg(p.lon_deg);
    rec.add_start_lat_deg(p.lat_deg);
    rec.add_start_ttr_hours(ttr_of.at({p.lon_deg, p.lat_deg}) / 3600.0);
    sim::Mission vm = m;
    vm.start_lon_deg = p.lon_deg;
    vm.start_lat_deg = p.lat_deg;
    missions.push_back(vm);
  }
  const bool fc = std::find(run.settings.begin(), run.settings.end(), FleetSetting::kFcHc) !=
                  run.settings.end();
  if (fc) {
    auto rmse =
        MissionForecastRmse(*run.truth, *run.forecasts, m, gm->hindsight.arrival_unix_s, g.sim);
    if (!rmse.ok()) return rmse.status();
    rec.set_forecast_rmse_mps(*rmse);
  }
  sim::ControllerConfig config = run.controller_config;
  config.cache = std::make_shared<sim::SolveCache>();
  sim::TruthSource truth_source(run.truth);
  for (FleetSetting setting : run.settings) {
    for (sim::Coordination c : run.coordinations) {
      std::vector<std::unique_ptr<sim::Controller>> owned;
      std::vector<sim::Controller*> policies;
      for (size_t k = 0; k < missions.size(); ++k) {
        if (setting == FleetSetting::kHcHc) {
          owned.push_back(std::make_unique<FixedValueController>(gm->truth_value));
        } else {
          auto ctrl = sim::MakeController("mtr", config);
          if (!ctrl.ok()) return ctrl.status();
          owned.push_back(*std::move(ctrl));
        }
        policies.push_back(owned.back().get());
      }
      sim::FleetSimOptions o = run.sim;
      o.sim = g.sim;
      o.coordination = c;
      sim::ForecastSource& src = setting == FleetSetting::kHcHc
                                     ? static_cast<sim::ForecastSource&>(truth_source)
                                     : *run.forecasts;
      auto r = sim::SimulateFleet(missions, *run.truth, src, policies, o);
      if (!r.ok()) {
        return absl::Status(r.status().code(),
                            absl::StrCat("mission ", index, ", ", FleetSettingName(setting), " ",
                                         sim::CoordinationName(c), ": ", r.status().message()));
      }
      *rec.add_runs() = ToFleetRun(setting, c, *r, m.start_unix_s, run.track_interval_s);
    }
  }
  return rec;
}

double Mean(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double Sd(const std::vector<double>& v) {
  if (v.size() < 2) return kNaN;
  const double m = Mean(v);
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
}

struct Group {
  int n = 0, collisions = 0, disconnections = 0, vessels = 0, arrived = 0;
  std::vector<double> ipm, lambda2, d_min, c1;
};

double WelchP(const std::vector<double>& a, const std::vector<double>& b) {
  auto w = sim::WelchTTest(a, b);
  return w.ok() ? w->p_two_sided : kNaN;
}

}  // namespace

std::string FleetSettingName(FleetSetting s) {
  return s == FleetSetting::kHcHc ? "hc-hc" : "fc-hc";
}

absl::StatusOr<FleetSetting> ParseFleetSetting(const std::string& name) {
  if (name == "hc-hc") return FleetSetting::kHcHc;
  if (name == "fc-hc") return FleetSetting::kFcHc;
  return absl::InvalidArgumentError(
      absl::StrCat("unknown setting '", name, "' (known: hc-hc, fc-hc)"));
}

absl::StatusOr<std::vector<sim::LonLat>> DrawFleetStarts(
    const sim::LonLat& first, int vessels, double spacing_min_m, double spacing_max_m,
    const std::function<bool(double, double)>& accept, synth::Rng& rng) {
  if (vessels < 1 || !(spacing_min_m > 0) || !(spacing_max_m >= spacing_min_m)) {
    return absl::InvalidArgumentError(absl::StrCat("a fleet of ", vessels, " vessels with spacing ",
                                                   spacing_min_m, "..", spacing_max_m,
                                                   " m (needs >= 1 vessel and 0 < min <= max)"));
  }
  std::vector<sim::LonLat> out = {first};
  while (static_cast<int>(out.size()) < vessels) {
    bool placed = false;
    for (int draw = 0; draw < kDrawsPerVessel && !placed; ++draw) {
      const sim::LonLat& parent = out[static_cast<size_t>(rng.Uniform() * out.size())];
      const double bearing = rng.Uniform(0, 360);
      const double d = rng.Uniform(spacing_min_m, spacing_max_m);
      sim::LonLat p;
      DestinationPoint(parent.lon_deg, parent.lat_deg, bearing, d, &p.lon_deg, &p.lat_deg);
      bool apart = true;
      for (const sim::LonLat& q : out) {
        apart &= GreatCircleDistanceM(p.lon_deg, p.lat_deg, q.lon_deg, q.lat_deg) >= spacing_min_m;
      }
      if (apart && accept(p.lon_deg, p.lat_deg)) {
        out.push_back(p);
        placed = true;
      }
    }
    if (!placed) {
      return absl::FailedPreconditionError(absl::StrCat(
          "no place for vessel ", out.size(), " of ", vessels, " in ", kDrawsPerVessel, " draws"));
    }
  }
  return out;
}

absl::StatusOr<std::vector<evalpb::FleetSummary>> SummarizeFleetRecords(
    const std::vector<evalpb::FleetMissionRecord>& records,
    const std::vector<std::string>& settings, const std::vector<std::string>& coordinations) {
  std::map<std::pair<std::string, std::string>, Group> groups;
  for (const auto& rec : records) {
    for (const evalpb::FleetRun& r : rec.runs()) {
      Group& gr = groups[{r.setting(), r.coordination()}];
      ++gr.n;
      gr.collisions += r.collision();
      gr.disconnections += r.disconnected();
      if (std::isfinite(r.ipm())) gr.ipm.push_back(r.ipm());
      if (std::isfinite(r.lambda2_min())) gr.lambda2.push_back(r.lambda2_min());
      if (std::isfinite(r.d_min_m())) gr.d_min.push_back(r.d_min_m());
      gr.c1.push_back(r.mean_c1());
      gr.vessels += r.vessels_size();
      gr.arrived += r.arrived();
    }
  }
  std::vector<evalpb::FleetSummary> out;
  for (const std::string& s : settings) {
    const auto lisic_it = groups.find({s, "lisic"});
    for (const std::string& c : coordinations) {
      const Group& gr = groups[{s, c}];
      if (gr.n != static_cast<int>(records.size())) {
        return absl::DataLossError(
            absl::StrCat(s, " ", c, " has ", gr.n, " runs for ", records.size(), " missions"));
      }
      evalpb::FleetSummary fs;
      fs.set_setting(s);
      fs.set_coordination(c);
      fs.set_missions(gr.n);
      const double n = gr.n;
      fs.set_collision_rate(gr.n ? gr.collisions / n : kNaN);
      fs.set_disconnection_rate(gr.n ? gr.disconnections / n : kNaN);
      auto ci = sim::WilsonInterval(gr.collisions, gr.n);
      auto di = sim::WilsonInterval(gr.disconnections, gr.n);
      if (!ci.ok()) return ci.status();
      if (!di.ok()) return di.status();
      fs.set_collision_ci95_lo(ci->lo);
      fs.set_collision_ci95_hi(ci->hi);
      fs.set_disconnection_ci95_lo(di->lo);
      fs.set_disconnection_ci95_hi(di->hi);
      fs.set_mean_ipm(Mean(gr.ipm));
      fs.set_sd_ipm(Sd(gr.ipm));
      fs.set_mean_lambda2_min(Mean(gr.lambda2));
      fs.set_sd_lambda2_min(Sd(gr.lambda2));
      fs.set_mean_d_min_m(Mean(gr.d_min));
      fs.set_sd_d_min_m(Sd(gr.d_min));
      fs.set_vessel_arrival_rate(gr.vessels ? static_cast<double>(gr.arrived) / gr.vessels : kNaN);
      fs.set_mean_c1(Mean(gr.c1));
      fs.set_p_collision_vs_lisic(kNaN);
      fs.set_p_disconnection_vs_lisic(kNaN);
      fs.set_p_ipm_vs_lisic(kNaN);
      fs.set_p_lambda2_min_vs_lisic(kNaN);
      fs.set_p_d_min_vs_lisic(kNaN);
      if (c != "lisic" && lisic_it != groups.end() && gr.n > 0) {
        const Group& li = lisic_it->second;
        auto zc = OneSidedProportionZTest(gr.collisions, gr.n, li.collisions, li.n);
        auto zd = OneSidedProportionZTest(gr.disconnections, gr.n, li.disconnections, li.n);
        if (!zc.ok()) return zc.status();
        if (!zd.ok()) return zd.status();
        fs.set_p_collision_vs_lisic(zc->p_value);
        fs.set_p_disconnection_vs_lisic(zd->p_value);
        fs.set_p_ipm_vs_lisic(WelchP(gr.ipm, li.ipm));
        fs.set_p_lambda2_min_vs_lisic(WelchP(gr.lambda2, li.lambda2));
        fs.set_p_d_min_vs_lisic(WelchP(gr.d_min, li.d_min));
      }
      out.push_back(std::move(fs));
    }
  }
  return out;
}

absl::StatusOr<evalpb::FleetResults> RunFleetEval(
    const FleetEvalRun& run, std::vector<evalpb::FleetMissionRecord>* records,
    const std::function<void(const Progress&)>& on_progress) {
  if (!run.truth) return absl::InvalidArgumentError("no truth");
  if (run.missions < 1) return absl::InvalidArgumentError("--missions must be >= 1");
  if (run.threads < 1) return absl::InvalidArgumentError("--threads must be >= 1");
  if (run.vessels < 2) return absl::InvalidArgumentError("--vessels must be >= 2");
  if (run.settings.empty() || run.coordinations.empty()) {
    return absl::InvalidArgumentError("no settings or no coordinations to run");
  }
  const bool fc = std::find(run.settings.begin(), run.settings.end(), FleetSetting::kFcHc) !=
                  run.settings.end();
  if (fc && !run.forecasts) return absl::InvalidArgumentError("fc-hc needs forecasts");
  if (!(run.spacing_min_m > run.sim.flocking.r_coll_m) ||
      !(run.spacing_max_m < run.sim.flocking.r_com_m) ||
      !(run.spacing_max_m >= run.spacing_min_m)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "start spacing ", run.spacing_min_m, "..", run.spacing_max_m,
        " m must lie in (R_coll, R_com) = (", run.sim.flocking.r_coll_m, ", ",
        run.sim.flocking.r_com_m, ") m so that the fleet starts connected and collision-free"));
  }
  if (!(run.track_interval_s > 0)) return absl::InvalidArgumentError("track interval must be > 0");
  if (absl::Status s = fleet::CheckFlockingOptions(run.sim.flocking); !s.ok()) return s;
  if (absl::Status s = fleet::CheckReactiveOptions(run.sim.reactive); !s.ok()) return s;
  if (absl::Status s = CheckMissionGenOptions(*run.truth, run.generation); !s.ok()) return s;
  auto start_nodes = StartNodes(*run.truth, run.generation);
  if (!start_nodes.ok()) return start_nodes.status();
  JournaledRun jr;
  jr.out_dir = run.out_dir;
  jr.options = &run.options;
  jr.missions = run.missions;
  jr.threads = run.threads;
  auto outcome = RunJournaled<evalpb::FleetMissionRecord>(
      jr, [&](int index) { return EvaluateFleetMission(run, *start_nodes, index); }, on_progress);
  if (!outcome.ok()) return outcome.status();
  records->clear();
  evalpb::FleetResults res;
  for (auto& [i, rec] : outcome->records) {
    if (rec.infeasible()) {
      res.add_skipped_missions(i);
    } else {
      records->push_back(rec);
    }
  }
  *res.mutable_options() = run.options;
  res.set_missions(static_cast<int>(records->size()));
  res.set_skipped_infeasible(res.skipped_missions_size());
  res.set_threads(run.threads);
  res.set_wall_s(outcome->wall_s);
  res.set_missions_per_minute(
      outcome->ran > 0 && outcome->wall_s > 0 ? outcome->ran / (outcome->wall_s / 60.0) : 0.0);
  double rmse = 0;
  for (const auto& rec : *records) rmse += rec.forecast_rmse_mps();
  res.set_mean_forecast_rmse_mps(fc ? rmse / std::max<size_t>(1, records->size()) : kNaN);
  std::vector<std::string> settings, coordinations;
  for (FleetSetting s : run.settings) settings.push_back(FleetSettingName(s));
  for (sim::Coordination c : run.coordinations) coordinations.push_back(sim::CoordinationName(c));
  auto summaries = SummarizeFleetRecords(*records, settings, coordinations);
  if (!summaries.ok()) return summaries.status();
  for (auto& s : *summaries) *res.add_summaries() = std::move(s);
  return res;
}

}  // namespace hh::eval
