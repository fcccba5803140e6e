// RiskMap: a regional stranding-risk map, the probability that a vessel floating from a cell at a
// start time strands within each of a few horizons (seed Fig. 7.1), as data, with its point
// lookup. sim/regional_risk.h computes it; storage/risk_map_blob.h stores it; the serving stage
// answers floating risk queries from it and exports it (NetCDF, GeoJSON contours).
//
// Contract:
// - `grid` holds the cell centres (a coarse regular lon/lat grid); `starts_unix_s` the drift start
//   times, strictly increasing; `horizons_s` the horizons, strictly increasing and > 0.
// - Per start s, horizon h and cell q: probability[(s * H + h) * N + q] in [0, 1], the fraction of
//   `members` perturbed drifts from the cell centre that strand within horizons_s[h]; it is NaN
//   on obstacle cells (`obstacle[q]` = 1: the centre is an obstacle of the field). Per start s and
//   cell q (index s * N + q): the time-to-strand quantiles p10/p50/p90 over the members (+inf when
//   fewer than that fraction strand within the longest horizon), the unperturbed forecast drift's
//   time to strand (+inf when it does not within the longest horizon) and the fraction of members
//   that left the field's domain (they count as not stranded). All in seconds; NaN on obstacles.
// - Lookup(lon, lat, t, horizon) answers for a water point inside the grid, t within
//   [first start, last start] and horizon within [first, last horizon]: the probability is
//   bilinear in space over the water corners of the point's cell (weights renormalised; a cell
//   with no water corner has no answer), linear in start time and linear in horizon. The quantiles
//   come from the nearest water corner at the nearest start. NotFound explains which bound
//   failed, so a caller can fall back to an ensemble.
#ifndef HITCHHIKE_SERVER_PLANNING_RISK_RISK_MAP_H_
#define HITCHHIKE_SERVER_PLANNING_RISK_RISK_MAP_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/planning/geo/lonlat_grid.h"

namespace hh {

struct RiskMap {
  LonLatGrid grid;
  std::vector<double> starts_unix_s;
  std::vector<double> horizons_s;
  std::vector<float> probability;           // (start, horizon, cell)
  std::vector<float> time_to_strand_p10_s;  // (start, cell)
  std::vector<float> time_to_strand_p50_s;
  std::vector<float> time_to_strand_p90_s;
  std::vector<float> forecast_time_to_strand_s;
  std::vector<float> left_domain_fraction;
  std::vector<uint8_t> obstacle;  // per cell
  int members = 0;
  double error_rmse_mps = 0;
  std::string error_model;         // as StrandingRisk.error_model says it
  std::string forecast_id;         // the forecast the drifts ran on
  double forecast_end_unix_s = 0;  // past it the last forecast slice is held
  double dt_s = 0;                 // the drifts' RK4 step

  size_t ProbabilityIndex(int s, int h, size_t q) const {
    return (static_cast<size_t>(s) * horizons_s.size() + h) * grid.size() + q;
  }
  size_t CellIndex(int s, size_t q) const { return static_cast<size_t>(s) * grid.size() + q; }
  // Sizes and orders as the contract states; InvalidArgument naming the first mismatch.
  absl::Status Validate() const;
};

struct RiskMapAnswer {
  double probability = 0;
  double cell_lon_deg = 0, cell_lat_deg = 0;  // the nearest water corner the quantiles are from
  double start_unix_s = 0;                    // the nearest start they are from
  double time_to_strand_p10_s = 0, time_to_strand_p50_s = 0, time_to_strand_p90_s = 0;  // or inf
  double left_domain_fraction = 0;
};

absl::StatusOr<RiskMapAnswer> LookupRisk(const RiskMap& map, double lon_deg, double lat_deg,
                                         double t_unix_s, double horizon_s);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_RISK_RISK_MAP_H_
