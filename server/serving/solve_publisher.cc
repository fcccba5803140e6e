#include "server/serving/solve_publisher.h"

#include <unistd.h>

#include <algorithm>
#include <optional>
#include <set>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/ingest/bathy/data_dir_obstacles.h"
#include "server/ingest/bathy/distance.h"
#include "server/planning/flow/planning_grid.h"
#include "server/planning/hj/avoid.h"
#include "server/planning/hj/mission_solve.h"
#include "server/planning/hj/reach_problem.h"
#include "server/serving/names.h"
#include "server/serving/obstacles.h"
#include "server/sim/regional_risk.h"
#include "storage/hash.h"
#include "storage/risk_map_blob.h"
#include "storage/value_blob.h"

namespace hh::serving {

using hitchhike::v1::Mission;

SolvePublisher::SolvePublisher(SolvePublisherOptions options, storage::Catalog* catalog,
                               ValueRecords* registry, FleetStore* fleet, OperationLog* log)
    : options_(std::move(options)),
      catalog_(catalog),
      registry_(registry),
      fleet_(fleet),
      log_(log) {}

namespace {

// The inevitable set of a mission (planning/hj/avoid.h) on its value function's box at the
// forecast's own spacing: first order, RK1, 3-hourly slices. It is a safety flag read at a point,
// not a plan, and that keeps it at about a tenth of the mission's solve (docs/numerics.md).
absl::StatusOr<ValueFunction> InevitableSet(const FlowField& f, const ValueFunction& vf,
                                            double u_max_mps, double t0, double horizon_s,
                                            const SolverOptions& base) {
  // The value box is already on the forecast's nodes: cut it there, unrefined.
  const TargetDisk& tg = vf.meta().target;
  auto cut = PlanningFlowFor(
      f, tg.lon_deg, tg.lat_deg, tg.radius_m, u_max_mps, horizon_s,
      PlanningGridOptions{.min_target_cells = 1e-9, .operating_area = vf.grid().Box()});
  if (!cut.ok()) return cut.status();
  SolverOptions o = base;
  o.scheme = SpatialScheme::kFirstOrder;
  o.time_scheme = TimeScheme::kRk1;
  o.output_interval_s = 3 * 3600.0;
  o.progress = nullptr;
  const FlowField& box = cut->flow;
  return SolveAvoid(box, AvoidClearanceM(box, DistanceToObstacleKm(box.grid(), box.land_mask())),
                    u_max_mps, t0, horizon_s, o);
}

// A blob beside the value blob: "v000001-F.hhb" -> "v000001-F.<part>.hhb" (the inevitable set
// is "avoid", the risk map "risk").
std::string SideBlobPath(const std::string& value_path, const std::string& part) {
  const std::string ext = ".hhb";
  if (value_path.size() < ext.size() ||
      value_path.compare(value_path.size() - ext.size(), ext.size(), ext) != 0) {
    return value_path + "." + part;
  }
  return value_path.substr(0, value_path.size() - ext.size()) + "." + part + ".hhb";
}
std::string AvoidBlobPath(const std::string& value_path) {
  return SideBlobPath(value_path, "avoid");
}
std::string RiskBlobPath(const std::string& value_path) { return SideBlobPath(value_path, "risk"); }

}  // namespace

absl::Status SolvePublisher::Load() {
  auto values = registry_->LatestValues();
  if (!values.ok()) return values.status();
  const std::shared_ptr<const FleetSnapshot> fleet = fleet_->view();
  std::map<std::string, std::shared_ptr<MissionValue>> loaded;
  for (const ValueRecord& r : *values) {
    {
      std::lock_guard<std::mutex> l(mu_);
      max_version_[r.mission] = r.version;
    }
    if (!fleet->missions.count(r.mission)) continue;
    auto vf = storage::LoadValueBlob(r.path);
    if (!vf.ok()) {
      // A damaged blob is reported and the mission is solved again; startup goes on.
      log_->SetError(r.mission,
                     "stored value function unreadable: " + std::string(vf.status().message()));
      continue;
    }
    auto mv = std::make_shared<MissionValue>();
    mv->mission = r.mission;
    mv->version = r.version;
    mv->forecast_id = r.forecast_id;
    mv->forecast_issue_unix_s = r.forecast_issue_unix_s;
    mv->computed_unix_s = r.computed_unix_s;
    mv->vf = *std::move(vf);
    // An older version has no inevitable set: its answers leave `inevitable` unset.
    if (auto avoid = storage::LoadValueBlob(AvoidBlobPath(r.path)); avoid.ok()) {
      mv->avoid = std::make_shared<const ValueFunction>(*std::move(avoid));
    }
    if (auto map = storage::LoadRiskMapBlob(RiskBlobPath(r.path)); map.ok()) {
      mv->risk_map = std::make_shared<const RiskMap>(*std::move(map));
    }
    loaded[r.mission] = std::move(mv);
  }
  std::set<std::string> sources;
  for (const storage::ForecastEntry& e : catalog_->snapshot()->entries()) sources.insert(e.source);
  for (const std::string& src : sources) (void)Recalibrate(src);  // a failure keeps none
  // Forecast flows for track prediction, through FlowFor (obstacles as in a solve, one load per
  // forecast); a forecast removed by retention leaves `flow` empty.
  for (auto& [name, mv] : loaded) {
    const std::shared_ptr<const Mission> m = fleet->missions.Get(name);
    auto obstacles = ObstaclesOf(*m);
    if (!obstacles.ok()) continue;
    if (auto flow = FlowFor(mv->forecast_id, *obstacles); flow.ok()) mv->flow = *std::move(flow);
  }
  {
    std::lock_guard<std::mutex> l(mu_);
    for (auto& [name, mv] : loaded) values_[name] = std::move(mv);
    ++values_generation_;
  }
  Publish();
  return absl::OkStatus();
}

void SolvePublisher::Publish() {
  std::lock_guard<std::mutex> pl(publish_mu_);
  auto s = std::make_shared<ServingSnapshot>();
  s->epoch = ++epoch_;
  s->catalog = catalog_->snapshot();
  const std::shared_ptr<const FleetSnapshot> stored = fleet_->view();
  {
    // Values and mission errors are read together: RunSolve changes both under mu_.
    std::lock_guard<std::mutex> l(mu_);
    std::optional<std::map<std::string, OperationLog::MissionState>> states =
        log_->MissionStatesSince(&composed_.states_generation);
    // The missions are composed again only when something they are composed from changed; a
    // vessel fix changes none of it, and its snapshot shares the composed missions and values.
    if (states || !composed_.stored.SameAs(stored->missions) ||
        !composed_.zones.SameAs(stored->zones) || composed_.catalog != s->catalog ||
        composed_.values_generation != values_generation_) {
      if (!states) states = log_->MissionStates();
      std::vector<std::shared_ptr<const Mission>> missions;
      std::vector<std::shared_ptr<const MissionValue>> values;
      missions.reserve(stored->missions.size());
      const std::optional<double> imported = ImportedMinDepthM(options_.data_dir);
      for (const std::shared_ptr<const Mission>& m : stored->missions) {  // by name
        auto v = values_.find(m->name());
        const MissionValue* value = v == values_.end() ? nullptr : v->second.get();
        if (value != nullptr) values.push_back(v->second);
        auto st = states->find(m->name());
        const std::string* err =
            st != states->end() && st->second.error ? &*st->second.error : nullptr;
        const bool failed = st != states->end() && st->second.latest_solve_failed;
        Mission composed = ComposeMission(*m, value, err, failed, *s->catalog);
        auto obstacles =
            ResolveObstacles(*m, imported, options_.obstacles_min_depth_m, stored->zones);
        composed.set_obstacles(obstacles.ok() ? obstacles->Describe()
                                              : std::string(obstacles.status().message()));
        missions.push_back(std::make_shared<const Mission>(std::move(composed)));
      }
      composed_.missions = NamedMap<Mission>::FromSorted(std::move(missions));
      composed_.values = NamedMap<MissionValue>::FromSorted(std::move(values));
      composed_.stored = stored->missions;
      composed_.zones = stored->zones;
      composed_.catalog = s->catalog;
      composed_.values_generation = values_generation_;
      composed_.newest_issue_unix_s = 0;
      for (const storage::ForecastEntry& e : s->catalog->entries()) {
        composed_.newest_issue_unix_s = std::max(composed_.newest_issue_unix_s, e.issue_unix_s);
      }
    }
  }
  s->values = composed_.values;
  s->newest_issue_unix_s = composed_.newest_issue_unix_s;
  {
    std::lock_guard<std::mutex> l(mu_);
    s->error_calibrations = calibrations_;
  }
  auto fleet = std::make_shared<FleetSnapshot>();
  fleet->missions = composed_.missions;
  fleet->mission_operator = stored->mission_operator;
  fleet->vessels = stored->vessels;
  fleet->vessel_by_handle = stored->vessel_by_handle;
  fleet->zones = stored->zones;
  s->fleet = std::move(fleet);
  snapshot_.Publish(std::move(s));
}

absl::Status SolvePublisher::Recalibrate(const std::string& source) {
  const std::shared_ptr<const storage::CatalogSnapshot> cat = catalog_->snapshot();
  std::vector<sim::CalibrationForecast> forecasts;
  for (const storage::ForecastEntry& e : cat->entries()) {
    if (e.source != source || e.steady()) continue;
    forecasts.push_back(
        sim::CalibrationForecast{.id = e.id,
                                 .issue_unix_s = e.issue_unix_s,
                                 .load = [this, id = e.id]() -> absl::StatusOr<FlowField> {
                                   auto fc = catalog_->LoadForecast(id);
                                   if (!fc.ok()) return fc.status();
                                   return std::move(fc->flow);
                                 },
                                 .valid_start_unix_s = e.valid_start_unix_s,
                                 .valid_end_unix_s = e.valid_end_unix_s});
  }
  auto c = sim::CalibrateForecastError(source, std::move(forecasts));
  if (!c.ok()) return c.status();
  {
    std::lock_guard<std::mutex> l(mu_);
    auto next = std::make_shared<std::map<std::string, sim::ErrorCalibration>>(*calibrations_);
    if (*c) {
      (*next)[source] = **std::move(c);
    } else {
      next->erase(source);
    }
    calibrations_ = std::move(next);
  }
  return absl::OkStatus();
}

absl::StatusOr<MissionObstacles> SolvePublisher::ObstaclesOf(const Mission& m) const {
  return ResolveObstacles(m, ImportedMinDepthM(options_.data_dir), options_.obstacles_min_depth_m,
                          fleet_->view()->zones);
}

absl::StatusOr<std::shared_ptr<const FlowField>> SolvePublisher::FlowFor(
    const std::string& forecast_id) {
  auto obstacles = ObstaclesOf(Mission());
  if (!obstacles.ok()) return obstacles.status();
  return FlowFor(forecast_id, *obstacles);
}

absl::StatusOr<std::shared_ptr<const FlowField>> SolvePublisher::FlowFor(
    const std::string& forecast_id, const MissionObstacles& obstacles) {
  const std::string key = forecast_id + "|" + obstacles.Key();
  {
    std::lock_guard<std::mutex> l(mu_);
    if (auto it = flows_.find(key); it != flows_.end()) {
      if (auto f = it->second.lock()) return f;
    }
  }
  auto fc = catalog_->LoadForecast(forecast_id);
  if (!fc.ok()) return fc.status();
  if (absl::Status s = ApplyObstacles(options_.data_dir, obstacles, &fc->flow); !s.ok()) return s;
  auto flow = std::make_shared<const FlowField>(std::move(fc->flow));
  std::lock_guard<std::mutex> l(mu_);
  for (auto it = flows_.begin(); it != flows_.end();) {  // forget flows nobody holds any more
    it = it->second.expired() ? flows_.erase(it) : std::next(it);
  }
  flows_[key] = flow;
  return flow;
}

std::shared_ptr<const MissionValue> SolvePublisher::Value(const std::string& mission) const {
  std::lock_guard<std::mutex> l(mu_);
  auto it = values_.find(mission);
  return it == values_.end() ? nullptr : it->second;
}

void SolvePublisher::Forget(const std::string& mission) {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (values_.erase(mission)) ++values_generation_;
  }
  Publish();
}

absl::Status SolvePublisher::RunSolve(const std::string& name, const std::string& forecast_id,
                                      const JobContext& ctx) {
  Mission m;
  std::string op;
  {
    const std::shared_ptr<const FleetSnapshot> fleet = fleet_->view();
    const std::shared_ptr<const Mission> stored = fleet->missions.Get(name);
    if (!stored) return absl::CancelledError("mission " + name + " was deleted");
    m = *stored;
    op = fleet->mission_operator.at(name);
  }
  const double t_begin = options_.now();
  auto obstacles = ObstaclesOf(m);
  if (!obstacles.ok()) return obstacles.status();
  auto flow = FlowFor(forecast_id, *obstacles);
  if (!flow.ok()) return flow.status();
  const FlowField& f = **flow;
  double t0 = f.times_unix_s().front();
  if (IsSet(m.start_window_start())) t0 = std::max(t0, ToUnixSeconds(m.start_window_start()));
  // A steady forecast (one time step) covers any time: hold it over the steady horizon.
  const double t_end = f.steady() ? t0 + options_.steady_horizon_s : f.times_unix_s().back();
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
  {
    ValueMeta meta = vf->meta();
    meta.obstacles = obstacles->Describe();
    vf = vf->WithMeta(std::move(meta));
  }
  auto avoid = InevitableSet(f, *vf, m.u_max_mps(), t0, t_end - t0, so);
  if (!avoid.ok()) return avoid.status();
  if (ctx.cancel->load()) return absl::CancelledError("solve cancelled");

  int64_t version;
  {
    std::lock_guard<std::mutex> l(mu_);
    version = ++max_version_[name];
  }
  auto parsed = ParseChildName("name", name, "missions");
  if (!parsed.ok()) return parsed.status();
  const std::string dir = absl::StrFormat("%s/values/%s/%s", options_.data_dir, op, parsed->id);
  // The inevitable set first: a value blob that exists always has its own beside it.
  const std::string file = absl::StrFormat("v%06d-%s.hhb", version, forecast_id);
  auto avoid_path =
      storage::PublishValueBlob(dir, AvoidBlobPath(file), *avoid,
                                {{"mission", name}, {"value_version", absl::StrCat(version)}});
  if (!avoid_path.ok()) return avoid_path.status();
  auto path = storage::PublishValueBlob(
      dir, file, *vf, {{"mission", name}, {"value_version", absl::StrCat(version)}});
  if (!path.ok()) {
    ::unlink(avoid_path->c_str());
    return path.status();
  }
  if (options_.after_blob_written) {
    if (absl::Status s = options_.after_blob_written(); !s.ok()) {
      ::unlink(path->c_str());
      ::unlink(avoid_path->c_str());
      return s;
    }
  }
  const storage::ForecastEntry* entry = catalog_->snapshot()->Get(forecast_id);
  ValueRecord rec{name,           version, forecast_id, entry ? entry->issue_unix_s : 0,
                  options_.now(), *path};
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
  if (auto mapped_avoid = storage::LoadValueBlob(*avoid_path); mapped_avoid.ok()) {
    mv->avoid = std::make_shared<const ValueFunction>(*std::move(mapped_avoid));
  }
  bool replaced = false;
  {
    std::lock_guard<std::mutex> l(mu_);
    // Checked under mu_: a DeleteMission removes the mission from the fleet before it drops
    // the value (Forget), so a value set here after a delete is always dropped.
    if (!fleet_->view()->missions.count(name)) {
      return absl::CancelledError("mission " + name + " was deleted");
    }
    auto cur = values_.find(name);
    // An older forecast's solve never replaces a value function from a newer one.
    if (cur == values_.end() || cur->second->forecast_issue_unix_s <= mv->forecast_issue_unix_s) {
      values_[name] = mv;
      ++values_generation_;
      log_->ClearError(name);
      replaced = true;
    }
  }
  if (replaced) Publish();
  last_solve_s_.store(options_.now() - t_begin);
  // The value is served already: a failed map is the mission's error, not the job's.
  absl::Status map_status = absl::OkStatus();
  if (replaced && options_.risk_map.members > 0) {
    map_status = AddRiskMap(dir, file, f, mv, ctx);
    if (!absl::IsCancelled(map_status)) map_status = absl::OkStatus();
  }
  // Retention of old versions: their mappings stay valid for readers (unlink keeps them).
  if (auto old = registry_->OldValues(name, std::max(1, options_.keep_value_versions)); old.ok()) {
    for (const ValueRecord& r : *old) {
      if (registry_->DeleteValue(r.mission, r.version).ok()) {
        ::unlink(r.path.c_str());
        ::unlink(AvoidBlobPath(r.path).c_str());
        ::unlink(RiskBlobPath(r.path).c_str());
      }
    }
  }
  return map_status;
}

absl::Status SolvePublisher::AddRiskMap(const std::string& dir, const std::string& value_file,
                                        const FlowField& flow,
                                        const std::shared_ptr<const MissionValue>& mv,
                                        const JobContext& ctx) {
  const double t_begin = options_.now();
  const RiskMapSettings& rs = options_.risk_map;
  const ValueFunction& vf = mv->vf;
  std::optional<sim::ErrorCalibration> calib;
  if (const storage::ForecastEntry* e = catalog_->snapshot()->Get(mv->forecast_id)) {
    std::lock_guard<std::mutex> l(mu_);
    if (auto it = calibrations_->find(e->source); it != calibrations_->end()) calib = it->second;
  }
  std::mutex progress_mu;
  sim::RegionalRiskOptions ro{
      .spacing_deg = rs.spacing_deg,
      .horizons_s = rs.horizons_s,
      .members = rs.members,
      .dt_s = rs.dt_s,
      .start_step_s = rs.start_step_s,
      .error_rmse_mps = rs.error_rmse_mps,
      .error_model =
          calib ? absl::StrCat("fourier-modes, ", calib->Describe())
                : absl::StrFormat(
                      "fourier-modes rmse=%g m/s (default: not calibrated on the catalogue)",
                      rs.error_rmse_mps),
      .rmse_at = calib ? std::function<double(double)>(
                             [c = *calib](double lead_s) { return c.RmseAt(lead_s); })
                       : nullptr,
      .issue_unix_s = mv->forecast_issue_unix_s,
      .seed = storage::Xxh64(mv->mission.data(), mv->mission.size(),
                             storage::Xxh64(mv->forecast_id.data(), mv->forecast_id.size())),
      .threads = std::max(1, options_.solver.threads),
      .cancelled = [&ctx] { return ctx.cancel->load(); },
      .progress =
          [&](double fr) {
            std::lock_guard<std::mutex> l(progress_mu);
            ctx.progress(0.95 + 0.05 * fr);
          },
  };
  // Starts over the span within the value and the forecast; a steady field has one.
  const double t_last =
      flow.steady() ? vf.t_start()
                    : std::min({vf.t_start() + rs.span_s, vf.t_end(), flow.times_unix_s().back()});
  auto map = sim::ComputeRiskMap(flow, vf.grid().Box(), vf.t_start(), t_last, ro);
  if (!map.ok()) {
    if (absl::IsCancelled(map.status())) return map.status();
    log_->SetError(mv->mission, "risk map: " + std::string(map.status().message()));
    return map.status();
  }
  auto path = storage::PublishRiskMapBlob(
      dir, RiskBlobPath(value_file), *map,
      {{"mission", mv->mission}, {"value_version", absl::StrCat(mv->version)}});
  if (!path.ok()) {
    log_->SetError(mv->mission, "risk map: " + std::string(path.status().message()));
    return path.status();
  }
  auto with_map = std::make_shared<MissionValue>(*mv);
  with_map->risk_map = std::make_shared<const RiskMap>(*std::move(map));
  bool swapped = false;
  {
    std::lock_guard<std::mutex> l(mu_);
    // Only onto the value it was computed for: a newer solve or a delete wins.
    if (auto cur = values_.find(mv->mission); cur != values_.end() && cur->second == mv) {
      cur->second = std::move(with_map);
      ++values_generation_;
      swapped = true;
    }
  }
  if (swapped) Publish();
  last_risk_map_s_.store(options_.now() - t_begin);
  return absl::OkStatus();
}

}  // namespace hh::serving
