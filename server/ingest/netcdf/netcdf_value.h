// Value-function NetCDF files (the output of `hitchhike plan`, the input of `hitchhike query`).
//
// Layout (CF-1.8; opens in xarray and Panoply without warnings):
//   dimensions  time (unlimited), lat, lon
//   time(time)  double, "seconds since 1970-01-01 00:00:00", calendar "standard", axis T
//   lat(lat), lon(lon)  double, degrees_north / degrees_east, standard_name latitude/longitude
//   value(time, lat, lon)  float, J; units "s" for kind "reach", and "s" for every other kind
//                          too (the writer always writes "s"); _FillValue NaN on obstacles
//   ttr_s(time, lat, lon)  float, units "s", time-to-reach; _FillValue NaN where unreachable or
//                          an obstacle
//   obstacle(lat, lon)     byte, flag_values 0 1, flag_meanings "water obstacle"
// Global attributes: Conventions, title, kind, objective, target_lon_deg, target_lat_deg,
// target_radius_m, u_max_mps, scheme, time_scheme, cfl, horizon_s, start_time, end_time
// (RFC 3339), forecast_id, discount_tau_s, creation_time (RFC 3339), history, grid_metric
// ("sphere"|"planar"; read as "sphere" unless it is "planar").
// Reading restores an equal ValueFunction (obstacles back to +infinity).
#ifndef HITCHHIKE_SERVER_INGEST_NETCDF_NETCDF_VALUE_H_
#define HITCHHIKE_SERVER_INGEST_NETCDF_NETCDF_VALUE_H_

#include <string>

#include "absl/status/statusor.h"
#include "server/planning/hj/value_function.h"

namespace hh {

absl::Status WriteValueNetcdf(const ValueFunction& vf, const std::string& path);
absl::StatusOr<ValueFunction> ReadValueNetcdf(const std::string& path);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_INGEST_NETCDF_NETCDF_VALUE_H_
