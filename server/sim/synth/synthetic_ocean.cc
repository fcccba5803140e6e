#include "server/sim/synth/synthetic_ocean.h"

#include <atomic>
#include <cmath>
#include <deque>
#include <functional>
#include <limits>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "server/sim/synth/error_normalisation.h"
#include "server/sim/synth/ocean_model.h"

namespace hh {
namespace {

constexpr double kDayS = 86400.0;
constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();

absl::Status Validate(const SyntheticOceanOptions& o) {
  if (!(o.resolution_deg > 0)) return absl::InvalidArgumentError("resolution must be > 0");
  if (!(o.lon1_deg > o.lon0_deg) || !(o.lat1_deg > o.lat0_deg)) {
    return absl::InvalidArgumentError("region must have lon1 > lon0 and lat1 > lat0");
  }
  if (o.days < 1) return absl::InvalidArgumentError("days must be >= 1");
  if (o.forecast_horizon_days < 1) {
    return absl::InvalidArgumentError("forecast horizon must be >= 1 day");
  }
  if (o.output_step_hours < 1 || 24 % o.output_step_hours != 0) {
    return absl::InvalidArgumentError("output step must be a divisor of 24 hours");
  }
  if (!(o.coast_fade_km > 0)) return absl::InvalidArgumentError("coast fade must be > 0 km");
  if (!(o.error_scale >= 0) || !std::isfinite(o.error_scale)) {
    return absl::InvalidArgumentError("forecast error scale must be a finite number >= 0");
  }
  if (!(o.error_free_hours >= 0) || !std::isfinite(o.error_free_hours)) {
    return absl::InvalidArgumentError("forecast error-free hours must be a finite number >= 0");
  }
  return absl::OkStatus();
}

absl::StatusOr<LonLatGrid> CheckedGrid(const SyntheticOceanOptions& o) {
  absl::StatusOr<LonLatGrid> grid = SyntheticOceanGrid(o);
  if (!grid.ok()) return grid.status();
  if (!o.land_mask.empty() && o.land_mask.size() != grid->size()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("land mask has %d nodes, the synthetic grid %d x %d", o.land_mask.size(),
                        grid->nlon, grid->nlat));
  }
  return grid;
}

std::atomic<int64_t> ocean_builds{0};

// The drawn ocean model and coast factor of the options' grid: what every field and the
// normalisation are evaluated on (the model draw and the coast distances cost milliseconds).
struct Ocean {
  synth::OceanModel model;
  std::vector<float> coast;
};

Ocean BuildOcean(const SyntheticOceanOptions& o, const LonLatGrid& g) {
  ocean_builds.fetch_add(1, std::memory_order_relaxed);
  return Ocean{synth::DrawOceanModel(o, g), synth::CoastFactor(g, o.land_mask, o.coast_fade_km)};
}

// The normalisation costs about as much as one forecast; the writer and the tests ask for
// every forecast of the same ocean, so the last few answers are kept, keyed by every option
// it depends on (all but error_scale and error_free_hours). `compute` runs on a miss only.
double Normalisation(const SyntheticOceanOptions& o, const std::function<double()>& compute) {
  if (!o.normalise_errors) return 1.0;
  const SynthComponents& c = o.components;
  const std::string key = absl::StrFormat(
      "%a %a %a %a %a %d %a %d %a %d %d %d%d%d%d %d", o.lon0_deg, o.lat0_deg, o.lon1_deg,
      o.lat1_deg, o.start_unix_s, o.days, o.resolution_deg, o.seed, o.coast_fade_km,
      o.forecast_horizon_days, o.output_step_hours, c.jet, c.eddies, c.oscillations, c.noise,
      std::hash<std::string_view>{}(
          std::string_view(reinterpret_cast<const char*>(o.land_mask.data()), o.land_mask.size())));
  static std::mutex mu;
  static auto* memo = new std::deque<std::pair<std::string, double>>();
  {
    std::lock_guard<std::mutex> lock(mu);
    for (const auto& [k, f] : *memo) {
      if (k == key) return f;
    }
  }
  const double f = compute();
  std::lock_guard<std::mutex> lock(mu);
  memo->emplace_back(key, f);
  if (memo->size() > 8) memo->pop_front();
  return f;
}

absl::StatusOr<FlowField> Synthesize(const SyntheticOceanOptions& o, int issue_day,
                                     std::vector<double> times) {
  absl::StatusOr<LonLatGrid> grid = CheckedGrid(o);
  if (!grid.ok()) return grid.status();
  const LonLatGrid& g = *grid;
  const Ocean ocean = BuildOcean(o, g);
  const synth::OceanModel& model = ocean.model;
  const std::vector<float>& coast = ocean.coast;
  synth::ForecastErrors errors;
  if (issue_day >= 0) {
    errors = synth::DrawForecastErrors(model, o.seed, issue_day);
    errors.error_scale =
        o.error_scale > 0
            ? o.error_scale *
                  Normalisation(o, [&] { return synth::ErrorNormalisation(model, o, g, coast); })
            : 0;
    errors.error_free_s = o.error_free_hours * 3600.0;
  }
  const size_t n = g.size();
  std::vector<float> u(times.size() * n), v(times.size() * n);
  for (size_t k = 0; k < times.size(); ++k) {
    synth::EvaluateSlice(model, issue_day >= 0 ? &errors : nullptr, o.components, g, coast,
                         times[k], u.data() + k * n, v.data() + k * n);
    if (o.land_mask.empty()) continue;
    for (size_t q = 0; q < n; ++q) {
      if (o.land_mask[q]) u[k * n + q] = v[k * n + q] = kNanF;
    }
  }
  const std::string id = issue_day >= 0
                             ? absl::StrFormat("synth:seed=%d:forecast=%d", o.seed, issue_day)
                             : absl::StrFormat("synth:seed=%d:truth", o.seed);
  return FlowField::Create(g, std::move(times), std::move(u), std::move(v), id);
}

}  // namespace

absl::StatusOr<LonLatGrid> SyntheticOceanGrid(const SyntheticOceanOptions& o) {
  if (absl::Status s = Validate(o); !s.ok()) return s;
  const int nlon =
      static_cast<int>(std::floor((o.lon1_deg - o.lon0_deg) / o.resolution_deg + 1e-6)) + 1;
  const int nlat =
      static_cast<int>(std::floor((o.lat1_deg - o.lat0_deg) / o.resolution_deg + 1e-6)) + 1;
  if (nlon < 2 || nlat < 2) {
    return absl::InvalidArgumentError("region is smaller than two grid cells");
  }
  return LonLatGrid::Create(o.lon0_deg, o.lat0_deg, o.resolution_deg, o.resolution_deg, nlon, nlat);
}

absl::StatusOr<FlowField> SynthesizeTruth(const SyntheticOceanOptions& o) {
  if (absl::Status s = Validate(o); !s.ok()) return s;
  const int steps = o.days * 24 / o.output_step_hours;
  std::vector<double> times(steps);
  for (int k = 0; k < steps; ++k) times[k] = o.start_unix_s + k * o.output_step_hours * 3600.0;
  return Synthesize(o, -1, std::move(times));
}

absl::StatusOr<double> ForecastErrorNormalisation(const SyntheticOceanOptions& o) {
  absl::StatusOr<LonLatGrid> grid = CheckedGrid(o);
  if (!grid.ok()) return grid.status();
  // The ocean is built only when the answer is not cached.
  return Normalisation(o, [&] {
    const Ocean ocean = BuildOcean(o, *grid);
    return synth::ErrorNormalisation(ocean.model, o, *grid, ocean.coast);
  });
}

int64_t SyntheticOceanBuilds() { return ocean_builds.load(std::memory_order_relaxed); }

absl::StatusOr<FlowField> SynthesizeForecast(const SyntheticOceanOptions& o, int issue_day) {
  if (absl::Status s = Validate(o); !s.ok()) return s;
  if (issue_day < 0 || issue_day >= o.days) {
    return absl::InvalidArgumentError(
        absl::StrFormat("forecast day %d is outside [0, %d)", issue_day, o.days));
  }
  const int steps = o.forecast_horizon_days * 24 / o.output_step_hours + 1;
  const double issue = o.start_unix_s + issue_day * kDayS;
  std::vector<double> times(steps);
  for (int k = 0; k < steps; ++k) times[k] = issue + k * o.output_step_hours * 3600.0;
  return Synthesize(o, issue_day, std::move(times));
}

}  // namespace hh
