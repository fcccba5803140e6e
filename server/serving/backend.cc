#include "server/serving/backend.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "server/ingest/bathy/data_dir_obstacles.h"
#include "server/ingest/inbox.h"
#include "server/ingest/reader.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/mission_solve.h"
#include "server/planning/hj/reach_problem.h"
#include "server/planning/hj/solver.h"
#include "server/serving/names.h"
#include "storage/fs_util.h"
#include "storage/hash.h"
#include "storage/value_blob.h"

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

SolveMetadata::State ToProto(JobState s) {
  switch (s) {
    case JobState::kQueued:
      return SolveMetadata::QUEUED;
    case JobState::kRunning:
      return SolveMetadata::RUNNING;
    case JobState::kSucceeded:
      return SolveMetadata::SUCCEEDED;
    case JobState::kFailed:
      return SolveMetadata::FAILED;
    case JobState::kCancelled:
      return SolveMetadata::CANCELLED;
  }
  return SolveMetadata::STATE_UNSPECIFIED;
}

bool IsFinished(SolveMetadata::State s) {
  return s == SolveMetadata::SUCCEEDED || s == SolveMetadata::FAILED ||
         s == SolveMetadata::CANCELLED;
}

storage::Region TargetBox(const Mission& m) {
  const double dlat = m.target_radius_m() / (kEarthRadiusM * M_PI / 180.0);
  const double coslat = std::max(0.01, std::cos(m.target().lat_deg() * M_PI / 180.0));
  const double dlon = dlat / coslat;
  return storage::Region{m.target().lon_deg() - dlon, m.target().lon_deg() + dlon,
                         m.target().lat_deg() - dlat, m.target().lat_deg() + dlat};
}

}  // namespace

Backend::Backend(BackendOptions options) : options_(std::move(options)) {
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
  auto catalog = storage::Catalog::Open(b->options_.data_dir);
  if (!catalog.ok()) return catalog.status();
  b->catalog_ = *std::move(catalog);
  auto registry = Registry::Open(b->options_.data_dir);
  if (!registry.ok()) return registry.status();
  b->registry_ = *std::move(registry);
  if (absl::Status s = b->Load(); !s.ok()) return s;
  Backend* self = b.get();
  b->scheduler_ = std::make_unique<Scheduler>(
      SchedulerOptions{.workers = b->options_.solve_workers, .nice = b->options_.solve_nice},
      [self](const JobInfo& info) { self->OnJobChange(info); });
  b->importer_ =
      std::make_unique<Scheduler>(SchedulerOptions{.workers = 1, .nice = 5},
                                  [self](const JobInfo& info) { self->OnJobChange(info); });
  b->whatif_ = std::make_unique<WhatIfRunner>(b->options_.whatif);
  // Jobs that were queued or running when the last process stopped run again, under their ids.
  auto jobs = b->registry_->LoadJobs();
  if (!jobs.ok()) return jobs.status();
  std::vector<JobRecord> rerun;
  {
    std::lock_guard<std::mutex> l(b->mu_);
    for (JobRecord& j : *jobs) {
      if (!IsFinished(j.meta.state())) rerun.push_back(j);
      b->solves_[j.id] = j.meta;
    }
  }
  for (const JobRecord& j : rerun) {
    const std::string mission = j.meta.mission(), fid = j.meta.forecast_id();
    {
      std::lock_guard<std::mutex> l(b->mu_);
      if (!b->missions_.count(mission)) continue;
      b->triggers_[SolveKey(mission, fid)] = "restart";
    }
    auto id = b->scheduler_->Submit(
        SolveKey(mission, fid),
        [self, mission, fid](const JobContext& ctx) { return self->RunSolve(mission, fid, ctx); },
        j.id);
    if (!id.ok()) return id.status();
  }
  b->ScheduleAll("startup", /*force=*/false);
  return b;
}

absl::Status Backend::Load() {
  auto missions = registry_->LoadMissions();
  if (!missions.ok()) return missions.status();
  auto vessels = registry_->LoadVessels();
  if (!vessels.ok()) return vessels.status();
  auto values = registry_->LatestValues();
  if (!values.ok()) return values.status();
  std::map<std::string, std::shared_ptr<MissionValue>> loaded;
  {
    std::lock_guard<std::mutex> l(mu_);
    for (Mission& m : *missions) {
      auto parsed = ParseChildName("name", m.name(), "missions");
      if (!parsed.ok()) {
        return absl::DataLossError("registry holds a bad mission name " + m.name());
      }
      mission_operator_[m.name()] = parsed->operator_id;
      missions_[m.name()] = std::move(m);
    }
    for (Vessel& v : *vessels) {
      next_handle_ = std::max(next_handle_, v.sbd_handle() + 1);
      vessel_by_handle_[v.sbd_handle()] = v.name();
      vessels_[v.name()] = std::move(v);
    }
    for (const ValueRecord& r : *values) {
      max_version_[r.mission] = r.version;
      if (!missions_.count(r.mission)) continue;
      auto vf = storage::LoadValueBlob(r.path);
      if (!vf.ok()) {
        // A damaged blob is reported and the mission is solved again; startup goes on.
        last_error_[r.mission] =
            "stored value function unreadable: " + std::string(vf.status().message());
        continue;
      }
      auto mv = std::make_shared<MissionValue>();
      mv->mission = r.mission;
      mv->version = r.version;
      mv->forecast_id = r.forecast_id;
      mv->forecast_issue_unix_s = r.forecast_issue_unix_s;
      mv->computed_unix_s = r.computed_unix_s;
      mv->vf = *std::move(vf);
      loaded[r.mission] = std::move(mv);
    }
  }
  // Forecast flows for track prediction, through FlowFor (obstacles as in a solve, one load per
  // forecast); a forecast removed by retention leaves `flow` empty.
  for (auto& [name, mv] : loaded) {
    if (auto flow = FlowFor(mv->forecast_id); flow.ok()) mv->flow = *std::move(flow);
  }
  std::lock_guard<std::mutex> l(mu_);
  for (auto& [name, mv] : loaded) values_[name] = std::move(mv);
  PublishLocked();
  return absl::OkStatus();
}

void Backend::PublishLocked() {
  auto s = std::make_shared<ServingSnapshot>();
  s->epoch = ++epoch_;
  for (const auto& [name, mv] : values_) s->values.emplace(name, mv);
  s->catalog = catalog_->snapshot();
  for (const storage::ForecastEntry& e : s->catalog->entries()) {
    s->newest_issue_unix_s = std::max(s->newest_issue_unix_s, e.issue_unix_s);
  }
  snapshot_.Publish(std::move(s));
}

const storage::ForecastEntry* Backend::CoveringForecast(const storage::CatalogSnapshot& cat,
                                                        const Mission& m) const {
  const storage::Region box = TargetBox(m);
  const double ws = IsSet(m.start_window_start()) ? ToUnixSeconds(m.start_window_start()) : 0;
  const double we = IsSet(m.start_window_end()) ? ToUnixSeconds(m.start_window_end()) : 0;
  for (const storage::ForecastEntry& e : cat.entries()) {  // newest issue first
    if (!storage::EntryCoversRegion(e, box)) continue;
    if (ws > 0 && e.valid_end_unix_s <= ws + 3600) continue;
    if (we > 0 && e.valid_start_unix_s > we) continue;
    return &e;
  }
  return nullptr;
}

void Backend::MaybeSchedule(const Mission& m, const std::string& forecast_id,
                            const std::string& trigger, bool force) {
  const std::string name = m.name();
  const std::string key = SolveKey(name, forecast_id);
  {
    std::lock_guard<std::mutex> l(mu_);
    auto it = values_.find(name);
    if (!force && it != values_.end() && it->second->forecast_id == forecast_id) return;
    triggers_.emplace(key, trigger);
  }
  auto id = scheduler_->Submit(key, [this, name, forecast_id](const JobContext& ctx) {
    return RunSolve(name, forecast_id, ctx);
  });
  if (!id.ok()) {
    std::lock_guard<std::mutex> l(mu_);
    last_error_[name] = std::string(id.status().message());
  }
}

void Backend::ScheduleAll(const std::string& trigger, bool force) {
  std::vector<std::pair<Mission, std::string>> todo;
  {
    std::lock_guard<std::mutex> l(mu_);
    auto cat = catalog_->snapshot();
    for (const auto& [name, m] : missions_) {
      if (const storage::ForecastEntry* e = CoveringForecast(*cat, m)) todo.emplace_back(m, e->id);
    }
  }
  for (const auto& [m, fid] : todo) MaybeSchedule(m, fid, trigger, force);
}

absl::StatusOr<std::shared_ptr<const FlowField>> Backend::FlowFor(const std::string& forecast_id) {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (auto it = flows_.find(forecast_id); it != flows_.end()) {
      if (auto f = it->second.lock()) return f;
    }
  }
  auto fc = catalog_->LoadForecast(forecast_id);
  if (!fc.ok()) return fc.status();
  if (absl::Status s =
          ApplyDataDirObstacles(options_.data_dir, options_.obstacles_min_depth_m, &fc->flow);
      !s.ok()) {
    return s;
  }
  auto flow = std::make_shared<const FlowField>(std::move(fc->flow));
  std::lock_guard<std::mutex> l(mu_);
  flows_[forecast_id] = flow;
  return flow;
}

absl::Status Backend::RunSolve(const std::string& name, const std::string& forecast_id,
                               const JobContext& ctx) {
  Mission m;
  std::string op;
  {
    std::lock_guard<std::mutex> l(mu_);
    auto it = missions_.find(name);
    if (it == missions_.end()) return absl::CancelledError("mission " + name + " was deleted");
    m = it->second;
    op = mission_operator_[name];
  }
  const double t_begin = Now();
  auto flow = FlowFor(forecast_id);
  if (!flow.ok()) return flow.status();
  const FlowField& f = **flow;
  double t0 = f.times_unix_s().front();
  const double t_end = f.times_unix_s().back();
  if (IsSet(m.start_window_start())) t0 = std::max(t0, ToUnixSeconds(m.start_window_start()));
  if (t0 >= t_end) {
    return absl::FailedPreconditionError(
        absl::StrFormat("forecast %s ends before the mission's start window", forecast_id));
  }
  SolverOptions so = options_.solver;
  so.forecast_id = forecast_id;
  so.cancel = ctx.cancel;
  so.progress = [&ctx](double fr) { ctx.progress(0.95 * fr); };
  auto vf =
      SolveReach(f, TargetDisk{m.target().lon_deg(), m.target().lat_deg(), m.target_radius_m()},
                 m.u_max_mps(), t0, t_end - t0, so);
  if (!vf.ok()) return vf.status();
  if (ctx.cancel->load()) return absl::CancelledError("solve cancelled");

  int64_t version;
  {
    std::lock_guard<std::mutex> l(mu_);
    version = ++max_version_[name];
  }
  auto parsed = ParseChildName("name", name, "missions");
  if (!parsed.ok()) return parsed.status();
  const std::string dir = absl::StrFormat("%s/values/%s/%s", options_.data_dir, op, parsed->id);
  auto path =
      storage::PublishValueBlob(dir, absl::StrFormat("v%06d-%s.hhb", version, forecast_id), *vf,
                                {{"mission", name}, {"value_version", absl::StrCat(version)}});
  if (!path.ok()) return path.status();
  if (options_.after_blob_written) {
    if (absl::Status s = options_.after_blob_written(); !s.ok()) {
      ::unlink(path->c_str());
      return s;
    }
  }
  const storage::ForecastEntry* entry = catalog_->snapshot()->Get(forecast_id);
  ValueRecord rec{name, version, forecast_id, entry ? entry->issue_unix_s : 0, Now(), *path};
  if (absl::Status s = registry_->AddValue(rec); !s.ok()) return s;
  auto mapped = storage::LoadValueBlob(*path);
  if (!mapped.ok()) return mapped.status();
  auto mv = std::make_shared<MissionValue>();
  mv->mission = name;
  mv->version = version;
  mv->forecast_id = forecast_id;
  mv->forecast_issue_unix_s = rec.forecast_issue_unix_s;
  mv->computed_unix_s = rec.computed_unix_s;
  mv->vf = *std::move(mapped);
  mv->flow = *flow;
  {
    std::lock_guard<std::mutex> l(mu_);
    if (!missions_.count(name)) return absl::CancelledError("mission " + name + " was deleted");
    auto cur = values_.find(name);
    // An older forecast's solve never replaces a value function from a newer one.
    if (cur == values_.end() || cur->second->forecast_issue_unix_s <= mv->forecast_issue_unix_s) {
      values_[name] = mv;
      last_error_.erase(name);
      PublishLocked();
    }
    last_solve_s_ = Now() - t_begin;
  }
  // Retention of old versions: their mappings stay valid for readers (unlink keeps them).
  if (auto old = registry_->OldValues(name, std::max(1, options_.keep_value_versions)); old.ok()) {
    for (const ValueRecord& r : *old) {
      if (registry_->DeleteValue(r.mission, r.version).ok()) ::unlink(r.path.c_str());
    }
  }
  return absl::OkStatus();
}

void Backend::OnJobChange(const JobInfo& info) {
  const bool import = absl::StartsWith(info.key, kImportPrefix);
  if (options_.on_job) options_.on_job(info, import ? "import" : "solve");
  if (import) {
    std::lock_guard<std::mutex> l(mu_);
    ImportJob& j = imports_[info.id];
    j.meta.set_progress_percent(100 * info.progress);
    if (info.end_unix_s > 0) *j.meta.mutable_end_time() = FromUnixSeconds(info.end_unix_s);
    return;
  }
  JobRecord rec;
  rec.id = info.id;
  {
    std::lock_guard<std::mutex> l(mu_);
    SolveMetadata& md = solves_[info.id];
    std::vector<std::string> parts = absl::StrSplit(info.key, absl::MaxSplits('@', 1));
    md.set_mission(parts[0]);
    if (parts.size() > 1) md.set_forecast_id(parts[1]);
    md.set_state(ToProto(info.state));
    md.set_progress_percent(100 * info.progress);
    *md.mutable_create_time() = FromUnixSeconds(info.create_unix_s);
    if (info.start_unix_s > 0) *md.mutable_start_time() = FromUnixSeconds(info.start_unix_s);
    if (info.end_unix_s > 0) *md.mutable_end_time() = FromUnixSeconds(info.end_unix_s);
    if (auto t = triggers_.find(info.key); t != triggers_.end()) {
      md.set_trigger(t->second);
      if (IsFinished(md.state())) triggers_.erase(t);
    }
    md.set_error_message(info.error);
    if (md.state() == SolveMetadata::SUCCEEDED) {
      ++solves_ok_;
      if (auto v = values_.find(md.mission()); v != values_.end()) {
        md.set_value_version(v->second->version);
      }
    } else if (md.state() == SolveMetadata::FAILED) {
      ++solves_failed_;
      last_error_[md.mission()] = info.error;
    }
    if (auto m = missions_.find(md.mission()); m != missions_.end()) {
      m->second.set_latest_operation(info.id);
    }
    rec.meta = md;
  }
  if (shutting_down_.load() && rec.meta.state() == SolveMetadata::CANCELLED) return;
  // Best effort: a lost job row only costs visibility (and a rerun after restart is then
  // triggered by the startup schedule instead).
  (void)registry_->PutJob(rec);
}

void Backend::SolveStats(double* last_s, int64_t* succeeded, int64_t* failed) const {
  std::lock_guard<std::mutex> l(mu_);
  *last_s = last_solve_s_;
  *succeeded = solves_ok_;
  *failed = solves_failed_;
}

// ---- Missions ----

absl::StatusOr<Mission> Backend::CreateMission(const std::string& operator_id, Mission m) {
  *m.mutable_create_time() = FromUnixSeconds(Now());
  {
    std::lock_guard<std::mutex> l(mu_);
    if (missions_.count(m.name())) {
      return absl::AlreadyExistsError("mission " + m.name() + " already exists");
    }
  }
  m.clear_value_state();
  if (absl::Status s = registry_->PutMission(m, operator_id); !s.ok()) return s;
  {
    std::lock_guard<std::mutex> l(mu_);
    missions_[m.name()] = m;
    mission_operator_[m.name()] = operator_id;
  }
  const storage::ForecastEntry* e = nullptr;
  auto cat = catalog_->snapshot();
  {
    std::lock_guard<std::mutex> l(mu_);
    e = CoveringForecast(*cat, m);
  }
  if (e != nullptr) MaybeSchedule(m, e->id, "mission-created", false);
  return *GetMission(m.name());
}

std::optional<Mission> Backend::GetMission(const std::string& name) const {
  std::lock_guard<std::mutex> l(mu_);
  auto it = missions_.find(name);
  if (it == missions_.end()) return std::nullopt;
  Mission m = it->second;
  auto v = values_.find(name);
  auto err = last_error_.find(name);
  if (v != values_.end()) {
    m.set_value_state(Mission::READY);
    m.set_value_version(v->second->version);
    auto* p = m.mutable_value_provenance();
    p->set_forecast_id(v->second->forecast_id);
    *p->mutable_forecast_issue_time() = FromUnixSeconds(v->second->forecast_issue_unix_s);
    p->set_value_version(v->second->version);
    *p->mutable_computed_time() = FromUnixSeconds(v->second->computed_unix_s);
    p->set_age_s(Now() - v->second->computed_unix_s);
  } else {
    m.set_value_state(Mission::PENDING);
    if (err != last_error_.end()) {
      // FAILED only when the newest solve job failed; a queued retry shows PENDING.
      auto job = solves_.find(m.latest_operation());
      if (job != solves_.end() && job->second.state() == SolveMetadata::FAILED) {
        m.set_value_state(Mission::FAILED);
      }
    }
  }
  if (err != last_error_.end()) {
    m.set_value_error(err->second);
  } else if (v == values_.end() && CoveringForecast(*catalog_->snapshot(), m) == nullptr) {
    m.set_value_error(
        "no catalogued forecast covers the target disk (and start window) yet; the mission is "
        "solved when one arrives");
  }
  return m;
}

std::vector<Mission> Backend::ListMissions(const std::string& operator_id) const {
  std::vector<std::string> names;
  {
    std::lock_guard<std::mutex> l(mu_);
    for (const auto& [name, op] : mission_operator_) {
      if (op == operator_id) names.push_back(name);
    }
  }
  std::vector<Mission> out;
  for (const std::string& n : names) {
    if (auto m = GetMission(n)) out.push_back(*std::move(m));
  }
  return out;
}

absl::Status Backend::DeleteMission(const std::string& name) {
  if (absl::Status s = registry_->DeleteMission(name); !s.ok()) return s;
  std::vector<std::string> jobs;
  {
    std::lock_guard<std::mutex> l(mu_);
    if (!missions_.erase(name)) return absl::NotFoundError("mission " + name + " not found");
    mission_operator_.erase(name);
    values_.erase(name);
    last_error_.erase(name);
    for (const auto& [id, md] : solves_) {
      if (md.mission() == name && !IsFinished(md.state())) jobs.push_back(id);
    }
    PublishLocked();
  }
  for (const std::string& id : jobs) (void)scheduler_->Cancel(id);
  return absl::OkStatus();
}

// ---- Vessels ----

absl::StatusOr<Vessel> Backend::RegisterVessel(const std::string& operator_id, Vessel v) {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (vessels_.count(v.name())) {
      return absl::AlreadyExistsError("vessel " + v.name() + " already exists");
    }
    v.set_sbd_handle(next_handle_++);
  }
  *v.mutable_create_time() = FromUnixSeconds(Now());
  v.set_last_sog_mps(-1);
  if (absl::Status s = registry_->PutVessel(v, operator_id); !s.ok()) return s;
  std::lock_guard<std::mutex> l(mu_);
  vessels_[v.name()] = v;
  vessel_by_handle_[v.sbd_handle()] = v.name();
  return v;
}

std::optional<Vessel> Backend::GetVessel(const std::string& name) const {
  std::lock_guard<std::mutex> l(mu_);
  auto it = vessels_.find(name);
  if (it == vessels_.end()) return std::nullopt;
  return it->second;
}

std::optional<Vessel> Backend::VesselByHandle(uint32_t handle) const {
  std::lock_guard<std::mutex> l(mu_);
  auto it = vessel_by_handle_.find(handle);
  if (it == vessel_by_handle_.end()) return std::nullopt;
  return vessels_.at(it->second);
}

std::vector<Vessel> Backend::ListVessels(const std::string& operator_id) const {
  const std::string prefix = "operators/" + operator_id + "/vessels/";
  std::lock_guard<std::mutex> l(mu_);
  std::vector<Vessel> out;
  for (const auto& [name, v] : vessels_) {
    if (absl::StartsWith(name, prefix)) out.push_back(v);
  }
  return out;
}

absl::StatusOr<bool> Backend::ReportFix(const std::string& vessel, double lon, double lat, double t,
                                        double sog_mps, std::optional<uint32_t> sequence) {
  if (sequence) {
    auto fresh = registry_->MarkSequence(vessel, *sequence);
    if (!fresh.ok()) return fresh.status();
    if (!*fresh) return false;
  }
  Vessel v;
  std::string op;
  {
    std::lock_guard<std::mutex> l(mu_);
    auto it = vessels_.find(vessel);
    if (it == vessels_.end()) return absl::NotFoundError("vessel " + vessel + " not found");
    if (it->second.has_last_position_time() && ToUnixSeconds(it->second.last_position_time()) > t) {
      return true;  // an older fix arriving late: recorded as seen, position kept
    }
    it->second.mutable_last_position()->set_lon_deg(lon);
    it->second.mutable_last_position()->set_lat_deg(lat);
    *it->second.mutable_last_position_time() = FromUnixSeconds(t);
    it->second.set_last_sog_mps(sog_mps);
    v = it->second;
    op = ParseChildName("name", vessel, "vessels")->operator_id;
  }
  if (absl::Status s = registry_->PutVessel(v, op); !s.ok()) return s;
  return true;
}

uint32_t Backend::NextScheduleSequence(const std::string& vessel) {
  std::lock_guard<std::mutex> l(mu_);
  return ++schedule_seq_[vessel];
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
  std::vector<Mission> todo;
  {
    std::lock_guard<std::mutex> l(mu_);
    PublishLocked();
    auto cat = catalog_->snapshot();
    for (const auto& [name, m] : missions_) {
      const storage::ForecastEntry* e = CoveringForecast(*cat, m);
      if (e != nullptr && e->id == forecast_id) todo.push_back(m);
    }
  }
  for (const Mission& m : todo) MaybeSchedule(m, forecast_id, "new-forecast", false);
}

// ---- Operations ----

absl::StatusOr<std::string> Backend::SubmitImport(
    const std::string& filename, std::function<absl::StatusOr<ImportForecastResponse>()> fn) {
  static std::atomic<uint64_t> counter{0};
  const std::string id =
      absl::StrFormat("operations/import-%d-%d", static_cast<int64_t>(Now()), counter.fetch_add(1));
  {
    std::lock_guard<std::mutex> l(mu_);
    ImportJob& j = imports_[id];
    j.meta.set_filename(filename);
    *j.meta.mutable_create_time() = FromUnixSeconds(Now());
  }
  return importer_->Submit(
      std::string(kImportPrefix) + id,
      [this, id, fn = std::move(fn)](const JobContext&) -> absl::Status {
        auto r = fn();
        if (!r.ok()) return r.status();
        std::lock_guard<std::mutex> l(mu_);
        imports_[id].response = *std::move(r);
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
  cat.load = [this](const std::string& id) { return FlowFor(id); };
  auto plan = PrepareWhatIf(r, target, cat, options_.whatif_limits, Now());
  if (!plan.ok()) return plan.status();
  return whatif_->Submit(operator_id, *std::move(plan));
}

absl::StatusOr<Operation> Backend::GetOperation(const std::string& name) const {
  if (auto w = whatif_->Get(name); w.ok()) return w;
  Operation op;
  op.set_name(name);
  absl::StatusOr<JobInfo> live = scheduler_->Get(name);
  if (!live.ok()) live = importer_->Get(name);
  std::lock_guard<std::mutex> l(mu_);
  if (auto it = imports_.find(name); it != imports_.end()) {
    hitchhike::v1::ImportForecastMetadata md = it->second.meta;
    if (!live.ok()) return absl::NotFoundError("operation " + name + " not found");
    md.set_progress_percent(100 * live->progress);
    op.mutable_metadata()->PackFrom(md);
    op.set_done(live->state != JobState::kQueued && live->state != JobState::kRunning);
    if (live->state == JobState::kSucceeded && it->second.response) {
      op.mutable_response()->PackFrom(*it->second.response);
    } else if (op.done()) {
      op.mutable_error()->set_code(live->state == JobState::kCancelled ? 1 : 3);
      op.mutable_error()->set_message(live->error);
    }
    return op;
  }
  auto it = solves_.find(name);
  if (it == solves_.end()) return absl::NotFoundError("operation " + name + " not found");
  SolveMetadata md = it->second;
  if (live.ok() && live->state == JobState::kRunning) {
    md.set_progress_percent(100 * live->progress);
  }
  op.mutable_metadata()->PackFrom(md);
  op.set_done(IsFinished(md.state()));
  if (md.state() == SolveMetadata::SUCCEEDED) {
    op.mutable_response()->PackFrom(md);
  } else if (md.state() == SolveMetadata::FAILED || md.state() == SolveMetadata::CANCELLED) {
    op.mutable_error()->set_code(md.state() == SolveMetadata::CANCELLED ? 1 : 13);
    op.mutable_error()->set_message(md.error_message());
  }
  return op;
}

std::vector<Operation> Backend::ListOperations(const std::string& mission) const {
  std::vector<std::string> ids;
  {
    std::lock_guard<std::mutex> l(mu_);
    for (const auto& [id, md] : solves_) {
      if (mission.empty() || md.mission() == mission) ids.push_back(id);
    }
    if (mission.empty()) {
      for (const auto& [id, j] : imports_) ids.push_back(id);
    }
  }
  for (const std::string& id : whatif_->Names(mission)) ids.push_back(id);
  std::vector<Operation> out;
  for (const std::string& id : ids) {
    if (auto op = GetOperation(id); op.ok()) out.push_back(*std::move(op));
  }
  return out;
}

std::string Backend::OperationMission(const std::string& name) const {
  if (std::string w = whatif_->MissionOf(name); !w.empty()) return w;
  std::lock_guard<std::mutex> l(mu_);
  auto it = solves_.find(name);
  return it == solves_.end() ? "" : it->second.mission();
}

absl::Status Backend::CancelOperation(const std::string& name) {
  if (!whatif_->MissionOf(name).empty()) return whatif_->Cancel(name);
  absl::Status s = scheduler_->Cancel(name);
  if (absl::IsNotFound(s)) s = importer_->Cancel(name);
  return s;
}

}  // namespace hh::serving
