#include "server/sim/synth/error_normalisation.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace hh::synth {
namespace {

constexpr double kDayS = 86400.0;
constexpr double kMaxSubNodes = 2048;
constexpr int kMaxForecasts = 6;
constexpr double kLeadStepS = 6 * 3600.0;

// The sub-grid, the sampled forecasts and the truth at their times, built once per search.
struct ErrorSample {
  LonLatGrid sub;
  std::vector<float> coast;
  std::vector<size_t> water;  // sub-grid nodes with coast factor > 0
  std::vector<int> days;
  std::vector<ForecastErrors> errors;    // per sampled forecast, error scale set per call
  std::vector<double> lead_s;            // 0, 6 h, ..., horizon
  std::vector<std::vector<float>> u, v;  // truth, [day * leads + lead][node]
  double period_end_s = 0;               // the last truth time, relative to the start
  bool Inside(size_t f, size_t k) const { return days[f] * kDayS + lead_s[k] <= period_end_s; }
};

ErrorSample MakeSample(const OceanModel& model, const SyntheticOceanOptions& o, const LonLatGrid& g,
                       const std::vector<float>& coast) {
  ErrorSample s;
  const int stride = std::max(1, static_cast<int>(std::ceil(std::sqrt(g.size() / kMaxSubNodes))));
  const int nlon = (g.nlon - 1) / stride + 1, nlat = (g.nlat - 1) / stride + 1;
  s.sub = *LonLatGrid::Create(g.lon0_deg, g.lat0_deg, g.dlon_deg * stride, g.dlat_deg * stride,
                              std::max(nlon, 2), std::max(nlat, 2));
  s.coast.resize(s.sub.size());
  for (int j = 0; j < s.sub.nlat; ++j) {
    for (int i = 0; i < s.sub.nlon; ++i) {
      const size_t q = g.index(std::min(i * stride, g.nlon - 1), std::min(j * stride, g.nlat - 1));
      s.coast[s.sub.index(i, j)] = coast[q];
    }
  }
  for (size_t q = 0; q < s.coast.size(); ++q) {
    if (s.coast[q] > 0) s.water.push_back(q);
  }
  const int count = std::min(o.days, kMaxForecasts);
  for (int k = 0; k < count; ++k) {
    const int d = count == 1 ? 0 : static_cast<int>(std::lround(k * (o.days - 1.0) / (count - 1)));
    s.days.push_back(d);
    s.errors.push_back(DrawForecastErrors(model, o.seed, d));
  }
  for (double t = 0; t <= o.forecast_horizon_days * kDayS + 1; t += kLeadStepS)
    s.lead_s.push_back(t);
  s.period_end_s = o.days * kDayS - o.output_step_hours * 3600.0;
  for (size_t f = 0; f < s.days.size(); ++f) {
    for (size_t k = 0; k < s.lead_s.size(); ++k) {
      s.u.emplace_back();
      s.v.emplace_back();
      if (!s.Inside(f, k)) continue;
      s.u.back().resize(s.sub.size());
      s.v.back().resize(s.sub.size());
      EvaluateSlice(model, nullptr, o.components, s.sub, s.coast,
                    o.start_unix_s + s.days[f] * kDayS + s.lead_s[k], s.u.back().data(),
                    s.v.back().data());
    }
  }
  return s;
}

double SampleRmseMps(const OceanModel& model, const SyntheticOceanOptions& o, ErrorSample& s,
                     double factor) {
  if (s.water.empty()) return 0;
  std::vector<float> u(s.sub.size()), v(s.sub.size());
  std::vector<double> sq(s.lead_s.size(), 0.0), count(s.lead_s.size(), 0.0);
  for (size_t f = 0; f < s.days.size(); ++f) {
    s.errors[f].error_scale = factor;
    s.errors[f].error_free_s = 0;
    for (size_t k = 0; k < s.lead_s.size(); ++k) {
      if (!s.Inside(f, k)) continue;
      EvaluateSlice(model, &s.errors[f], o.components, s.sub, s.coast,
                    o.start_unix_s + s.days[f] * kDayS + s.lead_s[k], u.data(), v.data());
      const std::vector<float>& tu = s.u[f * s.lead_s.size() + k];
      const std::vector<float>& tv = s.v[f * s.lead_s.size() + k];
      for (size_t q : s.water) {
        const double du = u[q] - tu[q], dv = v[q] - tv[q];
        sq[k] += du * du + dv * dv;
      }
      count[k] += static_cast<double>(s.water.size());
    }
  }
  double mean = 0;
  int leads = 0;
  for (size_t k = 0; k < sq.size(); ++k) {
    if (count[k] == 0) continue;
    mean += std::sqrt(sq[k] / count[k]);
    ++leads;
  }
  return leads > 0 ? mean / leads : 0.0;
}

}  // namespace

double ErrorNormalisation(const OceanModel& model, const SyntheticOceanOptions& options,
                          const LonLatGrid& grid, const std::vector<float>& coast) {
  ErrorSample s = MakeSample(model, options, grid, coast);
  auto rmse = [&](double f) { return SampleRmseMps(model, options, s, f); };
  // Bracket the target in log(factor), then bisect; the RMSE grows with the factor.
  double lo = 1, hi = 1;
  double r = rmse(1);
  if (r < kTargetMeanRmseMps) {
    while (hi < kMaxFactor && r < kTargetMeanRmseMps) {
      lo = hi;
      hi *= 2;
      r = rmse(hi);
    }
    if (r < kTargetMeanRmseMps) return kMaxFactor;
  } else {
    while (lo > kMinFactor && r > kTargetMeanRmseMps) {
      hi = lo;
      lo /= 2;
      r = rmse(lo);
    }
    if (r > kTargetMeanRmseMps) return kMinFactor;
  }
  for (int it = 0; it < 12; ++it) {
    const double mid = std::sqrt(lo * hi);
    const double rm = rmse(mid);
    if (std::abs(rm - kTargetMeanRmseMps) < 0.002 * kTargetMeanRmseMps) return mid;
    (rm < kTargetMeanRmseMps ? lo : hi) = mid;
  }
  return std::sqrt(lo * hi);
}

}  // namespace hh::synth
