#include "server/serving/backend.h"

#include <algorithm>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "server/ingest/inbox.h"
#include "server/ingest/reader.h"
#include "server/serving/names.h"
#include "server/serving/scheduler.h"
#include "storage/fs_util.h"

namespace hh::serving {

using hitchhike::v1::ImportForecastResponse;
using hitchhike::v1::Mission;
using hitchhike::v1::Operation;
using hitchhike::v1::SolveMetadata;
using hitchhike::v1::Vessel;

namespace {

constexpr char kImportPrefix[] = "import:";

std::string SolveKey(const std::string& mission, const std::string& forecast_id) {
  return mission + "@" + forecast_id;
}

}  // namespace

Backend::Backend(BackendOptions options) : options_(std::move(options)), log_(options_.operations) {
  if (!options_.now) {
    options_.now = [] { return absl::ToDoubleSeconds(absl::Now() - absl::UnixEpoch()); };
  }
}

Backend::~Backend() { Shutdown(); }

void Backend::Shutdown() {
  shutting_down_.store(true);
  if (scheduler_) scheduler_->Shutdown();
  if (importer_) importer_->Shutdown();
  if (whatif_) whatif_->Shutdown();
}

absl::StatusOr<std::unique_ptr<Backend>> Backend::Open(BackendOptions options) {
  if (options.data_dir.empty()) return absl::InvalidArgumentError("--data-dir is required");
  if (absl::Status s = storage::MakeDir(options.data_dir); !s.ok()) return s;
  auto abs_dir = storage::AbsolutePath(options.data_dir);
  if (!abs_dir.ok()) return abs_dir.status();
  options.data_dir = *abs_dir;
  std::unique_ptr<Backend> b(new Backend(std::move(options)));
  Backend* self = b.get();
  const BackendStores& stores = b->options_.stores;
  auto catalog = stores.open_catalog ? stores.open_catalog(b->options_.data_dir)
                                     : storage::Catalog::Open(b->options_.data_dir);
  if (!catalog.ok()) return catalog.status();
  b->catalog_ = *std::move(catalog);
  auto registry = stores.open_registry ? stores.open_registry(b->options_.data_dir)
                                       : Registry::Open(b->options_.data_dir);
  if (!registry.ok()) return registry.status();
  b->registry_ = *std::move(registry);
  // Every fleet change publishes a snapshot (the publisher exists before the first change).
  auto fleet = FleetStore::Open(b->registry_.get(), {.on_change = [self] {
                                  if (self->publisher_) self->publisher_->Publish();
                                }});
  if (!fleet.ok()) return fleet.status();
  b->fleet_ = *std::move(fleet);
  const BackendOptions& o = b->options_;
  b->publisher_ = std::make_unique<SolvePublisher>(
      SolvePublisherOptions{.data_dir = o.data_dir,
                            .solver = o.solver,
                            .obstacles_min_depth_m = o.obstacles_min_depth_m,
                            .steady_horizon_s = o.steady_horizon_s,
                            .keep_value_versions = o.keep_value_versions,
                            .after_blob_written = o.after_blob_written,
                            .now = o.now},
      b->catalog_.get(), b->registry_.get(), b->fleet_.get(), &b->log_);
  if (absl::Status s = b->publisher_->Load(); !s.ok()) return s;
  b->scheduler_ =
      MakeJobQueue(stores.make_job_queue, {.workers = o.solve_workers, .nice = o.solve_nice},
                   [self](const JobInfo& info) { self->OnJobChange(info); });
  b->importer_ = MakeJobQueue(stores.make_job_queue, {.workers = 1, .nice = 5},
                              [self](const JobInfo& info) { self->OnJobChange(info); });
  WhatIfRunnerOptions whatif = o.whatif;
  if (!whatif.make_queue) whatif.make_queue = stores.make_job_queue;
  b->whatif_ = std::make_unique<WhatIfRunner>(std::move(whatif));
  // Jobs that were queued or running when the last process stopped run again, under their ids.
  auto jobs = b->registry_->LoadJobs();
  if (!jobs.ok()) return jobs.status();
  std::vector<JobRecord> rerun;
  for (JobRecord& j : *jobs) {
    if (!IsFinished(j.meta.state())) rerun.push_back(j);
    b->log_.LoadSolve(j.id, j.meta);
  }
  for (const JobRecord& j : rerun) {
    const std::string mission = j.meta.mission(), fid = j.meta.forecast_id();
    if (!b->fleet_->view()->missions.count(mission)) continue;
    b->log_.SetTrigger(SolveKey(mission, fid), "restart");
    auto id = b->scheduler_->Submit(
        SolveKey(mission, fid),
        [self, mission, fid](const JobContext& ctx) {
          return self->publisher_->RunSolve(mission, fid, ctx);
        },
        j.id);
    if (!id.ok()) return id.status();
  }
  b->ScheduleAll("startup", /*force=*/false);
  return b;
}

void Backend::MaybeSchedule(const Mission& m, const std::string& forecast_id,
                            const std::string& trigger, bool force) {
  const std::string name = m.name();
  const std::string key = SolveKey(name, forecast_id);
  if (auto v = publisher_->Value(name); !force && v && v->forecast_id == forecast_id) return;
  log_.SetTrigger(key, trigger);
  auto id = scheduler_->Submit(key, [this, name, forecast_id](const JobContext& ctx) {
    return publisher_->RunSolve(name, forecast_id, ctx);
  });
  if (!id.ok()) {
    log_.SetError(name, std::string(id.status().message()));
    publisher_->Publish();
  }
}

void Backend::ScheduleAll(const std::string& trigger, bool force) {
  std::vector<std::pair<Mission, std::string>> todo;
  auto cat = catalog_->snapshot();
  for (const std::shared_ptr<const Mission>& m : fleet_->view()->missions) {
    if (const storage::ForecastEntry* e = CoveringForecast(*cat, *m)) todo.emplace_back(*m, e->id);
  }
  for (const auto& [m, fid] : todo) MaybeSchedule(m, fid, trigger, force);
}

void Backend::OnJobChange(const JobInfo& info) {
  const bool import = absl::StartsWith(info.key, kImportPrefix);
  if (options_.on_job) options_.on_job(info, import ? "import" : "solve");
  if (import) {
    log_.RecordImport(info);
    return;
  }
  const std::string mission = info.key.substr(0, info.key.find('@'));
  const std::shared_ptr<const MissionValue> v = publisher_->Value(mission);
  JobRecord rec{info.id, log_.RecordSolve(info, v ? v->version : 0)};
  // A new latest operation publishes through the fleet store; a finished job can change the
  // mission's value state or error without one.
  if (!fleet_->SetLatestOperation(rec.meta.mission(), info.id) && IsFinished(rec.meta.state())) {
    publisher_->Publish();
  }
  if (shutting_down_.load() && rec.meta.state() == SolveMetadata::CANCELLED) return;
  // Best effort: a lost job row only costs visibility (and a rerun after restart is then
  // triggered by the startup schedule instead).
  (void)registry_->PutJob(rec);
}

void Backend::SolveStats(double* last_s, int64_t* succeeded, int64_t* failed) const {
  *last_s = publisher_->last_solve_s();
  log_.Counts(succeeded, failed);
}

// ---- Missions ----

absl::StatusOr<Mission> Backend::CreateMission(const std::string& operator_id, Mission m) {
  *m.mutable_create_time() = FromUnixSeconds(Now());
  auto created = fleet_->CreateMission(operator_id, std::move(m));
  if (!created.ok()) return created.status();
  if (const storage::ForecastEntry* e = CoveringForecast(*catalog_->snapshot(), *created)) {
    MaybeSchedule(*created, e->id, "mission-created", false);
  }
  return *GetMission(created->name());
}

std::optional<Mission> Backend::GetMission(const std::string& name) const {
  return snapshot()->GetMission(name, Now());
}

std::vector<Mission> Backend::ListMissions(const std::string& operator_id) const {
  return snapshot()->ListMissions(operator_id, Now());
}

absl::Status Backend::DeleteMission(const std::string& name) {
  if (absl::Status s = fleet_->DeleteMission(name); !s.ok()) return s;
  log_.ForgetMission(name);
  publisher_->Forget(name);
  for (const std::string& id : log_.UnfinishedSolves(name)) (void)scheduler_->Cancel(id);
  return absl::OkStatus();
}

// ---- Vessels ----

absl::StatusOr<Vessel> Backend::RegisterVessel(const std::string& operator_id, Vessel v) {
  return fleet_->RegisterVessel(operator_id, std::move(v), Now());
}

std::optional<Vessel> Backend::GetVessel(const std::string& name) const {
  return snapshot()->GetVessel(name);
}

std::optional<Vessel> Backend::VesselByHandle(uint32_t handle) const {
  return snapshot()->VesselByHandle(handle);
}

std::vector<Vessel> Backend::ListVessels(const std::string& operator_id) const {
  return snapshot()->ListVessels(operator_id);
}

absl::StatusOr<FixOutcome> Backend::ReportFix(const std::string& vessel, double lon, double lat,
                                              double t, double sog_mps,
                                              std::optional<uint32_t> sequence) {
  return fleet_->ReportFix(vessel, lon, lat, t, sog_mps, sequence);
}

absl::StatusOr<Vessel> Backend::RetractFix(const std::string& vessel,
                                           const google::protobuf::Timestamp& time) {
  return fleet_->RetractFix(vessel, time);
}

absl::Status Backend::DeleteVessel(const std::string& name) { return fleet_->DeleteVessel(name); }

uint32_t Backend::NextScheduleSequence(const std::string& vessel) {
  return fleet_->NextScheduleSequence(vessel);
}

// ---- Forecasts ----

absl::StatusOr<storage::IngestResult> Backend::IngestFiles(const std::vector<std::string>& paths,
                                                           const std::string& source,
                                                           const std::string& u_var,
                                                           const std::string& v_var) {
  ReadOptions ro;
  if (!source.empty()) ro.source = source;
  ro.u_var = u_var;
  ro.v_var = v_var;
  auto read = ingest::MakeForecastReader(ro)(paths);
  if (!read.ok()) return read.status();
  absl::StatusOr<storage::IngestResult> r;
  {
    std::lock_guard<std::mutex> l(ingest_mu_);
    r = catalog_->Ingest(read->first, read->second);
  }
  if (!r.ok()) return r;
  AfterIngest(r->id);
  return r;
}

absl::Status Backend::PollInbox(double min_age_s) {
  const ingest::ForecastReader reader = ingest::MakeForecastReader();
  absl::StatusOr<std::vector<ingest::InboxItem>> items;
  {
    std::lock_guard<std::mutex> l(ingest_mu_);
    items = ingest::ProcessInbox(*catalog_, reader, ingest::InboxOptions{min_age_s});
  }
  if (!items.ok()) return items.status();
  for (const ingest::InboxItem& it : *items) {
    if (it.outcome == ingest::InboxOutcome::kIngested) AfterIngest(it.forecast_id);
  }
  return absl::OkStatus();
}

void Backend::AfterIngest(const std::string& forecast_id) {
  if (options_.retention.max_cycles_per_source > 0 || options_.retention.max_total_bytes > 0) {
    std::lock_guard<std::mutex> l(ingest_mu_);
    (void)catalog_->ApplyRetention(options_.retention);
  }
  publisher_->Publish();
  std::vector<Mission> todo;
  auto cat = catalog_->snapshot();
  for (const std::shared_ptr<const Mission>& m : fleet_->view()->missions) {
    const storage::ForecastEntry* e = CoveringForecast(*cat, *m);
    if (e != nullptr && e->id == forecast_id) todo.push_back(*m);
  }
  for (const Mission& m : todo) MaybeSchedule(m, forecast_id, "new-forecast", false);
}

// ---- Operations ----

absl::StatusOr<std::string> Backend::SubmitImport(
    const std::string& filename, std::function<absl::StatusOr<ImportForecastResponse>()> fn) {
  static std::atomic<uint64_t> counter{0};
  const std::string id =
      absl::StrFormat("operations/import-%d-%d", static_cast<int64_t>(Now()), counter.fetch_add(1));
  log_.AddImport(id, filename, Now());
  return importer_->Submit(
      std::string(kImportPrefix) + id,
      [this, id, fn = std::move(fn)](const JobContext&) -> absl::Status {
        auto r = fn();
        if (!r.ok()) return r.status();
        log_.SetImportResponse(id, *std::move(r));
        return absl::OkStatus();
      },
      id);
}

absl::StatusOr<Operation> Backend::CreateWhatIf(const std::string& operator_id,
                                                const hitchhike::v1::CreateWhatIfRequest& r) {
  std::optional<Mission> m = GetMission(r.mission());
  if (!m) return absl::NotFoundError("mission " + r.mission() + " not found");
  if (m->value_state() != Mission::READY) {
    return absl::FailedPreconditionError(absl::StrCat(
        "mission ", r.mission(), " has no value function yet (value_state ",
        Mission::ValueState_Name(m->value_state()), "); a what-if needs a READY mission",
        m->value_error().empty() ? "" : ": ", m->value_error()));
  }
  WhatIfTarget target{m->name(), m->target().lon_deg(), m->target().lat_deg(), m->target_radius_m(),
                      m->u_max_mps()};
  WhatIfCatalog cat;
  cat.entries = catalog_->snapshot()->entries();
  cat.load = [this](const std::string& id) { return publisher_->FlowFor(id); };
  auto plan = PrepareWhatIf(r, target, cat, options_.whatif_limits, Now());
  if (!plan.ok()) return plan.status();
  return whatif_->Submit(operator_id, *std::move(plan));
}

absl::StatusOr<Operation> Backend::GetOperation(const std::string& name) const {
  if (auto w = whatif_->Get(name); w.ok()) return w;
  absl::StatusOr<JobInfo> live = scheduler_->Get(name);
  if (!live.ok()) live = importer_->Get(name);
  return log_.Get(name, live);
}

std::vector<Operation> Backend::ListOperations(const std::string& mission) const {
  std::vector<std::string> ids = log_.Ids(mission);
  for (const std::string& id : whatif_->Names(mission)) ids.push_back(id);
  std::vector<Operation> out;
  for (const std::string& id : ids) {
    if (auto op = GetOperation(id); op.ok()) out.push_back(*std::move(op));
  }
  return out;
}

std::string Backend::OperationMission(const std::string& name) const {
  if (std::string w = whatif_->MissionOf(name); !w.empty()) return w;
  return log_.SolveMission(name);
}

absl::Status Backend::CancelOperation(const std::string& name) {
  if (!whatif_->MissionOf(name).empty()) return whatif_->Cancel(name);
  absl::Status s = scheduler_->Cancel(name);
  if (absl::IsNotFound(s)) s = importer_->Cancel(name);
  return s;
}

}  // namespace hh::serving
