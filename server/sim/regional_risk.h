// Regional stranding-risk maps (seed Fig. 7.1): for each cell centre of a coarse grid over a
// region and each start time, an ensemble of passive (floating) drifts on the forecast plus
// forecast-error perturbations, counted per horizon. The result is a RiskMap
// (planning/risk/risk_map.h).
//
// Contract:
// - The grid covers `region` with nodes every spacing_deg (at least 2 per axis, the last node on
//   the region's far edge); a node is an obstacle when the forecast's nearest node is land or an
//   obstacle (FlowField::IsLandAt).
// - Starts: t_first, t_first + start_step_s, ... up to t_last (t_last itself included when it is
//   within a minute of a step); one start when t_last <= t_first.
// - Each water cell and start runs EstimateStrandingRisk (stranding.h) with no thrust, the
//   longest horizon, dt_s and `members` members. Member k's error is one coherent perturbed ocean
//   for the whole map: PointPerturbation (ensemble.h) with error_rmse_mps and seed about the
//   region's centre and t_first, the same for every cell and start (scaled by rmse_at(t - issue)
//   when given: LeadScaledErrorModel). Past the forecast's last time
//   the field holds its last slice (FlowField's rule); the map records forecast_end_unix_s.
// - probability(s, h, q) = members stranded within horizons_s[h] / members. Quantiles over all
//   members with +inf for those that do not strand (type 7); the forecast drift's time to strand
//   from the unperturbed track, +inf when none.
// - Deterministic in its inputs (independent of the thread count). `cancelled` is polled once per
//   grid row; `progress` gets the fraction of rows done.
#ifndef HITCHHIKE_SERVER_SIM_REGIONAL_RISK_H_
#define HITCHHIKE_SERVER_SIM_REGIONAL_RISK_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/risk/risk_map.h"

namespace hh::sim {

struct RegionalRiskOptions {
  double spacing_deg = 0.25;
  std::vector<double> horizons_s = {3 * 86400.0, 5 * 86400.0, 10 * 86400.0};
  int members = 32;
  double dt_s = 3600;
  double start_step_s = 86400;
  double error_rmse_mps = 0.2;
  std::string error_model;  // recorded in the map; empty: a description from error_rmse_mps
  // Optional: the error's RMSE by lead from issue_unix_s (a calibration, error_calibration.h),
  // instead of the constant error_rmse_mps (which is then only recorded).
  std::function<double(double lead_s)> rmse_at;
  double issue_unix_s = 0;
  uint64_t seed = 1;
  int threads = 1;
  std::function<bool()> cancelled;
  std::function<void(double fraction)> progress;
};

// InvalidArgument for a spacing <= 0, no horizon or one <= 0, members < 1, dt_s outside
// [1, 3600], a start step <= 0, a region that is empty or not inside the forecast's grid, or more
// than 2 million cell-starts (a map that size is a configuration mistake); Cancelled when
// cancelled.
absl::StatusOr<RiskMap> ComputeRiskMap(const FlowField& forecast, const LonLatBox& region,
                                       double t_first_unix_s, double t_last_unix_s,
                                       const RegionalRiskOptions& options);

}  // namespace hh::sim

#endif  // HITCHHIKE_SERVER_SIM_REGIONAL_RISK_H_
