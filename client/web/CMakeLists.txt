# The dashboard's own logic (js/format.js, js/api.js) under Node's built-in test runner (Node 18,
# Debian 12's nodejs, or newer). The page itself is embedded into hitchhiked by
# server/transport/daemon/CMakeLists.txt and tested in a browser by tests/dashboard_browser_test.py.
find_program(HH_NODE node)
if(HH_NODE)
  file(GLOB HH_WEB_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*.test.js)
  add_test(NAME DashboardJsUnit COMMAND ${HH_NODE} --test ${HH_WEB_TESTS}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
else()
  message(WARNING "node not found: the dashboard's JavaScript unit tests are not registered "
                  "(scripts/setup.sh installs nodejs)")
endif()
