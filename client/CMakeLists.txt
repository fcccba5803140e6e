# hh_client: the C++ gRPC client of hitchhiked, used by the `hitchhike` client
# subcommands (server/tools/remote/client_commands.cc) and by tests.
add_library(hh_client client.cc)
target_include_directories(hh_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_client PUBLIC hh_api gRPC::grpc++ hh_planning absl::status absl::statusor
                      absl::strings absl::str_format absl::time absl::cord)
add_subdirectory(web)  # the dashboard: its JavaScript unit tests (client/web/CMakeLists.txt)
