// SolvePublisher: the published value functions of the missions and the ServingSnapshot the
// API reads.
//
// Contract:
// - Load() maps the newest stored value function of every mission of the fleet (checksums
//   verified); an unreadable blob is recorded as the mission's error and skipped (the mission
//   is then solved again), startup goes on.
// - RunSolve(mission, forecast) loads the forecast with the mission's obstacles (obstacles.h;
//   one load shared by every solve and query on that forecast with the same obstacles; a
//   mission whose settings cannot be met fails with their error), solves multi-time reachability,
//   writes the blob durably (storage/value_blob.h), records the version in the registry and
//   publishes. A failed, cancelled or killed solve publishes nothing; an older forecast's solve
//   never replaces a value function from a newer one; versions beyond keep_value_versions are
//   deleted.
// - Then, when risk maps are on (RiskMapSettings::members > 0), the same job computes the
//   mission's regional stranding-risk map (sim/regional_risk.h: floating drifts from a coarse
//   grid over the value's box, starts over RiskMapSettings::span_s from the value's start, within
//   the forecast), stores it
//   beside the value blob (vN-F.risk.hhb, storage/risk_map_blob.h) and publishes the value again
//   with it. The value is served meanwhile; a failed map leaves it served without one and sets
//   the mission's error. Load() maps a stored map with its value; a value whose map was lost
//   (a crash between the two) has none until its next solve.
// - Publish() composes a new ServingSnapshot from the newest state of every source (the fleet
//   store's view, the operation log's mission errors, the values and the catalog) and swaps it
//   in. Publishes are serialized and each reads its sources after taking the publish lock, so
//   once a change's Publish() returns, every later snapshot shows it. Missions are composed
//   again only when the stored missions or zones, the values, the mission errors or the catalog
//   changed
//   since the last publish; otherwise (a vessel fix) the new snapshot shares the composed
//   missions and values of the previous one. Callers must not hold a lock of the fleet store or
//   the operation log while calling it.
// - Thread-safe.
#ifndef HITCHHIKE_SERVER_SERVING_SOLVE_PUBLISHER_H_
#define HITCHHIKE_SERVER_SERVING_SOLVE_PUBLISHER_H_

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/planning/hj/solver.h"
#include "server/serving/fleet_store.h"
#include "server/serving/job_queue.h"
#include "server/serving/obstacles.h"
#include "server/serving/operation_log.h"
#include "server/serving/registry.h"
#include "server/serving/snapshot.h"
#include "server/sim/error_calibration.h"
#include "storage/catalog.h"

namespace hh::serving {

// The regional stranding-risk maps computed after each solve (see above).
struct RiskMapSettings {
  int members = 0;  // 0: no maps
  double spacing_deg = 0.25;
  std::vector<double> horizons_s = {3 * 86400.0, 5 * 86400.0, 10 * 86400.0};
  double dt_s = 3600;
  // Drift starts from the value's start every start_step_s over span_s (default: that time and a
  // day later, which covers the day until the next daily forecast).
  double start_step_s = 86400;
  double span_s = 86400;
  double error_rmse_mps = 0.2;
};

struct SolvePublisherOptions {
  std::string data_dir;
  SolverOptions solver;
  double obstacles_min_depth_m = -1;
  double steady_horizon_s = 120 * 3600.0;  // see BackendOptions
  int keep_value_versions = 3;
  RiskMapSettings risk_map;
  std::function<absl::Status()> after_blob_written;  // see BackendOptions
  std::function<double()> now;
};

class SolvePublisher {
 public:
  // Every pointer must outlive the publisher.
  SolvePublisher(SolvePublisherOptions options, storage::Catalog* catalog, ValueRecords* registry,
                 FleetStore* fleet, OperationLog* log);

  absl::Status Load();
  absl::Status RunSolve(const std::string& mission, const std::string& forecast_id,
                        const JobContext& ctx);
  // The forecast with the server's default obstacles (no margin), e.g. for what-ifs' truth ...
  absl::StatusOr<std::shared_ptr<const FlowField>> FlowFor(const std::string& forecast_id);
  // ... or with a mission's.
  absl::StatusOr<std::shared_ptr<const FlowField>> FlowFor(const std::string& forecast_id,
                                                           const MissionObstacles& obstacles);
  // The mission's obstacles as a solve starting now would use them.
  absl::StatusOr<MissionObstacles> ObstaclesOf(const hitchhike::v1::Mission& m) const;

  // The mission's published value (nullptr when none).
  std::shared_ptr<const MissionValue> Value(const std::string& mission) const;
  // Calibrates the forecast error of `source` on its catalogued forecasts
  // (sim/error_calibration.h); the next Publish() carries it. Load() does it for every source
  // before its publish; after an ingest the backend calls it, on the ingest's thread, before
  // publishing. A failure keeps the previous calibration and is returned.
  absl::Status Recalibrate(const std::string& source);
  // Seconds spent on the last risk map (0 before the first).
  double last_risk_map_s() const { return last_risk_map_s_.load(); }
  // Drops a deleted mission's value (call after the fleet store deleted it).
  void Forget(const std::string& mission);

  void Publish();
  std::shared_ptr<const ServingSnapshot> snapshot() const { return snapshot_.Load(); }
  // Seconds spent in the last solve that published.
  double last_solve_s() const { return last_solve_s_.load(); }

 private:
  const SolvePublisherOptions options_;
  storage::Catalog* const catalog_;
  ValueRecords* const registry_;
  FleetStore* const fleet_;
  OperationLog* const log_;
  SnapshotHolder snapshot_;
  std::atomic<double> last_solve_s_{0};
  std::atomic<double> last_risk_map_s_{0};

  // The risk map step of RunSolve for the value `mv` just published from `flow`.
  absl::Status AddRiskMap(const std::string& dir, const std::string& value_file,
                          const FlowField& flow, const std::shared_ptr<const MissionValue>& mv,
                          const JobContext& ctx);

  std::mutex publish_mu_;  // serializes Publish(); taken before mu_, which is taken before the
                           // operation log's lock
  uint64_t epoch_ = 0;     // guarded by publish_mu_
  // What the last Publish composed and what from (guarded by publish_mu_; read under mu_).
  struct Composed {
    NamedMap<hitchhike::v1::Mission> stored;  // the fleet store's missions
    NamedMap<hitchhike::v1::Zone> zones;      // the fleet store's zones
    std::shared_ptr<const storage::CatalogSnapshot> catalog;
    uint64_t values_generation = 0;             // of values_
    uint64_t states_generation = 0;             // of the operation log's mission states
    NamedMap<hitchhike::v1::Mission> missions;  // composed
    NamedMap<MissionValue> values;              // of the stored missions
    double newest_issue_unix_s = 0;
  } composed_;
  mutable std::mutex mu_;  // guards everything below
  std::map<std::string, std::shared_ptr<const MissionValue>> values_;
  uint64_t values_generation_ = 1;  // changes with every change of values_
  // By forecast id + "|" + MissionObstacles::Key().
  std::map<std::string, std::weak_ptr<const FlowField>> flows_;
  std::map<std::string, int64_t> max_version_;  // mission -> highest version recorded
  std::shared_ptr<const std::map<std::string, sim::ErrorCalibration>> calibrations_ =
      std::make_shared<const std::map<std::string, sim::ErrorCalibration>>();
};

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_SOLVE_PUBLISHER_H_
