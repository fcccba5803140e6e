// CF NetCDF currents writer, behind `hitchhike synth flow` and the demo. Reading currents is the
// job of server/ingest (ReadForecast / ReadCurrents), which handles every provider family.
//
// Writer contract: dimensions time (unlimited), lat, lon; time as double "seconds since
// 1970-01-01 00:00:00"; lat/lon as double with CF attributes (rows south to north); u, v as float
// (time, lat, lon) in m s-1 with standard_name eastward/northward_sea_water_velocity and
// _FillValue NaN on land; global Conventions "CF-1.8", land_encoding "fill" (the readers then
// take exact zeros as calm water, not land) plus the given attributes. The file is
// written to PATH.tmp and renamed, so a failed write never leaves a half file.
#ifndef HITCHHIKE_SERVER_INGEST_NETCDF_NETCDF_CURRENTS_H_
#define HITCHHIKE_SERVER_INGEST_NETCDF_NETCDF_CURRENTS_H_

#include <map>
#include <string>

#include "absl/status/status.h"
#include "server/planning/flow/flow_field.h"

namespace hh {

absl::Status WriteCfCurrents(const FlowField& flow, const std::string& path,
                             const std::map<std::string, std::string>& global_attrs = {});

}  // namespace hh

#endif  // HITCHHIKE_SERVER_INGEST_NETCDF_NETCDF_CURRENTS_H_
