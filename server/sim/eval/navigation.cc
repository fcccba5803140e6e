#include "server/sim/eval/navigation.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/planning/common/proto_json.h"
#include "server/planning/common/time_util.h"
#include "server/planning/geo/sphere.h"
#include "server/sim/eval/metrics.h"
#include "server/sim/eval/run_journal.h"
#include "server/sim/synth/forecast_error.h"
#include "storage/fs_util.h"

namespace hh::eval {
namespace {

absl::StatusOr<evalpb::MissionRecord> EvaluateMission(const NavigationRun& run,
                                                      const std::vector<size_t>& start_nodes,
                                                      int index) {
  auto gm = GenerateMission(*run.truth, start_nodes, run.generation, index);
  evalpb::MissionRecord rec;
  rec.set_index(index);
  if (IsInfeasibleMission(gm.status())) {  // skipped, and journaled as such
    rec.set_infeasible(true);
    rec.set_attempts(run.generation.max_attempts);
    return rec;
  }
  if (!gm.ok()) return gm.status();
  const sim::Mission& m = gm->mission;
  rec = StartRecord(*gm, run.track_interval_s);
  auto rmse = MissionForecastRmse(*run.truth, *run.forecasts, m, gm->hindsight.arrival_unix_s,
                                  run.generation.sim);
  if (!rmse.ok()) return rmse.status();
  rec.set_forecast_rmse_mps(*rmse);
  // The controllers of this mission share their multi-time solves (one per forecast arrival).
  sim::ControllerConfig config = run.controller_config;
  config.cache = std::make_shared<sim::SolveCache>();
  for (const std::string& name : run.controllers) {
    auto ctrl = sim::MakeController(name, config);
    if (!ctrl.ok()) return ctrl.status();
    auto r = sim::Simulate(m, *run.truth, *run.forecasts, **ctrl, run.generation.sim);
    if (!r.ok()) {
      return absl::Status(r.status().code(), absl::StrCat("mission ", index, ", controller ", name,
                                                          ": ", r.status().message()));
    }
    *rec.add_runs() = ToControllerRun(name, *r, m, run.track_interval_s);
  }
  return rec;
}

Outcome ToOutcome(const std::string& status) {
  if (status == "success") return Outcome::kSuccess;
  if (status == "stranded") return Outcome::kStranded;
  if (status == "out-of-domain") return Outcome::kOutOfDomain;
  return Outcome::kTimeout;
}

MissionResult ToResult(const evalpb::ControllerRun& r, double rmse) {
  MissionResult out;
  out.outcome = ToOutcome(r.status());
  out.travel_time_s = r.travel_time_hours() * 3600.0;
  out.min_distance_m = r.min_distance_m();
  out.min_distance_deg = r.min_distance_m() / (kEarthRadiusM * kDegToRad);
  out.forecast_rmse_mps = rmse;
  return out;
}

}  // namespace

evalpb::ControllerRun ToControllerRun(const std::string& name, const sim::Result& r,
                                      const sim::Mission& m, double track_interval_s) {
  evalpb::ControllerRun run;
  run.set_controller(name);
  run.set_status(sim::StatusName(r.status));
  const sim::RunOutline outline = sim::OutlineRun(r, track_interval_s);
  run.set_travel_time_hours((outline.end_unix_s - m.start_unix_s) / 3600.0);
  run.set_min_distance_m(r.min_distance_m);
  run.set_forecasts_seen(static_cast<int>(r.forecast_issues_seen.size()));
  for (const sim::TrackSample& s : outline.track) {
    evalpb::Point* p = run.add_track();
    p->set_lon_deg(s.lon_deg);
    p->set_lat_deg(s.lat_deg);
    p->set_hours((s.t_unix_s - m.start_unix_s) / 3600.0);
  }
  return run;
}

evalpb::MissionRecord StartRecord(const GeneratedMission& gm, double track_interval_s) {
  evalpb::MissionRecord rec;
  const sim::Mission& m = gm.mission;
  rec.set_index(gm.index);
  rec.set_start_time(FormatRfc3339(m.start_unix_s));
  rec.set_start_lon_deg(m.start_lon_deg);
  rec.set_start_lat_deg(m.start_lat_deg);
  rec.set_target_lon_deg(m.target.lon_deg);
  rec.set_target_lat_deg(m.target.lat_deg);
  rec.set_target_radius_m(m.target.radius_m);
  rec.set_u_max_mps(m.u_max_mps);
  rec.set_t_max_hours(m.t_max_s / 3600.0);
  rec.set_lead_hours(gm.lead_s / 3600.0);
  rec.set_hindsight_ttr_hours(gm.hindsight_ttr_s / 3600.0);
  rec.set_attempts(gm.attempts);
  *rec.mutable_hindsight() = ToControllerRun("hindsight", gm.hindsight, m, track_interval_s);
  return rec;
}

absl::StatusOr<std::map<int, evalpb::MissionRecord>> ReadJournal(const std::string& path,
                                                                 int missions, std::string* kept) {
  return ReadJournalOf<evalpb::MissionRecord>(path, missions, kept);
}

absl::StatusOr<double> MissionForecastRmse(const FlowField& truth, sim::ForecastSource& forecasts,
                                           const sim::Mission& m, double end_unix_s,
                                           const sim::SimOptions& sim) {
  if (!std::isfinite(end_unix_s)) end_unix_s = m.start_unix_s + m.t_max_s;
  const LonLatGrid& g = truth.grid();
  const double lon_lo = std::min(m.start_lon_deg, m.target.lon_deg) - 0.5;
  const double lon_hi = std::max(m.start_lon_deg, m.target.lon_deg) + 0.5;
  const double lat_lo = std::min(m.start_lat_deg, m.target.lat_deg) - 0.5;
  const double lat_hi = std::max(m.start_lat_deg, m.target.lat_deg) + 0.5;
  const std::vector<double> issues = sim::IssueTimes(m.start_unix_s, end_unix_s, sim);
  double sum = 0;
  int64_t n = 0;
  size_t k = 0;
  std::shared_ptr<const FlowField> cycle;
  for (double t = m.start_unix_s; t <= end_unix_s + 1e-6; t += 3 * 3600.0) {
    bool changed = !cycle;
    while (k + 1 < issues.size() && issues[k + 1] <= t + 1e-6) {
      ++k;
      changed = true;
    }
    if (changed) {
      auto c = forecasts.CycleIssuedAt(issues[k]);
      if (!c.ok()) return c.status();
      cycle = c->flow;
    }
    if (!cycle || !cycle->CoversTime(t) || !truth.CoversTime(t)) continue;
    for (int j = 0; j < g.nlat; ++j) {
      const double lat = g.lat_deg(j);
      if (lat < lat_lo || lat > lat_hi) continue;
      for (int i = 0; i < g.nlon; ++i) {
        const double lon = g.lon_deg(i);
        if (lon < lon_lo || lon > lon_hi || truth.IsLandNode(i, j)) continue;
        if (cycle->IsLandAt(lon, lat)) continue;
        Velocity vt, vf;
        if (!truth.Sample(lon, lat, t, &vt) || !cycle->Sample(lon, lat, t, &vf)) continue;
        sum += (vt.u_mps - vf.u_mps) * (vt.u_mps - vf.u_mps) +
               (vt.v_mps - vf.v_mps) * (vt.v_mps - vf.v_mps);
        ++n;
      }
    }
  }
  if (n == 0) return absl::FailedPreconditionError("no forecast sample over the mission's span");
  return std::sqrt(sum / static_cast<double>(n));
}

evalpb::HindsightConsistency HindsightConsistencyOf(
    const std::vector<evalpb::MissionRecord>& records) {
  std::vector<double> over_arrival, over_lead;
  int naive_faster = 0;
  bool naive_run = false;
  for (const auto& rec : records) {
    const evalpb::ControllerRun& h = rec.hindsight();
    if (h.status() == "success" && h.travel_time_hours() > 0) {
      over_arrival.push_back(rec.hindsight_ttr_hours() / h.travel_time_hours());
    }
    if (rec.lead_hours() > 0) over_lead.push_back(rec.hindsight_ttr_hours() / rec.lead_hours());
    for (const auto& r : rec.runs()) {
      if (r.controller() != "naive") continue;
      naive_run = true;
      if (r.status() == "success" && h.status() == "success" &&
          r.travel_time_hours() < 0.98 * h.travel_time_hours()) {
        ++naive_faster;
      }
    }
  }
  const double nan = std::nan("");
  auto max_of = [&](const std::vector<double>& v) {
    return v.empty() ? nan : *std::max_element(v.begin(), v.end());
  };
  auto min_of = [&](const std::vector<double>& v) {
    return v.empty() ? nan : *std::min_element(v.begin(), v.end());
  };
  evalpb::HindsightConsistency c;
  c.set_missions(static_cast<int32_t>(records.size()));
  c.set_ttr_over_arrival_median(Quantile(over_arrival, 0.5));
  c.set_ttr_over_arrival_p90(Quantile(over_arrival, 0.9));
  c.set_ttr_over_arrival_min(min_of(over_arrival));
  c.set_ttr_over_arrival_max(max_of(over_arrival));
  c.set_ttr_over_lead_median(Quantile(over_lead, 0.5));
  c.set_ttr_over_lead_max(max_of(over_lead));
  c.set_naive_faster_missions(naive_faster);
  c.set_naive_faster_fraction(
      naive_run && !records.empty() ? static_cast<double>(naive_faster) / records.size() : nan);
  return c;
}

evalpb::LeadDistribution LeadDistributionOf(const std::vector<evalpb::MissionRecord>& records) {
  std::vector<double> leads;
  for (const auto& rec : records) leads.push_back(rec.lead_hours());
  evalpb::LeadDistribution d;
  d.set_missions(static_cast<int32_t>(leads.size()));
  d.set_min_hours(Quantile(leads, 0));
  d.set_p10_hours(Quantile(leads, 0.1));
  d.set_median_hours(Quantile(leads, 0.5));
  d.set_p90_hours(Quantile(leads, 0.9));
  d.set_max_hours(Quantile(leads, 1));
  return d;
}

absl::StatusOr<std::vector<evalpb::ControllerSummary>> SummarizeRecords(
    const std::vector<evalpb::MissionRecord>& records,
    const std::vector<std::string>& controllers) {
  return SummarizeRecordsAgainst(records, controllers, "naive");
}

absl::StatusOr<std::vector<evalpb::ControllerSummary>> SummarizeRecordsAgainst(
    const std::vector<evalpb::MissionRecord>& records, const std::vector<std::string>& controllers,
    const std::string& baseline) {
  std::vector<MissionResult> hindsight;
  std::map<std::string, std::vector<MissionResult>> by_name;
  for (const auto& rec : records) {
    hindsight.push_back(ToResult(rec.hindsight(), rec.forecast_rmse_mps()));
    for (const auto& r : rec.runs()) {
      by_name[r.controller()].push_back(ToResult(r, rec.forecast_rmse_mps()));
    }
  }
  std::vector<std::string> names = {"hindsight"};
  names.insert(names.end(), controllers.begin(), controllers.end());
  by_name["hindsight"] = hindsight;
  std::vector<evalpb::ControllerSummary> out;
  for (const std::string& name : names) {
    const auto& results = by_name[name];
    if (results.size() != hindsight.size()) {
      return absl::DataLossError(absl::StrCat("controller ", name, " has ", results.size(),
                                              " runs for ", hindsight.size(), " missions"));
    }
    auto s = Summarize(results, hindsight);
    if (!s.ok()) return s.status();
    evalpb::ControllerSummary cs;
    cs.set_controller(name);
    cs.set_missions(s->missions);
    cs.set_success_rate(s->success_rate);
    cs.set_success_ci95_lo(s->success_ci95_lo);
    cs.set_success_ci95_hi(s->success_ci95_hi);
    cs.set_stranding_rate(s->stranding_rate);
    cs.set_timeout_rate(s->timeout_rate);
    cs.set_out_of_domain_rate(s->out_of_domain_rate);
    cs.set_rho_count(s->rho_count);
    cs.set_rho_mean(s->rho_mean);
    cs.set_rho_median(s->rho_median);
    cs.set_rho_p90(s->rho_p90);
    cs.set_mean_min_distance_m(s->mean_min_distance_m);
    cs.set_mean_min_distance_deg(s->mean_min_distance_deg);
    cs.set_z_vs_naive(std::nan(""));
    cs.set_p_value_vs_naive(std::nan(""));
    const double nan = std::nan("");
    cs.set_stranding_ci95_lo(nan);
    cs.set_stranding_ci95_hi(nan);
    if (auto ci = WilsonInterval(s->strandings, s->missions); ci.ok()) {
      cs.set_stranding_ci95_lo(ci->lo);
      cs.set_stranding_ci95_hi(ci->hi);
    }
    cs.set_baseline(baseline);
    cs.set_z_success_vs_baseline(nan);
    cs.set_p_success_vs_baseline(nan);
    cs.set_z_stranding_vs_baseline(nan);
    cs.set_p_stranding_vs_baseline(nan);
    if (by_name.count(baseline) && name != baseline && !results.empty()) {
      auto base = Summarize(by_name[baseline], hindsight);
      if (!base.ok()) return base.status();
      auto z = OneSidedProportionZTest(s->successes, s->missions, base->successes, base->missions);
      if (!z.ok()) return z.status();
      cs.set_z_success_vs_baseline(z->z);
      cs.set_p_success_vs_baseline(z->p_value);
      if (baseline == "naive") {
        cs.set_z_vs_naive(z->z);
        cs.set_p_value_vs_naive(z->p_value);
      }
      // Stranding, H1: this controller strands less than the baseline.
      auto zs =
          OneSidedProportionZTest(base->strandings, base->missions, s->strandings, s->missions);
      if (!zs.ok()) return zs.status();
      cs.set_z_stranding_vs_baseline(zs->z);
      cs.set_p_stranding_vs_baseline(zs->p_value);
    }
    if (!results.empty()) {
      auto bins = BinByForecastRmse(results, 20);
      if (!bins.ok()) return bins.status();
      for (const RmseBin& b : bins->bins) {
        evalpb::RmseBin* pb = cs.add_success_by_rmse();
        pb->set_lo_mps(b.lo_mps);
        pb->set_hi_mps(b.hi_mps);
        pb->set_count(b.count);
        pb->set_success_rate(b.success_rate);
      }
      cs.set_fit_intercept(bins->fit.intercept);
      cs.set_fit_slope_per_mps(bins->fit.slope_per_mps);
      cs.set_fit_r2(bins->fit.r2);
    }
    out.push_back(std::move(cs));
  }
  return out;
}

absl::Status SetRecordStatistics(const std::vector<evalpb::MissionRecord>& records,
                                 const std::vector<std::string>& controllers,
                                 evalpb::Results* results) {
  auto summaries = SummarizeRecords(records, controllers);
  if (!summaries.ok()) return summaries.status();
  results->clear_controllers();
  for (auto& s : *summaries) *results->add_controllers() = std::move(s);
  *results->mutable_hindsight_consistency() = HindsightConsistencyOf(records);
  *results->mutable_leads() = LeadDistributionOf(records);
  return absl::OkStatus();
}

absl::StatusOr<evalpb::Results> RunMissionRecords(
    const evalpb::RunOptions& options, const std::string& out_dir, int missions, int threads,
    const FlowField& truth, sim::ForecastSource& forecasts, const MissionGenOptions& gen,
    const std::function<absl::StatusOr<evalpb::MissionRecord>(int index)>& evaluate,
    const std::function<void(const Progress&)>& on_progress,
    std::vector<evalpb::MissionRecord>* records) {
  JournaledRun jr;
  jr.out_dir = out_dir;
  jr.options = &options;
  jr.missions = missions;
  jr.threads = threads;
  auto journaled = RunJournaled<evalpb::MissionRecord>(jr, evaluate, on_progress);
  if (!journaled.ok()) return journaled.status();
  evalpb::Results res;
  records->clear();
  for (const auto& [i, rec] : journaled->records) {
    if (rec.infeasible()) {
      res.add_skipped_missions(i);
    } else {
      records->push_back(rec);
    }
  }
  *res.mutable_options() = options;
  res.set_missions(static_cast<int>(records->size()));
  res.set_skipped_infeasible(res.skipped_missions_size());
  res.set_threads(threads);
  res.set_truth_steady(truth.steady());
  res.set_wall_s(journaled->wall_s);
  const int ran = journaled->ran;
  res.set_missions_per_minute(ran > 0 && res.wall_s() > 0 ? ran / (res.wall_s() / 60.0) : 0.0);
  double rmse_sum = 0;
  for (const auto& rec : *records) rmse_sum += rec.forecast_rmse_mps();
  res.set_mean_forecast_rmse_mps(rmse_sum / std::max<size_t>(1, records->size()));
  // Forecast error of every cycle the run could see.
  std::vector<std::vector<LeadStats>> per_cycle;
  for (double issue :
       sim::IssueTimes(gen.window_start_unix_s, gen.window_end_unix_s + gen.t_max_s, gen.sim)) {
    auto c = forecasts.CycleIssuedAt(issue);
    if (!c.ok() || !c->flow) continue;  // no cycle issued yet at the window's start
    auto stats = ForecastErrorByLead(truth, *c->flow, c->issue_unix_s);
    if (stats.ok()) per_cycle.push_back(*std::move(stats));
  }
  for (const LeadStats& s : AverageByLead(per_cycle)) {
    evalpb::LeadError* e = res.add_forecast_error_by_lead();
    e->set_lead_hours(s.lead_h);
    e->set_rmse_mps(s.rmse_mps);
    e->set_vector_correlation(s.vector_correlation);
    e->set_samples(s.samples);
  }
  return res;
}

absl::StatusOr<evalpb::Results> RunNavigation(
    const NavigationRun& run, std::vector<evalpb::MissionRecord>* records,
    const std::function<void(const Progress&)>& on_progress) {
  if (!run.truth || !run.forecasts) return absl::InvalidArgumentError("no truth or forecasts");
  if (run.missions < 1) return absl::InvalidArgumentError("--missions must be >= 1");
  if (run.threads < 1) return absl::InvalidArgumentError("--threads must be >= 1");
  for (const std::string& name : run.controllers) {
    if (auto c = sim::MakeController(name, run.controller_config); !c.ok()) return c.status();
  }
  // Everything that can be checked is checked before anything is written.
  if (absl::Status s = CheckMissionGenOptions(*run.truth, run.generation); !s.ok()) return s;
  auto start_nodes = StartNodes(*run.truth, run.generation);
  if (!start_nodes.ok()) return start_nodes.status();
  auto res = RunMissionRecords(
      run.options, run.out_dir, run.missions, run.threads, *run.truth, *run.forecasts,
      run.generation, [&](int index) { return EvaluateMission(run, *start_nodes, index); },
      on_progress, records);
  if (!res.ok()) return res.status();
  if (absl::Status s = SetRecordStatistics(*records, run.controllers, &*res); !s.ok()) return s;
  return res;
}

}  // namespace hh::eval
