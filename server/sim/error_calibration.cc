#include "server/sim/error_calibration.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <optional>

#include "absl/strings/str_format.h"
#include "server/sim/ensemble.h"
#include "server/sim/synth/forecast_error.h"

namespace hh::sim {
namespace {

constexpr double kAnalysisWindowS = 24 * 3600.0;
constexpr int kMaxPairs = 16;

}  // namespace

double ErrorCalibration::RmseAt(double lead_s) const {
  if (lead_h.empty()) return 0;
  const double h = lead_s / 3600;
  if (h <= lead_h.front()) return rmse_mps.front();
  if (h >= lead_h.back()) return rmse_mps.back();
  size_t k = 1;
  while (lead_h[k] < h) ++k;
  const double w = (h - lead_h[k - 1]) / (lead_h[k] - lead_h[k - 1]);
  return (1 - w) * rmse_mps[k - 1] + w * rmse_mps[k];
}

double ErrorCalibration::RmsOver(double lead0_s, double span_s) const {
  const int n = std::max(1, static_cast<int>(std::ceil(span_s / 3600)));
  double sum = 0;
  for (int k = 0; k <= n; ++k) {
    const double r = RmseAt(lead0_s + span_s * k / n);
    sum += r * r;
  }
  return std::sqrt(sum / (n + 1));
}

std::string ErrorCalibration::Describe() const {
  std::string bins;
  for (size_t k = 0; k < lead_h.size(); ++k) {
    absl::StrAppendFormat(&bins, "%s%.0f h %.3f", k ? ", " : "", lead_h[k], rmse_mps[k]);
  }
  return absl::StrFormat("calibrated on %d forecast pairs of %s (RMSE m/s by lead: %s)", pairs,
                         source, bins);
}

absl::StatusOr<std::optional<ErrorCalibration>> CalibrateForecastError(
    const std::string& source, std::vector<CalibrationForecast> forecasts, double bin_h) {
  if (!(bin_h > 0)) return absl::InvalidArgumentError("bin_h must be > 0");
  std::sort(forecasts.begin(), forecasts.end(),
            [](const CalibrationForecast& a, const CalibrationForecast& b) {
              return a.issue_unix_s < b.issue_unix_s;
            });
  // At most two fields in memory: each B once, each A again for every B it pairs with; the
  // newest kMaxPairs pairs only (B newest first).
  std::map<long, std::pair<double, long>> bins;  // bin -> (sum samples * mse, samples)
  int pairs = 0;
  for (size_t b = forecasts.size(); b-- > 1 && pairs < kMaxPairs;) {
    const CalibrationForecast& fb = forecasts[b];
    std::optional<FlowField> flow_b;
    for (size_t a = b; a-- > 0 && pairs < kMaxPairs;) {
      const CalibrationForecast& fa = forecasts[a];
      if (!(fb.issue_unix_s > fa.issue_unix_s)) continue;
      if (fb.valid_start_unix_s < fa.valid_start_unix_s ||
          fb.valid_start_unix_s > fa.valid_end_unix_s) {
        continue;
      }
      if (!flow_b) {
        auto loaded = fb.load();
        if (!loaded.ok()) return loaded.status();
        flow_b = *std::move(loaded);
      }
      auto flow_a = fa.load();
      if (!flow_a.ok()) return flow_a.status();
      if (flow_a->steady() || flow_b->steady()) continue;
      auto stats = ForecastErrorByLead(*flow_b, *flow_a, fa.issue_unix_s);
      if (!stats.ok()) continue;  // no common water or times
      bool used = false;
      for (const LeadStats& st : *stats) {
        const double t = fa.issue_unix_s + st.lead_h * 3600;
        if (t < fb.valid_start_unix_s - 1e-6 || t >= fb.valid_start_unix_s + kAnalysisWindowS) {
          continue;
        }
        if (st.samples <= 0 || !std::isfinite(st.rmse_mps)) continue;
        auto& bin = bins[static_cast<long>(std::floor(st.lead_h / bin_h))];
        bin.first += st.samples * st.rmse_mps * st.rmse_mps;
        bin.second += st.samples;
        used = true;
      }
      pairs += used;
    }
  }
  if (pairs == 0) return std::optional<ErrorCalibration>();
  ErrorCalibration c;
  c.source = source;
  c.pairs = pairs;
  for (const auto& [k, sum] : bins) {
    c.lead_h.push_back((k + 0.5) * bin_h);
    c.rmse_mps.push_back(std::sqrt(sum.first / sum.second));
    c.samples.push_back(sum.second);
  }
  return std::optional<ErrorCalibration>(std::move(c));
}

ErrorModel LeadScaledErrorModel(const LeadRmse& rmse_at, double issue_unix_s, uint64_t seed,
                                double lon0_deg, double lat0_deg, double t0_unix_s, int members) {
  auto table = std::make_shared<std::vector<PointPerturbation>>();
  for (int k = 0; k <= members; ++k) {
    table->emplace_back(1.0, seed, k, lon0_deg, lat0_deg, t0_unix_s);
  }
  return [table, rmse_at, issue_unix_s](int member, double lon, double lat, double t) {
    if (member < 0 || member >= static_cast<int>(table->size())) return Velocity{};
    const Velocity e = (*table)[member].At(lon, lat, t);
    const double s = rmse_at(t - issue_unix_s);
    return Velocity{s * e.u_mps, s * e.v_mps};
  };
}

}  // namespace hh::sim
