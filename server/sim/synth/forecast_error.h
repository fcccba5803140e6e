// Forecast-error statistics by lead time: vector RMSE and the Crosby et al. (1993) vector
// correlation between a truth and a forecast current field.
//
// Contract:
// - Lead times are forecast times minus the issue time (default: the forecast's first time).
// - Only forecast times that the truth covers are used; the truth is interpolated (linear in
//   time, bilinear in space) to each forecast node and time.
// - Samples are the nodes that are water in both fields (forecast land mask, and the truth's
//   nearest node).
// - rmse_mps = sqrt(mean(du^2 + dv^2)). vector_correlation is rho^2 = Tr(S11^-1 S12 S22^-1 S21)
//   of the 2x2 (co)variance matrices of the anomalies about the sample means; it lies in [0, 2]
//   (0 = unrelated, 2 = perfectly related up to a linear map, e.g. a rotation). It is NaN when
//   either covariance matrix is singular or there are fewer than 3 samples.
#ifndef HITCHHIKE_SERVER_SIM_SYNTH_FORECAST_ERROR_H_
#define HITCHHIKE_SERVER_SIM_SYNTH_FORECAST_ERROR_H_

#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"

namespace hh {

struct LeadStats {
  double lead_h = 0;
  double rmse_mps = 0;
  double vector_correlation = 0;
  int samples = 0;
};

// Crosby vector correlation rho^2 of paired samples (u1[k], v1[k]) and (u2[k], v2[k]).
double VectorCorrelation(const std::vector<double>& u1, const std::vector<double>& v1,
                         const std::vector<double>& u2, const std::vector<double>& v2);

// One LeadStats per forecast time covered by the truth, in forecast time order. Fails if no
// forecast time is covered or no node is water in both.
absl::StatusOr<std::vector<LeadStats>> ForecastErrorByLead(
    const FlowField& truth, const FlowField& forecast,
    std::optional<double> issue_unix_s = std::nullopt);

// Averages several forecasts' stats lead by lead (leads matched to 1e-6 h); the result has one
// entry per distinct lead, sorted, with samples summed, RMSE combined as the sample-weighted
// sqrt(mean MSE) and vector_correlation the plain mean of the finite values (NaN if none).
std::vector<LeadStats> AverageByLead(const std::vector<std::vector<LeadStats>>& per_forecast);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_SIM_SYNTH_FORECAST_ERROR_H_
