# hh_rest, the REST/JSON front end: google.api.http transcoding (router, with path_template
# and field_binding), AIP-193 error bodies on the convention of server/serving/errors.h
# (error_response), a strict JSON grammar check (json_strict) and an event-driven HTTP/1.1 server
# on Boost.Beast/Asio around the router (http_server, with http_request_reader, worker_pool,
# connection_limits and in_flight_budget). Beast and Asio are header-only: Boost::headers plus
# OpenSSL for HTTPS.
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)

add_library(hh_rest router.cc path_template.cc field_binding.cc json_strict.cc error_response.cc
                    http_request_reader.cc worker_pool.cc connection_limits.cc in_flight_budget.cc
                    gzip_body.cc http_server.cc)
target_link_libraries(hh_rest PUBLIC hh_planning hh_proto_json hh_errors hh_api hh_googleapis
                      protobuf::libprotobuf absl::cord absl::hash absl::str_format Boost::headers OpenSSL::SSL
                      OpenSSL::Crypto ZLIB::ZLIB Threads::Threads)
if(HH_SANITIZE)
  # Beast's composed operations, instantiated for plain and TLS streams, take clang's inliner
  # 150 s of CPU under ASan at -O1 (38 s at -O0), the longest compile in the CI by far. The
  # sanitizer tree checks memory and UB, not speed: this one file goes unoptimised there.
  set_source_files_properties(http_server.cc PROPERTIES COMPILE_OPTIONS -O0)
endif()
