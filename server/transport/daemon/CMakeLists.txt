# hitchhiked: the planning server process (flags, services, loops: docs/architecture.md).
add_library(hh_daemon log.cc grpc_services.cc server.cc)
target_link_libraries(hh_daemon PUBLIC hh_serving hh_rest gRPC::grpc++ gRPC::grpc++_reflection)
add_executable(hitchhiked main.cc)
target_include_directories(hitchhiked PRIVATE ${CLI11_INCLUDE})
set_target_properties(hitchhiked PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(hitchhiked PRIVATE hh_daemon)
