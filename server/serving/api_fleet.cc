// Api (api.h): the mission and vessel RPCs (SBD position reports included).
#include <optional>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "google/protobuf/empty.pb.h"
#include "server/planning/common/time_util.h"
#include "server/serving/api.h"
#include "server/serving/api_internal.h"
#include "server/serving/errors.h"
#include "server/serving/names.h"
#include "server/serving/obstacles.h"
#include "server/serving/wire/sbd.h"

namespace hh::serving {

namespace v1 = hitchhike::v1;
using api_internal::CheckPosition;
using api_internal::Finite;
using api_internal::Paginate;
using api_internal::PermissionDenied;
using google::protobuf::Message;

// ---- Missions ----

absl::Status Api::CreateMission(const Caller& c, const v1::CreateMissionRequest& r,
                                v1::Mission* out) {
  if (absl::Status s = CheckOwner(c, "parent", r.parent(), ""); !s.ok()) return s;
  if (!IsValidId(r.mission_id())) {
    return absl::InvalidArgumentError(
        absl::StrCat("mission_id must match [a-z]([a-z0-9-]{0,61}[a-z0-9])?, got \"",
                     EchoValue(r.mission_id()), "\""));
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
  const std::optional<double> min_depth_m =
      r.has_min_depth_m() ? std::optional<double>(r.min_depth_m()) : std::nullopt;
  if (absl::Status s = CheckObstacleSettings(min_depth_m, r.safety_margin_km()); !s.ok()) {
    return s;
  }
  v1::Mission m;
  m.set_name(absl::StrCat(r.parent(), "/missions/", r.mission_id()));
  if (min_depth_m) m.set_min_depth_m(*min_depth_m);
  m.set_safety_margin_km(r.safety_margin_km());
  if (absl::Status s = CheckMissionZones(c, *backend_->snapshot(), r.zones(), r.target());
      !s.ok()) {
    return s;
  }
  *m.mutable_zones() = r.zones();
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
  if (std::shared_ptr<const MissionValue> v = snap.values.Get(m->name())) {
    *m->mutable_value_provenance() = MakeProvenance(*v, snap, backend_->Now());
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
    return absl::InvalidArgumentError(
        absl::StrCat("vessel_id must match [a-z]([a-z0-9-]{0,61}[a-z0-9])?, got \"",
                     EchoValue(r.vessel_id()), "\""));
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

absl::Status Api::CheckFixTime(const std::string& what, double t_unix_s) const {
  if (!(t_unix_s > 0)) {
    return absl::InvalidArgumentError(
        what + " must be after 1970-01-01T00:00:00Z (unix 0 is not \"now\": give the fix time)");
  }
  const double now = backend_->Now();
  if (t_unix_s > now + limits_.max_fix_future_s) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s %s is more than %g s ahead of the server's clock (%s); fixes from the future are "
        "refused",
        what, FormatRfc3339(t_unix_s), limits_.max_fix_future_s, FormatRfc3339(now)));
  }
  return absl::OkStatus();
}

absl::Status Api::ReportPosition(const Caller& c, const v1::ReportPositionRequest& r,
                                 v1::ReportPositionResponse* out) {
  std::string vessel;
  if (!r.sbd_message().empty()) {
    if (absl::Status s = CheckOwner(c, "parent", r.parent(), ""); !s.ok()) return s;
    auto msg = wire::DecodePositionReport(r.sbd_message());
    if (!msg.ok()) return absl::InvalidArgumentError(msg.status().message());
    auto v = backend_->snapshot()->VesselByHandle(msg->vessel_handle);
    if (!v || !absl::StartsWith(v->name(), r.parent() + "/")) {
      return PermissionDenied(absl::StrCat("sbd vessel handle ", msg->vessel_handle));
    }
    vessel = v->name();
    // The JSON rules per fix: one with an unset or future time is refused (counted in
    // fixes_refused) and the others are stored; the sequence guards the message against
    // retries and is recorded with the first fix that is not refused.
    std::vector<const wire::PositionFix*> good;
    for (const wire::PositionFix& f : msg->fixes) {
      if (CheckFixTime("fix time", static_cast<double>(f.time_unix_s)).ok()) {
        good.push_back(&f);
      } else {
        out->set_fixes_refused(out->fixes_refused() + 1);
      }
    }
    if (good.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("every fix of the message is unset (unix 0) or more than ",
                       limits_.max_fix_future_s, " s ahead of the server's clock"));
    }
    bool first = true;
    int accepted = 0;
    for (const wire::PositionFix* f : good) {
      auto outcome = backend_->ReportFix(
          vessel, f->lon_deg, f->lat_deg, static_cast<double>(f->time_unix_s),
          f->sog_mps.value_or(-1), first ? std::optional<uint32_t>(msg->sequence) : std::nullopt);
      if (!outcome.ok()) return outcome.status();
      if (*outcome == FixOutcome::kDuplicateSequence) {
        out->set_duplicate(true);
        out->set_fixes_refused(0);
        break;
      }
      first = false;
      if (*outcome == FixOutcome::kStored) ++accepted;
    }
    out->set_fixes_accepted(accepted);
  } else {
    if (absl::Status s = CheckOwner(c, "name", r.name(), "vessels"); !s.ok()) return s;
    if (!r.has_position()) return absl::InvalidArgumentError("position is required");
    if (absl::Status s = CheckPosition("position", r.position()); !s.ok()) return s;
    if (!r.has_time()) return absl::InvalidArgumentError("time is required");
    if (absl::Status s = CheckFixTime("time", ToUnixSeconds(r.time())); !s.ok()) return s;
    if (r.has_sog_mps() && (!Finite(r.sog_mps()) || r.sog_mps() > 50)) {
      return absl::InvalidArgumentError("sog_mps must be a finite speed below 50 m/s");
    }
    auto outcome = backend_->ReportFix(r.name(), r.position().lon_deg(), r.position().lat_deg(),
                                       ToUnixSeconds(r.time()), r.has_sog_mps() ? r.sog_mps() : -1,
                                       std::nullopt);
    if (!outcome.ok()) return outcome.status();
    out->set_fixes_accepted(*outcome == FixOutcome::kStored ? 1 : 0);
    vessel = r.name();
  }
  // The vessel as GetVessel shows it (plan included), from the snapshot the write published.
  v1::GetVesselRequest g;
  g.set_name(vessel);
  return GetVesselIn(c, *backend_->snapshot(), g, out->mutable_vessel());
}

absl::Status Api::DeleteVessel(const Caller& c, const v1::DeleteVesselRequest& r, Message*) {
  if (absl::Status s = CheckOwner(c, "name", r.name(), "vessels"); !s.ok()) return s;
  return backend_->DeleteVessel(r.name());
}

absl::Status Api::RetractFix(const Caller& c, const v1::RetractFixRequest& r, v1::Vessel* out) {
  if (absl::Status s = CheckOwner(c, "name", r.name(), "vessels"); !s.ok()) return s;
  if (!r.has_time()) {
    return absl::InvalidArgumentError("time is required: the time of the fix to retract");
  }
  auto retracted = backend_->RetractFix(r.name(), r.time());
  if (!retracted.ok()) return retracted.status();
  v1::GetVesselRequest g;
  g.set_name(r.name());
  return GetVesselIn(c, *backend_->snapshot(), g, out);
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

}  // namespace hh::serving
