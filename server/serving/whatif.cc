#include "server/serving/whatif.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "server/planning/geo/geojson.h"
#include "server/planning/geo/sphere.h"
#include "server/serving/names.h"
#include "server/serving/scheduler.h"
#include "server/sim/controller_factory.h"
#include "server/sim/ensemble.h"
#include "server/sim/listed_source.h"
#include "server/sim/simulator.h"

namespace hh::serving {

namespace v1 = hitchhike::v1;

namespace {

constexpr double kDefaultTMaxHours = 150;
constexpr double kDefaultDtS = 600;
constexpr double kMinDtS = 60, kMaxDtS = 3600;
constexpr double kMaxErrorRmseMps = 5;

double NowS() { return absl::ToDoubleSeconds(absl::Now() - absl::UnixEpoch()); }

storage::Region TargetRegion(double lon, double lat, double radius_m) {
  const double dlat = radius_m / (kEarthRadiusM * kDegToRad);
  const double coslat = std::max(0.01, std::cos(lat * kDegToRad));
  const double dlon = dlat / coslat;
  return storage::Region{lon - dlon, lon + dlon, lat - dlat, lat + dlat};
}

std::string TimeText(double t) {
  return absl::FormatTime("%Y-%m-%dT%H:%M:%SZ", absl::FromUnixSeconds(std::llround(t)),
                          absl::UTCTimeZone());
}

// The catalogued forecasts as they would have been issued.
// The plan's catalogued cycles as issued; a start before the oldest kept cycle uses that one.
sim::ListedSource CatalogSource(const WhatIfPlan& plan) {
  std::vector<sim::ListedCycle> cycles;
  for (const storage::ForecastEntry& e : plan.cycles) cycles.push_back({e.id, e.issue_unix_s});
  return sim::ListedSource(
      "the catalogue", std::move(cycles),
      [&plan](size_t k) { return plan.load(plan.cycles[k].id); },
      sim::ListedSource::BeforeFirst::kOldest);
}

// Wraps a controller: reports the run's progress at every step and stops work on cancel (a
// cancelled run drifts without solving until the simulator returns, which is immediate).
class Watched : public sim::Controller {
 public:
  Watched(sim::Controller* inner, const std::atomic<bool>* cancel,
          std::function<void(double)> progress)
      : inner_(inner), cancel_(cancel), progress_(std::move(progress)) {}
  std::string name() const override { return inner_->name(); }
  absl::Status OnForecast(const sim::ForecastCycle& c, const sim::Mission& m) override {
    if (cancelled()) return absl::CancelledError("what-if cancelled");
    return inner_->OnForecast(c, m);
  }
  sim::Control Decide(const sim::VesselState& s, const sim::Mission& m) override {
    if (progress_) progress_(std::clamp((s.t_unix_s - m.start_unix_s) / m.t_max_s, 0.0, 0.999));
    if (cancelled()) return sim::Control{};
    return inner_->Decide(s, m);
  }
  bool cancelled() const { return cancel_ != nullptr && cancel_->load(); }

 private:
  sim::Controller* inner_;
  const std::atomic<bool>* cancel_;
  std::function<void(double)> progress_;
};

absl::Status Invalid(const std::string& msg) { return absl::InvalidArgumentError(msg); }

}  // namespace

std::string TrackGeoJson(const std::vector<double>& lon, const std::vector<double>& lat,
                         const std::vector<double>& t, int start_index, int member,
                         const std::string& status) {
  std::string times;
  for (size_t i = 0; i < t.size(); ++i) absl::StrAppendFormat(&times, "%s%.0f", i ? "," : "", t[i]);
  // A run that starts inside the target has one position; the writer repeats it.
  return LineStringFeature(
      lon, lat, /*decimals=*/6,
      absl::StrCat(R"({"start_index":)", start_index, R"(,"member":)", member, R"(,"status":")",
                   status, R"(","times_unix_s":[)", times, "]}"));
}

absl::StatusOr<WhatIfPlan> PrepareWhatIf(const v1::CreateWhatIfRequest& r,
                                         const WhatIfTarget& target, const WhatIfCatalog& catalog,
                                         const WhatIfLimits& limits, double now) {
  WhatIfPlan p;
  p.mission = target.mission;
  p.controller = r.controller().empty() ? "mtr" : r.controller();
  if (auto c = sim::MakeController(p.controller); !c.ok()) {
    return Invalid(absl::StrCat("controller: ", c.status().message()));
  }
  p.target_lon_deg = target.lon_deg;
  p.target_lat_deg = target.lat_deg;
  p.target_radius_m = target.radius_m;
  if (!(target.radius_m > 0)) return Invalid("the target radius must be > 0");
  if (!std::isfinite(r.u_max_mps()) || r.u_max_mps() < 0) {
    return Invalid(
        absl::StrFormat("u_max_mps must be >= 0 (0: the mission's), got %g", r.u_max_mps()));
  }
  p.u_max_mps = r.u_max_mps() > 0 ? r.u_max_mps() : target.u_max_mps;
  if (!(p.u_max_mps > 0) || p.u_max_mps > 10) {
    return Invalid(
        absl::StrFormat("u_max_mps must be in (0, 10] after defaults, got %g", p.u_max_mps));
  }
  const double t_max_h = r.t_max_hours() == 0 ? kDefaultTMaxHours : r.t_max_hours();
  if (!(t_max_h > 0) || t_max_h > limits.max_t_max_hours) {
    return Invalid(absl::StrFormat("t_max_hours must be in (0, %g], got %g", limits.max_t_max_hours,
                                   r.t_max_hours()));
  }
  p.t_max_s = t_max_h * 3600;
  p.dt_s = r.dt_s() == 0 ? kDefaultDtS : r.dt_s();
  if (!(p.dt_s >= kMinDtS && p.dt_s <= kMaxDtS)) {
    return Invalid(absl::StrFormat("dt_s must be in [%g, %g], got %g", kMinDtS, kMaxDtS, r.dt_s()));
  }
  const v1::WhatIfEnsemble& ens = r.ensemble();
  if (ens.members() < 0 || ens.members() > limits.max_members) {
    return Invalid(absl::StrFormat("ensemble.members must be in [0, %d], got %d",
                                   limits.max_members, ens.members()));
  }
  if (!std::isfinite(ens.error_rmse_mps()) || ens.error_rmse_mps() < 0 ||
      ens.error_rmse_mps() > kMaxErrorRmseMps) {
    return Invalid(absl::StrFormat("ensemble.error_rmse_mps must be in [0, %g], got %g",
                                   kMaxErrorRmseMps, ens.error_rmse_mps()));
  }
  if (ens.error_rmse_mps() > 0 && ens.members() < 2) {
    return Invalid("ensemble.error_rmse_mps needs ensemble.members >= 2 (member 0 is unperturbed)");
  }
  p.members = ens.members() > 1 ? ens.members() : 0;
  p.error_rmse_mps = ens.error_rmse_mps();
  p.seed = ens.seed();
  if (r.starts().empty()) return Invalid("starts must hold at least one start");
  const int64_t runs = static_cast<int64_t>(r.starts_size()) * std::max<int64_t>(1, ens.members());
  if (runs > limits.max_runs) {
    return Invalid(absl::StrFormat(
        "starts * ensemble.members = %d runs, more than the limit of %d per what-if", runs,
        limits.max_runs));
  }

  // The truth: the newest catalogued forecast covering the target disk.
  const storage::Region box = TargetRegion(target.lon_deg, target.lat_deg, target.radius_m);
  for (const storage::ForecastEntry& e : catalog.entries) {
    if (storage::EntryCoversRegion(e, box)) p.cycles.push_back(e);
  }
  if (p.cycles.empty()) {
    return absl::FailedPreconditionError(
        "no catalogued forecast covers the mission's target disk; a what-if needs one");
  }
  p.load = catalog.load;
  p.truth_id = p.cycles.front().id;
  auto truth = catalog.load(p.truth_id);
  if (!truth.ok()) return truth.status();
  p.truth = *std::move(truth);
  const FlowField& f = *p.truth;
  for (int i = 0; i < r.starts_size(); ++i) {
    const v1::WhatIfStart& s = r.starts(i);
    WhatIfPlan::Start st{s.lon_deg(), s.lat_deg(),
                         s.has_start_time() ? ToUnixSeconds(s.start_time()) : now};
    const std::string field = absl::StrCat("starts[", i, "]");
    if (!std::isfinite(st.lon_deg) || !std::isfinite(st.lat_deg) ||
        !f.grid().Contains(st.lon_deg, st.lat_deg)) {
      return Invalid(absl::StrFormat(
          "%s (%g, %g) is outside the grid of the truth forecast %s (lon %g..%g, lat %g..%g)",
          field, st.lon_deg, st.lat_deg, p.truth_id, f.grid().lon0_deg, f.grid().lon_max_deg(),
          f.grid().lat0_deg, f.grid().lat_max_deg()));
    }
    if (f.IsLandAt(st.lon_deg, st.lat_deg)) {
      return Invalid(
          absl::StrFormat("%s (%g, %g) is on land or an obstacle", field, st.lon_deg, st.lat_deg));
    }
    if (!f.CoversTime(st.t_unix_s)) {
      return Invalid(absl::StrFormat(
          "%s.start_time %s is outside the valid times of the truth forecast %s (%s .. %s)", field,
          TimeText(st.t_unix_s), p.truth_id, TimeText(f.times_unix_s().front()),
          TimeText(f.times_unix_s().back())));
    }
    p.starts.push_back(st);
  }
  return p;
}

absl::StatusOr<v1::WhatIfResult> RunWhatIf(const WhatIfPlan& plan, const std::atomic<bool>* cancel,
                                           const WhatIfProgress& progress) {
  v1::WhatIfResult out;
  out.set_mission(plan.mission);
  out.set_controller(plan.controller);
  out.set_u_max_mps(plan.u_max_mps);
  out.set_truth_forecast_id(plan.truth_id);
  out.set_truth_steady(plan.truth->steady());
  sim::ControllerConfig cc;
  cc.solver = plan.solver;
  cc.solver.threads = 1;
  cc.solver.cancel = cancel;
  // Every run sees the same catalogued cycles, so runs from the same start time (an ensemble's
  // members, above all) share their multi-time solves.
  cc.cache = std::make_shared<sim::SolveCache>();
  const int members = std::max(1, plan.members);
  const int n = static_cast<int>(plan.starts.size());
  int done = 0, successes = 0;
  double success_hours = 0;
  auto cancelled = [&] { return cancel != nullptr && cancel->load(); };
  for (int k = 0; k < members; ++k) {
    if (cancelled()) return absl::CancelledError("what-if cancelled");
    std::shared_ptr<const FlowField> truth = plan.truth;
    if (k > 0) {
      auto pf = sim::PerturbFlow(*plan.truth, plan.error_rmse_mps, plan.seed, k);
      if (!pf.ok()) return pf.status();
      truth = std::make_shared<const FlowField>(*std::move(pf));
    }
    for (int i = 0; i < n; ++i) {
      if (cancelled()) return absl::CancelledError("what-if cancelled");
      const WhatIfPlan::Start& s = plan.starts[i];
      sim::Mission m;
      m.start_lon_deg = s.lon_deg;
      m.start_lat_deg = s.lat_deg;
      m.start_unix_s = s.t_unix_s;
      m.target = TargetDisk{plan.target_lon_deg, plan.target_lat_deg, plan.target_radius_m};
      m.u_max_mps = plan.u_max_mps;
      m.t_max_s = plan.t_max_s;
      auto controller = sim::MakeController(plan.controller, cc);
      if (!controller.ok()) return controller.status();
      Watched watched(controller->get(), cancel, [&](double f) {
        if (progress) progress(done, f);
      });
      sim::ListedSource source = CatalogSource(plan);
      sim::SimOptions so;
      so.dt_s = plan.dt_s;
      auto res = sim::Simulate(m, *truth, source, watched, so);
      if (cancelled()) return absl::CancelledError("what-if cancelled");
      if (!res.ok()) {
        return absl::Status(res.status().code(), absl::StrCat("run of starts[", i, "] member ", k,
                                                              ": ", res.status().message()));
      }
      v1::WhatIfRun* run = out.add_runs();
      run->set_start_index(i);
      run->set_member(k);
      const std::string status = sim::StatusName(res->status);
      run->set_status(status);
      const sim::RunOutline outline = sim::OutlineRun(*res, 0);
      const double end_t = outline.end_unix_s;
      if (res->status == sim::Status::kSuccess) {
        *run->mutable_arrival_time() = FromUnixSeconds(res->arrival_unix_s);
        ++successes;
        success_hours += (end_t - s.t_unix_s) / 3600;
      }
      run->set_duration_hours((end_t - s.t_unix_s) / 3600);
      run->set_min_distance_m(res->min_distance_m);
      std::vector<double> lon, lat, t;
      for (const sim::TrackSample& p : outline.track) {
        lon.push_back(p.lon_deg);
        lat.push_back(p.lat_deg);
        t.push_back(p.t_unix_s);
      }
      run->set_track_geojson(TrackGeoJson(lon, lat, t, i, k, status));
      ++done;
      if (progress) progress(done, 0);
    }
  }
  v1::WhatIfSummary* sum = out.mutable_summary();
  sum->set_runs(out.runs_size());
  sum->set_successes(successes);
  sum->set_success_fraction(out.runs_size() ? double(successes) / out.runs_size() : 0);
  sum->set_mean_success_duration_hours(successes ? success_hours / successes : 0);
  return out;
}

// ---- WhatIfRunner ----

namespace {

v1::SolveMetadata::State ToState(JobState s) {
  switch (s) {
    case JobState::kQueued:
      return v1::SolveMetadata::QUEUED;
    case JobState::kRunning:
      return v1::SolveMetadata::RUNNING;
    case JobState::kSucceeded:
      return v1::SolveMetadata::SUCCEEDED;
    case JobState::kFailed:
      return v1::SolveMetadata::FAILED;
    case JobState::kCancelled:
      return v1::SolveMetadata::CANCELLED;
  }
  return v1::SolveMetadata::STATE_UNSPECIFIED;
}

bool Finished(v1::SolveMetadata::State s) {
  return s == v1::SolveMetadata::SUCCEEDED || s == v1::SolveMetadata::FAILED ||
         s == v1::SolveMetadata::CANCELLED;
}

}  // namespace

WhatIfRunner::WhatIfRunner(WhatIfRunnerOptions options) : options_(std::move(options)) {
  if (!options_.run) options_.run = RunWhatIf;
  queue_ = MakeJobQueue(options_.make_queue,
                        JobQueueOptions{.workers = std::max(1, options_.workers),
                                        .max_queue = std::max(0, options_.max_queue),
                                        .nice = options_.nice,
                                        .idle_class = options_.idle_class,
                                        .keep_finished = std::max(1, options_.keep_finished)},
                        [this](const JobInfo& info) { OnChange(info); });
}

WhatIfRunner::~WhatIfRunner() { Shutdown(); }

void WhatIfRunner::Shutdown() { queue_->Shutdown(); }

absl::StatusOr<v1::Operation> WhatIfRunner::Submit(const std::string& operator_id,
                                                   WhatIfPlan plan) {
  std::string id;
  {
    std::lock_guard<std::mutex> l(mu_);
    int& active = active_[operator_id];
    if (active >= options_.per_tenant) {
      return absl::ResourceExhaustedError(absl::StrFormat(
          "operator %s already has %d what-if operations queued or running (the limit per "
          "operator, --whatif-per-tenant); wait for one to finish or cancel one",
          operator_id, active));
    }
    static thread_local std::mt19937_64 rng{std::random_device{}()};
    id = absl::StrFormat("operations/whatif-%d-%08x", next_++, static_cast<uint32_t>(rng()));
    ++active;
    Entry& e = entries_[id];
    e.operator_id = operator_id;
    e.meta.set_mission(plan.mission);
    e.meta.set_state(v1::SolveMetadata::QUEUED);
    e.meta.set_runs_total(plan.runs_total());
    *e.meta.mutable_create_time() = FromUnixSeconds(NowS());
    e.forecasts.push_back(plan.truth_id);
    for (const storage::ForecastEntry& c : plan.cycles) e.forecasts.push_back(c.id);
    order_.push_back(id);
  }
  auto shared = std::make_shared<const WhatIfPlan>(std::move(plan));
  auto submitted = queue_->Submit(
      id,
      [this, id, shared](const JobContext& ctx) -> absl::Status {
        const int total = std::max(1, shared->runs_total());
        auto r = options_.run(*shared, ctx.cancel, [&](int done, double f) {
          const double frac = std::clamp((done + f) / total, 0.0, 1.0);
          ctx.progress(frac);
          std::lock_guard<std::mutex> l(mu_);
          auto it = entries_.find(id);
          if (it == entries_.end()) return;
          v1::WhatIfMetadata& md = it->second.meta;
          md.set_runs_done(done);
          // Never backwards (a late report of the previous run cannot lower it).
          md.set_progress_percent(std::max(md.progress_percent(), 100 * frac));
        });
        if (ctx.cancel->load()) return absl::CancelledError("what-if cancelled");
        if (!r.ok()) return r.status();
        std::lock_guard<std::mutex> l(mu_);
        auto it = entries_.find(id);
        if (it != entries_.end()) {
          it->second.result = std::make_unique<v1::WhatIfResult>(*std::move(r));
        }
        return absl::OkStatus();
      },
      id);
  if (!submitted.ok()) {
    std::lock_guard<std::mutex> l(mu_);
    --active_[operator_id];
    entries_.erase(id);
    order_.erase(std::remove(order_.begin(), order_.end(), id), order_.end());
    if (absl::IsResourceExhausted(submitted.status())) {
      return absl::ResourceExhaustedError(
          absl::StrCat("the what-if queue is full (", options_.max_queue,
                       " queued, --whatif-max-queue); retry later"));
    }
    return submitted.status();
  }
  return Get(id);
}

void WhatIfRunner::OnChange(const JobInfo& info) {
  std::lock_guard<std::mutex> l(mu_);
  auto it = entries_.find(info.id);
  if (it == entries_.end()) return;
  Entry& e = it->second;
  e.meta.set_state(ToState(info.state));
  if (info.start_unix_s > 0) *e.meta.mutable_start_time() = FromUnixSeconds(info.start_unix_s);
  if (info.end_unix_s > 0) *e.meta.mutable_end_time() = FromUnixSeconds(info.end_unix_s);
  e.meta.set_error_message(info.error);
  if (info.state == JobState::kSucceeded) {
    e.meta.set_progress_percent(100);
    e.meta.set_runs_done(e.meta.runs_total());
  }
  if (Finished(e.meta.state())) {
    if (e.counted) {
      --active_[e.operator_id];
      e.counted = false;
    }
    if (e.meta.state() != v1::SolveMetadata::SUCCEEDED) e.result.reset();
    // Forget the oldest finished what-ifs beyond keep_finished.
    int finished = 0;
    for (const std::string& n : order_) finished += Finished(entries_[n].meta.state()) ? 1 : 0;
    for (auto o = order_.begin(); finished > options_.keep_finished && o != order_.end();) {
      if (Finished(entries_[*o].meta.state())) {
        entries_.erase(*o);
        o = order_.erase(o);
        --finished;
      } else {
        ++o;
      }
    }
  }
}

absl::StatusOr<v1::Operation> WhatIfRunner::Get(const std::string& name) const {
  std::lock_guard<std::mutex> l(mu_);
  auto it = entries_.find(name);
  if (it == entries_.end()) return absl::NotFoundError("operation " + name + " not found");
  const Entry& e = it->second;
  v1::Operation op;
  op.set_name(name);
  op.mutable_metadata()->PackFrom(e.meta);
  op.set_done(Finished(e.meta.state()));
  if (e.meta.state() == v1::SolveMetadata::SUCCEEDED && e.result) {
    op.mutable_response()->PackFrom(*e.result);
  } else if (op.done()) {
    const bool c = e.meta.state() == v1::SolveMetadata::CANCELLED;
    op.mutable_error()->set_code(c ? static_cast<int>(absl::StatusCode::kCancelled)
                                   : static_cast<int>(absl::StatusCode::kInternal));
    op.mutable_error()->set_message(e.meta.error_message());
  }
  return op;
}

absl::Status WhatIfRunner::Cancel(const std::string& name) {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (!entries_.count(name)) return absl::NotFoundError("operation " + name + " not found");
  }
  absl::Status s = queue_->Cancel(name);
  // A finished job the scheduler has forgotten: nothing to cancel.
  return absl::IsNotFound(s) ? absl::OkStatus() : s;
}

std::string WhatIfRunner::MissionOf(const std::string& name) const {
  std::lock_guard<std::mutex> l(mu_);
  auto it = entries_.find(name);
  return it == entries_.end() ? "" : it->second.meta.mission();
}

std::vector<std::string> WhatIfRunner::Names(const std::string& mission) const {
  std::lock_guard<std::mutex> l(mu_);
  std::vector<std::string> out;
  for (const std::string& n : order_) {
    if (mission.empty() || entries_.at(n).meta.mission() == mission) out.push_back(n);
  }
  return out;
}

std::set<std::string> WhatIfRunner::ForecastsInUse() const {
  std::set<std::string> out;
  std::lock_guard<std::mutex> l(mu_);
  for (const auto& [name, e] : entries_) {
    const v1::SolveMetadata::State st = e.meta.state();
    if (st != v1::SolveMetadata::QUEUED && st != v1::SolveMetadata::RUNNING) continue;
    out.insert(e.forecasts.begin(), e.forecasts.end());
  }
  return out;
}

int WhatIfRunner::active(const std::string& operator_id) const {
  std::lock_guard<std::mutex> l(mu_);
  auto it = active_.find(operator_id);
  return it == active_.end() ? 0 : it->second;
}

}  // namespace hh::serving
