# hitchhiked: the planning server process (flags, services, loops: docs/architecture.md).
#
# The dashboard (client/web/) and the Leaflet it uses (Debian's libjs-leaflet, installed by
# scripts/setup.sh) are embedded in the binary: client/web/embed_assets.py turns the files into
# byte arrays (raw and gzipped) in a generated web_assets.cc (web_assets.h).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_path(HH_LEAFLET_DIR leaflet.min.js PATHS /usr/share/javascript/leaflet NO_DEFAULT_PATH)
if(NOT HH_LEAFLET_DIR)
  message(FATAL_ERROR "Leaflet not found in /usr/share/javascript/leaflet: install libjs-leaflet "
                      "(scripts/setup.sh), or set HH_LEAFLET_DIR")
endif()
set(HH_WEB_DIR ${PROJECT_SOURCE_DIR}/client/web)
file(GLOB HH_WEB_FILES CONFIGURE_DEPENDS ${HH_WEB_DIR}/*.html ${HH_WEB_DIR}/*.css
     ${HH_WEB_DIR}/js/*.js ${HH_WEB_DIR}/*.png)
set(HH_WEB_ARGS)
foreach(f ${HH_WEB_FILES})
  file(RELATIVE_PATH rel ${HH_WEB_DIR} ${f})
  list(APPEND HH_WEB_ARGS "/${rel}=${f}")
endforeach()
set(HH_LEAFLET_FILES ${HH_LEAFLET_DIR}/leaflet.min.js ${HH_LEAFLET_DIR}/leaflet.css)
file(GLOB HH_LEAFLET_IMAGES ${HH_LEAFLET_DIR}/images/*.png)
foreach(f ${HH_LEAFLET_FILES} ${HH_LEAFLET_IMAGES})
  file(RELATIVE_PATH rel ${HH_LEAFLET_DIR} ${f})
  list(APPEND HH_WEB_ARGS "/vendor/leaflet/${rel}=${f}")
endforeach()
set(HH_WEB_ASSETS_CC ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc)
add_custom_command(
  OUTPUT ${HH_WEB_ASSETS_CC}
  COMMAND ${Python3_EXECUTABLE} ${HH_WEB_DIR}/embed_assets.py ${HH_WEB_ASSETS_CC} ${HH_WEB_ARGS}
  DEPENDS ${HH_WEB_DIR}/embed_assets.py ${HH_WEB_FILES} ${HH_LEAFLET_FILES} ${HH_LEAFLET_IMAGES}
  COMMENT "embedding the dashboard (client/web/) and Leaflet")
add_library(hh_web_assets STATIC ${HH_WEB_ASSETS_CC})
target_include_directories(hh_web_assets PUBLIC ${PROJECT_SOURCE_DIR})

add_library(hh_daemon log.cc grpc_services.cc dashboard.cc server.cc)
target_link_libraries(hh_daemon PUBLIC hh_serving hh_rest hh_web_assets gRPC::grpc++
                      gRPC::grpc++_reflection)
add_executable(hitchhiked main.cc)
target_include_directories(hitchhiked PRIVATE ${CLI11_INCLUDE})
set_target_properties(hitchhiked PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(hitchhiked PRIVATE hh_daemon)
