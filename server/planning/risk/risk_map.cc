#include "server/planning/risk/risk_map.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_format.h"

namespace hh {
namespace {

bool StrictlyIncreasing(const std::vector<double>& v) {
  for (size_t k = 1; k < v.size(); ++k) {
    if (!(v[k] > v[k - 1])) return false;
  }
  return true;
}

// The bracket of x in the increasing axis v (x within [v.front(), v.back()]).
void Bracket(const std::vector<double>& v, double x, int* k0, double* w) {
  int k = 0;
  while (k + 2 < static_cast<int>(v.size()) && v[k + 1] <= x) ++k;
  if (v.size() == 1) {
    *k0 = 0;
    *w = 0;
    return;
  }
  *k0 = k;
  *w = std::clamp((x - v[k]) / (v[k + 1] - v[k]), 0.0, 1.0);
}

}  // namespace

absl::Status RiskMap::Validate() const {
  const size_t n = grid.size();
  const size_t s = starts_unix_s.size(), h = horizons_s.size();
  if (n == 0) return absl::InvalidArgumentError("risk map: empty grid");
  if (s == 0 || !StrictlyIncreasing(starts_unix_s)) {
    return absl::InvalidArgumentError("risk map: starts must be non-empty and increasing");
  }
  if (h == 0 || !StrictlyIncreasing(horizons_s) || !(horizons_s.front() > 0)) {
    return absl::InvalidArgumentError("risk map: horizons must be non-empty, increasing, > 0");
  }
  if (probability.size() != s * h * n) {
    return absl::InvalidArgumentError(
        absl::StrFormat("risk map: %d probabilities, expected %d", probability.size(), s * h * n));
  }
  for (const std::vector<float>* f :
       {&time_to_strand_p10_s, &time_to_strand_p50_s, &time_to_strand_p90_s,
        &forecast_time_to_strand_s, &left_domain_fraction}) {
    if (f->size() != s * n) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "risk map: a per-cell field has %d values, expected %d", f->size(), s * n));
    }
  }
  if (obstacle.size() != n) return absl::InvalidArgumentError("risk map: obstacle mask size");
  if (members < 1) return absl::InvalidArgumentError("risk map: members must be >= 1");
  return absl::OkStatus();
}

absl::StatusOr<RiskMapAnswer> LookupRisk(const RiskMap& map, double lon_deg, double lat_deg,
                                         double t_unix_s, double horizon_s) {
  const LonLatGrid& g = map.grid;
  if (!std::isfinite(lon_deg) || !std::isfinite(lat_deg) || !g.Contains(lon_deg, lat_deg)) {
    return absl::NotFoundError(
        absl::StrFormat("(%.4f, %.4f) is outside the risk map's region", lon_deg, lat_deg));
  }
  const double s0 = map.starts_unix_s.front(), s1 = map.starts_unix_s.back();
  if (!(t_unix_s >= s0 - 1e-6 && t_unix_s <= s1 + 1e-6)) {
    return absl::NotFoundError("the time is outside the risk map's start times");
  }
  const double h0 = map.horizons_s.front(), h1 = map.horizons_s.back();
  if (!(horizon_s >= h0 - 1e-6 && horizon_s <= h1 + 1e-6)) {
    return absl::NotFoundError(
        absl::StrFormat("the horizon %.1f h is outside the risk map's horizons [%.1f, %.1f] h",
                        horizon_s / 3600, h0 / 3600, h1 / 3600));
  }
  const double fx = std::clamp(g.FracLon(lon_deg), 0.0, g.nlon - 1.0);
  const double fy = std::clamp(g.FracLat(lat_deg), 0.0, g.nlat - 1.0);
  const int i0 = std::min(static_cast<int>(fx), std::max(g.nlon - 2, 0));
  const int j0 = std::min(static_cast<int>(fy), std::max(g.nlat - 2, 0));
  const double wx = g.nlon > 1 ? fx - i0 : 0, wy = g.nlat > 1 ? fy - j0 : 0;
  struct Corner {
    size_t q;
    double w;
  };
  Corner corners[4];
  int nc = 0;
  double wsum = 0;
  for (int dj = 0; dj <= 1; ++dj) {
    for (int di = 0; di <= 1; ++di) {
      const int i = std::min(i0 + di, g.nlon - 1), j = std::min(j0 + dj, g.nlat - 1);
      const double w = (di ? wx : 1 - wx) * (dj ? wy : 1 - wy);
      const size_t q = g.index(i, j);
      if (map.obstacle[q] || w <= 0) continue;
      corners[nc++] = {q, w};
      wsum += w;
    }
  }
  if (nc == 0 || !(wsum > 0)) {
    return absl::NotFoundError("the risk map has no water cell around the point");
  }
  int ks, kh;
  double ws, wh;
  Bracket(map.starts_unix_s, t_unix_s, &ks, &ws);
  Bracket(map.horizons_s, horizon_s, &kh, &wh);
  const int ks1 = std::min(ks + 1, static_cast<int>(map.starts_unix_s.size()) - 1);
  const int kh1 = std::min(kh + 1, static_cast<int>(map.horizons_s.size()) - 1);
  auto at = [&](int s, int h) {
    double p = 0;
    for (int c = 0; c < nc; ++c)
      p += corners[c].w * map.probability[map.ProbabilityIndex(s, h, corners[c].q)];
    return p / wsum;
  };
  const double p = (1 - ws) * ((1 - wh) * at(ks, kh) + wh * at(ks, kh1)) +
                   ws * ((1 - wh) * at(ks1, kh) + wh * at(ks1, kh1));
  const Corner* best = &corners[0];
  for (int c = 1; c < nc; ++c) {
    if (corners[c].w > best->w) best = &corners[c];
  }
  const int sn = ws > 0.5 ? ks1 : ks;
  const size_t idx = map.CellIndex(sn, best->q);
  RiskMapAnswer a;
  a.probability = std::clamp(p, 0.0, 1.0);
  a.cell_lon_deg = g.lon_deg(static_cast<int>(best->q % g.nlon));
  a.cell_lat_deg = g.lat_deg(static_cast<int>(best->q / g.nlon));
  a.start_unix_s = map.starts_unix_s[sn];
  a.time_to_strand_p10_s = map.time_to_strand_p10_s[idx];
  a.time_to_strand_p50_s = map.time_to_strand_p50_s[idx];
  a.time_to_strand_p90_s = map.time_to_strand_p90_s[idx];
  a.left_domain_fraction = map.left_domain_fraction[idx];
  return a;
}

}  // namespace hh
