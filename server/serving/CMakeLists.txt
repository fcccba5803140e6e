# hh_serving: the planning server's state, scheduler and transport-neutral API (issue 4).
add_library(hh_serving
  names.cc
  registry.cc
  scheduler.cc
  backend.cc
  isochrones.cc
  api.cc
  pipeline.cc
  whatif.cc
)
target_link_libraries(hh_serving PUBLIC hh_core hh_io hh_ingest hh_bathy hh_storage hh_api
                      hh_wire hh_auth hh_metrics hh_rest)
