// Regional stranding-risk maps (planning/risk/risk_map.h) as CF NetCDF, for ExportRiskMap and
// `hitchhike risk-map`.
//
// Layout (CF-1.8; opens in xarray without warnings):
//   dimensions  time (the drift start times), horizon, lat, lon
//   time(time)  double, "seconds since 1970-01-01 00:00:00"; lat, lon as in every file we write
//   horizon(horizon)  double, units "h" (hours; not "hours", which xarray decodes as a
//                     timedelta), long_name "stranding horizon"
//   stranding_probability(time, horizon, lat, lon)  float, units "1", valid_range [0, 1]: the
//                     fraction of members floating from the cell that strand within the horizon;
//                     _FillValue NaN on obstacle cells
//   time_to_strand_p10_s, time_to_strand_p50_s, time_to_strand_p90_s(time, lat, lon)  float, "s":
//                     quantiles over the members; NaN on obstacles and where fewer than that
//                     fraction strand within the longest horizon
//   forecast_time_to_strand_s(time, lat, lon)  float, "s": the unperturbed drift; NaN as above
//   left_domain_fraction(time, lat, lon)  float, "1"
//   obstacle(lat, lon)  byte, flag_values 0 1, flag_meanings "water obstacle"
// Global attributes: Conventions, title, members, error_model, error_rmse_mps, forecast_id,
// forecast_end_time (RFC 3339; past it the drifts hold the last forecast slice), drift_dt_s,
// creation_time, history, plus `extra` text attributes (e.g. the mission).
#ifndef HITCHHIKE_SERVER_INGEST_NETCDF_NETCDF_RISK_MAP_H_
#define HITCHHIKE_SERVER_INGEST_NETCDF_NETCDF_RISK_MAP_H_

#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "server/planning/risk/risk_map.h"

namespace hh {

absl::Status WriteRiskMapNetcdf(const RiskMap& map, const std::string& path, double created_unix_s,
                                const std::vector<std::pair<std::string, std::string>>& extra = {});

}  // namespace hh

#endif  // HITCHHIKE_SERVER_INGEST_NETCDF_NETCDF_RISK_MAP_H_
