// PlanningService.GetStrandingRisk: the stranding risk of a vessel's last fix, or of a mission's
// position and time, on the forecast the mission's published value function was solved on
// (sim/stranding.h does the counting); RiskFrom is shared with the heading schedule, whose
// vessels learn their risk level over SBD. Answers are cached by their inputs (risk_cache.h).
// Floating answers come from the mission's regional risk map when it covers them
// (api_risk_map.cc); the error model is the catalogue's calibration when the source has one.
#include <cmath>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/planning/common/time_util.h"
#include "server/planning/hj/avoid.h"
#include "server/serving/api.h"
#include "server/serving/api_internal.h"
#include "server/sim/error_calibration.h"
#include "server/sim/stranding.h"

namespace hh::serving {

namespace v1 = hitchhike::v1;
using api_internal::Finite;

namespace {

// FNV-1a: the ensemble's seed from what names the answer, so repeated polls agree.
uint64_t StableSeed(const std::string& key) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : key) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  return h;
}

// The four steps of StrandingRisk.risk_level (planning.proto).
v1::StrandingRisk::Level LevelOf(const v1::StrandingRisk& r) {
  if (r.already_stranded() || r.inevitable() || r.has_forecast_time_to_strand_s() ||
      r.probability() >= 0.5) {
    return v1::StrandingRisk::HIGH;
  }
  return r.probability() >= 0.05 ? v1::StrandingRisk::ELEVATED : v1::StrandingRisk::LOW;
}

}  // namespace

absl::StatusOr<v1::StrandingRisk> Api::RiskFrom(const Caller& c, const Start& start,
                                                const MissionValue& mv, bool floating, double hours,
                                                int members) {
  const std::string policy_name = floating ? "floating" : "closed-loop";
  // The error model: calibrated on the catalogue when the forecast's source has history, with
  // the RMSE growing with lead as measured; else the flag's RMSE.
  const sim::ErrorCalibration* calib = backend_->snapshot()->CalibrationFor(mv.forecast_id);
  const double lead0_s = start.t_unix_s - mv.forecast_issue_unix_s;
  const double rmse_mps =
      calib ? calib->RmsOver(lead0_s, hours * 3600) : limits_.risk_error_rmse_mps;
  const std::string model =
      calib ? absl::StrCat("fourier-modes, ", calib->Describe())
            : absl::StrFormat(
                  "fourier-modes rmse=%g m/s (default: not calibrated on the catalogue)", rmse_mps);
  const std::string key =
      absl::StrFormat("%s|%d|%s|%s|%.17g|%.17g|%.17g|%s|%.17g|%d|%.17g|%s", mv.mission, mv.version,
                      mv.forecast_id, start.vessel, start.lon_deg, start.lat_deg, start.t_unix_s,
                      policy_name, hours, members, rmse_mps, model);
  if (std::optional<v1::StrandingRisk> hit = risk_cache_->Get(key)) {
    hit->set_cached(true);
    return *std::move(hit);
  }
  const ValueFunction& vf = mv.vf;
  const uint64_t seed = StableSeed(
      absl::StrCat(start.vessel, "|", start.mission, "|", mv.forecast_id, "|", policy_name));
  const sim::ThrustPolicy policy =
      floating ? sim::ThrustPolicy() : sim::ValueFunctionPolicy(vf, vf.meta().u_max_mps);
  const sim::ErrorModel errors =
      calib ? sim::LeadScaledErrorModel([c = *calib](double lead_s) { return c.RmseAt(lead_s); },
                                        mv.forecast_issue_unix_s, seed, start.lon_deg,
                                        start.lat_deg, start.t_unix_s, members)
            : sim::FourierErrorModel(rmse_mps, seed, start.lon_deg, start.lat_deg, start.t_unix_s,
                                     members);
  int polled = 0;
  absl::StatusOr<sim::StrandingRisk> risk = sim::EstimateStrandingRisk(
      *mv.flow, policy, errors, start.lon_deg, start.lat_deg, start.t_unix_s,
      sim::StrandingOptions{.members = members, .horizon_s = hours * 3600, .dt_s = 600},
      [&] { return (++polled & 7) == 0 && !CheckDeadline(c).ok(); });
  if (!risk.ok()) {
    if (absl::IsCancelled(risk.status())) return CheckDeadline(c);
    return risk.status();
  }
  v1::StrandingRisk out;
  out.set_already_stranded(risk->already_stranded);
  if (risk->forecast_time_to_strand_s) {
    out.set_forecast_time_to_strand_s(*risk->forecast_time_to_strand_s);
  }
  out.set_probability(risk->probability);
  out.set_probability_low(risk->probability_ci95.lo);
  out.set_probability_high(risk->probability_ci95.hi);
  if (risk->time_to_strand_p10_s) out.set_time_to_strand_p10_s(*risk->time_to_strand_p10_s);
  if (risk->time_to_strand_p50_s) out.set_time_to_strand_p50_s(*risk->time_to_strand_p50_s);
  if (risk->time_to_strand_p90_s) out.set_time_to_strand_p90_s(*risk->time_to_strand_p90_s);
  if (risk->nearest_obstacle_m) {
    out.set_nearest_obstacle_km(*risk->nearest_obstacle_m / 1000);
    out.set_nearest_obstacle_bearing_deg(risk->nearest_obstacle_bearing_deg);
  }
  out.set_members(risk->members);
  out.set_stranded_members(risk->stranded);
  out.set_left_domain_members(risk->left_domain);
  out.set_error_model(model);
  out.set_error_rmse_mps(rmse_mps);
  out.set_policy(policy_name);
  out.set_source("ensemble");
  out.set_horizon_hours(hours);
  if (mv.avoid) {
    out.set_inevitable(Inevitable(*mv.avoid, start.lon_deg, start.lat_deg, start.t_unix_s));
  }
  out.set_risk_level(LevelOf(out));
  risk_cache_->Put(key, out);
  return out;
}

absl::Status Api::GetStrandingRisk(const Caller& c, const v1::StrandingRiskRequest& r,
                                   v1::StrandingRisk* out) {
  auto snap = backend_->snapshot();
  auto start = ResolveStart(c, *snap, r.vessel(), r.mission(), &r.position(), r.has_position(),
                            r.has_time() ? &r.time() : nullptr);
  if (!start.ok()) return start.status();
  const bool floating = r.policy() == v1::StrandingRiskRequest::FLOATING;
  if (!floating && r.policy() != v1::StrandingRiskRequest::CLOSED_LOOP &&
      r.policy() != v1::StrandingRiskRequest::POLICY_UNSPECIFIED) {
    return absl::InvalidArgumentError("policy must be CLOSED_LOOP or FLOATING");
  }
  const double hours = r.horizon_hours() == 0 ? 72 : r.horizon_hours();
  if (!(hours > 0) || !Finite(hours)) {
    return absl::InvalidArgumentError("horizon_hours must be > 0");
  }
  const int members = r.members() == 0 ? 64 : r.members();
  if (members < 1 || members > limits_.max_risk_members) {
    return absl::InvalidArgumentError(
        absl::StrFormat("members must be in [1, %d] (--max-risk-members), got %d",
                        limits_.max_risk_members, r.members()));
  }
  auto mv = TrackableValueOf(c, *snap, *start);
  if (!mv.ok()) return mv.status();
  const v1::StrandingRiskRequest::Source source = r.source();
  if (source != v1::StrandingRiskRequest::SOURCE_UNSPECIFIED &&
      source != v1::StrandingRiskRequest::ENSEMBLE &&
      source != v1::StrandingRiskRequest::REGIONAL_MAP) {
    return absl::InvalidArgumentError("source must be ENSEMBLE or REGIONAL_MAP");
  }
  if (source == v1::StrandingRiskRequest::REGIONAL_MAP && !floating) {
    return absl::InvalidArgumentError(
        "source REGIONAL_MAP answers the FLOATING policy only (the maps are passive drifts)");
  }
  // A floating answer from the mission's regional map: its horizons may reach past the forecast
  // (the map's drifts hold the last slice, and the answer's provenance names the forecast).
  if (floating && (source == v1::StrandingRiskRequest::REGIONAL_MAP ||
                   (source == v1::StrandingRiskRequest::SOURCE_UNSPECIFIED && r.members() == 0))) {
    auto from_map = RiskFromMap(*start, **mv, hours);
    if (from_map.ok()) {
      *out = *std::move(from_map);
      if ((*mv)->avoid) {
        out->set_inevitable(
            Inevitable(*(*mv)->avoid, start->lon_deg, start->lat_deg, start->t_unix_s));
      }
      out->set_risk_level(LevelOf(*out));
      *out->mutable_provenance() = MakeProvenance(**mv, *snap, backend_->Now());
      return absl::OkStatus();
    }
    if (source == v1::StrandingRiskRequest::REGIONAL_MAP) {
      return absl::FailedPreconditionError(from_map.status().message());
    }
  }
  // The forecast's reach: the value function's span (a steady field's solve horizon included).
  const double reach_h = ((*mv)->vf.t_end() - start->t_unix_s) / 3600.0;
  if (hours > reach_h + 1e-6) {
    return absl::OutOfRangeError(
        absl::StrFormat("horizon_hours %g reaches past the forecast: at most %.2f h from %s", hours,
                        reach_h, FormatRfc3339(start->t_unix_s)));
  }
  auto risk = RiskFrom(c, *start, **mv, floating, hours, members);
  if (!risk.ok()) return risk.status();
  *out = *std::move(risk);
  *out->mutable_provenance() = MakeProvenance(**mv, *snap, backend_->Now());
  return absl::OkStatus();
}

absl::Status Api::BatchGetStrandingRisk(const Caller& c, const v1::BatchStrandingRiskRequest& r,
                                        v1::BatchStrandingRiskResponse* out) {
  if (absl::Status s = CheckOwner(c, "parent", r.parent(), ""); !s.ok()) return s;
  std::vector<std::string> vessels(r.vessels().begin(), r.vessels().end());
  if (vessels.empty()) {
    for (const v1::Vessel& v : backend_->snapshot()->ListVessels(c.operator_id)) {
      vessels.push_back(v.name());
    }
  }
  if (static_cast<int>(vessels.size()) > limits_.max_risk_batch) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%d vessels, at most %d per call (--max-risk-batch): list them in several calls",
        vessels.size(), limits_.max_risk_batch));
  }
  // Every name first: one of another operator (or outside parent) refuses the whole call.
  std::set<std::string> seen;
  for (const std::string& v : vessels) {
    if (absl::Status s = CheckOwner(c, "vessels", v, "vessels"); !s.ok()) return s;
    if (!seen.insert(v).second) {
      return absl::InvalidArgumentError("vessels: " + v + " is listed twice");
    }
  }
  for (const std::string& v : vessels) {
    v1::VesselStrandingRisk* e = out->add_results();
    e->set_vessel(v);
    absl::Status s = CheckDeadline(c);
    if (s.ok()) {
      v1::StrandingRiskRequest one;
      one.set_vessel(v);
      one.set_policy(r.policy());
      one.set_horizon_hours(r.horizon_hours());
      one.set_members(r.members());
      s = GetStrandingRisk(c, one, e->mutable_risk());
    }
    if (!s.ok()) {
      e->clear_risk();
      e->set_error_code(static_cast<int>(s.code()));
      e->set_error_message(std::string(s.message()));
    }
  }
  return absl::OkStatus();
}

}  // namespace hh::serving
