// PlanningService.GetStrandingRisk: the stranding risk of a vessel's last fix, or of a mission's
// position and time, on the forecast the mission's published value function was solved on
// (sim/stranding.h does the counting).
#include <cmath>
#include <cstdint>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/planning/common/time_util.h"
#include "server/serving/api.h"
#include "server/serving/api_internal.h"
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

}  // namespace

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
  const ValueFunction& vf = (*mv)->vf;
  const std::shared_ptr<const FlowField> flow = (*mv)->flow;
  // The forecast's reach: the value function's span (a steady field's solve horizon included).
  const double reach_h = (vf.t_end() - start->t_unix_s) / 3600.0;
  if (hours > reach_h + 1e-6) {
    return absl::OutOfRangeError(
        absl::StrFormat("horizon_hours %g reaches past the forecast: at most %.2f h from %s", hours,
                        reach_h, FormatRfc3339(start->t_unix_s)));
  }
  const double rmse_mps = limits_.risk_error_rmse_mps;
  const std::string policy_name = floating ? "floating" : "closed-loop";
  const uint64_t seed = StableSeed(
      absl::StrCat(start->vessel, "|", start->mission, "|", (*mv)->forecast_id, "|", policy_name));
  const sim::ThrustPolicy policy =
      floating ? sim::ThrustPolicy() : sim::ValueFunctionPolicy(vf, vf.meta().u_max_mps);
  const sim::ErrorModel errors = sim::FourierErrorModel(rmse_mps, seed, start->lon_deg,
                                                        start->lat_deg, start->t_unix_s, members);
  int polled = 0;
  absl::StatusOr<sim::StrandingRisk> risk = sim::EstimateStrandingRisk(
      *flow, policy, errors, start->lon_deg, start->lat_deg, start->t_unix_s,
      sim::StrandingOptions{.members = members, .horizon_s = hours * 3600, .dt_s = 600},
      [&] { return (++polled & 7) == 0 && !CheckDeadline(c).ok(); });
  if (!risk.ok()) {
    if (absl::IsCancelled(risk.status())) return CheckDeadline(c);
    return risk.status();
  }
  out->set_already_stranded(risk->already_stranded);
  if (risk->forecast_time_to_strand_s) {
    out->set_forecast_time_to_strand_s(*risk->forecast_time_to_strand_s);
  }
  out->set_probability(risk->probability);
  out->set_probability_low(risk->probability_ci95.lo);
  out->set_probability_high(risk->probability_ci95.hi);
  if (risk->time_to_strand_p10_s) out->set_time_to_strand_p10_s(*risk->time_to_strand_p10_s);
  if (risk->time_to_strand_p50_s) out->set_time_to_strand_p50_s(*risk->time_to_strand_p50_s);
  if (risk->time_to_strand_p90_s) out->set_time_to_strand_p90_s(*risk->time_to_strand_p90_s);
  if (risk->nearest_obstacle_m) {
    out->set_nearest_obstacle_km(*risk->nearest_obstacle_m / 1000);
    out->set_nearest_obstacle_bearing_deg(risk->nearest_obstacle_bearing_deg);
  }
  out->set_members(risk->members);
  out->set_stranded_members(risk->stranded);
  out->set_left_domain_members(risk->left_domain);
  out->set_error_model(absl::StrFormat(
      "fourier-modes rmse=%g m/s (default: not calibrated on the catalogue)", rmse_mps));
  out->set_error_rmse_mps(rmse_mps);
  out->set_policy(policy_name);
  out->set_horizon_hours(hours);
  *out->mutable_provenance() = MakeProvenance(**mv, *snap, backend_->Now());
  return absl::OkStatus();
}

}  // namespace hh::serving
