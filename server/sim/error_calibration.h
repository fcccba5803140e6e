// Forecast-error calibration from the catalogue (issue 14 §2): the RMSE of a source's forecasts
// against its own later analyses, by lead, for the stranding-risk ensembles and maps.
//
// Contract:
// - A pair is (A, B) of the same source with B issued after A and B's first time inside A's time
//   span. B's first day stands for the analysis: every time of A within [B.start, B.start + 24 h)
//   is compared with B there (sim/synth/forecast_error.h ForecastErrorByLead: A's water nodes
//   that are water in B, B interpolated to them), at lead = that time minus A's issue time.
// - The newest 16 pairs are used (by B's issue time, then A's, newest first), with at most two
//   fields loaded at a time.
// - Leads are pooled in bins of bin_h hours (bin k holds [k bin_h, (k + 1) bin_h)); a bin's RMSE
//   is sqrt(sum(samples * rmse^2) / sum(samples)) over every pair's times in it. Empty bins are
//   left out.
// - RmseAt(lead) is linear between bin centres and held beyond the first and last. Describe()
//   says how many pairs and bins it rests on.
// - No pair (one forecast, steady means, no overlap): nullopt, and callers use their default.
#ifndef HITCHHIKE_SERVER_SIM_ERROR_CALIBRATION_H_
#define HITCHHIKE_SERVER_SIM_ERROR_CALIBRATION_H_

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"
#include "server/sim/stranding.h"

namespace hh::sim {

struct CalibrationForecast {
  std::string id;
  double issue_unix_s = 0;
  std::function<absl::StatusOr<FlowField>()> load;  // called only for forecasts in a pair
  double valid_start_unix_s = 0, valid_end_unix_s = 0;
};

struct ErrorCalibration {
  std::string source;
  int pairs = 0;
  std::vector<double> lead_h;  // bin centres, increasing
  std::vector<double> rmse_mps;
  std::vector<long> samples;
  double RmseAt(double lead_s) const;
  // The root mean square of RmseAt over [lead0_s, lead0_s + span_s], sampled hourly: the one
  // figure an answer over that span reports.
  double RmsOver(double lead0_s, double span_s) const;
  std::string Describe() const;
};

// `forecasts` are one source's, in any order. Pairs whose fields share no water node are skipped;
// a load error fails the calibration.
absl::StatusOr<std::optional<ErrorCalibration>> CalibrateForecastError(
    const std::string& source, std::vector<CalibrationForecast> forecasts, double bin_h = 24);

// Scales member k's PointPerturbation (ensemble.h, RMSE 1 about (lon0, lat0, t0)) by
// calibration.RmseAt(t - issue_unix_s) at each time t: the forecast error grows with lead as
// measured.
using LeadRmse = std::function<double(double lead_s)>;
ErrorModel LeadScaledErrorModel(const LeadRmse& rmse_at, double issue_unix_s, uint64_t seed,
                                double lon0_deg, double lat0_deg, double t0_unix_s, int members);

}  // namespace hh::sim

#endif  // HITCHHIKE_SERVER_SIM_ERROR_CALIBRATION_H_
