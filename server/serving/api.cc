#include "server/serving/api.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/strip.h"
#include "google/protobuf/empty.pb.h"
#include "server/ingest/inbox.h"
#include "server/ingest/netcdf/netcdf_value.h"
#include "server/planning/common/time_util.h"
#include "server/planning/hj/heading.h"
#include "server/serving/isochrones.h"
#include "server/serving/names.h"
#include "server/serving/wire/sbd.h"
#include "server/sim/closed_loop.h"

namespace hh::serving {

namespace v1 = hitchhike::v1;
using google::protobuf::Message;

namespace {

template <typename Req, typename Resp>
Api::Method Bind(Api* api, absl::Status (Api::*fn)(const Caller&, const Req&, Resp*)) {
  return [api, fn](const Caller& c, const Message& req, Message* resp) {
    return (api->*fn)(c, static_cast<const Req&>(req), static_cast<Resp*>(resp));
  };
}

bool Finite(double x) { return std::isfinite(x); }

absl::Status CheckPosition(const char* field, const v1::LonLat& p) {
  if (!Finite(p.lon_deg()) || !Finite(p.lat_deg()) || p.lat_deg() < -90 || p.lat_deg() > 90 ||
      p.lon_deg() < -180 || p.lon_deg() >= 360) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s must have lon_deg in [-180, 360) and lat_deg in [-90, 90], got (%g, %g)", field,
        p.lon_deg(), p.lat_deg()));
  }
  return absl::OkStatus();
}

// Page tokens are offsets into a deterministic order: "o<offset>".
absl::StatusOr<size_t> PageStart(const std::string& token, size_t total) {
  if (token.empty()) return 0;
  size_t off = 0;
  absl::string_view t = token;
  if (!absl::ConsumePrefix(&t, "o") || !absl::SimpleAtoi(t, &off) || off > total) {
    return absl::InvalidArgumentError("page_token is not one this server issued");
  }
  return off;
}

absl::StatusOr<size_t> PageSize(int requested, int max) {
  if (requested < 0) return absl::InvalidArgumentError("page_size must be >= 0");
  if (requested == 0) return static_cast<size_t>(std::min(100, max));
  return static_cast<size_t>(std::min(requested, max));
}

template <typename T, typename Add>
absl::Status Paginate(const std::vector<T>& all, int page_size, const std::string& token, int max,
                      std::string* next, Add add) {
  auto start = PageStart(token, all.size());
  if (!start.ok()) return start.status();
  auto size = PageSize(page_size, max);
  if (!size.ok()) return size.status();
  const size_t end = std::min(all.size(), *start + *size);
  for (size_t i = *start; i < end; ++i) add(all[i]);
  if (end < all.size()) *next = absl::StrCat("o", end);
  return absl::OkStatus();
}

void FillForecast(const storage::ForecastEntry& e, v1::Forecast* f) {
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
  f->set_pinned(e.pinned);
  *f->mutable_ingest_time() = FromUnixSeconds(e.ingested_unix_s);
  for (const std::string& file : e.files) f->add_files(file);
}

// A fresh file name in DATA/uploads/ (created if needed) for staging uploads and exports.
std::string StagingPath(const std::string& data_dir, const std::string& name) {
  static std::atomic<uint64_t> n{0};
  const std::string dir = data_dir + "/uploads";
  ::mkdir(dir.c_str(), 0755);
  return absl::StrFormat("%s/%d-%d-%s", dir, ::getpid(), n.fetch_add(1), name);
}

absl::Status PermissionDenied(const std::string& name) {
  return absl::PermissionDeniedError(
      absl::StrCat("permission denied on ", name, " (or it does not exist)"));
}

}  // namespace

Api::Api(Backend* backend, ApiLimits limits) : backend_(backend), limits_(limits) {
  const std::string fs = "/hitchhike.v1.ForecastService/";
  methods_[fs + "ListForecasts"] = Bind(this, &Api::ListForecasts);
  methods_[fs + "GetForecast"] = Bind(this, &Api::GetForecast);
  methods_[fs + "ImportForecast"] = Bind(this, &Api::ImportForecast);
  const std::string ms = "/hitchhike.v1.MissionService/";
  methods_[ms + "CreateMission"] = Bind(this, &Api::CreateMission);
  methods_[ms + "GetMission"] = Bind(this, &Api::GetMission);
  methods_[ms + "ListMissions"] = Bind(this, &Api::ListMissions);
  methods_[ms + "DeleteMission"] = [this](const Caller& c, const Message& req, Message* resp) {
    return DeleteMission(c, static_cast<const v1::DeleteMissionRequest&>(req), resp);
  };
  const std::string vs = "/hitchhike.v1.VesselService/";
  methods_[vs + "RegisterVessel"] = Bind(this, &Api::RegisterVessel);
  methods_[vs + "ReportPosition"] = Bind(this, &Api::ReportPosition);
  methods_[vs + "GetVessel"] = Bind(this, &Api::GetVessel);
  methods_[vs + "ListVessels"] = Bind(this, &Api::ListVessels);
  const std::string ps = "/hitchhike.v1.PlanningService/";
  methods_[ps + "ComputeHeading"] = Bind(this, &Api::ComputeHeading);
  methods_[ps + "GetTimeToReach"] = Bind(this, &Api::GetTimeToReach);
  methods_[ps + "ExportValue"] = Bind(this, &Api::ExportValue);
  methods_[ps + "GetHeadingSchedule"] = Bind(this, &Api::GetHeadingSchedule);
  methods_[ps + "CreateWhatIf"] = Bind(this, &Api::CreateWhatIf);
  const std::string os = "/hitchhike.v1.OperationsService/";
  methods_[os + "GetOperation"] = Bind(this, &Api::GetOperation);
  methods_[os + "ListOperations"] = Bind(this, &Api::ListOperations);
  methods_[os + "CancelOperation"] = Bind(this, &Api::CancelOperation);
}

absl::Status Api::CheckDeadline(const Caller& c) const {
  if (c.deadline_unix_s > 0 && backend_->Now() > c.deadline_unix_s) {
    return absl::DeadlineExceededError("the request ran past its server-side deadline");
  }
  return absl::OkStatus();
}

const Api::Method* Api::Find(const std::string& full_method) const {
  auto it = methods_.find(full_method);
  return it == methods_.end() ? nullptr : &it->second;
}

std::vector<std::string> Api::MethodNames() const {
  std::vector<std::string> names;
  for (const auto& [name, method] : methods_) names.push_back(name);
  return names;
}

absl::Status Api::CheckOwner(const Caller& c, const std::string& field, const std::string& name,
                             const std::string& collection) const {
  absl::StatusOr<std::string> op;
  if (collection.empty()) {
    op = ParseOperatorName(field, name);
  } else {
    auto child = ParseChildName(field, name, collection);
    if (!child.ok()) return child.status();
    op = child->operator_id;
  }
  if (!op.ok()) return op.status();
  if (*op != c.operator_id) return PermissionDenied(name);
  return absl::OkStatus();
}

// ---- Forecasts ----

absl::Status Api::ListForecasts(const Caller&, const v1::ListForecastsRequest& r,
                                v1::ListForecastsResponse* out) {
  auto snap = backend_->snapshot();
  std::vector<const storage::ForecastEntry*> entries;
  for (const storage::ForecastEntry& e : snap->catalog->entries()) {
    if (r.source().empty() || e.source == r.source()) entries.push_back(&e);
  }
  return Paginate(entries, r.page_size(), r.page_token(), limits_.max_page_size,
                  out->mutable_next_page_token(),
                  [&](const storage::ForecastEntry* e) { FillForecast(*e, out->add_forecasts()); });
}

absl::Status Api::GetForecast(const Caller&, const v1::GetForecastRequest& r, v1::Forecast* out) {
  absl::string_view id = r.name();
  if (!absl::ConsumePrefix(&id, "forecasts/") || id.empty()) {
    return absl::InvalidArgumentError("name must look like forecasts/{forecast_id}");
  }
  const storage::ForecastEntry* e = backend_->snapshot()->catalog->Get(std::string(id));
  if (e == nullptr) return absl::NotFoundError(absl::StrCat("forecast ", id, " not found"));
  FillForecast(*e, out);
  return absl::OkStatus();
}

absl::Status Api::ImportForecast(const Caller& c, const v1::ImportForecastRequest& r,
                                 v1::Operation* out) {
  if (!c.admin) return absl::PermissionDeniedError("importing forecasts needs an admin key");
  const std::string data_dir = backend_->options().data_dir;
  std::string path;
  std::string filename;
  bool remove_after = false;
  if (r.input_case() == v1::ImportForecastRequest::kContent) {
    if (r.content().empty()) return absl::InvalidArgumentError("content is empty");
    if (static_cast<int64_t>(r.content().size()) > limits_.max_import_bytes) {
      return absl::InvalidArgumentError(
          absl::StrFormat("content has %d bytes, more than --max-import-bytes %d",
                          r.content().size(), limits_.max_import_bytes));
    }
    filename = r.filename().empty() ? "upload.nc" : r.filename();
    if (filename.find('/') != std::string::npos || filename.front() == '.') {
      return absl::InvalidArgumentError("filename must be a plain file name");
    }
    // Uploads are staged outside the inbox so the inbox watcher never sees a partial file.
    path = StagingPath(data_dir, filename);
    std::ofstream f(path, std::ios::binary);
    f.write(r.content().data(), static_cast<std::streamsize>(r.content().size()));
    if (!f.good()) return absl::InternalError("cannot stage the upload as " + path);
    remove_after = true;
  } else if (r.input_case() == v1::ImportForecastRequest::kInboxFile) {
    auto p = ingest::ResolveInboxPath(data_dir, r.inbox_file());
    if (!p.ok()) return p.status();
    path = *p;
    filename = r.inbox_file();
  } else {
    return absl::InvalidArgumentError("give content or inbox_file");
  }
  Backend* b = backend_;
  const std::string source = r.source(), u = r.u_var(), v = r.v_var();
  auto id = backend_->SubmitImport(
      filename,
      [b, path, source, u, v, remove_after]() -> absl::StatusOr<v1::ImportForecastResponse> {
        auto res = b->IngestFiles({path}, source, u, v);
        if (remove_after) ::unlink(path.c_str());
        if (!res.ok()) return res.status();
        v1::ImportForecastResponse resp;
        resp.set_already_present(res->already_present);
        if (const storage::ForecastEntry* e = b->snapshot()->catalog->Get(res->id)) {
          FillForecast(*e, resp.mutable_forecast());
        }
        return resp;
      });
  if (!id.ok()) return id.status();
  auto op = backend_->GetOperation(*id);
  if (!op.ok()) return op.status();
  *out = *std::move(op);
  return absl::OkStatus();
}

// ---- Missions ----

absl::Status Api::CreateMission(const Caller& c, const v1::CreateMissionRequest& r,
                                v1::Mission* out) {
  if (absl::Status s = CheckOwner(c, "parent", r.parent(), ""); !s.ok()) return s;
  if (!IsValidId(r.mission_id())) {
    return absl::InvalidArgumentError(absl::StrCat(
        "mission_id must match [a-z]([a-z0-9-]{0,61}[a-z0-9])?, got \"", r.mission_id(), "\""));
  }
  if (!r.has_target()) return absl::InvalidArgumentError("target is required");
  if (absl::Status s = CheckPosition("target", r.target()); !s.ok()) return s;
  if (!(r.target_radius_m() > 0) || !Finite(r.target_radius_m())) {
    return absl::InvalidArgumentError("target_radius_m must be > 0");
  }
  if (!(r.u_max_mps() > 0) || r.u_max_mps() > 10) {
    return absl::InvalidArgumentError("u_max_mps must be in (0, 10]");
  }
  if (r.objective() == v1::Mission::GROWTH) {
    return absl::UnimplementedError("the GROWTH objective is not served yet");
  }
  if (r.objective() != v1::Mission::NAVIGATION &&
      r.objective() != v1::Mission::OBJECTIVE_UNSPECIFIED) {
    return absl::InvalidArgumentError("objective must be NAVIGATION");
  }
  if (IsSet(r.start_window_start()) && IsSet(r.start_window_end()) &&
      ToUnixSeconds(r.start_window_end()) <= ToUnixSeconds(r.start_window_start())) {
    return absl::InvalidArgumentError("start_window_end must be after start_window_start");
  }
  v1::Mission m;
  m.set_name(absl::StrCat(r.parent(), "/missions/", r.mission_id()));
  *m.mutable_target() = r.target();
  m.set_target_radius_m(r.target_radius_m());
  m.set_u_max_mps(r.u_max_mps());
  m.set_objective(v1::Mission::NAVIGATION);
  if (r.has_start_window_start()) *m.mutable_start_window_start() = r.start_window_start();
  if (r.has_start_window_end()) *m.mutable_start_window_end() = r.start_window_end();
  auto created = backend_->CreateMission(c.operator_id, std::move(m));
  if (!created.ok()) return created.status();
  *out = *std::move(created);
  return absl::OkStatus();
}

absl::Status Api::GetMission(const Caller& c, const v1::GetMissionRequest& r, v1::Mission* out) {
  if (absl::Status s = CheckOwner(c, "name", r.name(), "missions"); !s.ok()) return s;
  auto snap = backend_->snapshot();
  auto m = snap->GetMission(r.name(), backend_->Now());
  if (!m) return absl::NotFoundError("mission " + r.name() + " not found");
  *out = *std::move(m);
  FillProvenance(*snap, out);
  return absl::OkStatus();
}

void Api::FillProvenance(const ServingSnapshot& snap, v1::Mission* m) const {
  auto it = snap.values.find(m->name());
  if (it != snap.values.end()) {
    *m->mutable_value_provenance() = MakeProvenance(*it->second, snap, backend_->Now());
  }
}

absl::Status Api::ListMissions(const Caller& c, const v1::ListMissionsRequest& r,
                               v1::ListMissionsResponse* out) {
  if (absl::Status s = CheckOwner(c, "parent", r.parent(), ""); !s.ok()) return s;
  auto snap = backend_->snapshot();
  const std::vector<v1::Mission> all = snap->ListMissions(c.operator_id, backend_->Now());
  return Paginate(all, r.page_size(), r.page_token(), limits_.max_page_size,
                  out->mutable_next_page_token(), [&](const v1::Mission& m) {
                    v1::Mission* added = out->add_missions();
                    *added = m;
                    FillProvenance(*snap, added);
                  });
}

absl::Status Api::DeleteMission(const Caller& c, const v1::DeleteMissionRequest& r, Message*) {
  if (absl::Status s = CheckOwner(c, "name", r.name(), "missions"); !s.ok()) return s;
  return backend_->DeleteMission(r.name());
}

// ---- Vessels ----

absl::Status Api::RegisterVessel(const Caller& c, const v1::RegisterVesselRequest& r,
                                 v1::Vessel* out) {
  if (absl::Status s = CheckOwner(c, "parent", r.parent(), ""); !s.ok()) return s;
  if (!IsValidId(r.vessel_id())) {
    return absl::InvalidArgumentError(absl::StrCat(
        "vessel_id must match [a-z]([a-z0-9-]{0,61}[a-z0-9])?, got \"", r.vessel_id(), "\""));
  }
  if (absl::Status s = CheckOwner(c, "mission", r.mission(), "missions"); !s.ok()) return s;
  auto m = backend_->snapshot()->GetMission(r.mission(), backend_->Now());
  if (!m) return absl::NotFoundError("mission " + r.mission() + " not found");
  if (r.u_max_mps() < 0 || r.u_max_mps() > 10 || !Finite(r.u_max_mps())) {
    return absl::InvalidArgumentError("u_max_mps must be in [0, 10] (0 = the mission's)");
  }
  v1::Vessel v;
  v.set_name(absl::StrCat(r.parent(), "/vessels/", r.vessel_id()));
  v.set_mission(r.mission());
  v.set_u_max_mps(r.u_max_mps() > 0 ? r.u_max_mps() : m->u_max_mps());
  auto created = backend_->RegisterVessel(c.operator_id, std::move(v));
  if (!created.ok()) return created.status();
  *out = *std::move(created);
  return absl::OkStatus();
}

absl::Status Api::ReportPosition(const Caller& c, const v1::ReportPositionRequest& r,
                                 v1::ReportPositionResponse* out) {
  if (!r.sbd_message().empty()) {
    if (absl::Status s = CheckOwner(c, "parent", r.parent(), ""); !s.ok()) return s;
    auto msg = wire::DecodePositionReport(r.sbd_message());
    if (!msg.ok()) return absl::InvalidArgumentError(msg.status().message());
    auto v = backend_->snapshot()->VesselByHandle(msg->vessel_handle);
    if (!v || !absl::StartsWith(v->name(), r.parent() + "/")) {
      return PermissionDenied(absl::StrCat("sbd vessel handle ", msg->vessel_handle));
    }
    // Every fix is stored; the sequence number guards the whole message against retries.
    bool first = true;
    int accepted = 0;
    for (const wire::PositionFix& f : msg->fixes) {
      auto fresh = backend_->ReportFix(
          v->name(), f.lon_deg, f.lat_deg, static_cast<double>(f.time_unix_s),
          f.sog_mps.value_or(-1), first ? std::optional<uint32_t>(msg->sequence) : std::nullopt);
      if (!fresh.ok()) return fresh.status();
      if (first && !*fresh) {
        out->set_duplicate(true);
        break;
      }
      first = false;
      ++accepted;
    }
    out->set_fixes_accepted(accepted);
    // The vessel as the snapshot published by the write shows it.
    *out->mutable_vessel() = *backend_->snapshot()->GetVessel(v->name());
    return absl::OkStatus();
  }
  if (absl::Status s = CheckOwner(c, "name", r.name(), "vessels"); !s.ok()) return s;
  if (!r.has_position()) return absl::InvalidArgumentError("position is required");
  if (absl::Status s = CheckPosition("position", r.position()); !s.ok()) return s;
  if (!r.has_time()) return absl::InvalidArgumentError("time is required");
  if (r.has_sog_mps() && (!Finite(r.sog_mps()) || r.sog_mps() > 50)) {
    return absl::InvalidArgumentError("sog_mps must be a finite speed below 50 m/s");
  }
  auto ok = backend_->ReportFix(r.name(), r.position().lon_deg(), r.position().lat_deg(),
                                ToUnixSeconds(r.time()), r.has_sog_mps() ? r.sog_mps() : -1,
                                std::nullopt);
  if (!ok.ok()) return ok.status();
  out->set_fixes_accepted(1);
  *out->mutable_vessel() = *backend_->snapshot()->GetVessel(r.name());
  return absl::OkStatus();
}

absl::Status Api::GetVessel(const Caller& c, const v1::GetVesselRequest& r, v1::Vessel* out) {
  return GetVesselIn(c, *backend_->snapshot(), r, out);
}

absl::Status Api::GetVesselIn(const Caller& c, const ServingSnapshot& snap,
                              const v1::GetVesselRequest& r, v1::Vessel* out) const {
  if (absl::Status s = CheckOwner(c, "name", r.name(), "vessels"); !s.ok()) return s;
  auto v = snap.GetVessel(r.name());
  if (!v) return absl::NotFoundError("vessel " + r.name() + " not found");
  *out = *std::move(v);
  if (!out->has_last_position()) {
    out->set_plan_note("no position reported yet");
    return absl::OkStatus();
  }
  v1::ComputeHeadingRequest q;
  q.set_vessel(r.name());
  v1::HeadingAnswer a;
  if (absl::Status s = ComputeHeadingIn(c, snap, q, &a); !s.ok()) {
    out->set_plan_note(std::string(s.message()));
    return absl::OkStatus();
  }
  out->set_heading_deg(a.heading_deg());
  out->set_thrust_fraction(a.thrust_fraction());
  out->set_ttr_s(a.ttr_s());
  out->set_reachable(a.reachable());
  *out->mutable_provenance() = a.provenance();
  out->set_plan_note(a.note());
  return absl::OkStatus();
}

absl::Status Api::ListVessels(const Caller& c, const v1::ListVesselsRequest& r,
                              v1::ListVesselsResponse* out) {
  if (absl::Status s = CheckOwner(c, "parent", r.parent(), ""); !s.ok()) return s;
  auto snap = backend_->snapshot();
  const std::vector<v1::Vessel> all = snap->ListVessels(c.operator_id);
  return Paginate(all, r.page_size(), r.page_token(), limits_.max_page_size,
                  out->mutable_next_page_token(), [&](const v1::Vessel& v) {
                    v1::GetVesselRequest g;
                    g.set_name(v.name());
                    if (!GetVesselIn(c, *snap, g, out->add_vessels()).ok()) {
                      *out->mutable_vessels(out->vessels_size() - 1) = v;
                    }
                  });
}

// ---- Planning ----

absl::StatusOr<std::shared_ptr<const MissionValue>> Api::ValueOf(const Caller& c,
                                                                 const ServingSnapshot& snap,
                                                                 const std::string& mission) const {
  if (absl::Status s = CheckOwner(c, "mission", mission, "missions"); !s.ok()) return s;
  auto it = snap.values.find(mission);
  if (it != snap.values.end()) return it->second;
  auto m = snap.GetMission(mission, backend_->Now());
  if (!m) return absl::NotFoundError("mission " + mission + " not found");
  return absl::FailedPreconditionError(
      absl::StrCat("mission ", mission, " has no value function yet (value_state ",
                   v1::Mission::ValueState_Name(m->value_state()),
                   m->value_error().empty() ? "" : ": " + m->value_error(), ")"));
}

v1::Provenance Api::MakeProvenance(const MissionValue& mv, const ServingSnapshot& snap,
                                   double now_s) const {
  v1::Provenance p;
  p.set_forecast_id(mv.forecast_id);
  *p.mutable_forecast_issue_time() = FromUnixSeconds(mv.forecast_issue_unix_s);
  p.set_value_version(mv.version);
  *p.mutable_computed_time() = FromUnixSeconds(mv.computed_unix_s);
  p.set_age_s(now_s - mv.computed_unix_s);
  p.set_planning_grid(mv.vf.meta().planning_grid);
  const double newest = std::max(snap.newest_issue_unix_s, mv.forecast_issue_unix_s);
  if (now_s - newest > limits_.stale_after_s) {
    p.set_stale(true);
    p.set_stale_reason(absl::StrFormat("the newest forecast was issued %.1f h ago (limit %.1f h)",
                                       (now_s - newest) / 3600, limits_.stale_after_s / 3600));
  } else if (now_s > mv.vf.t_end()) {
    p.set_stale(true);
    p.set_stale_reason("now is past the value function's forecast horizon");
  }
  return p;
}

absl::Status Api::Answer(const MissionValue& mv, const ServingSnapshot& snap, double lon,
                         double lat, double t, v1::HeadingAnswer* out) const {
  auto a = QueryPoint(mv.vf, lon, lat, t);
  if (!a.ok()) return a.status();
  out->set_heading_deg(a->heading_deg.value_or(0));
  out->set_thrust_fraction(a->thrust_fraction);
  out->set_reachable(a->reachable);
  out->set_in_target(a->in_target);
  if (a->reachable && a->ttr_s) out->set_ttr_s(*a->ttr_s);
  if (a->reachable && a->arrival_unix_s) {
    *out->mutable_arrival_time() = FromUnixSeconds(*a->arrival_unix_s);
  }
  out->set_closest_approach_m(a->closest_approach_m.value_or(0));
  out->set_note(a->note);
  *out->mutable_provenance() = MakeProvenance(mv, snap, backend_->Now());
  return absl::OkStatus();
}

absl::StatusOr<Api::Start> Api::ResolveStart(const Caller& c, const ServingSnapshot& snap,
                                             const std::string& vessel, const std::string& mission,
                                             const v1::LonLat* pos, bool has_position,
                                             const google::protobuf::Timestamp& time) const {
  Start s;
  if (!vessel.empty()) {
    if (absl::Status st = CheckOwner(c, "vessel", vessel, "vessels"); !st.ok()) return st;
    auto v = snap.GetVessel(vessel);
    if (!v) return absl::NotFoundError("vessel " + vessel + " not found");
    if (!v->has_last_position()) {
      return absl::FailedPreconditionError("vessel " + vessel + " has reported no position yet");
    }
    s.vessel = vessel;
    s.mission = v->mission();
    s.lon_deg = v->last_position().lon_deg();
    s.lat_deg = v->last_position().lat_deg();
    s.t_unix_s = IsSet(time) ? ToUnixSeconds(time) : ToUnixSeconds(v->last_position_time());
    return s;
  }
  if (mission.empty()) return absl::InvalidArgumentError("give a vessel, or a mission");
  if (!has_position) return absl::InvalidArgumentError("position is required with a mission");
  if (absl::Status st = CheckPosition("position", *pos); !st.ok()) return st;
  s.mission = mission;
  s.lon_deg = pos->lon_deg();
  s.lat_deg = pos->lat_deg();
  s.t_unix_s = IsSet(time) ? ToUnixSeconds(time) : backend_->Now();
  return s;
}

absl::Status Api::ComputeHeading(const Caller& c, const v1::ComputeHeadingRequest& r,
                                 v1::HeadingAnswer* out) {
  return ComputeHeadingIn(c, *backend_->snapshot(), r, out);
}

absl::Status Api::ComputeHeadingIn(const Caller& c, const ServingSnapshot& snap,
                                   const v1::ComputeHeadingRequest& r,
                                   v1::HeadingAnswer* out) const {
  auto start =
      ResolveStart(c, snap, r.vessel(), r.mission(), &r.position(), r.has_position(), r.time());
  if (!start.ok()) return start.status();
  auto mv = ValueOf(c, snap, start->mission);
  if (!mv.ok()) return mv.status();
  return Answer(**mv, snap, start->lon_deg, start->lat_deg, start->t_unix_s, out);
}

absl::Status Api::GetTimeToReach(const Caller& c, const v1::TimeToReachRequest& r,
                                 v1::TimeToReachResponse* out) {
  auto snap = backend_->snapshot();
  auto start = ResolveStart(c, *snap, "", r.mission(), &r.position(), r.has_position(), r.time());
  if (!start.ok()) return start.status();
  auto mv = ValueOf(c, *snap, start->mission);
  if (!mv.ok()) return mv.status();
  const ValueFunction& vf = (*mv)->vf;
  if (absl::Status s = Answer(**mv, *snap, start->lon_deg, start->lat_deg, start->t_unix_s,
                              out->mutable_answer());
      !s.ok()) {
    return s;
  }
  const double step = r.window_step_s() == 0 ? 3600 : r.window_step_s();
  if (!(step > 0) || !Finite(step)) return absl::InvalidArgumentError("window_step_s must be > 0");
  const double w0 = IsSet(r.window_start()) ? ToUnixSeconds(r.window_start()) : vf.t_start();
  const double w1 = IsSet(r.window_end()) ? ToUnixSeconds(r.window_end()) : vf.t_end();
  if (w1 < w0) return absl::InvalidArgumentError("window_end is before window_start");
  if (w0 < vf.t_start() - 1e-6 || w1 > vf.t_end() + 1e-6) {
    return absl::OutOfRangeError(
        absl::StrFormat("the window must lie within the value function's %s .. %s",
                        FormatRfc3339(vf.t_start()), FormatRfc3339(vf.t_end())));
  }
  const double n = std::floor((w1 - w0) / step + 1e-9) + 1;
  if (n > limits_.max_window_samples) {
    return absl::InvalidArgumentError(
        absl::StrFormat("the window has %.0f starts, more than --max-window-samples %d", n,
                        limits_.max_window_samples));
  }
  for (int k = 0; k < static_cast<int>(n); ++k) {
    if ((k & 63) == 0) {
      if (absl::Status s = CheckDeadline(c); !s.ok()) return s;
    }
    const double t = w0 + k * step;
    auto a = QueryPoint(vf, start->lon_deg, start->lat_deg, t);
    if (!a.ok()) return a.status();
    v1::TtrSample* s = out->add_window();
    *s->mutable_start_time() = FromUnixSeconds(t);
    s->set_reachable(a->reachable);
    if (a->reachable && a->ttr_s) s->set_ttr_s(*a->ttr_s);
    if (a->reachable && a->arrival_unix_s) {
      *s->mutable_arrival_time() = FromUnixSeconds(*a->arrival_unix_s);
    }
  }
  *out->mutable_provenance() = out->answer().provenance();
  return absl::OkStatus();
}

absl::Status Api::ExportValue(const Caller& c, const v1::ExportValueRequest& r,
                              v1::ExportValueResponse* out) {
  auto snap = backend_->snapshot();
  auto mv = ValueOf(c, *snap, r.mission());
  if (!mv.ok()) return mv.status();
  const ValueFunction& vf = (*mv)->vf;
  if (r.format() == v1::ExportValueRequest::GEOJSON) {
    const double t = IsSet(r.time()) ? ToUnixSeconds(r.time()) : vf.t_start();
    const double step = r.isochrone_interval_s() == 0 ? 6 * 3600.0 : r.isochrone_interval_s();
    if (!(step >= 60) || !Finite(step)) {
      return absl::InvalidArgumentError("isochrone_interval_s must be >= 60");
    }
    auto json = IsochronesGeoJson(vf, t, step, [&] { return !CheckDeadline(c).ok(); });
    if (!json.ok()) return json.status();
    out->set_content_type("application/geo+json");
    out->set_data(*std::move(json));
  } else if (r.format() == v1::ExportValueRequest::NETCDF ||
             r.format() == v1::ExportValueRequest::FORMAT_UNSPECIFIED) {
    const std::string path = StagingPath(backend_->options().data_dir, "export.nc");
    absl::Status s = WriteValueNetcdf(vf, path);
    if (s.ok()) {
      std::ifstream f(path, std::ios::binary);
      std::stringstream ss;
      ss << f.rdbuf();
      out->set_data(ss.str());
    }
    ::unlink(path.c_str());
    if (!s.ok()) return s;
    out->set_content_type("application/x-netcdf");
  } else {
    return absl::InvalidArgumentError("format must be NETCDF or GEOJSON");
  }
  *out->mutable_provenance() = MakeProvenance(**mv, *snap, backend_->Now());
  return absl::OkStatus();
}

absl::Status Api::GetHeadingSchedule(const Caller& c, const v1::HeadingScheduleRequest& r,
                                     v1::HeadingSchedule* out) {
  auto snap = backend_->snapshot();
  auto start =
      ResolveStart(c, *snap, r.vessel(), r.mission(), &r.position(), r.has_position(), r.time());
  if (!start.ok()) return start.status();
  const double horizon = r.horizon_s() == 0 ? 24 * 3600.0 : r.horizon_s();
  const double step = r.step_s() == 0 ? 1800.0 : r.step_s();
  if (!(step >= 60) || step > 65535 || !Finite(step)) {
    return absl::InvalidArgumentError("step_s must be in [60, 65535]");
  }
  if (!(horizon >= step) || !Finite(horizon)) {
    return absl::InvalidArgumentError("horizon_s must be at least one step");
  }
  const int steps = static_cast<int>(std::floor(horizon / step + 1e-9));
  if (steps > limits_.max_schedule_steps) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "horizon_s / step_s gives %d steps, more than %d", steps, limits_.max_schedule_steps));
  }
  auto mv = ValueOf(c, *snap, start->mission);
  if (!mv.ok()) return mv.status();
  const ValueFunction& vf = (*mv)->vf;
  const std::shared_ptr<const FlowField> flow = (*mv)->flow;
  if (!flow) {
    return absl::FailedPreconditionError(
        "the forecast of this value function is no longer stored; wait for the next solve");
  }
  if (absl::Status s = vf.CheckQuery(start->lon_deg, start->lat_deg, start->t_unix_s); !s.ok()) {
    return s;
  }
  // The predicted track: the vessel holds each scheduled heading over its step, riding the
  // forecast currents (RK4, one step per schedule step).
  auto truth = [&](double lon, double lat, double t) {
    Velocity v{0, 0};
    flow->Sample(lon, lat, std::clamp(t, flow->times_unix_s().front(), flow->times_unix_s().back()),
                 &v);
    return v;
  };
  auto land = [&](double lon, double lat) { return flow->IsLandAt(lon, lat); };
  const Track track = SimulateClosedLoop(vf, truth, land, start->lon_deg, start->lat_deg,
                                         start->t_unix_s, start->t_unix_s + steps * step, step);
  v1::HeadingAnswer first;
  if (absl::Status s = Answer(**mv, *snap, start->lon_deg, start->lat_deg, start->t_unix_s, &first);
      !s.ok()) {
    return s;
  }
  const auto fallback = r.fallback() == v1::HeadingScheduleRequest::FALLBACK_UNSPECIFIED
                            ? v1::HeadingScheduleRequest::HOLD_HEADING
                            : r.fallback();
  wire::HeadingScheduleMsg msg;
  for (int k = 0; k < steps; ++k) {
    // After the track ends (arrival, strand, horizon) the schedule holds position: no thrust.
    const bool on_track = k < static_cast<int>(track.points.size());
    const TrackPoint& p = track.points[std::min<size_t>(k, track.points.size() - 1)];
    v1::ScheduleStep* s = out->add_steps();
    *s->mutable_time() = FromUnixSeconds(start->t_unix_s + k * step);
    const bool thrust = on_track && std::isfinite(p.heading_deg);
    s->set_heading_deg(thrust ? p.heading_deg : 0);
    s->set_thrust_fraction(thrust ? p.thrust_fraction : 0);
    s->mutable_predicted_position()->set_lon_deg(p.lon_deg);
    s->mutable_predicted_position()->set_lat_deg(p.lat_deg);
    msg.steps.push_back({s->heading_deg(), s->thrust_fraction()});
  }
  const double expiry = std::min(start->t_unix_s + steps * step, vf.t_end());
  *out->mutable_expiry_time() = FromUnixSeconds(expiry);
  out->set_fallback(fallback);
  out->set_sequence(start->vessel.empty() ? 0 : backend_->NextScheduleSequence(start->vessel));
  out->set_ttr_s(first.ttr_s());
  out->set_reachable(first.reachable());
  *out->mutable_provenance() = first.provenance();

  msg.sequence = out->sequence();
  if (!start->vessel.empty()) msg.vessel_handle = snap->GetVessel(start->vessel)->sbd_handle();
  msg.value_version = static_cast<uint32_t>((*mv)->version);
  msg.start_unix_s = static_cast<int64_t>(std::llround(start->t_unix_s));
  msg.step_s = static_cast<uint32_t>(step);
  msg.expiry_unix_s = static_cast<int64_t>(std::llround(expiry));
  msg.fallback = fallback == v1::HeadingScheduleRequest::DRIFT ? wire::Fallback::kDrift
                                                               : wire::Fallback::kHoldHeading;
  msg.reachable = first.reachable();
  msg.stale = first.provenance().stale();
  if (first.reachable()) msg.ttr_s = static_cast<uint32_t>(std::llround(first.ttr_s()));
  auto bytes = wire::EncodeHeadingSchedule(msg);
  if (!bytes.ok()) return bytes.status();
  out->set_sbd_message(*std::move(bytes));
  return absl::OkStatus();
}

// ---- What-if ----

absl::Status Api::CreateWhatIf(const Caller& c, const v1::CreateWhatIfRequest& r,
                               v1::Operation* out) {
  if (absl::Status s = CheckOwner(c, "mission", r.mission(), "missions"); !s.ok()) return s;
  for (int i = 0; i < r.starts_size(); ++i) {
    const std::string field = absl::StrCat("starts[", i, "]");
    v1::LonLat p;
    p.set_lon_deg(r.starts(i).lon_deg());
    p.set_lat_deg(r.starts(i).lat_deg());
    if (absl::Status s = CheckPosition(field.c_str(), p); !s.ok()) return s;
  }
  auto op = backend_->CreateWhatIf(c.operator_id, r);
  if (!op.ok()) return op.status();
  *out = *std::move(op);
  return absl::OkStatus();
}

// ---- Operations ----

absl::Status Api::GetOperation(const Caller& c, const v1::GetOperationRequest& r,
                               v1::Operation* out) {
  const std::string mission = backend_->OperationMission(r.name());
  if (mission.empty() ? !c.admin : !absl::StartsWith(mission, "operators/" + c.operator_id + "/")) {
    return PermissionDenied(r.name());
  }
  auto op = backend_->GetOperation(r.name());
  if (!op.ok()) return op.status();
  *out = *std::move(op);
  return absl::OkStatus();
}

absl::Status Api::ListOperations(const Caller& c, const v1::ListOperationsRequest& r,
                                 v1::ListOperationsResponse* out) {
  if (!r.mission().empty()) {
    if (absl::Status s = CheckOwner(c, "mission", r.mission(), "missions"); !s.ok()) return s;
  }
  std::vector<v1::Operation> visible;
  for (v1::Operation& op : backend_->ListOperations(r.mission())) {
    const std::string mission = backend_->OperationMission(op.name());
    const bool mine =
        mission.empty() ? c.admin : absl::StartsWith(mission, "operators/" + c.operator_id + "/");
    if (mine) visible.push_back(std::move(op));
  }
  return Paginate(visible, r.page_size(), r.page_token(), limits_.max_page_size,
                  out->mutable_next_page_token(),
                  [&](const v1::Operation& op) { *out->add_operations() = op; });
}

absl::Status Api::CancelOperation(const Caller& c, const v1::CancelOperationRequest& r,
                                  v1::Operation* out) {
  v1::GetOperationRequest g;
  g.set_name(r.name());
  if (absl::Status s = GetOperation(c, g, out); !s.ok()) return s;
  if (absl::Status s = backend_->CancelOperation(r.name()); !s.ok()) return s;
  return GetOperation(c, g, out);
}

}  // namespace hh::serving
