#include "server/serving/backend.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "server/ingest/inbox.h"
#include "server/ingest/limits.h"
#include "server/ingest/reader.h"
#include "server/ingest/reader_options.h"
#include "server/serving/names.h"
#include "server/serving/scheduler.h"
#include "storage/fs_util.h"

namespace hh::serving {

using hitchhike::v1::ImportForecastMetadata;
using hitchhike::v1::ImportForecastResponse;
using hitchhike::v1::Mission;
using hitchhike::v1::Operation;
using hitchhike::v1::SolveMetadata;
using hitchhike::v1::Vessel;

namespace {

constexpr char kImportPrefix[] = "import:";

// "mission@forecast", and "#" + a hash of the obstacles when given: a solve asked for after the
// mission's obstacles changed (a zone edit) is not deduplicated into one running with the old.
std::string SolveKey(const std::string& mission, const std::string& forecast_id,
                     const std::string& obstacles = "") {
  std::string key = mission + "@" + forecast_id;
  if (!obstacles.empty()) {
    absl::StrAppend(&key, "#", absl::Hex(std::hash<std::string>()(obstacles)));
  }
  return key;
}

// The final Operation of an import: its response, or `why` as the error.
Operation ImportOperation(const PendingImport& p, double end_unix_s,
                          const absl::StatusOr<ImportForecastResponse>& r) {
  Operation op;
  op.set_name(p.id);
  ImportForecastMetadata md;
  md.set_filename(p.filename);
  *md.mutable_create_time() = FromUnixSeconds(p.create_unix_s);
  *md.mutable_end_time() = FromUnixSeconds(end_unix_s);
  md.set_progress_percent(100);
  op.mutable_metadata()->PackFrom(md);
  op.set_done(true);
  if (r.ok()) {
    op.mutable_response()->PackFrom(*r);
  } else {
    op.mutable_error()->set_code(static_cast<int>(r.status().code()));
    op.mutable_error()->set_message(std::string(r.status().message()));
  }
  return op;
}

}  // namespace

void FillForecastProto(const storage::ForecastEntry& e, bool in_use, hitchhike::v1::Forecast* f) {
  f->set_name("forecasts/" + e.id);
  f->set_forecast_id(e.id);
  f->set_source(e.source);
  f->set_product(e.product);
  *f->mutable_issue_time() = FromUnixSeconds(e.issue_unix_s);
  *f->mutable_start_time() = FromUnixSeconds(e.valid_start_unix_s);
  *f->mutable_end_time() = FromUnixSeconds(e.valid_end_unix_s);
  f->set_lon_min_deg(e.lon_min_deg);
  f->set_lon_max_deg(e.lon_max_deg);
  f->set_lat_min_deg(e.lat_min_deg);
  f->set_lat_max_deg(e.lat_max_deg);
  f->set_nlon(e.nlon);
  f->set_nlat(e.nlat);
  f->set_num_times(e.num_times);
  f->set_blob_bytes(e.blob_bytes);
  f->set_pinned(e.pinned || in_use);
  *f->mutable_ingest_time() = FromUnixSeconds(e.ingested_unix_s);
  for (const std::string& file : e.files) f->add_files(file);
}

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
  auto journal = ImportJournal::Open(b->options_.data_dir);
  if (!journal.ok()) return journal.status();
  b->journal_ = *std::move(journal);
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
                            .risk_map = o.risk_map,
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
  if (absl::Status s = b->RecoverImports(); !s.ok()) return s;
  b->ScheduleAll("startup", /*force=*/false);
  return b;
}

void Backend::MaybeSchedule(const Mission& m, const std::string& forecast_id,
                            const std::string& trigger, bool force) {
  const std::string name = m.name();
  // The obstacles a solve would use now; a value solved with others (or whose settings cannot be
  // met: the solve then fails with why) is solved again. Values stored before obstacles were
  // recorded (empty) count as current.
  auto obstacles = publisher_->ObstaclesOf(m);
  const std::string now_obstacles =
      obstacles.ok() ? obstacles->Describe() : std::string(obstacles.status().message());
  const std::string key = SolveKey(name, forecast_id, now_obstacles);
  if (auto v = publisher_->Value(name);
      !force && v && v->forecast_id == forecast_id &&
      (v->vf.meta().obstacles.empty() || v->vf.meta().obstacles == now_obstacles)) {
    return;
  }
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
    // Cancelled before it ran (a running import finishes on its own): final, unless by a
    // shutdown, whose queued imports run again at the next start.
    if (info.state == JobState::kCancelled && !shutting_down_.load()) {
      std::optional<PendingImport> p;
      {
        std::lock_guard<std::mutex> l(imports_mu_);
        if (auto it = pending_imports_.find(info.id); it != pending_imports_.end()) {
          p = it->second;
          pending_imports_.erase(it);
        }
      }
      if (p) {
        const absl::Status why = absl::CancelledError("cancelled by CancelOperation");
        FinishImport(*p, ImportOperation(*p, Now(), why), why);
      }
    }
    return;
  }
  const std::string mission = info.key.substr(0, info.key.find('@'));  // SolveKey
  const std::shared_ptr<const MissionValue> v = publisher_->Value(mission);
  JobRecord rec{info.id, log_.RecordSolve(info, v ? v->version : 0)};
  // A new latest operation publishes through the fleet store; a finished job can change the
  // mission's value state or error without one.
  if (!fleet_->SetLatestOperation(rec.meta.mission(), info.id) && IsFinished(rec.meta.state())) {
    publisher_->Publish();
  }
  // A succeeded solve may have released the forecast its mission used before.
  if (rec.meta.state() == SolveMetadata::SUCCEEDED) ApplyRetention("");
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
  // Settings the data directory cannot meet (a depth without a bathymetry) are refused here.
  if (auto obstacles = publisher_->ObstaclesOf(m); !obstacles.ok()) return obstacles.status();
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

// ---- Zones ----

absl::StatusOr<hitchhike::v1::Zone> Backend::CreateZone(const std::string& operator_id,
                                                        hitchhike::v1::Zone zone) {
  return fleet_->CreateZone(operator_id, std::move(zone), Now());
}

absl::StatusOr<hitchhike::v1::Zone> Backend::UpdateZone(const hitchhike::v1::Zone& zone,
                                                        int64_t expected_version) {
  auto updated = fleet_->UpdateZone(zone, expected_version, Now());
  if (updated.ok()) ResolveZoneUsers(zone.name(), "zone-updated");
  return updated;
}

absl::Status Backend::DeleteZone(const std::string& name) {
  if (absl::Status s = fleet_->DeleteZone(name); !s.ok()) return s;
  ResolveZoneUsers(name, "zone-deleted");
  return absl::OkStatus();
}

void Backend::ResolveZoneUsers(const std::string& zone, const std::string& trigger) {
  std::vector<std::pair<Mission, std::string>> todo;
  auto cat = catalog_->snapshot();
  for (const std::shared_ptr<const Mission>& m : fleet_->view()->missions) {
    if (std::find(m->zones().begin(), m->zones().end(), zone) == m->zones().end()) continue;
    if (const storage::ForecastEntry* e = CoveringForecast(*cat, *m)) todo.emplace_back(*m, e->id);
  }
  // Not forced: MaybeSchedule sees that the obstacles changed.
  for (const auto& [m, fid] : todo) MaybeSchedule(m, fid, trigger, /*force=*/false);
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

ReadOptions Backend::IngestReadOptions() const {
  ReadOptions ro;
  ro.max_decoded_bytes = options_.max_decoded_bytes;
  if (options_.ingest_deadline_s > 0) {
    ro.deadline = absl::Now() + absl::Seconds(options_.ingest_deadline_s);
  }
  return ro;
}

absl::StatusOr<storage::IngestResult> Backend::IngestFiles(const std::vector<std::string>& paths,
                                                           const std::string& source,
                                                           const std::string& u_var,
                                                           const std::string& v_var) {
  ReadOptions ro;
  if (!source.empty()) ro.source = source;
  ro.u_var = u_var;
  ro.v_var = v_var;
  return IngestFiles(paths, std::move(ro));
}

absl::StatusOr<storage::IngestResult> Backend::IngestFiles(const std::vector<std::string>& paths,
                                                           ReadOptions ro) {
  const ReadOptions limits = IngestReadOptions();
  ro.max_decoded_bytes = limits.max_decoded_bytes;
  ro.deadline = limits.deadline;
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
  // A fresh deadline for every entry.
  const ingest::InboxReader reader = [this](const std::vector<std::string>& paths,
                                            const ReadOptions& entry) {
    ReadOptions ro = entry;  // the entry's NAME.options.json, else the defaults
    const ReadOptions limits = IngestReadOptions();
    ro.max_decoded_bytes = limits.max_decoded_bytes;
    ro.deadline = limits.deadline;
    return ingest::MakeForecastReader(ro)(paths);
  };
  absl::StatusOr<std::vector<ingest::InboxItem>> items;
  {
    std::lock_guard<std::mutex> l(ingest_mu_);
    items =
        ingest::ProcessInbox(options_.data_dir, *catalog_, reader, ingest::InboxOptions{min_age_s});
  }
  if (!items.ok()) return items.status();
  for (const ingest::InboxItem& it : *items) {
    if (it.outcome == ingest::InboxOutcome::kIngested) AfterIngest(it.forecast_id);
  }
  return absl::OkStatus();
}

std::set<std::string> Backend::ForecastsInUse() const {
  std::set<std::string> ids = log_.UnfinishedSolveForecasts();
  for (const auto& v : snapshot()->values) ids.insert(v->forecast_id);
  if (whatif_) ids.merge(whatif_->ForecastsInUse());
  return ids;
}

void Backend::ApplyRetention(const std::string& also_keep) {
  if (options_.retention.max_cycles_per_source <= 0 && options_.retention.max_total_bytes <= 0) {
    return;
  }
  std::set<std::string> keep = ForecastsInUse();
  if (!also_keep.empty()) keep.insert(also_keep);
  std::vector<std::string> deleted;
  {
    std::lock_guard<std::mutex> l(ingest_mu_);
    auto r = catalog_->ApplyRetention(options_.retention, keep);
    if (r.ok()) deleted = *std::move(r);
  }
  if (!deleted.empty()) publisher_->Publish();
}

void Backend::AfterIngest(const std::string& forecast_id) {
  ApplyRetention(forecast_id);  // the new forecast is about to be solved on
  // The new forecast may pair with earlier ones of its source: calibrate before its solves (the
  // publish below carries it).
  if (const storage::ForecastEntry* e = catalog_->snapshot()->Get(forecast_id)) {
    (void)publisher_->Recalibrate(e->source);  // a failure keeps the previous calibration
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

void Backend::ImportStepHook(ImportStep step) const {
  if (options_.import_step) options_.import_step(step);
}

absl::StatusOr<ReadOptions> Backend::ImportReadOptions(const PendingImport& p) const {
  ingest::ReaderOptionValues values;
  if (!p.source.empty()) values.emplace_back("source", p.source);
  if (!p.u_var.empty()) values.emplace_back("u-var", p.u_var);
  if (!p.v_var.empty()) values.emplace_back("v-var", p.v_var);
  for (const auto& kv : p.reader_options) values.push_back(kv);
  ingest::ReaderOptionContext ctx;
  ctx.prefix = "reader option ";
  ctx.resolve = [&](const std::string& name) -> absl::StatusOr<std::string> {
    for (const auto& [filename, path] : p.extra) {
      if (filename == name) return path;
    }
    if (p.staged) {
      return absl::NotFoundError(absl::StrCat("names ", ingest::Quoted(name),
                                              ", which is not one of the import's extra_files"));
    }
    absl::StatusOr<std::string> in_inbox = ingest::ResolveInboxPath(options_.data_dir, name);
    if (!in_inbox.ok()) return in_inbox.status();
    struct stat st;
    if (::stat(in_inbox->c_str(), &st) != 0 || !S_ISREG(st.st_mode)) {
      return absl::NotFoundError(absl::StrCat("names ", ingest::Quoted(name),
                                              ", which is neither one of the import's "
                                              "extra_files nor a file in DATA/inbox/"));
    }
    return *in_inbox;
  };
  ctx.exists = [&](const std::string& name) { return ctx.resolve(name).ok(); };
  ReadOptions ro;
  if (absl::Status s = ingest::ApplyReaderOptions(values, ctx, &ro); !s.ok()) return s;
  for (const auto& [filename, path] : p.extra) {
    if (path != ro.v_file && path != ro.mesh_file && path != ro.mask_file && !filename.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("extra file ", ingest::Quoted(filename),
                       " is not named by a file option (v-file, mesh or mask in reader_options)"));
    }
  }
  return ro;
}

absl::StatusOr<std::string> Backend::Import(ImportRequest r) {
  static std::atomic<uint64_t> counter{0};
  PendingImport p;
  // The pid and a counter make ids unique within a second; a restarted process may have the
  // same pid (PID 1 in a container) and restart its counter, so a used id is skipped.
  do {
    p.id = absl::StrFormat("operations/import-%d-%d-%d", static_cast<int64_t>(Now()), ::getpid(),
                           counter.fetch_add(1));
  } while (journal_->Used(p.id));
  p.filename = r.filename;
  p.source = r.source;
  p.u_var = r.u_var;
  p.v_var = r.v_var;
  if (r.inbox_path.empty() && r.content == nullptr) {
    return absl::InvalidArgumentError("give content or inbox_file");
  }
  p.reader_options = r.reader_options;
  p.staged = r.inbox_path.empty();
  for (const auto& [filename, content] : r.extra_files) {
    if (absl::Status s = ingest::CheckUploadFileName(filename); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("extra_files: ", s.message()));
    }
    for (const auto& [other, path] : p.extra) {
      if (other == filename) {
        return absl::InvalidArgumentError(
            absl::StrCat("extra_files: ", ingest::Quoted(filename), " is given twice"));
      }
    }
    if (filename == r.filename) {
      return absl::InvalidArgumentError(absl::StrCat("extra_files: ", ingest::Quoted(filename),
                                                     " is also the name of the forecast file"));
    }
    p.extra.emplace_back(filename, journal_->ExtraUploadPath(p.id, filename));
  }
  if (absl::StatusOr<ReadOptions> ro = ImportReadOptions(p); !ro.ok()) return ro.status();
  p.staged = false;
  p.create_unix_s = Now();
  for (size_t e = 0; e < r.extra_files.size(); ++e) {
    if (absl::Status s = journal_->StageUpload(p.extra[e].second, *r.extra_files[e].second);
        !s.ok()) {
      for (size_t k = 0; k <= e; ++k) ::unlink(p.extra[k].second.c_str());
      return absl::UnavailableError(absl::StrCat("cannot stage an extra file: ", s.message()));
    }
  }
  const auto unstage_extra = [&p] {
    for (const auto& [filename, path] : p.extra) ::unlink(path.c_str());
  };
  if (r.inbox_path.empty()) {
    p.path = journal_->UploadPath(p.id, p.filename);
    p.staged = true;
    if (absl::Status s = journal_->StageUpload(p.path, *r.content); !s.ok()) {
      ::unlink(p.path.c_str());
      unstage_extra();
      return absl::UnavailableError(absl::StrCat("cannot stage the upload: ", s.message()));
    }
    ImportStepHook(ImportStep::kStaged);
  } else {
    p.path = r.inbox_path;
  }
  if (absl::Status s = journal_->PutPending(p); !s.ok()) {
    if (p.staged) ::unlink(p.path.c_str());
    unstage_extra();
    return absl::UnavailableError(absl::StrCat("cannot record the import: ", s.message()));
  }
  ImportStepHook(ImportStep::kAccepted);
  log_.AddImport(p.id, p.filename, p.create_unix_s);
  if (absl::Status s = SubmitImportJob(p); !s.ok()) return s;
  return p.id;
}

absl::Status Backend::SubmitImportJob(const PendingImport& p) {
  {
    std::lock_guard<std::mutex> l(imports_mu_);
    pending_imports_[p.id] = p;
  }
  auto id = importer_->Submit(
      std::string(kImportPrefix) + p.id,
      [this, p](const JobContext&) -> absl::Status { return RunImport(p); }, p.id);
  if (!id.ok()) {
    // Not queued: the import stays pending and runs at the next start.
    std::lock_guard<std::mutex> l(imports_mu_);
    pending_imports_.erase(p.id);
    return id.status();
  }
  return absl::OkStatus();
}

absl::Status Backend::RunImport(PendingImport p) {
  {
    std::lock_guard<std::mutex> l(imports_mu_);
    pending_imports_.erase(p.id);
  }
  ++p.attempts;
  (void)journal_->PutPending(p);  // best effort: a lost count only allows one more attempt
  ImportStepHook(ImportStep::kStarted);
  absl::StatusOr<ReadOptions> ro = ImportReadOptions(p);  // checked when accepted
  absl::StatusOr<storage::IngestResult> res =
      ro.ok() ? IngestFiles({p.path}, *std::move(ro)) : ro.status();
  ImportStepHook(ImportStep::kIngested);
  absl::StatusOr<ImportForecastResponse> resp = ImportForecastResponse();
  if (res.ok()) {
    resp->set_already_present(res->already_present);
    if (const storage::ForecastEntry* e = snapshot()->catalog->Get(res->id)) {
      FillForecastProto(*e, ForecastsInUse().contains(e->id), resp->mutable_forecast());
    }
    log_.SetImportResponse(p.id, *resp);
  } else {
    resp = res.status();
  }
  FinishImport(p, ImportOperation(p, Now(), resp), res.status());
  return res.status();
}

void Backend::FinishImport(const PendingImport& p, const Operation& op, const absl::Status& why) {
  // If the record cannot be written the import stays pending and runs again at the next start.
  const absl::Status recorded = journal_->Finish(p.id, op);
  ImportStepHook(ImportStep::kFinished);
  if (recorded.ok()) DisposeUpload(p, why);
  log_.FinishImport(op);
  journal_->Prune(options_.operations.keep_finished);
}

void Backend::DisposeUpload(const PendingImport& p, const absl::Status& why) const {
  // Extra uploads go with their import: deleted on success, else into DATA/failed/ too.
  for (const auto& [filename, path] : p.extra) {
    struct stat st;
    if (::lstat(path.c_str(), &st) != 0) continue;  // disposed of already
    if (why.ok()) {
      ::unlink(path.c_str());
    } else {
      const std::string name =
          filename.empty() ? std::filesystem::path(path).filename().string() : filename;
      (void)ingest::MoveToFailed(options_.data_dir, path, name, why);
    }
  }
  if (!p.staged) return;
  if (why.ok()) {
    ::unlink(p.path.c_str());
    return;
  }
  struct stat st;
  if (::lstat(p.path.c_str(), &st) != 0) return;  // disposed of already
  (void)ingest::MoveToFailed(options_.data_dir, p.path, p.filename.empty() ? "upload" : p.filename,
                             why);
}

absl::Status Backend::RecoverImports() {
  auto finished = journal_->LoadFinished();
  if (!finished.ok()) return finished.status();
  for (const Operation& op : *finished) log_.LoadImport(op);
  auto rec = journal_->Recover();
  if (!rec.ok()) return rec.status();
  for (const auto& entry : rec->finished_unclean) {
    const PendingImport& p = entry.first;
    const Operation& op = entry.second;
    const absl::Status why =
        op.has_error()
            ? absl::Status(static_cast<absl::StatusCode>(op.error().code()), op.error().message())
            : absl::OkStatus();
    FinishImport(p, op, why);
  }
  for (const std::string& path : rec->orphan_uploads) {
    (void)ingest::MoveToFailed(
        options_.data_dir, path, std::filesystem::path(path).filename().string(),
        absl::AbortedError("ORPHANED: an upload whose ImportForecast was not accepted before the "
                           "server stopped (the client got no operation); import it again"));
  }
  for (PendingImport& p : rec->pending) {
    if (p.attempts >= options_.import_max_attempts) {
      const absl::Status why = absl::AbortedError(absl::StrFormat(
          "the import was interrupted %d times by the server stopping (a crash, a kill or an "
          "out-of-memory kill while reading it?); it is not retried again",
          p.attempts));
      FinishImport(p, ImportOperation(p, Now(), why), why);
      continue;
    }
    log_.AddImport(p.id, p.filename, p.create_unix_s);
    if (absl::Status s = SubmitImportJob(p); !s.ok()) return s;
  }
  return absl::OkStatus();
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
