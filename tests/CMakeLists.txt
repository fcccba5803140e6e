include(GoogleTest)

# Test-only protos (hh_test_protos), e.g. for the REST transcoder.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/proto/CMakeLists.txt)
  add_subdirectory(proto)
endif()

set(HH_TEST_TMPDIR ${CMAKE_CURRENT_BINARY_DIR}/tmp)
file(MAKE_DIRECTORY ${HH_TEST_TMPDIR})

function(hh_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE hh_core hh_io GTest::gtest_main GTest::gmock
    $<TARGET_NAME_IF_EXISTS:hh_ingest> $<TARGET_NAME_IF_EXISTS:hh_bathy>
    $<TARGET_NAME_IF_EXISTS:hh_synth> $<TARGET_NAME_IF_EXISTS:hh_storage>
    $<TARGET_NAME_IF_EXISTS:hh_wire> $<TARGET_NAME_IF_EXISTS:hh_metrics>
    $<TARGET_NAME_IF_EXISTS:hh_auth> $<TARGET_NAME_IF_EXISTS:hh_rest>
    $<TARGET_NAME_IF_EXISTS:hh_serving> $<TARGET_NAME_IF_EXISTS:hh_daemon>
    $<TARGET_NAME_IF_EXISTS:hh_client> $<TARGET_NAME_IF_EXISTS:hh_eval>
    $<TARGET_NAME_IF_EXISTS:hh_test_protos>)
  target_compile_definitions(${name} PRIVATE
    HH_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
    HH_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # The test bodies themselves need no -O3: the work they time or repeat runs in the libraries,
  # which keep the build type's flags. -O1 compiles gtest's macro-heavy bodies about 35% faster.
  if(CMAKE_BUILD_TYPE STREQUAL "Release")
    target_compile_options(${name} PRIVATE -O1)
  endif()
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

# libFuzzer targets (issue 4 §8): built only with clang and -DHH_FUZZ=ON (see .ci/run).
if(HH_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
