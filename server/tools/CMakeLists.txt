# The `hitchhike` CLI: offline tools that run the stages in-process (local/: plan, query, ingest,
# synth, eval, admin, what-if on a data directory, demo) and the client commands that talk gRPC to
# a running hitchhiked (remote/). main.cc wires both; cli_errors.h is their shared error output.
file(GLOB HH_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/local/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/remote/*.cc)
add_executable(hitchhike main.cc ${HH_CLI_SOURCES})
set_target_properties(hitchhike PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_include_directories(hitchhike PRIVATE ${CLI11_INCLUDE})
target_link_libraries(hitchhike PRIVATE hh_planning hh_proto_json hh_netcdf_io hh_ingest hh_bathy
                      hh_storage hh_sim hh_synth hh_client hh_auth hh_eval hh_serving)
# Its 19 files each parse CLI11, gRPC's client, the API protos and Abseil again (13-19 s of CPU
# apiece): one precompiled header for the target.
target_precompile_headers(hitchhike PRIVATE
  <algorithm> <cmath> <cstdio> <filesystem> <fstream> <functional> <map> <memory> <sstream>
  <string> <vector> <CLI/CLI.hpp> <absl/status/statusor.h> <absl/strings/str_cat.h>
  <absl/strings/str_format.h> <absl/strings/str_split.h> <absl/time/time.h>
  <google/protobuf/util/json_util.h> <grpcpp/grpcpp.h> <hitchhike/v1/mission.pb.h>
  <hitchhike/v1/planning.pb.h> <hitchhike/v1/forecast.pb.h>)
