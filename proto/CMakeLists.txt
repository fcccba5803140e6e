# Protobuf/gRPC code generation.
#
# hh_googleapis: the google.api (http annotations), google.rpc (Status, ErrorInfo) protos that the
# public API imports. Debian 12 ships them as .proto files in golang-github-gogo-googleapis-dev
# (plain proto3 files; only their go_package differs from upstream); we generate C++ from there.
# hh_api: our public API, proto/hitchhike/v1/*.proto (messages and gRPC services).
# hh_proto_library(NAME ROOT DIR PROTOS a.proto ...): generates C++ (and gRPC stubs with GRPC)
# for PROTOS given relative to DIR, into the build tree, and makes a static library.
find_program(HH_GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
find_program(HH_PROTOC protoc REQUIRED)
find_path(HH_GOOGLEAPIS_DIR google/api/annotations.proto
          PATHS /usr/share/gocode/src/github.com/gogo/googleapis REQUIRED NO_DEFAULT_PATH)
set(HH_PROTO_OUT ${PROJECT_BINARY_DIR}/proto_gen)
file(MAKE_DIRECTORY ${HH_PROTO_OUT})

function(hh_proto_library name)
  cmake_parse_arguments(P "GRPC" "DIR" "PROTOS;DEPS" ${ARGN})
  set(srcs)
  foreach(proto ${P_PROTOS})
    string(REGEX REPLACE "\\.proto$" "" base ${proto})
    set(outs ${HH_PROTO_OUT}/${base}.pb.cc ${HH_PROTO_OUT}/${base}.pb.h)
    set(args --cpp_out=${HH_PROTO_OUT})
    if(P_GRPC)
      list(APPEND outs ${HH_PROTO_OUT}/${base}.grpc.pb.cc ${HH_PROTO_OUT}/${base}.grpc.pb.h)
      list(APPEND args --grpc_out=${HH_PROTO_OUT} --plugin=protoc-gen-grpc=${HH_GRPC_CPP_PLUGIN})
    endif()
    add_custom_command(
      OUTPUT ${outs}
      COMMAND ${HH_PROTOC} -I${P_DIR} -I${HH_GOOGLEAPIS_DIR}
              -I/usr/include ${args} ${P_DIR}/${proto}
      DEPENDS ${P_DIR}/${proto} ${HH_PROTOC}
      COMMENT "protoc ${proto}")
    list(FILTER outs INCLUDE REGEX "\\.cc$")
    list(APPEND srcs ${outs})
  endforeach()
  add_library(${name} STATIC ${srcs})
  # Generated code is not ours to warn about.
  target_compile_options(${name} PRIVATE -w)
  target_include_directories(${name} SYSTEM PUBLIC ${HH_PROTO_OUT})
  target_link_libraries(${name} PUBLIC protobuf::libprotobuf gRPC::grpc++ ${P_DEPS})
endfunction()

hh_proto_library(hh_googleapis DIR ${HH_GOOGLEAPIS_DIR}
  PROTOS google/api/http.proto google/api/annotations.proto google/rpc/code.proto
         google/rpc/status.proto google/rpc/error_details.proto)

file(GLOB HH_API_PROTOS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hitchhike/v1/*.proto)
if(HH_API_PROTOS)
  hh_proto_library(hh_api GRPC DIR ${CMAKE_CURRENT_SOURCE_DIR} PROTOS ${HH_API_PROTOS}
                   DEPS hh_googleapis)
endif()

# hh_eval_proto: the records `hitchhike eval navigation` writes (journal, results.json).
hh_proto_library(hh_eval_proto DIR ${CMAKE_CURRENT_SOURCE_DIR}
                 PROTOS hitchhike/eval/v1/navigation.proto hitchhike/eval/v1/fleet.proto)
