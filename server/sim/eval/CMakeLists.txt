# hh_eval: evaluating heading controllers over simulated missions — forecast and truth
# sources, mission generation, the evaluation runner and its reports, and their statistics.
file(GLOB HH_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(hh_eval ${HH_EVAL_SOURCES})
target_link_libraries(hh_eval PUBLIC hh_planning hh_proto_json hh_netcdf_io hh_ingest hh_storage hh_sim hh_synth
                      hh_bathy hh_eval_proto)
