#include "server/sim/eval/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace hh::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

absl::Status Validate(const MissionResult& r, const char* which, size_t i) {
  if (r.outcome == Outcome::kSuccess && !(std::isfinite(r.travel_time_s) && r.travel_time_s > 0))
    return absl::InvalidArgumentError(absl::StrCat(which, " mission ", i,
                                                   ": a success needs a finite travel_time_s > 0, "
                                                   "got ",
                                                   r.travel_time_s));
  if (!(r.min_distance_m >= 0) || !(r.min_distance_deg >= 0))
    return absl::InvalidArgumentError(
        absl::StrCat(which, " mission ", i, ": min distance must be >= 0, got ", r.min_distance_m,
                     " m, ", r.min_distance_deg, " deg"));
  return absl::OkStatus();
}

double Ratio(int num, int den) { return den > 0 ? static_cast<double>(num) / den : kNaN; }

}  // namespace

absl::StatusOr<ControllerSummary> Summarize(const std::vector<MissionResult>& ctrl,
                                            const std::vector<MissionResult>& hindsight) {
  if (ctrl.size() != hindsight.size())
    return absl::InvalidArgumentError(absl::StrCat("Summarize: ", ctrl.size(),
                                                   " controller results but ", hindsight.size(),
                                                   " hindsight results"));
  ControllerSummary s;
  std::vector<double> rho;
  double dist_m = 0.0;
  double dist_deg = 0.0;
  for (size_t i = 0; i < ctrl.size(); ++i) {
    const MissionResult& c = ctrl[i];
    const MissionResult& h = hindsight[i];
    if (absl::Status st = Validate(c, "controller", i); !st.ok()) return st;
    if (absl::Status st = Validate(h, "hindsight", i); !st.ok()) return st;
    ++s.missions;
    switch (c.outcome) {
      case Outcome::kSuccess:
        ++s.successes;
        break;
      case Outcome::kTimeout:
        ++s.timeouts;
        break;
      case Outcome::kStranded:
        ++s.strandings;
        break;
      case Outcome::kOutOfDomain:
        ++s.out_of_domain;
        break;
    }
    if (c.outcome == Outcome::kSuccess && h.outcome == Outcome::kSuccess)
      rho.push_back(c.travel_time_s / h.travel_time_s);
    dist_m += c.min_distance_m;
    dist_deg += c.min_distance_deg;
  }
  s.success_rate = Ratio(s.successes, s.missions);
  const Interval ci = *WilsonInterval(s.successes, s.missions);
  s.success_ci95_lo = ci.lo;
  s.success_ci95_hi = ci.hi;
  s.timeout_rate = Ratio(s.timeouts, s.missions);
  s.stranding_rate = Ratio(s.strandings, s.missions);
  s.out_of_domain_rate = Ratio(s.out_of_domain, s.missions);
  s.rho_count = static_cast<int>(rho.size());
  if (rho.empty()) {
    s.rho_mean = s.rho_median = s.rho_p90 = kNaN;
  } else {
    double sum = 0.0;
    for (double r : rho) sum += r;
    s.rho_mean = sum / static_cast<double>(rho.size());
    s.rho_median = Quantile(rho, 0.5);
    s.rho_p90 = Quantile(rho, 0.9);
  }
  s.mean_min_distance_m = s.missions > 0 ? dist_m / s.missions : kNaN;
  s.mean_min_distance_deg = s.missions > 0 ? dist_deg / s.missions : kNaN;
  return s;
}

absl::StatusOr<ZTest> OneSidedProportionZTest(int successes_a, int n_a, int successes_b, int n_b) {
  if (n_a <= 0 || n_b <= 0)
    return absl::InvalidArgumentError(
        absl::StrCat("OneSidedProportionZTest: sample sizes must be > 0, got ", n_a, ", ", n_b));
  if (successes_a < 0 || successes_a > n_a || successes_b < 0 || successes_b > n_b)
    return absl::InvalidArgumentError(
        absl::StrCat("OneSidedProportionZTest: successes must be in [0, n], got ", successes_a, "/",
                     n_a, ", ", successes_b, "/", n_b));
  const double pa = static_cast<double>(successes_a) / n_a;
  const double pb = static_cast<double>(successes_b) / n_b;
  const double p = static_cast<double>(successes_a + successes_b) / (n_a + n_b);
  const double var = p * (1.0 - p) * (1.0 / n_a + 1.0 / n_b);
  // Pooled p in {0, 1} implies p_a = p_b: no evidence either way.
  if (!(var > 0)) return ZTest{.z = 0.0, .p_value = 0.5};
  const double z = (pa - pb) / std::sqrt(var);
  return ZTest{.z = z, .p_value = 0.5 * std::erfc(z / std::sqrt(2.0))};
}

absl::StatusOr<RmseBinning> BinByForecastRmse(const std::vector<MissionResult>& results, int bins) {
  if (bins < 1)
    return absl::InvalidArgumentError(
        absl::StrCat("BinByForecastRmse: bins must be >= 1, got ", bins));
  if (results.empty()) return absl::InvalidArgumentError("BinByForecastRmse: no missions");
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (size_t i = 0; i < results.size(); ++i) {
    const double x = results[i].forecast_rmse_mps;
    if (!(std::isfinite(x) && x >= 0))
      return absl::InvalidArgumentError(
          absl::StrCat("BinByForecastRmse: mission ", i,
                       ": forecast_rmse_mps must be finite and >= 0, got ", x));
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  const double width = (hi - lo) / bins;
  RmseBinning out;
  out.bins.resize(static_cast<size_t>(bins));
  for (int k = 0; k < bins; ++k) {
    RmseBin& b = out.bins[static_cast<size_t>(k)];
    b.lo_mps = lo + k * width;
    b.hi_mps = k + 1 == bins ? hi : lo + (k + 1) * width;
    b.centre_mps = 0.5 * (b.lo_mps + b.hi_mps);
  }
  std::vector<int> successes(static_cast<size_t>(bins), 0);
  for (const MissionResult& r : results) {
    const double x = r.forecast_rmse_mps;
    int k = 0;
    if (width > 0) {
      k = std::clamp(static_cast<int>(std::floor((x - lo) / width)), 0, bins - 1);
      // Make the index agree with the stored edges despite rounding in the division.
      while (k > 0 && x < out.bins[static_cast<size_t>(k)].lo_mps) --k;
      while (k + 1 < bins && x >= out.bins[static_cast<size_t>(k + 1)].lo_mps) ++k;
    }
    ++out.bins[static_cast<size_t>(k)].count;
    if (r.outcome == Outcome::kSuccess) ++successes[static_cast<size_t>(k)];
  }
  double w_sum = 0.0;
  double wx = 0.0;
  double wy = 0.0;
  int non_empty = 0;
  for (size_t k = 0; k < out.bins.size(); ++k) {
    RmseBin& b = out.bins[k];
    b.success_rate = Ratio(successes[k], b.count);
    if (b.count == 0) continue;
    ++non_empty;
    w_sum += b.count;
    wx += b.count * b.centre_mps;
    wy += b.count * b.success_rate;
  }
  WeightedFit& fit = out.fit;
  if (non_empty < 2) {
    fit = WeightedFit{.valid = false, .intercept = kNaN, .slope_per_mps = kNaN, .r2 = kNaN};
    return out;
  }
  const double xbar = wx / w_sum;
  const double ybar = wy / w_sum;
  double sxx = 0.0;
  double sxy = 0.0;
  double syy = 0.0;
  for (const RmseBin& b : out.bins) {
    if (b.count == 0) continue;
    const double dx = b.centre_mps - xbar;
    const double dy = b.success_rate - ybar;
    sxx += b.count * dx * dx;
    sxy += b.count * dx * dy;
    syy += b.count * dy * dy;
  }
  fit.valid = true;
  fit.slope_per_mps = sxy / sxx;  // sxx > 0: two non-empty bins have distinct centres.
  fit.intercept = ybar - fit.slope_per_mps * xbar;
  if (syy > 0) {
    double ss_res = 0.0;
    for (const RmseBin& b : out.bins) {
      if (b.count == 0) continue;
      const double e = b.success_rate - fit.intercept - fit.slope_per_mps * b.centre_mps;
      ss_res += b.count * e * e;
    }
    fit.r2 = 1.0 - ss_res / syy;
  } else {
    fit.r2 = 1.0;
  }
  return out;
}

absl::StatusOr<std::vector<ReliabilityBinStats>> ReliabilityTable(
    const std::vector<ReliabilityPoint>& points, int bins) {
  if (bins < 1) return absl::InvalidArgumentError("reliability needs at least one bin");
  const double nan = std::nan("");
  std::vector<ReliabilityBinStats> out(bins);
  std::vector<double> sum(bins, 0.0);
  for (int k = 0; k < bins; ++k) {
    out[k].lo = static_cast<double>(k) / bins;
    out[k].hi = static_cast<double>(k + 1) / bins;
  }
  for (const ReliabilityPoint& p : points) {
    if (!(p.predicted >= 0 && p.predicted <= 1)) {
      return absl::InvalidArgumentError(
          absl::StrCat("a predicted probability must lie in [0, 1], got ", p.predicted));
    }
    const int k = std::min(bins - 1, static_cast<int>(std::floor(p.predicted * bins)));
    ++out[k].count;
    sum[k] += p.predicted;
    out[k].observed += p.observed;
  }
  for (int k = 0; k < bins; ++k) {
    ReliabilityBinStats& b = out[k];
    if (b.count == 0) {
      b.mean_predicted = b.observed_frequency = b.observed_ci95_lo = b.observed_ci95_hi = nan;
      continue;
    }
    b.mean_predicted = sum[k] / b.count;
    b.observed_frequency = static_cast<double>(b.observed) / b.count;
    auto ci = WilsonInterval(b.observed, b.count);
    if (!ci.ok()) return ci.status();
    b.observed_ci95_lo = ci->lo;
    b.observed_ci95_hi = ci->hi;
  }
  return out;
}

double BrierScore(const std::vector<ReliabilityPoint>& points) {
  if (points.empty()) return std::nan("");
  double s = 0;
  for (const ReliabilityPoint& p : points) {
    const double d = p.predicted - (p.observed ? 1.0 : 0.0);
    s += d * d;
  }
  return s / static_cast<double>(points.size());
}

}  // namespace hh::eval
