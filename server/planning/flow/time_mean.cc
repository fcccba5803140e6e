#include "server/planning/flow/time_mean.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "absl/strings/str_format.h"

namespace hh {

absl::StatusOr<FlowField> TimeMeanFlow(const FlowField& flow, double window_s) {
  if (!(window_s > 0) || !std::isfinite(window_s)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("mean window must be positive, got %g s", window_s));
  }
  if (flow.steady()) return flow;
  const std::vector<double>& t = flow.times_unix_s();
  const double t0 = t.front(), t1 = t.back();
  std::vector<std::pair<double, double>> windows;
  for (double a = t0; a < t1 - 1e-6; a += window_s)
    windows.push_back({a, std::min(a + window_s, t1)});
  if (windows.size() > 1 && windows.back().second - windows.back().first < 0.1 * window_s) {
    windows[windows.size() - 2].second = windows.back().second;
    windows.pop_back();
  }
  const LonLatGrid& g = flow.grid();
  const size_t n = g.size();
  std::vector<double> times;
  std::vector<float> u(windows.size() * n), v(windows.size() * n);
  std::vector<double> w(t.size());
  for (size_t q = 0; q < windows.size(); ++q) {
    const auto [a, b] = windows[q];
    // Weights of the slices in the integral of the piecewise-linear field over [a, b].
    std::fill(w.begin(), w.end(), 0.0);
    for (size_t k = 0; k + 1 < t.size(); ++k) {
      const double s0 = std::max(a, t[k]), s1 = std::min(b, t[k + 1]);
      if (!(s1 > s0)) continue;
      const double len = t[k + 1] - t[k];
      const double f0 = (s0 - t[k]) / len, f1 = (s1 - t[k]) / len;  // positions in the segment
      // int_{s0}^{s1} [(1 - f) x_k + f x_{k+1}] ds, f linear from f0 to f1.
      const double fm = 0.5 * (f0 + f1);
      w[k] += (s1 - s0) * (1 - fm);
      w[k + 1] += (s1 - s0) * fm;
    }
    for (double& x : w) x /= (b - a);
    float* uo = u.data() + q * n;
    float* vo = v.data() + q * n;
    for (size_t c = 0; c < n; ++c) {
      if (flow.land_mask()[c]) {
        uo[c] = vo[c] = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      double su = 0, sv = 0;
      for (size_t k = 0; k < t.size(); ++k) {
        if (w[k] == 0) continue;
        su += w[k] * flow.u_slice(static_cast<int>(k))[c];
        sv += w[k] * flow.v_slice(static_cast<int>(k))[c];
      }
      uo[c] = static_cast<float>(su);
      vo[c] = static_cast<float>(sv);
    }
    times.push_back(0.5 * (a + b));
  }
  times.front() = t0;
  if (times.size() > 1) {
    times.back() = t1;
  } else {
    // One window: steady over the span; two stamps keep CoversTime's span explicit.
    times = {t0, t1};
    const std::vector<float> u1 = u, v1 = v;
    u.insert(u.end(), u1.begin(), u1.end());
    v.insert(v.end(), v1.begin(), v1.end());
  }
  return FlowField::Create(
      g, std::move(times), std::move(u), std::move(v),
      flow.source_id() + absl::StrFormat(" (%.0f-day means)", window_s / 86400));
}

}  // namespace hh
