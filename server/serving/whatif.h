// What-if service: closed-loop simulations of vessels from given starts, as
// long-running operations of PlanningService.CreateWhatIf.
//
// Two layers:
// - The engine (PrepareWhatIf + RunWhatIf): request -> validated plan -> runs -> WhatIfResult.
//   The server's jobs and `hitchhike whatif --data-dir` (offline) both call it, so the same
//   request on the same catalogue gives the same result bit for bit.
// - WhatIfRunner: the operations. Its own job queue (job_queue.h; separate from solves: by
//   default `workers` SCHED_IDLE threads, at most `max_queue` queued what-ifs, more ->
//   RESOURCE_EXHAUSTED), a per-operator limit of queued + running what-ifs (more ->
//   RESOURCE_EXHAUSTED), progress, cancel.
//
// Engine contract:
// - Truth: the newest catalogued forecast whose grid covers the target disk (loaded through
//   the caller's loader, i.e. Backend::FlowFor with the data dir's bathymetry obstacles).
//   Ensemble member k >= 1 runs on PerturbFlow(truth, error_rmse_mps, seed, k)
//   (sim/ensemble.h); member 0 on the truth itself.
// - Forecasts: the controller receives, on the simulator's daily schedule (00Z), the newest
//   catalogued forecast covering the target issued at or before the delivery time (the oldest
//   one when none was issued yet). The controller never sees the perturbation.
// - HJ controllers solve with weno3/rk3, one thread, 1 h output slices (fixed: results do not
//   depend on server flags); the runs of one what-if share a SolveCache (sim/solve_cache.h).
// - Validation (INVALID_ARGUMENT naming the field): controller unknown; no starts;
//   starts * max(1, members) > max_runs; a start outside the truth's grid, on land, or at a
//   time outside the truth's valid times; u_max_mps <= 0 after defaults; t_max_hours outside
//   (0, max_t_max_hours]; dt_s outside [60, 3600]; members outside [0, max_members];
//   error_rmse_mps outside [0, 5] or > 0 without members. No covering forecast:
//   FAILED_PRECONDITION.
// - RunWhatIf checks `cancel` at every simulation step and in every controller solve; a
//   cancelled run returns CANCELLED (no partial result). progress(runs_done, fraction) is
//   called with monotonically increasing runs_done + fraction in [0, runs_total].
#ifndef HITCHHIKE_SERVER_SERVING_WHATIF_H_
#define HITCHHIKE_SERVER_SERVING_WHATIF_H_

#include <atomic>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "hitchhike/v1/operations.pb.h"
#include "hitchhike/v1/planning.pb.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/hj/solver_presets.h"
#include "server/serving/job_queue.h"
#include "storage/catalog.h"

namespace hh::serving {

struct WhatIfLimits {
  int max_runs = 64;  // starts * max(1, members)
  int max_members = 32;
  double max_t_max_hours = 240;
};

// The forecasts a what-if may use (newest issue first, as CatalogSnapshot::entries()) and how
// to load one (with obstacles).
struct WhatIfCatalog {
  std::vector<storage::ForecastEntry> entries;
  std::function<absl::StatusOr<std::shared_ptr<const FlowField>>(const std::string& id)> load;
};

// The mission side of a request: the target disk and the default u_max.
struct WhatIfTarget {
  std::string mission;
  double lon_deg = 0, lat_deg = 0, radius_m = 0;
  double u_max_mps = 0;
};

struct WhatIfPlan {
  struct Start {
    double lon_deg = 0, lat_deg = 0, t_unix_s = 0;
  };
  std::string mission, controller;
  double target_lon_deg = 0, target_lat_deg = 0, target_radius_m = 0;
  double u_max_mps = 0, t_max_s = 0, dt_s = 0;
  std::vector<Start> starts;
  int members = 0;  // 0: no ensemble
  double error_rmse_mps = 0;
  uint64_t seed = 0;
  std::string truth_id;
  std::shared_ptr<const FlowField> truth;
  // Forecasts covering the target, newest issue first, and their loader.
  std::vector<storage::ForecastEntry> cycles;
  std::function<absl::StatusOr<std::shared_ptr<const FlowField>>(const std::string& id)> load;
  // The controllers' solves, each on one thread: the default preset whatever the server's
  // --scheme, so that `hitchhike whatif --data-dir` gives the same result offline.
  SolverOptions solver = SolverPreset();

  int runs_total() const { return static_cast<int>(starts.size()) * (members > 0 ? members : 1); }
};

// Validates and resolves a request (defaults applied; start_time unset = now_unix_s).
absl::StatusOr<WhatIfPlan> PrepareWhatIf(const hitchhike::v1::CreateWhatIfRequest& request,
                                         const WhatIfTarget& target, const WhatIfCatalog& catalog,
                                         const WhatIfLimits& limits, double now_unix_s);

using WhatIfProgress = std::function<void(int runs_done, double run_fraction)>;

absl::StatusOr<hitchhike::v1::WhatIfResult> RunWhatIf(const WhatIfPlan& plan,
                                                      const std::atomic<bool>* cancel,
                                                      const WhatIfProgress& progress);

// The GeoJSON Feature of one run's track (what WhatIfRun.track_geojson holds).
std::string TrackGeoJson(const std::vector<double>& lon_deg, const std::vector<double>& lat_deg,
                         const std::vector<double>& t_unix_s, int start_index, int member,
                         const std::string& status);

struct WhatIfRunnerOptions {
  int workers = 1;
  int max_queue = 16;
  int per_tenant = 2;
  int nice = 10;
  // SCHED_IDLE workers (scheduler.h): a what-if only uses CPU time the queries leave over.
  bool idle_class = true;
  // Finished what-ifs kept for GetOperation (oldest forgotten first).
  int keep_finished = 100;
  // The queue the what-ifs run on (job_queue.h); empty: an in-process Scheduler.
  JobQueueFactory make_queue;
  // Test hook: runs a plan instead of RunWhatIf.
  std::function<absl::StatusOr<hitchhike::v1::WhatIfResult>(
      const WhatIfPlan&, const std::atomic<bool>*, const WhatIfProgress&)>
      run;
};

// Thread-safe. Operation names are "operations/whatif-<n>-<hex>".
class WhatIfRunner {
 public:
  explicit WhatIfRunner(WhatIfRunnerOptions options);
  ~WhatIfRunner();

  absl::StatusOr<hitchhike::v1::Operation> Submit(const std::string& operator_id, WhatIfPlan plan);
  // NOT_FOUND when `name` is not a what-if this runner knows.
  absl::StatusOr<hitchhike::v1::Operation> Get(const std::string& name) const;
  absl::Status Cancel(const std::string& name);
  // The mission of a what-if ("" when unknown).
  std::string MissionOf(const std::string& name) const;
  // What-ifs of `mission` ("" = all), oldest first.
  std::vector<std::string> Names(const std::string& mission) const;
  // Queued + running what-ifs of an operator.
  int active(const std::string& operator_id) const;
  // The forecasts queued and running what-ifs may still load: each one's truth and the cycles
  // its controller may be delivered (WhatIfPlan::truth_id, cycles), so retention keeps them.
  std::set<std::string> ForecastsInUse() const;
  int queue_depth() const { return queue_->queue_depth(); }
  int running() const { return queue_->running(); }
  void WaitIdle() { queue_->WaitIdle(); }
  void Shutdown();

 private:
  struct Entry {
    std::string operator_id;
    hitchhike::v1::WhatIfMetadata meta;
    std::unique_ptr<hitchhike::v1::WhatIfResult> result;
    std::vector<std::string> forecasts;  // truth_id and cycles of its plan
    bool counted = true;                 // holds a slot of the operator's limit
  };
  void OnChange(const JobInfo& info);

  WhatIfRunnerOptions options_;
  mutable std::mutex mu_;
  std::map<std::string, Entry> entries_;
  std::deque<std::string> order_;
  std::map<std::string, int> active_;
  uint64_t next_ = 1;
  std::unique_ptr<JobQueue> queue_;  // last: its workers stop before the maps go
};

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_WHATIF_H_
