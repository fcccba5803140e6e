cmake_minimum_required(VERSION 3.25)
project(hitchhike LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(HH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HH_BENCH "Build the benchmarks in bench/" ON)
# The solver's inner loops rely on auto-vectorisation: no errno from sqrt, no FP traps (so that
# branches become selects), and fused multiply-adds. None of these changes results between runs
# or thread counts on one machine.
add_compile_options(-Wall -Wextra -Werror -fno-math-errno -fno-trapping-math -ffp-contract=fast)

# lld (Debian's `lld`, installed by scripts/setup.sh) links a test binary about 4x faster than
# GNU ld, and there are about a hundred of them per tree; GNU ld remains the fallback.
include(CheckLinkerFlag)
check_linker_flag(CXX "-fuse-ld=lld" HH_HAVE_LLD)
if(HH_HAVE_LLD)
  add_link_options(-fuse-ld=lld)
endif()

# Target ISA. "native" (the default) tunes for the build machine, which is where the README
# commands run the server; use e.g. -DHH_ARCH=x86-64-v3 for binaries that move between machines
# (docker/ does), or -DHH_ARCH= for the compiler's baseline.
set(HH_ARCH "native" CACHE STRING "-march value (empty for the compiler default)")
if(HH_ARCH)
  add_compile_options(-march=${HH_ARCH})
endif()
if(HH_SANITIZE)
  # GCC 12 reports spurious maybe-uninitialized warnings inside libstdc++ (std::regex,
  # std::function) when sanitizers are on; they are not ours and not real.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_compile_definitions(HH_SANITIZED=1)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  add_link_options(-fsanitize=address,undefined)
endif()

# All Debian 12 packages from the start (see scripts/setup.sh).
find_package(Threads REQUIRED)
find_package(absl REQUIRED CONFIG)
find_package(Eigen3 REQUIRED CONFIG)
find_package(Protobuf REQUIRED)
find_package(gRPC REQUIRED CONFIG)
find_package(GTest REQUIRED CONFIG)
find_package(benchmark REQUIRED CONFIG)
find_library(NETCDF_CXX_LIB netcdf_c++4 REQUIRED)
find_library(NETCDF_C_LIB netcdf REQUIRED)
find_path(NETCDF_CXX_INCLUDE ncFile.h REQUIRED)
find_path(CLI11_INCLUDE CLI/CLI.hpp REQUIRED)
add_library(hh_netcdf INTERFACE)
target_link_libraries(hh_netcdf INTERFACE ${NETCDF_CXX_LIB} ${NETCDF_C_LIB})
target_include_directories(hh_netcdf SYSTEM INTERFACE ${NETCDF_CXX_INCLUDE})
# The HDF5 under NetCDF-4 prints its error stack (HDF5-DIAG) to stderr on every thread unless told
# not to; netcdf_util silences it per thread when the library is linkable (Debian: libhdf5-dev).
find_path(HDF5_C_INCLUDE hdf5.h PATH_SUFFIXES hdf5/serial)
find_library(HDF5_C_LIB NAMES hdf5_serial hdf5)
if(HDF5_C_INCLUDE AND HDF5_C_LIB)
  target_link_libraries(hh_netcdf INTERFACE ${HDF5_C_LIB})
  target_include_directories(hh_netcdf SYSTEM INTERFACE ${HDF5_C_INCLUDE})
  target_compile_definitions(hh_netcdf INTERFACE HH_HAVE_HDF5=1)
endif()

enable_testing()
add_subdirectory(proto)
add_subdirectory(client)
add_subdirectory(server)
if(EXISTS ${PROJECT_SOURCE_DIR}/storage/CMakeLists.txt)
  add_subdirectory(storage)  # hh_storage: catalog and blobs (issue 3)
endif()
add_subdirectory(tests)
if(HH_BENCH)
  add_subdirectory(bench)
endif()
