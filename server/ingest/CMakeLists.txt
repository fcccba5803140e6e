# Forecast ingest (issue 3 §1): readers for HYCOM/RTOFS, Copernicus Marine and generic CF files.
add_library(hh_ingest
  errors.cc
  file_check.cc
  nc_decode.cc
  grid_reader.cc
  reader.cc
  regrid.cc
  hycom_reader.cc
  cmems_reader.cc
  cf_reader.cc
  curvilinear.cc
  nc_dims.cc
)
target_link_libraries(hh_ingest PUBLIC hh_core hh_io hh_netcdf)
