# REST/JSON front end (issue 4): google.api.http transcoding (router, with path_template and
# field_binding), AIP-193 error bodies on the convention of server/serving/errors.h
# (error_response) and an httplib server around the router (http_server).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(hh_rest router.cc path_template.cc field_binding.cc json_strict.cc error_response.cc
                    http_server.cc)
# PkgConfig::HTTPLIB carries the CPPHTTPLIB_*_SUPPORT defines the Debian library was built with;
# httplib.h's class layouts depend on them, so every includer must see the same ones.
target_link_libraries(hh_rest PUBLIC hh_planning hh_proto_json hh_errors hh_api hh_googleapis
                      protobuf::libprotobuf absl::cord PkgConfig::HTTPLIB)
