# Planning (the bottom stage): lon/lat grids and the sphere, flow fields and planning grids, the
# HJ solvers, value functions and headings, the seaweed growth model (growth/). No I/O beyond the standard library.
add_library(hh_planning
  common/thread_pool.cc
  common/time_util.cc
  geo/lonlat_grid.cc
  geo/sphere.cc
  geo/geojson.cc
  geo/polygon.cc
  flow/flow_field.cc
  flow/analytic.cc
  flow/planning_grid.cc
  flow/scalar_field.cc
  flow/time_mean.cc
  growth/solar.cc
  growth/ngr.cc
  growth/climatology.cc
  growth/growth_field.cc
  hj/schemes.cc
  hj/reach_problem.cc
  hj/local_reach.cc
  hj/solver.cc
  hj/solver_presets.cc
  hj/mission_solve.cc
  hj/avoid.cc
  hj/forward_reach.cc
  hj/value_function.cc
  hj/heading.cc
  hj/growth_solve.cc
  risk/risk_map.cc
  fleet/fleet_input.cc
  fleet/graph_metrics.cc
  fleet/flocking.cc
  fleet/reactive.cc
)
target_include_directories(hh_planning PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_planning PUBLIC absl::function_ref absl::status absl::statusor
                      absl::strings absl::str_format absl::time Threads::Threads)
# fleet/graph_metrics: the Laplacian's eigenvalues (headers do not expose Eigen).
target_link_libraries(hh_planning PRIVATE Eigen3::Eigen)
# GCC 12 with -march=native reports a spurious maybe-uninitialized inside its own AVX-512
# intrinsics (avx512fintrin.h) as inlined into Eigen's solver; not ours and not real.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(fleet/graph_metrics.cc PROPERTIES COMPILE_OPTIONS
                              -Wno-maybe-uninitialized)
endif()

# The one JSON print set-up for protos (common/proto_json.h), apart so that hh_planning needs no
# protobuf: hh_rest, hh_eval and the CLI link it.
add_library(hh_proto_json common/proto_json.cc)
target_include_directories(hh_proto_json PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_proto_json PUBLIC absl::status protobuf::libprotobuf)
