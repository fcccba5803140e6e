// CF NetCDF currents: the minimal reader behind `hitchhike plan --currents`, and the writer
// behind `hitchhike synth flow`.
//
// Reader contract:
// - Dimensions (time, lat, lon); one extra dimension (depth or any other) of any non-zero length
//   is accepted, and only its level 0 is read.
// - Coordinates: `time` with units "seconds|minutes|hours|days since <date>", `lat`/`latitude`,
//   `lon`/`longitude`. Both axes must be regularly spaced (checked to 1e-4 of a cell, plus float32
//   rounding for float coordinates). A descending axis (e.g. latitude north-to-south) is reversed
//   on read. Longitudes that cross the dateline (..., 179, -179, ...) are unwrapped into one
//   continuous range (e.g. 179, 181).
// - Velocities: `u`/`v`, else the variables whose standard_name is eastward_sea_water_velocity /
//   northward_sea_water_velocity, else the names in options. Units must be m s-1 (or m/s);
//   scale_factor/add_offset are applied; _FillValue, missing_value and NaN become land.
// - Several files are concatenated along time; they must share the grid and have disjoint,
//   increasing times.
// - Every failure is an absl::Status with a one-line message naming the file and the problem.
//
// Writer contract: writes the same layout (time as double "seconds since 1970-01-01 00:00:00",
// lat/lon as double with CF attributes, u/v as float with _FillValue NaN on land), CF-1.8.
#ifndef HITCHHIKE_SERVER_IO_NETCDF_CURRENTS_H_
#define HITCHHIKE_SERVER_IO_NETCDF_CURRENTS_H_

#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/flow/flow_field.h"

namespace hh {

struct CurrentsReadOptions {
  std::string u_var;  // optional explicit names
  std::string v_var;
};

absl::StatusOr<FlowField> ReadCfCurrents(const std::vector<std::string>& paths,
                                         const CurrentsReadOptions& options = {});

absl::Status WriteCfCurrents(const FlowField& flow, const std::string& path,
                             const std::map<std::string, std::string>& global_attrs = {});

}  // namespace hh

#endif  // HITCHHIKE_SERVER_IO_NETCDF_CURRENTS_H_
