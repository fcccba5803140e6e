# Ingest: NetCDF I/O (netcdf/: currents in, value functions in and out), bathymetry and obstacles
# (bathy/), the forecast readers for HYCOM/RTOFS, Copernicus Marine and generic CF files (this
# folder), the biogeochemistry reader for the growth model (bgc_reader.h), and the inbox workflow that reads and catalogues dropped files (inbox.h).
add_subdirectory(netcdf)
add_subdirectory(bathy)

add_library(hh_ingest
  errors.cc
  file_check.cc
  nc_decode.cc
  grid_reader.cc
  reader.cc
  reader_options.cc
  regrid.cc
  hycom_reader.cc
  cmems_reader.cc
  cf_reader.cc
  curvilinear.cc
  cgrid.cc
  land_mask.cc
  mapped_grid.cc
  projection.cc
  nc_dims.cc
  inbox.cc
  limits.cc
  bgc_reader.cc
)
target_link_libraries(hh_ingest PUBLIC hh_planning hh_netcdf_io hh_storage hh_netcdf)
