// Api (api.h): the planning queries (heading, time to reach, export, SBD heading schedules)
// and the provenance they carry.
#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/ingest/netcdf/netcdf_value.h"
#include "server/planning/common/time_util.h"
#include "server/planning/hj/avoid.h"
#include "server/planning/hj/heading.h"
#include "server/serving/api.h"
#include "server/serving/api_internal.h"
#include "server/serving/isochrones.h"
#include "server/serving/names.h"
#include "server/serving/wire/sbd.h"
#include "server/sim/closed_loop.h"

namespace hh::serving {

namespace v1 = hitchhike::v1;
using api_internal::CheckPosition;
using api_internal::ExportViaFile;
using api_internal::Finite;

// ---- Planning ----

absl::StatusOr<std::shared_ptr<const MissionValue>> Api::ValueOf(const Caller& c,
                                                                 const ServingSnapshot& snap,
                                                                 const std::string& mission) const {
  if (absl::Status s = CheckOwner(c, "mission", mission, "missions"); !s.ok()) return s;
  if (std::shared_ptr<const MissionValue> v = snap.values.Get(mission)) return v;
  auto m = snap.GetMission(mission, backend_->Now());
  if (!m) return absl::NotFoundError("mission " + mission + " not found");
  return absl::FailedPreconditionError(
      absl::StrCat("mission ", mission, " has no value function yet (value_state ",
                   v1::Mission::ValueState_Name(m->value_state()),
                   m->value_error().empty() ? "" : ": " + m->value_error(), ")"));
}

absl::StatusOr<std::shared_ptr<const MissionValue>> Api::TrackableValueOf(
    const Caller& c, const ServingSnapshot& snap, const Start& start) const {
  auto mv = ValueOf(c, snap, start.mission);
  if (!mv.ok()) return mv.status();
  if (!(*mv)->flow) {
    return absl::FailedPreconditionError(
        "the forecast of this value function is no longer stored; wait for the next solve");
  }
  if (absl::Status s = (*mv)->vf.CheckQuery(start.lon_deg, start.lat_deg, start.t_unix_s);
      !s.ok()) {
    return s;
  }
  return mv;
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
  p.set_steady_currents(mv.vf.meta().steady_currents);
  p.set_obstacles(mv.vf.meta().obstacles);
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
  if (mv.avoid) out->set_inevitable(Inevitable(*mv.avoid, lon, lat, t));
  *out->mutable_provenance() = MakeProvenance(mv, snap, backend_->Now());
  return absl::OkStatus();
}

absl::StatusOr<Api::Start> Api::ResolveStart(const Caller& c, const ServingSnapshot& snap,
                                             const std::string& vessel, const std::string& mission,
                                             const v1::LonLat* pos, bool has_position,
                                             const google::protobuf::Timestamp* time) const {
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
    s.t_unix_s = time ? ToUnixSeconds(*time) : ToUnixSeconds(v->last_position_time());
    return s;
  }
  if (mission.empty()) return absl::InvalidArgumentError("give a vessel, or a mission");
  if (!has_position) return absl::InvalidArgumentError("position is required with a mission");
  if (absl::Status st = CheckPosition("position", *pos); !st.ok()) return st;
  s.mission = mission;
  s.lon_deg = pos->lon_deg();
  s.lat_deg = pos->lat_deg();
  s.t_unix_s = time ? ToUnixSeconds(*time) : backend_->Now();
  return s;
}

absl::Status Api::ComputeHeading(const Caller& c, const v1::ComputeHeadingRequest& r,
                                 v1::HeadingAnswer* out) {
  return ComputeHeadingIn(c, *backend_->snapshot(), r, out);
}

absl::Status Api::ComputeHeadingIn(const Caller& c, const ServingSnapshot& snap,
                                   const v1::ComputeHeadingRequest& r,
                                   v1::HeadingAnswer* out) const {
  auto start = ResolveStart(c, snap, r.vessel(), r.mission(), &r.position(), r.has_position(),
                            r.has_time() ? &r.time() : nullptr);
  if (!start.ok()) return start.status();
  auto mv = ValueOf(c, snap, start->mission);
  if (!mv.ok()) return mv.status();
  return Answer(**mv, snap, start->lon_deg, start->lat_deg, start->t_unix_s, out);
}

absl::Status Api::GetTimeToReach(const Caller& c, const v1::TimeToReachRequest& r,
                                 v1::TimeToReachResponse* out) {
  auto snap = backend_->snapshot();
  auto start = ResolveStart(c, *snap, "", r.mission(), &r.position(), r.has_position(),
                            r.has_time() ? &r.time() : nullptr);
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
  const double w0 = r.has_window_start() ? ToUnixSeconds(r.window_start()) : vf.t_start();
  const double w1 = r.has_window_end() ? ToUnixSeconds(r.window_end()) : vf.t_end();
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
    const double t = r.has_time() ? ToUnixSeconds(r.time()) : vf.t_start();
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
    auto bytes = ExportViaFile(backend_->options().data_dir, "export.nc",
                               [&](const std::string& path) { return WriteValueNetcdf(vf, path); });
    if (!bytes.ok()) return bytes.status();
    out->set_data(*std::move(bytes));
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
  auto start = ResolveStart(c, *snap, r.vessel(), r.mission(), &r.position(), r.has_position(),
                            r.has_time() ? &r.time() : nullptr);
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
  auto mv = TrackableValueOf(c, *snap, *start);
  if (!mv.ok()) return mv.status();
  const ValueFunction& vf = (*mv)->vf;
  const std::shared_ptr<const FlowField> flow = (*mv)->flow;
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
  if (first.has_inevitable()) out->set_inevitable(first.inevitable());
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
  // A vessel's schedule carries its stranding risk (the default ensemble, in closed loop), so a
  // vessel on a satellite link learns it without another message.
  const double reach_h = (vf.t_end() - start->t_unix_s) / 3600.0;
  if (!start->vessel.empty() && !r.omit_risk() && reach_h >= 1) {
    auto risk = RiskFrom(c, *start, **mv, /*floating=*/false, std::min(72.0, reach_h),
                         std::min(64, limits_.max_risk_members));
    if (!risk.ok() && absl::IsDeadlineExceeded(risk.status())) return risk.status();
    if (risk.ok()) {
      static_assert(static_cast<int>(wire::RiskLevel::kLow) == v1::StrandingRisk::LOW &&
                    static_cast<int>(wire::RiskLevel::kElevated) == v1::StrandingRisk::ELEVATED &&
                    static_cast<int>(wire::RiskLevel::kHigh) == v1::StrandingRisk::HIGH);
      msg.risk = static_cast<wire::RiskLevel>(risk->risk_level());
      *out->mutable_risk() = *std::move(risk);
    }
  }
  if (first.reachable()) msg.ttr_s = static_cast<uint32_t>(std::llround(first.ttr_s()));
  auto bytes = wire::EncodeHeadingSchedule(msg);
  if (!bytes.ok()) return bytes.status();
  out->set_sbd_message(*std::move(bytes));
  return absl::OkStatus();
}

}  // namespace hh::serving
