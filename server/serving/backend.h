// Backend: the server's state and background work, below the API layer.
//
// Owns the forecast catalog, the registry (both through their interfaces, opened by
// BackendOptions::stores), the fleet store (missions, vessels: fleet_store.h),
// the operation log (solve and import jobs: operation_log.h), the solve publisher (value
// functions and the published ServingSnapshot: solve_publisher.h) and the job queues; it
// decides what to solve when, and takes in forecasts.
//
// Contract:
// - Open() loads the fleet and the newest stored value function of every mission (memory-mapped,
//   checksums verified) and publishes them before it returns, so a server can report SERVING
//   right after. Jobs that were queued or running when the previous process died are submitted
//   again.
// - A solve job (mission, forecast) loads the forecast, solves multi-time reachability, writes
//   the blob durably (storage/value_blob.h), records the version, then publishes a new snapshot.
//   A failed, cancelled or killed solve publishes nothing: the previous version keeps serving.
// - Jobs are deduplicated on (mission, forecast): a mission already solved on a forecast is not
//   solved again on it except by the daily schedule or when its stored version is missing.
// - New forecasts (ImportForecast, files in DATA/inbox/) schedule a solve for every mission
//   whose target they cover, when they are the newest covering forecast.
// - Every change to missions, vessels, values, mission errors or the catalog publishes a new
//   snapshot before the changing call returns. Readers (the API; GetMission, ListMissions,
//   GetVessel, VesselByHandle, ListVessels here) read one snapshot and take no lock.
// - Operation metadata is bounded (BackendOptions::operations.keep_finished finished entries
//   per kind; unfinished ones are kept).
// - Imports (Import) survive a crash: the upload and a pending record are durable in
//   DATA/imports/ (import_journal.h) before the operation is returned. Open() finishes what a
//   previous process left: an accepted import runs again under its operation id (the catalog's
//   ingest is idempotent), unless it already started import_max_attempts times (then FAILED, as
//   a file that kills the server would otherwise do so at every start); a finished import whose
//   upload was not yet disposed of is disposed of; an upload the client never got an operation
//   for goes to DATA/failed/ with a reason. A failed (or cancelled) upload always ends in
//   DATA/failed/<filename> with <filename>.reason; a succeeded one is deleted. Finished import
//   operations are kept (bounded as above) and answered after a restart.
// - Imports and inbox entries take reader options (ImportRequest::reader_options, the entry's
//   NAME.options.json: ingest/reader_options.h, ingest/inbox.h); Import refuses unknown or bad
//   ones with InvalidArgument naming the option before it stages anything, and extra files no
//   option names. Extra uploads are staged and disposed of with the upload.
// - Every ingest (Import, IngestFiles, PollInbox) reads with ReadOptions::max_decoded_bytes (the
//   declared sizes are checked before any read, TOO_LARGE) and a deadline of ingest_deadline_s
//   (DEADLINE_EXCEEDED); a failed ingest leaves the catalog as it was.
// - Retention never deletes a forecast in use: one that a published value was solved on, that
//   an unfinished solve job is for, or that a queued or running what-if may load (its truth and
//   the cycles its controller may be delivered) (ForecastsInUse); those show pinned: true. It
//   runs after every ingest and after every succeeded solve (which may release the mission's
//   previous forecast).
// - A mission is solved with its obstacles (obstacles.h): its depth threshold, margin and zones
//   as they are when the solve starts. A change of what a solve would use (a zone edited or
//   deleted, a bathymetry imported) schedules the mission again even on the same forecast.
// - Resource methods do no tenant checks: the API layer (api.h) does them.
// - Thread-safe.
#ifndef HITCHHIKE_SERVER_SERVING_BACKEND_H_
#define HITCHHIKE_SERVER_SERVING_BACKEND_H_

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "hitchhike/v1/forecast.pb.h"
#include "hitchhike/v1/mission.pb.h"
#include "hitchhike/v1/operations.pb.h"
#include "hitchhike/v1/vessel.pb.h"
#include "server/ingest/reader.h"
#include "server/planning/hj/solver_presets.h"
#include "server/serving/fleet_store.h"
#include "server/serving/import_journal.h"
#include "server/serving/job_queue.h"
#include "server/serving/operation_log.h"
#include "server/serving/registry.h"
#include "server/serving/snapshot.h"
#include "server/serving/solve_publisher.h"
#include "server/serving/whatif.h"
#include "storage/catalog.h"

namespace hh::serving {

// Where the backend keeps its state, behind narrow interfaces. Each factory left empty picks
// the embedded default: the SQLite catalog (storage/sqlite_catalog.h), the SQLite registry
// (sqlite_registry.h) and in-process job queues (scheduler.h) for solves, imports and what-ifs.
struct BackendStores {
  std::function<absl::StatusOr<std::unique_ptr<storage::Catalog>>(const std::string& data_dir)>
      open_catalog;
  std::function<absl::StatusOr<std::unique_ptr<Registry>>(const std::string& data_dir)>
      open_registry;
  JobQueueFactory make_job_queue;
};

// Where a test may stop an import (BackendOptions::import_step, e.g. with raise(SIGKILL)).
enum class ImportStep {
  kStaged,    // the upload is durable in DATA/imports/, no pending record yet
  kAccepted,  // the pending record is durable (the client gets the operation)
  kStarted,   // the job started (its attempt count is durable)
  kIngested,  // the ingest returned (catalogued or failed), nothing recorded yet
  kFinished,  // the final Operation is durable, the upload not yet disposed of
};

// One ImportForecast: the bytes of an upload, or a file already in DATA/inbox/.
struct ImportRequest {
  std::string filename;  // shown in the operation (a checked plain name for uploads)
  const std::string* content = nullptr;  // the uploaded bytes (not owned); or inbox_path
  std::string inbox_path;                // absolute path of a file in DATA/inbox/
  std::string source, u_var, v_var;
  // Reader options by name (ingest/reader_options.h), and the extra files their file options
  // name (filename, bytes not owned). Import checks them all before it stages anything.
  std::vector<std::pair<std::string, std::string>> reader_options;
  std::vector<std::pair<std::string, const std::string*>> extra_files;
};

struct BackendOptions {
  std::string data_dir;
  BackendStores stores;
  int solve_workers = 1;
  int solve_nice = 10;
  // Schemes, threads per solve and slice spacing of every solve (and of what-ifs); cancel,
  // progress and forecast_id are set per solve.
  SolverOptions solver = SolverPreset();
  // Obstacles from the data dir's bathymetry (bathy/data_dir_obstacles.h); < 0: the imported
  // setting.
  double obstacles_min_depth_m = -1;
  // A forecast with one time step (a daily mean) is held steady over this many seconds from its
  // time (or the mission's start window, when later); the value's provenance says so.
  double steady_horizon_s = 120 * 3600.0;
  // Value versions kept on disk per mission (the published one included).
  int keep_value_versions = 3;
  // Regional stranding-risk maps after each solve (solve_publisher.h); off (members 0) unless set.
  RiskMapSettings risk_map;
  storage::RetentionPolicy retention;
  // Test hook: called in a solve job after the blob is written and before it is recorded; an
  // error fails the job there (as a crash would: nothing is recorded or published).
  std::function<absl::Status()> after_blob_written;
  // Optional: told about every job state change (logging, metrics), on the job's thread.
  std::function<void(const JobInfo& info, const std::string& kind)> on_job;
  // The clock (unix seconds, UTC).
  std::function<double()> now;
  // What-if operations (whatif.h): their own workers, queue bound and per-operator limit.
  WhatIfRunnerOptions whatif;
  WhatIfLimits whatif_limits;
  // Bound of the solve and import metadata kept for GetOperation/ListOperations.
  OperationLogOptions operations;
  // Most bytes one file's velocity pair may take decoded (ingest/limits.h); 0 = half the memory
  // limit (ingest::DefaultDecodeBudgetBytes), < 0 = no limit.
  int64_t max_decoded_bytes = 0;
  // Wall-clock budget of one ingest (one import or one inbox entry); 0 = none.
  double ingest_deadline_s = 0;
  // An import interrupted by this many process deaths (started, never finished) fails at the next
  // start instead of running again.
  int import_max_attempts = 3;
  // Test hook: runs at each ImportStep. (Catalog ingest hooks go to the catalog itself, e.g.
  // storage::SqliteCatalog::Open through stores.open_catalog.)
  std::function<void(ImportStep)> import_step;
};

// The API view of a catalogue entry; `in_use` (Backend::ForecastsInUse) shows as pinned too.
void FillForecastProto(const storage::ForecastEntry& e, bool in_use, hitchhike::v1::Forecast* f);

class Backend {
 public:
  static absl::StatusOr<std::unique_ptr<Backend>> Open(BackendOptions options);
  ~Backend();

  std::shared_ptr<const ServingSnapshot> snapshot() const { return publisher_->snapshot(); }
  double Now() const { return options_.now(); }
  const BackendOptions& options() const { return options_; }

  // Missions. `name` is the full resource name. The getters read the current snapshot.
  absl::StatusOr<hitchhike::v1::Mission> CreateMission(const std::string& operator_id,
                                                       hitchhike::v1::Mission mission);
  std::optional<hitchhike::v1::Mission> GetMission(const std::string& name) const;
  std::vector<hitchhike::v1::Mission> ListMissions(const std::string& operator_id) const;
  absl::Status DeleteMission(const std::string& name);

  // Vessels.
  absl::StatusOr<hitchhike::v1::Vessel> RegisterVessel(const std::string& operator_id,
                                                       hitchhike::v1::Vessel vessel);
  std::optional<hitchhike::v1::Vessel> GetVessel(const std::string& name) const;
  std::optional<hitchhike::v1::Vessel> VesselByHandle(uint32_t handle) const;
  std::vector<hitchhike::v1::Vessel> ListVessels(const std::string& operator_id) const;
  // Fixes and vessel removal: FleetStore's (fleet_store.h).
  absl::StatusOr<FixOutcome> ReportFix(const std::string& vessel, double lon_deg, double lat_deg,
                                       double t_unix_s, double sog_mps,
                                       std::optional<uint32_t> sequence);
  absl::StatusOr<hitchhike::v1::Vessel> RetractFix(const std::string& vessel,
                                                   const google::protobuf::Timestamp& time);
  absl::Status DeleteVessel(const std::string& name);
  // Next schedule sequence number of a vessel (1, 2, ...).
  uint32_t NextScheduleSequence(const std::string& vessel);

  // Forbidden zones (FleetStore's). Updating or deleting one schedules a solve of every mission
  // that lists it on its covering forecast (trigger "zone-updated" / "zone-deleted"); a solve
  // already running with the old zone is not waited for.
  absl::StatusOr<hitchhike::v1::Zone> CreateZone(const std::string& operator_id,
                                                 hitchhike::v1::Zone zone);
  absl::StatusOr<hitchhike::v1::Zone> UpdateZone(const hitchhike::v1::Zone& zone,
                                                 int64_t expected_version);
  absl::Status DeleteZone(const std::string& name);

  // Forecasts: ingest files (already on disk) and schedule the affected missions.
  absl::StatusOr<storage::IngestResult> IngestFiles(const std::vector<std::string>& paths,
                                                    const std::string& source,
                                                    const std::string& u_var,
                                                    const std::string& v_var);
  // The same with any reader options (their limits and deadline are the backend's).
  absl::StatusOr<storage::IngestResult> IngestFiles(const std::vector<std::string>& paths,
                                                    ReadOptions read);
  // Processes DATA/inbox/ once (the server calls it on a timer).
  absl::Status PollInbox(double min_age_s);
  // Schedules a solve of every mission on its newest covering forecast.
  void ScheduleAll(const std::string& trigger, bool force);

  // Operations (solve jobs and imports).
  absl::StatusOr<hitchhike::v1::Operation> GetOperation(const std::string& name) const;
  std::vector<hitchhike::v1::Operation> ListOperations(const std::string& mission) const;
  absl::Status CancelOperation(const std::string& name);
  // The mission an operation belongs to ("" for imports).
  std::string OperationMission(const std::string& name) const;
  // Stages the import durably and queues it; returns the operation id (see the contract).
  absl::StatusOr<std::string> Import(ImportRequest request);
  // Ids of the forecasts that published values were solved on or unfinished solves are for.
  std::set<std::string> ForecastsInUse() const;

  // What-ifs (whatif.h): validates the request against the mission (NOT_FOUND when unknown,
  // FAILED_PRECONDITION while its value function is not READY) and the catalogue, and queues
  // it as an operation of `operator_id`. What-if operations are served by GetOperation,
  // ListOperations, CancelOperation and OperationMission like solves.
  absl::StatusOr<hitchhike::v1::Operation> CreateWhatIf(
      const std::string& operator_id, const hitchhike::v1::CreateWhatIfRequest& request);
  WhatIfRunner* whatif() { return whatif_.get(); }

  int queue_depth() const { return scheduler_->queue_depth(); }
  int running_jobs() const { return scheduler_->running(); }
  // Seconds spent in the last finished solve (for metrics), and a count of finished solves.
  void SolveStats(double* last_s, int64_t* succeeded, int64_t* failed) const;
  void WaitIdle() { scheduler_->WaitIdle(); }
  void Shutdown();

 private:
  explicit Backend(BackendOptions options);
  // Submits a solve of `mission` on `forecast_id` unless it is already published (or force).
  void MaybeSchedule(const hitchhike::v1::Mission& m, const std::string& forecast_id,
                     const std::string& trigger, bool force);
  void OnJobChange(const JobInfo& info);
  void AfterIngest(const std::string& forecast_id);
  // Schedules every mission that lists `zone` on its covering forecast.
  void ResolveZoneUsers(const std::string& zone, const std::string& trigger);
  // Applies options_.retention, keeping ForecastsInUse() and `also_keep`; publishes if it
  // deleted anything. Runs after every ingest and every succeeded solve.
  void ApplyRetention(const std::string& also_keep);
  ReadOptions IngestReadOptions() const;
  // The reader options of an import (its fields and reader_options; file options resolved to
  // its extra uploads, or for an inbox import to files in DATA/inbox/). InvalidArgument naming
  // the option.
  absl::StatusOr<ReadOptions> ImportReadOptions(const PendingImport& p) const;
  void ImportStepHook(ImportStep step) const;
  absl::Status SubmitImportJob(const PendingImport& p);
  absl::Status RunImport(PendingImport p);
  // Records the final Operation durably, disposes of a staged upload (deleted on success, moved
  // to DATA/failed/ otherwise) and shows the Operation; `why` is the failure (OK on success).
  void FinishImport(const PendingImport& p, const hitchhike::v1::Operation& op,
                    const absl::Status& why);
  void DisposeUpload(const PendingImport& p, const absl::Status& why) const;
  absl::Status RecoverImports();

  BackendOptions options_;
  std::unique_ptr<storage::Catalog> catalog_;
  std::unique_ptr<Registry> registry_;
  std::unique_ptr<ImportJournal> journal_;
  std::unique_ptr<FleetStore> fleet_;
  OperationLog log_;
  std::unique_ptr<SolvePublisher> publisher_;
  std::unique_ptr<JobQueue> scheduler_;   // solves
  std::unique_ptr<JobQueue> importer_;    // imports never wait behind solves
  std::unique_ptr<WhatIfRunner> whatif_;  // what-ifs never wait behind solves either
  // Set by Shutdown(): jobs cancelled by a shutdown stay "running" in the registry, so the next
  // start runs them again.
  std::atomic<bool> shutting_down_{false};
  std::mutex ingest_mu_;  // one ingest at a time
  std::mutex imports_mu_;
  std::map<std::string, PendingImport> pending_imports_;  // queued imports, by id (imports_mu_)
};

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_BACKEND_H_
