# Serving: the planning server's state, scheduler and transport-neutral API (this folder), with
# the SBD codecs (wire/), metrics (metrics/) and API keys and rate limits (auth/). hh_errors is the
# error-details convention (errors.h) both the API and the transports use.
add_subdirectory(wire)
add_subdirectory(metrics)
add_subdirectory(auth)

add_library(hh_errors errors.cc)
target_link_libraries(hh_errors PUBLIC hh_planning hh_googleapis protobuf::libprotobuf absl::status)

add_library(hh_serving
  names.cc
  registry.cc
  sqlite_registry.cc
  scheduler.cc
  snapshot.cc
  fleet_store.cc
  operation_log.cc
  import_journal.cc
  obstacles.cc
  zones.cc
  solve_publisher.cc
  backend.cc
  isochrones.cc
  api.cc
  api_forecasts.cc
  api_fleet.cc
  api_zones.cc
  api_queries.cc
  api_whatif.cc
  api_risk.cc
  api_risk_map.cc
  contours.cc
  api_map.cc
  map_layers.cc
  pipeline.cc
  whatif.cc
)
target_link_libraries(hh_serving PUBLIC hh_planning hh_netcdf_io hh_ingest hh_bathy hh_storage
                      hh_sim hh_api hh_errors hh_wire hh_auth hh_metrics)
# 20 files that each parse the API protos, Abseil and the standard library again.
target_precompile_headers(hh_serving PRIVATE
  <algorithm> <cmath> <functional> <map> <memory> <mutex> <string> <vector>
  <absl/status/statusor.h> <absl/strings/str_cat.h> <absl/strings/str_format.h>
  <google/protobuf/util/json_util.h> <hitchhike/v1/mission.pb.h> <hitchhike/v1/planning.pb.h>
  <hitchhike/v1/forecast.pb.h> <hitchhike/v1/operations.pb.h>)
