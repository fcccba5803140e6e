# libFuzzer targets (clang only, -DHH_FUZZ=ON; .ci/run builds them in its sanitizer tree). Run
# e.g. `build-asan/tests/fuzz/sbd_fuzz
# -max_total_time=30`.
#
# libFuzzer only sees coverage in code compiled with -fsanitize=fuzzer, so the code under test is
# compiled into the fuzz target itself (from its library's own source list) instead of linking the
# uninstrumented library; linking hh_wire would leave the fuzzer blind inside the decoders.
function(hh_fuzz_sources out lib)
  get_target_property(dir ${lib} SOURCE_DIR)
  get_target_property(srcs ${lib} SOURCES)
  list(TRANSFORM srcs PREPEND ${dir}/)
  set(${out} ${srcs} PARENT_SCOPE)
endfunction()

# SBD decoders (server/serving/wire/sbd.h): no crash/UB on any input; accepted input round-trips exactly.
hh_fuzz_sources(HH_WIRE_FUZZ_SOURCES hh_wire)
add_executable(sbd_fuzz sbd_fuzz.cc ${HH_WIRE_FUZZ_SOURCES})
target_compile_options(sbd_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(sbd_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(sbd_fuzz PRIVATE hh_planning)  # include dirs and absl, as hh_wire gets them

# REST transcoder (server/transport/rest/router.h): no crash/UB on any method/path/query/body;
# every error body parses back as hitchhike.v1.ErrorBody. The transcoder's sources of the rest
# folder (not the socket server), and errors.cc.
set(HH_REST_FUZZ_SOURCES ${PROJECT_SOURCE_DIR}/server/transport/rest/router.cc
                         ${PROJECT_SOURCE_DIR}/server/transport/rest/path_template.cc
                         ${PROJECT_SOURCE_DIR}/server/transport/rest/field_binding.cc
                         ${PROJECT_SOURCE_DIR}/server/transport/rest/json_strict.cc
                         ${PROJECT_SOURCE_DIR}/server/transport/rest/error_response.cc
                         ${PROJECT_SOURCE_DIR}/server/serving/errors.cc)
add_executable(rest_fuzz rest_fuzz.cc ${HH_REST_FUZZ_SOURCES})
target_compile_options(rest_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(rest_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(rest_fuzz PRIVATE hh_planning hh_proto_json hh_api hh_googleapis hh_test_protos)

# HTTP request reading (server/transport/rest/http_request_reader.h, issue 13): Boost.Beast's
# parser with our limits and checks on raw bytes, then the router on every complete request; no
# crash/UB, every refusal is 400/413/431 with an AIP-193 body.
find_package(Boost 1.74 REQUIRED)
add_executable(http_fuzz http_fuzz.cc ${HH_REST_FUZZ_SOURCES}
                         ${PROJECT_SOURCE_DIR}/server/transport/rest/http_request_reader.cc)
target_compile_options(http_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(http_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(http_fuzz PRIVATE hh_planning hh_proto_json hh_api hh_googleapis hh_test_protos
                      Boost::headers)
