# hh_bathy, bathymetry and obstacles: bathymetry readers, conservative coarsening onto a
# planning grid, depth-threshold obstacle masks and distance-to-obstacle on the sphere.
add_library(hh_bathy
  bathymetry.cc
  coarsen.cc
  distance.cc
  data_dir_obstacles.cc
)
target_link_libraries(hh_bathy PUBLIC hh_planning hh_netcdf_io hh_storage hh_netcdf)
