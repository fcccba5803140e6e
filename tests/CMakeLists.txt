include(GoogleTest)

find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_library(hh_test_httplib INTERFACE)
target_link_libraries(hh_test_httplib INTERFACE PkgConfig::HTTPLIB)

# Test-only protos (hh_test_protos), e.g. for the REST transcoder.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/proto/CMakeLists.txt)
  add_subdirectory(proto)
endif()

set(HH_TEST_TMPDIR ${CMAKE_CURRENT_BINARY_DIR}/tmp)
file(MAKE_DIRECTORY ${HH_TEST_TMPDIR})

# Each test links the targets of the folders it (and the tests/*.h helpers it uses) includes,
# no more: a test of the planning stage does not link serving. The map follows the stages of
# server/CMakeLists.txt, most specific folder first.
set(HH_INCLUDE_TARGETS
  "server/planning/common/proto_json" hh_proto_json
  "server/planning/" hh_planning
  "storage/" hh_storage
  "server/ingest/netcdf/" hh_netcdf_io
  "server/ingest/bathy/" hh_bathy
  "server/ingest/" hh_ingest
  "server/sim/synth/" hh_synth
  "server/sim/eval/" hh_eval
  "server/sim/" hh_sim
  "server/serving/errors" hh_errors
  "server/serving/wire/" hh_wire
  "server/serving/metrics/" hh_metrics
  "server/serving/auth/" hh_auth
  "server/serving/" hh_serving
  "server/transport/rest/" hh_rest
  "server/transport/daemon/" hh_daemon
  "client/" hh_client
  "hitchhike/eval/" hh_eval_proto
  "hitchhike/" hh_api
  "hhtest/" hh_test_protos
  # cpp-httplib: only the tests' HTTP client since the server moved to Boost.Beast (issue 13);
  # the Debian build's CPPHTTPLIB_*_SUPPORT defines and library come with hh_test_httplib.
  "httplib.h" hh_test_httplib)

function(hh_included_targets out src)
  file(STRINGS ${src} lines REGEX "^#include [\"<]")
  set(headers)
  foreach(line ${lines})
    string(REGEX REPLACE "^#include [\"<]([^\">]+)[\">].*" "\\1" inc "${line}")
    list(APPEND headers ${inc})
    string(REGEX REPLACE "^tests/" "" helper "${inc}")
    if(helper MATCHES "\\.h$" AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${helper})
      file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/${helper} hlines REGEX "^#include [\"<]")
      foreach(hline ${hlines})
        string(REGEX REPLACE "^#include [\"<]([^\">]+)[\">].*" "\\1" hinc "${hline}")
        list(APPEND headers ${hinc})
      endforeach()
    endif()
  endforeach()
  set(targets)
  foreach(inc ${headers})
    set(map ${HH_INCLUDE_TARGETS})
    while(map)
      list(POP_FRONT map prefix target)
      string(FIND "${inc}" "${prefix}" at)
      if(at EQUAL 0)
        if(TARGET ${target})
          list(APPEND targets ${target})
        endif()
        break()
      endif()
    endwhile()
  endforeach()
  list(REMOVE_DUPLICATES targets)
  set(${out} ${targets} PARENT_SCOPE)
endfunction()

# One precompiled header for every test: gtest/gmock, the standard library, Abseil, the API's
# protos, gRPC and the httplib client, which every test TU otherwise parses again (about half of an
# e2e test's compile time). The PCH's compiler flags and macros must equal each test's exactly
# (clang refuses any difference; GCC's -Winvalid-pch with -Werror does too), so every test gets the
# union of the macros and include folders its libraries would bring, whether it links them or not.
set(HH_TEST_DEFINES
  HH_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  HH_BINARY_DIR="${PROJECT_BINARY_DIR}"
  GTEST_HAS_PTHREAD=1 BOOST_ALL_NO_LIB
  CPPHTTPLIB_OPENSSL_SUPPORT CPPHTTPLIB_ZLIB_SUPPORT CPPHTTPLIB_BROTLI_SUPPORT)
if(HDF5_C_INCLUDE AND HDF5_C_LIB)
  list(APPEND HH_TEST_DEFINES HH_HAVE_HDF5=1)
endif()
function(hh_test_flags name)
  target_compile_definitions(${name} PRIVATE ${HH_TEST_DEFINES})
  # The PCH needs the generated API headers' folder and -pthread's _REENTRANT in every test.
  target_include_directories(${name} SYSTEM PRIVATE ${PROJECT_BINARY_DIR}/proto_gen)
  target_compile_options(${name} PRIVATE -pthread)
  # The test bodies themselves need no -O3: the work they time or repeat runs in the libraries,
  # which keep the build type's flags. -O1 compiles gtest's macro-heavy bodies about 35% faster.
  if(CMAKE_BUILD_TYPE STREQUAL "Release")
    target_compile_options(${name} PRIVATE -O1)
  endif()
endfunction()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/test_pch_anchor.cc "")
add_library(hh_test_pch OBJECT ${CMAKE_CURRENT_BINARY_DIR}/test_pch_anchor.cc)
target_link_libraries(hh_test_pch PRIVATE hh_api gRPC::grpc++ hh_test_httplib GTest::gtest
                      GTest::gmock absl::status absl::statusor absl::strings absl::time)
hh_test_flags(hh_test_pch)
target_precompile_headers(hh_test_pch PRIVATE
  <algorithm> <atomic> <chrono> <cmath> <filesystem> <fstream> <functional> <map> <memory>
  <optional> <set> <sstream> <string> <thread> <utility> <vector>
  <gtest/gtest.h> <gmock/gmock.h>
  <absl/status/statusor.h> <absl/strings/str_cat.h> <absl/strings/str_format.h>
  <absl/time/time.h>
  <hitchhike/v1/mission.pb.h> <hitchhike/v1/planning.pb.h> <google/protobuf/util/json_util.h>
  <grpcpp/grpcpp.h> <httplib.h>)

function(hh_test name)
  add_executable(${name} ${ARGN})
  hh_included_targets(libs ${ARGN})
  target_link_libraries(${name} PRIVATE hh_planning ${libs} GTest::gtest_main GTest::gmock)
  hh_test_flags(${name})
  target_precompile_headers(${name} REUSE_FROM hh_test_pch)
  # Scratch files go under this build tree, not a shared /tmp: two test runs at once (a CI clone
  # and a developer tree, or the Release and ASan builds) must never see each other's files.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "TEST_TMPDIR=${HH_TEST_TMPDIR}")
endfunction()

file(GLOB HH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src ${HH_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  hh_test(${name} ${src})
endforeach()

# The CF layout must open in xarray without warnings (Debian's python3-xarray, see setup.sh).
add_test(NAME CfFilesOpenInXarray
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cf_xarray_check.py
                 $<TARGET_FILE:hitchhike> ${CMAKE_CURRENT_BINARY_DIR}/xarray_check)

# The operator dashboard (client/web/, issue 17) in headless Chromium against a real hitchhiked
# (Debian's chromium, chromium-driver, python3-selenium; see setup.sh). Screenshots of every view
# go to build/artifacts/dashboard/. Skipped (77) in a sanitizer tree: its solves and Chromium's
# start take minutes there, and the page's logic is the same.
set(HH_DASHBOARD_SKIP "")
if(HH_SANITIZE)
  set(HH_DASHBOARD_SKIP "--skip=sanitizer tree: the browser test runs in the Release tree")
endif()
add_test(NAME DashboardInBrowser
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_browser_test.py
                 --hitchhiked $<TARGET_FILE:hitchhiked> --hitchhike $<TARGET_FILE:hitchhike>
                 --artifacts ${PROJECT_BINARY_DIR}/artifacts/dashboard
                 --bathymetry ${PROJECT_SOURCE_DIR}/../shared/data/bathymetry/etopo5_gulf-of-mexico.nc
                 ${HH_DASHBOARD_SKIP})
set_tests_properties(DashboardInBrowser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 240
                     ENVIRONMENT "TMPDIR=${HH_TEST_TMPDIR}")

# libFuzzer targets (issue 4 §8): built only with clang and -DHH_FUZZ=ON (see .ci/run).
if(HH_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
