# Test-only protos: hhtest/rest_test.proto exercises the REST transcoder (server/transport/rest).
# HH_PROTO_OUT is a normal variable of proto/'s scope; hh_proto_library reads it from ours.
set(HH_PROTO_OUT ${PROJECT_BINARY_DIR}/proto_gen)
hh_proto_library(hh_test_protos GRPC DIR ${CMAKE_CURRENT_SOURCE_DIR} PROTOS hhtest/rest_test.proto
                 DEPS hh_googleapis hh_api)
