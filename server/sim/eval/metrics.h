// Evaluation statistics for heading controllers over many simulated missions (the seed
// dissertation's protocol, §5.3). Pure functions: no I/O, no global state, thread-safe.
//
// Contract (N = number of missions, all sums over missions unless stated):
// - MissionResult::min_distance_m is the closest great-circle distance from the vessel to the
//   target disk's EDGE over the mission, max(0, d_centre - r_target); it is 0 when the target was
//   reached (so 0 for every success). min_distance_deg is the same distance in degrees of great
//   circle. travel_time_s is start-to-arrival time and is only read for successes (failures may
//   carry NaN or anything else). Summarize rejects (InvalidArgument) a success whose
//   travel_time_s is not finite and > 0, and any negative or NaN min distance.
// - Rates: success_rate = successes / N, stranding_rate = stranded / N, timeout_rate =
//   timeouts / N, out_of_domain_rate = out_of_domain / N. All rates are NaN when N = 0.
// - Time-optimality ratio (the seed's eq. 5.8 as we read it): the ratio of the controller's
//   travel time to best-in-hindsight's on the missions both reach,
//     rho_i = T_controller_i / T_hindsight_i   for every i where both outcomes are kSuccess;
//   rho = 1 is optimal. Reported: rho_count, rho_mean = sum(rho_i) / rho_count, rho_median and
//   rho_p90, quantiles by linear interpolation between order statistics (Hyndman-Fan type 7,
//   numpy's default): with sorted r_0..r_{n-1}, Q(q) = r_k + f (r_{k+1} - r_k), where
//   k = floor((n-1) q), f = (n-1) q - k. NaN when rho_count = 0. rho_i < 1 is kept (the hindsight
//   planner is discretised, so a controller can beat it slightly).
// - Success confidence interval: the Wilson score interval at 95 % (z = 1.959964),
//     c = (p + z^2/2n) / (1 + z^2/n), h = z sqrt(p(1-p)/n + z^2/4n^2) / (1 + z^2/n),
//     [c - h, c + h] with p = successes / n, clamped to [0, 1]. It stays inside [0, 1] and is
//     not empty at p = 0 or 1 (the normal interval is). Both ends NaN when n = 0.
// - mean_min_distance_m / _deg = sum(min_distance) / N over ALL missions (successes count 0);
//   NaN when N = 0.
// - OneSidedProportionZTest, H1: p_a > p_b, pooled variance:
//     p_a = s_a / n_a, p_b = s_b / n_b, p = (s_a + s_b) / (n_a + n_b),
//     se = sqrt(p (1 - p) (1/n_a + 1/n_b)), z = (p_a - p_b) / se,
//     p_value = 1 - Phi(z) = erfc(z / sqrt(2)) / 2.
//   Degenerate cases: n_a = 0 or n_b = 0 (a rate of nothing is undefined), n < 0, s < 0 or s > n
//   are InvalidArgument. Pooled p in {0, 1} (both groups all failures or all successes) means the
//   rates are equal and se = 0: we return z = 0, p_value = 0.5 (no evidence either way). That is
//   the only case with se = 0 once n_a, n_b > 0.
// - BinByForecastRmse: `bins` >= 1 equal-width bins over [lo, hi] = [min, max] of the missions'
//   forecast_rmse_mps, width w = (hi - lo) / bins; bin k covers [lo + k w, lo + (k+1) w), the last
//   one also includes hi (its hi_mps is exactly the max). centre_mps = (lo_mps + hi_mps) / 2,
//   success_rate = successes / count (NaN for an empty bin). If all RMSEs are equal (w = 0) every
//   bin has lo = hi = centre = that value and all missions fall in bin 0.
//   Fit: weighted least squares y = a + b x through the non-empty bins, x = centre_mps,
//   y = success_rate, weight w_k = count (empty bins skipped):
//     W = sum w_k, xbar = sum w_k x_k / W, ybar = sum w_k y_k / W,
//     Sxx = sum w_k (x_k - xbar)^2, Sxy = sum w_k (x_k - xbar)(y_k - ybar),
//     Syy = sum w_k (y_k - ybar)^2,
//     slope b = Sxy / Sxx, intercept a = ybar - b xbar,
//     r2 = 1 - sum w_k (y_k - a - b x_k)^2 / Syy  (= Sxy^2 / (Sxx Syy)); r2 = 1 when Syy = 0
//     (all non-empty bins have the same rate, so the flat line fits exactly).
//   Fewer than 2 non-empty bins: fit.valid = false and a, b, r2 are NaN. Errors
//   (InvalidArgument): bins < 1, no missions, an RMSE that is negative or not finite.
#ifndef HITCHHIKE_SERVER_SIM_EVAL_METRICS_H_
#define HITCHHIKE_SERVER_SIM_EVAL_METRICS_H_

#include <vector>

#include "absl/status/statusor.h"
#include "server/sim/stats.h"

namespace hh::eval {

enum class Outcome { kSuccess, kTimeout, kStranded, kOutOfDomain };

// One mission under one controller.
struct MissionResult {
  Outcome outcome = Outcome::kTimeout;
  double travel_time_s = 0.0;      // Start to arrival; read only for successes.
  double min_distance_m = 0.0;     // Closest distance to the target disk edge, 0 when reached.
  double min_distance_deg = 0.0;   // The same, in degrees of great circle.
  double forecast_rmse_mps = 0.0;  // RMSE of the forecast vs truth over the mission's span.
};

struct ControllerSummary {
  int missions = 0;
  int successes = 0;
  int timeouts = 0;
  int strandings = 0;
  int out_of_domain = 0;
  double success_rate = 0.0;
  double success_ci95_lo = 0.0;  // Wilson score interval (see the contract)
  double success_ci95_hi = 0.0;
  double stranding_rate = 0.0;
  double timeout_rate = 0.0;
  double out_of_domain_rate = 0.0;
  // Time-optimality ratio T_controller / T_hindsight over missions both reach.
  int rho_count = 0;
  double rho_mean = 0.0;
  double rho_median = 0.0;
  double rho_p90 = 0.0;
  // Over all missions.
  double mean_min_distance_m = 0.0;
  double mean_min_distance_deg = 0.0;
};

// `ctrl` and `hindsight` list the same missions in the same order (hindsight = the
// best-in-hindsight planner on the true currents). InvalidArgument on a size mismatch or an
// invalid result (see the contract above).
absl::StatusOr<ControllerSummary> Summarize(const std::vector<MissionResult>& ctrl,
                                            const std::vector<MissionResult>& hindsight);

// The Wilson interval and the type-7 quantile (server/sim/stats.h), used here under these names.
using sim::Interval;
using sim::Quantile;
using sim::WilsonInterval;

struct ZTest {
  double z = 0.0;
  double p_value = 0.5;
};

// One-sided two-sample z-test for proportions, H1: p_a > p_b (pooled variance).
absl::StatusOr<ZTest> OneSidedProportionZTest(int successes_a, int n_a, int successes_b, int n_b);

struct RmseBin {
  double lo_mps = 0.0;
  double hi_mps = 0.0;
  double centre_mps = 0.0;
  int count = 0;
  double success_rate = 0.0;  // NaN when count = 0.
};

struct WeightedFit {
  bool valid = false;
  double intercept = 0.0;      // Success rate at RMSE 0 (a fraction).
  double slope_per_mps = 0.0;  // Change in success rate per m/s of forecast RMSE.
  double r2 = 0.0;             // Weighted coefficient of determination.
};

struct RmseBinning {
  std::vector<RmseBin> bins;
  WeightedFit fit;
};

// Success rate binned by forecast RMSE, and a count-weighted line through the bins.
absl::StatusOr<RmseBinning> BinByForecastRmse(const std::vector<MissionResult>& results,
                                              int bins = 20);

// Reliability of a probability forecast (the stranding-risk query against what the truth did):
// `bins` >= 1 equal-width bins over [0, 1]; bin k holds the predictions in [k/bins, (k+1)/bins),
// the last one also 1. Per bin: count, mean prediction, observed events and their frequency with
// its 95 % Wilson interval (NaN mean, frequency and interval for an empty bin). InvalidArgument
// for bins < 1 or a prediction outside [0, 1] or NaN.
struct ReliabilityPoint {
  double predicted = 0;
  bool observed = false;
};
struct ReliabilityBinStats {
  double lo = 0, hi = 0;
  int count = 0;
  double mean_predicted = 0;
  int observed = 0;
  double observed_frequency = 0;
  double observed_ci95_lo = 0, observed_ci95_hi = 0;
};
absl::StatusOr<std::vector<ReliabilityBinStats>> ReliabilityTable(
    const std::vector<ReliabilityPoint>& points, int bins = 5);

// Mean squared difference between prediction and outcome (1 or 0); NaN with no points.
double BrierScore(const std::vector<ReliabilityPoint>& points);

}  // namespace hh::eval

#endif  // HITCHHIKE_SERVER_SIM_EVAL_METRICS_H_
