#include "server/sim/regional_risk.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>

#include "absl/strings/str_format.h"
#include "server/planning/common/thread_pool.h"
#include "server/sim/error_calibration.h"
#include "server/sim/stats.h"
#include "server/sim/stranding.h"

namespace hh::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr size_t kMaxCellStarts = 2'000'000;

int NodesAlong(double lo, double hi, double spacing) {
  return std::max(2, static_cast<int>(std::floor((hi - lo) / spacing + 1e-9)) + 1);
}

}  // namespace

absl::StatusOr<RiskMap> ComputeRiskMap(const FlowField& forecast, const LonLatBox& region,
                                       double t_first, double t_last,
                                       const RegionalRiskOptions& o) {
  if (!(o.spacing_deg > 0) || !std::isfinite(o.spacing_deg)) {
    return absl::InvalidArgumentError("the risk map spacing must be > 0 degrees");
  }
  if (o.horizons_s.empty()) return absl::InvalidArgumentError("the risk map needs a horizon");
  for (size_t h = 0; h < o.horizons_s.size(); ++h) {
    if (!(o.horizons_s[h] > 0) || !std::isfinite(o.horizons_s[h]) ||
        (h > 0 && !(o.horizons_s[h] > o.horizons_s[h - 1]))) {
      return absl::InvalidArgumentError("risk map horizons must be > 0 and increasing");
    }
  }
  if (o.members < 1) return absl::InvalidArgumentError("risk map members must be >= 1");
  if (!(o.dt_s >= 1 && o.dt_s <= 3600)) {
    return absl::InvalidArgumentError("the risk map's dt_s must be in [1, 3600]");
  }
  if (!(o.start_step_s > 0)) return absl::InvalidArgumentError("the start step must be > 0");
  if (!std::isfinite(t_first) || !std::isfinite(t_last)) {
    return absl::InvalidArgumentError("the risk map's start times must be finite");
  }
  if (!(region.lon_max_deg > region.lon_min_deg) || !(region.lat_max_deg > region.lat_min_deg)) {
    return absl::InvalidArgumentError("the risk map's region is empty");
  }
  const LonLatGrid& fg = forecast.grid();
  for (double lon : {region.lon_min_deg, region.lon_max_deg}) {
    for (double lat : {region.lat_min_deg, region.lat_max_deg}) {
      if (!fg.Contains(lon, lat)) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "the risk map's region corner (%.3f, %.3f) is outside the forecast's grid", lon, lat));
      }
    }
  }
  const int nlon = NodesAlong(region.lon_min_deg, region.lon_max_deg, o.spacing_deg);
  const int nlat = NodesAlong(region.lat_min_deg, region.lat_max_deg, o.spacing_deg);
  auto grid = LonLatGrid::Create(region.lon_min_deg, region.lat_min_deg, o.spacing_deg,
                                 o.spacing_deg, nlon, nlat, fg.metric);
  if (!grid.ok()) return grid.status();

  RiskMap map;
  map.grid = *grid;
  for (double t = t_first;; t += o.start_step_s) {
    map.starts_unix_s.push_back(t);
    if (t + o.start_step_s > t_last + 60) break;
  }
  map.horizons_s = o.horizons_s;
  const size_t n = map.grid.size(), ns = map.starts_unix_s.size(), nh = o.horizons_s.size();
  if (n * ns > kMaxCellStarts) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "the risk map would have %d cells x %d starts: coarsen its spacing or lengthen its start "
        "step (at most %d cell-starts)",
        n, ns, kMaxCellStarts));
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  map.probability.assign(ns * nh * n, nan);
  for (std::vector<float>* f :
       {&map.time_to_strand_p10_s, &map.time_to_strand_p50_s, &map.time_to_strand_p90_s,
        &map.forecast_time_to_strand_s, &map.left_domain_fraction}) {
    f->assign(ns * n, nan);
  }
  map.obstacle.assign(n, 0);
  for (int j = 0; j < nlat; ++j) {
    for (int i = 0; i < nlon; ++i) {
      map.obstacle[map.grid.index(i, j)] =
          forecast.IsLandAt(map.grid.lon_deg(i), map.grid.lat_deg(j)) ? 1 : 0;
    }
  }
  map.members = o.members;
  map.error_rmse_mps = o.error_rmse_mps;
  map.error_model = o.error_model.empty()
                        ? absl::StrFormat("fourier-modes rmse=%g m/s", o.error_rmse_mps)
                        : o.error_model;
  map.forecast_id = forecast.source_id();
  map.forecast_end_unix_s = forecast.times_unix_s().back();
  map.dt_s = o.dt_s;

  // One coherent perturbed ocean per member for the whole map.
  const double clon = 0.5 * (region.lon_min_deg + region.lon_max_deg);
  const double clat = 0.5 * (region.lat_min_deg + region.lat_max_deg);
  const ErrorModel errors =
      o.rmse_at
          ? LeadScaledErrorModel(o.rmse_at, o.issue_unix_s, o.seed, clon, clat, t_first, o.members)
          : FourierErrorModel(o.error_rmse_mps, o.seed, clon, clat, t_first, o.members);
  const StrandingOptions so{.members = o.members, .horizon_s = o.horizons_s.back(), .dt_s = o.dt_s};
  std::atomic<bool> stop{false};
  std::atomic<int> rows_done{0};
  std::vector<absl::Status> row_status(nlat);
  auto run_rows = [&](int begin, int end) {
    for (int j = begin; j < end; ++j) {
      if (stop.load() || (o.cancelled && o.cancelled())) {
        stop.store(true);
        return;
      }
      for (int i = 0; i < nlon; ++i) {
        const size_t q = map.grid.index(i, j);
        if (map.obstacle[q]) continue;
        for (size_t s = 0; s < ns; ++s) {
          auto r = EstimateStrandingRisk(forecast, ThrustPolicy(), errors, map.grid.lon_deg(i),
                                         map.grid.lat_deg(j), map.starts_unix_s[s], so);
          if (!r.ok()) {
            row_status[j] = r.status();
            stop.store(true);
            return;
          }
          for (size_t h = 0; h < nh; ++h) {
            int count = 0;
            for (double tts : r->member_time_to_strand_s) count += tts <= o.horizons_s[h] + 1e-6;
            map.probability[map.ProbabilityIndex(static_cast<int>(s), static_cast<int>(h), q)] =
                static_cast<float>(static_cast<double>(count) / o.members);
          }
          const size_t c = map.CellIndex(static_cast<int>(s), q);
          map.time_to_strand_p10_s[c] = static_cast<float>(r->time_to_strand_p10_s.value_or(kInf));
          map.time_to_strand_p50_s[c] = static_cast<float>(r->time_to_strand_p50_s.value_or(kInf));
          map.time_to_strand_p90_s[c] = static_cast<float>(r->time_to_strand_p90_s.value_or(kInf));
          map.forecast_time_to_strand_s[c] =
              static_cast<float>(r->forecast_time_to_strand_s.value_or(kInf));
          map.left_domain_fraction[c] = static_cast<float>(r->left_domain) / o.members;
        }
      }
      const int done = ++rows_done;
      if (o.progress) o.progress(static_cast<double>(done) / nlat);
    }
  };
  if (o.threads > 1) {
    ThreadPool pool(o.threads);
    pool.ParallelFor(nlat, run_rows);
  } else {
    run_rows(0, nlat);
  }
  for (const absl::Status& s : row_status) {
    if (!s.ok()) return s;
  }
  if (stop.load()) return absl::CancelledError("the risk map was cancelled");
  return map;
}

}  // namespace hh::sim
