add_executable(hj_bench hj_bench.cc)
target_link_libraries(hj_bench PRIVATE hh_planning hh_bathy benchmark::benchmark)

if(TARGET hh_storage AND TARGET hh_ingest)
  add_executable(storage_bench storage_bench.cc)
  target_link_libraries(storage_bench PRIVATE hh_planning hh_ingest hh_storage benchmark::benchmark)
  target_compile_definitions(storage_bench PRIVATE
    HH_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
endif()

# Ingest speed, curvilinear against regular (issue 12; docs/performance.md).
if(TARGET hh_ingest)
  add_executable(ingest_bench ingest_bench.cc)
  target_link_libraries(ingest_bench PRIVATE hh_ingest)
endif()

# Metrics registry hot path (issue 4 §2: /metrics must cost nothing per request).
add_executable(metrics_bench metrics_bench.cc)
target_link_libraries(metrics_bench PRIVATE hh_metrics benchmark::benchmark_main)

# Closed-loop gRPC load generator for the planning server (issue 4; scripts/bench_server.sh).
add_executable(load_gen load_gen.cc)
target_include_directories(load_gen PRIVATE ${CLI11_INCLUDE})
target_link_libraries(load_gen PRIVATE hh_api gRPC::grpc++ absl::time absl::strings)

# Lagrangian-consistency sweep of a value file (issue 10 §4): follow the heading from sampled
# reachable nodes and print arrival / TTR.
if(TARGET hh_ingest AND TARGET hh_eval)
  add_executable(ttr_follow ttr_follow.cc)
  target_link_libraries(ttr_follow PRIVATE hh_planning hh_netcdf_io hh_ingest hh_sim hh_eval)
  # Prototype semi-Lagrangian solve (docs/numerics.md, "TTR across jumps"): a measurement tool.
  add_executable(sl_proto sl_proto.cc)
  target_link_libraries(sl_proto PRIVATE hh_planning hh_netcdf_io hh_ingest)
endif()

# Fleet publish cost of one SBD vessel fix with 10 / 100 / 1000 vessels and 100 missions.
if(TARGET hh_serving)
  add_executable(serving_bench serving_bench.cc)
  target_link_libraries(serving_bench PRIVATE hh_serving benchmark::benchmark)
endif()

# Stranding-risk latency: 64 members x 72 h on a GoM-size grid, closed loop and floating.
add_executable(risk_bench risk_bench.cc)
target_link_libraries(risk_bench PRIVATE hh_planning hh_sim benchmark::benchmark)

# Growth value functions (issue 15 §3): the coarse 60 x 40 deg / 1/6 deg / 90-day solve and the
# fine 10 deg / 1/12 deg / 5-day solve on 2 threads, and their memory (docs/performance.md).
if(TARGET hh_synth)
  add_executable(growth_bench growth_bench.cc)
  target_link_libraries(growth_bench PRIVATE hh_planning hh_synth benchmark::benchmark)
endif()
# One fleet coordination query (LISIC, reactive) at 30 / 300 / 1000 vessels, and its parts
# (issue 16 §3; docs/performance.md, "Fleet coordination").
add_executable(fleet_bench fleet_bench.cc)
target_link_libraries(fleet_bench PRIVATE hh_planning benchmark::benchmark)
