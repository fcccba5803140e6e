# The closed-loop simulator and its controllers (issue 5): every sim/*.cc.
file(GLOB HH_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cc)

# Planning core library: everything the CLI, the server and the tests link against.
add_library(hh_core
  common/thread_pool.cc
  common/time_util.cc
  geo/lonlat_grid.cc
  geo/sphere.cc
  geo/geojson.cc
  flow/flow_field.cc
  flow/analytic.cc
  flow/planning_grid.cc
  hj/schemes.cc
  hj/reach_problem.cc
  hj/local_reach.cc
  hj/solver.cc
  hj/mission_solve.cc
  hj/forward_reach.cc
  hj/value_function.cc
  hj/heading.cc
  ${HH_SIM_SOURCES}
)
target_include_directories(hh_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_core PUBLIC absl::function_ref absl::status absl::statusor absl::strings
                      absl::str_format absl::time Threads::Threads)

# The one JSON print set-up for protos (common/proto_json.h), apart so that hh_core needs no
# protobuf: hh_rest, hh_eval and the CLI link it.
add_library(hh_proto_json common/proto_json.cc)
target_include_directories(hh_proto_json PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_proto_json PUBLIC absl::status protobuf::libprotobuf)

add_library(hh_io
  io/netcdf_currents.cc
  io/netcdf_util.cc
  io/netcdf_value.cc
)
target_link_libraries(hh_io PUBLIC hh_core hh_netcdf)

# Ingest (issue 3): forecast readers, bathymetry, the synthetic ocean. Each folder owns its
# CMakeLists.txt and library target (hh_ingest, hh_bathy, hh_synth). Serving (issue 4): hh_wire
# (SBD codecs), hh_metrics, hh_auth (keys, rate limits), hh_rest, hh_serving, hitchhiked.
foreach(dir ingest bathy synth wire metrics auth rest serving daemon eval)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# The `hitchhike` CLI: every cli/*.cc (one file per command family).
file(GLOB HH_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cc)
add_executable(hitchhike ${HH_CLI_SOURCES})
target_include_directories(hitchhike PRIVATE ${CLI11_INCLUDE})
target_link_libraries(hitchhike PRIVATE hh_core hh_proto_json hh_io hh_ingest hh_bathy hh_storage
                      hh_synth hh_client hh_auth hh_eval hh_serving)
