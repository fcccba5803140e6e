# NetCDF I/O: CF currents files in (netcdf_currents), value-function files in and out
# (netcdf_value), regional risk maps out (netcdf_risk_map), and the shared netCDF-C++ helpers of
# the ingest stage (netcdf_util).
add_library(hh_netcdf_io
  netcdf_currents.cc
  netcdf_util.cc
  netcdf_value.cc
  netcdf_risk_map.cc
)
target_link_libraries(hh_netcdf_io PUBLIC hh_planning hh_netcdf)
