# Simulation: the vessel kinematics, the closed-loop simulator and its heading controllers, and
# forecast-error ensembles (this folder); the synthetic ocean (synth/); the navigation
# evaluation (eval/).
file(GLOB HH_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(hh_sim ${HH_SIM_SOURCES})
target_link_libraries(hh_sim PUBLIC hh_planning hh_synth)

add_subdirectory(synth)
add_subdirectory(eval)
