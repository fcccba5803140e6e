#include "server/sim/eval/safety.h"

#include <cmath>
#include <map>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "server/sim/controllers.h"
#include "server/sim/eval/metrics.h"
#include "server/sim/kinematics.h"
#include "server/sim/synth/random.h"

namespace hh::eval {
namespace {

// The thrust of a controller's policy for the risk query (see the contract).
sim::ThrustPolicy RiskPolicy(std::string_view name, std::shared_ptr<const ValueFunction> vf,
                             std::shared_ptr<const FlowField> chart,
                             std::shared_ptr<const FlowField> forecast, double u_max_mps,
                             const sim::EscapeOptions& escape) {
  if (name == "floating") return sim::ThrustPolicy();
  sim::ThrustPolicy planned = vf ? sim::ValueFunctionPolicy(*vf, u_max_mps) : sim::ThrustPolicy();
  // The value function must outlive the policy: the lambda holds it.
  auto follow = [vf, planned](double lon, double lat, double t) {
    return planned ? planned(lon, lat, t) : Velocity{};
  };
  if (name != "switching" && name != "switching-obstacles") return follow;
  return [follow, chart, forecast, u_max_mps, escape](double lon, double lat, double t) {
    Velocity current;
    if (!forecast || !forecast->Sample(lon, lat, t, &current)) current = Velocity{};
    if (auto c = sim::EscapeControl(*chart, lon, lat, current, u_max_mps, escape)) {
      return sim::ThrustMps(u_max_mps, c->thrust_fraction, c->heading_deg);
    }
    return follow(lon, lat, t);
  };
}

absl::StatusOr<evalpb::RiskQuery> QueryRisk(const SafetyRun& run, const std::string& name,
                                            const sim::Mission& m, int index,
                                            const sim::ControllerConfig& config,
                                            const evalpb::ControllerRun& truth_run) {
  const double issue =
      sim::IssueTimes(m.start_unix_s, m.start_unix_s, run.generation.base.sim).front();
  auto obstacle_cycle = run.obstacle_forecasts->CycleIssuedAt(issue);
  if (!obstacle_cycle.ok()) return obstacle_cycle.status();
  if (!obstacle_cycle->flow) return absl::FailedPreconditionError("no forecast at the start");
  std::shared_ptr<const ValueFunction> vf;
  std::shared_ptr<const FlowField> seen = obstacle_cycle->flow;
  if (name != "floating") {
    sim::ForecastCycle plan_cycle = *obstacle_cycle;
    if (!PlansWithObstacles(name)) {
      auto plain = run.forecasts->CycleIssuedAt(issue);
      if (!plain.ok()) return plain.status();
      plan_cycle = *std::move(plain);
      seen = plan_cycle.flow;
    }
    // The controller's first plan (now = 0 before its first decision): a cache hit.
    auto planned = sim::PlanMultiTime(plan_cycle, m, 0, config.solver, config.cache.get());
    if (!planned.ok()) return planned.status();
    vf = *std::move(planned);
  }
  const sim::ThrustPolicy policy = RiskPolicy(name, vf, run.truth, seen, m.u_max_mps, run.escape);
  const int members = run.risk.members;
  const uint64_t seed =
      synth::MixSeed(run.generation.base.seed ^ 0x5afe7ULL, static_cast<uint64_t>(index));
  const sim::ErrorModel errors = sim::FourierErrorModel(
      run.risk_error_rmse_mps, seed, m.start_lon_deg, m.start_lat_deg, m.start_unix_s, members);
  auto risk = sim::EstimateStrandingRisk(*obstacle_cycle->flow, policy, errors, m.start_lon_deg,
                                         m.start_lat_deg, m.start_unix_s, run.risk);
  if (!risk.ok()) return risk.status();
  evalpb::RiskQuery q;
  q.set_probability(risk->probability);
  q.set_probability_ci95_lo(risk->probability_ci95.lo);
  q.set_probability_ci95_hi(risk->probability_ci95.hi);
  q.set_members(risk->members);
  q.set_stranded_members(risk->stranded);
  q.set_horizon_hours(run.risk.horizon_s / 3600);
  q.set_forecast_time_to_strand_hours(
      risk->forecast_time_to_strand_s ? *risk->forecast_time_to_strand_s / 3600 : std::nan(""));
  q.set_stranded_within_horizon(truth_run.status() == "stranded" &&
                                truth_run.travel_time_hours() <= q.horizon_hours() + 1e-9);
  return q;
}

absl::StatusOr<evalpb::MissionRecord> EvaluateSafetyMission(const SafetyRun& run,
                                                            const SafetyNodes& nodes, int index) {
  auto gm = GenerateSafetyMission(*run.truth, nodes, run.generation, index);
  if (IsInfeasibleMission(gm.status())) {
    evalpb::MissionRecord rec;
    rec.set_index(index);
    rec.set_infeasible(true);
    rec.set_attempts(run.generation.base.max_attempts);
    return rec;
  }
  if (!gm.ok()) return gm.status();
  const sim::Mission& m = gm->mission;
  evalpb::MissionRecord rec = StartRecord(*gm, run.track_interval_s);
  auto rmse = MissionForecastRmse(*run.truth, *run.forecasts, m, gm->hindsight.arrival_unix_s,
                                  run.generation.base.sim);
  if (!rmse.ok()) return rmse.status();
  rec.set_forecast_rmse_mps(*rmse);
  sim::ControllerConfig config = run.controller_config;
  config.cache = std::make_shared<sim::SolveCache>();
  for (const std::string& name : run.controllers) {
    auto ctrl = MakeSafetyController(name, config, run.truth, run.escape);
    if (!ctrl.ok()) return ctrl.status();
    sim::ForecastSource& source =
        PlansWithObstacles(name) ? *run.obstacle_forecasts : *run.forecasts;
    auto r = sim::Simulate(m, *run.truth, source, **ctrl, run.generation.base.sim);
    if (!r.ok()) {
      return absl::Status(r.status().code(), absl::StrCat("mission ", index, ", controller ", name,
                                                          ": ", r.status().message()));
    }
    evalpb::ControllerRun cr = ToControllerRun(name, *r, m, run.track_interval_s);
    auto risk = QueryRisk(run, name, m, index, config, cr);
    if (!risk.ok()) {
      return absl::Status(risk.status().code(),
                          absl::StrCat("mission ", index, ", controller ", name,
                                       ", stranding risk: ", risk.status().message()));
    }
    *cr.mutable_risk() = *std::move(risk);
    *rec.add_runs() = std::move(cr);
  }
  return rec;
}

}  // namespace

const std::vector<std::string>& SafetyControllerNames() {
  static const std::vector<std::string> kNames = {"mtr", "mtr-no-obstacles", "switching",
                                                  "switching-obstacles", "floating"};
  return kNames;
}

bool PlansWithObstacles(std::string_view name) {
  return name == "mtr" || name == "switching-obstacles";
}

absl::StatusOr<std::unique_ptr<sim::Controller>> MakeSafetyController(
    std::string_view name, const sim::ControllerConfig& config,
    std::shared_ptr<const FlowField> obstacles, const sim::EscapeOptions& escape) {
  auto mtr = [&](std::string n) {
    auto c = std::make_unique<sim::MtrController>(config.solver, std::move(n));
    c->set_solve_cache(config.cache);
    return c;
  };
  if (name == "mtr" || name == "mtr-no-obstacles") return mtr(std::string(name));
  if (name == "floating") return std::make_unique<sim::FloatingController>();
  if (name == "switching" || name == "switching-obstacles") {
    if (!obstacles) return absl::InvalidArgumentError("a switching controller needs a chart");
    return std::make_unique<sim::SwitchingController>(
        mtr(name == "switching" ? "mtr-no-obstacles" : "mtr"), std::move(obstacles),
        std::string(name), escape);
  }
  return absl::InvalidArgumentError(
      absl::StrCat("unknown safety controller \"", std::string(name),
                   "\" (known: ", absl::StrJoin(SafetyControllerNames(), ", "), ")"));
}

absl::Status SetReliability(const std::vector<evalpb::MissionRecord>& records,
                            const std::vector<std::string>& controllers, evalpb::Results* results) {
  std::vector<ReliabilityPoint> all;
  std::map<std::string, std::vector<ReliabilityPoint>> by_name;
  for (const auto& rec : records) {
    for (const auto& r : rec.runs()) {
      if (!r.has_risk()) continue;
      // Arrived within the horizon: the truth run stopped there, so whether it would have
      // stranded later in the horizon (as the risk query's tracks may) is unknown.
      if (r.status() == "success" && r.travel_time_hours() <= r.risk().horizon_hours()) continue;
      const ReliabilityPoint p{r.risk().probability(), r.risk().stranded_within_horizon()};
      all.push_back(p);
      by_name[r.controller()].push_back(p);
    }
  }
  auto bins = ReliabilityTable(all, 5);
  if (!bins.ok()) return bins.status();
  results->clear_reliability();
  for (const ReliabilityBinStats& b : *bins) {
    evalpb::ReliabilityBin* pb = results->add_reliability();
    pb->set_lo(b.lo);
    pb->set_hi(b.hi);
    pb->set_count(b.count);
    pb->set_mean_predicted(b.mean_predicted);
    pb->set_stranded(b.observed);
    pb->set_observed_frequency(b.observed_frequency);
    pb->set_observed_ci95_lo(b.observed_ci95_lo);
    pb->set_observed_ci95_hi(b.observed_ci95_hi);
  }
  results->clear_reliability_by_controller();
  for (const std::string& name : controllers) {
    const std::vector<ReliabilityPoint>& pts = by_name[name];
    evalpb::PolicyReliability* pr = results->add_reliability_by_controller();
    pr->set_controller(name);
    pr->set_count(static_cast<int>(pts.size()));
    double predicted = 0, observed = 0;
    for (const auto& p : pts) {
      predicted += p.predicted;
      observed += p.observed;
    }
    const double n = static_cast<double>(pts.size());
    pr->set_mean_predicted(pts.empty() ? std::nan("") : predicted / n);
    pr->set_observed_frequency(pts.empty() ? std::nan("") : observed / n);
    pr->set_brier_score(BrierScore(pts));
  }
  return absl::OkStatus();
}

absl::StatusOr<evalpb::Results> RunSafety(const SafetyRun& run,
                                          std::vector<evalpb::MissionRecord>* records,
                                          const std::function<void(const Progress&)>& on_progress) {
  if (!run.truth || !run.forecasts || !run.obstacle_forecasts) {
    return absl::InvalidArgumentError("no truth or forecasts");
  }
  if (run.missions < 1) return absl::InvalidArgumentError("--missions must be >= 1");
  if (run.threads < 1) return absl::InvalidArgumentError("--threads must be >= 1");
  if (run.controllers.empty()) return absl::InvalidArgumentError("no controllers");
  for (const std::string& name : run.controllers) {
    auto c = MakeSafetyController(name, run.controller_config, run.truth, run.escape);
    if (!c.ok()) return c.status();
  }
  if (run.risk.members < 1 || !(run.risk.horizon_s > 0) || !(run.risk_error_rmse_mps >= 0)) {
    return absl::InvalidArgumentError(
        "the risk query needs members >= 1, a horizon > 0 and an error RMSE >= 0");
  }
  if (!(run.escape.escape_distance_m >= 0) || !(run.escape.step_s > 0)) {
    return absl::InvalidArgumentError("the escape needs a distance >= 0 and a step > 0");
  }
  if (absl::Status s = CheckSafetyMissionOptions(*run.truth, run.generation); !s.ok()) return s;
  auto nodes = SafetyMissionNodes(*run.truth, run.generation);
  if (!nodes.ok()) return nodes.status();
  auto results = RunMissionRecords(
      run.options, run.out_dir, run.missions, run.threads, *run.truth, *run.forecasts,
      run.generation.base, [&](int index) { return EvaluateSafetyMission(run, *nodes, index); },
      on_progress, records);
  if (!results.ok()) return results.status();
  evalpb::Results& res = *results;
  auto summaries = SummarizeRecordsAgainst(*records, run.controllers, kSafetyBaseline);
  if (!summaries.ok()) return summaries.status();
  for (auto& s : *summaries) *res.add_controllers() = std::move(s);
  *res.mutable_hindsight_consistency() = HindsightConsistencyOf(*records);
  *res.mutable_leads() = LeadDistributionOf(*records);
  if (absl::Status s = SetReliability(*records, run.controllers, &res); !s.ok()) return s;
  return res;
}

}  // namespace hh::eval
