# hh_synth, the synthetic ocean: a seeded truth + daily forecasts, provider-style writers, and
# forecast-error statistics, and the biogeochemistry for growth planning (synth_bgc).
add_library(hh_synth
  error_normalisation.cc
  forecast_error.cc
  ocean_model.cc
  synthetic_ocean.cc
  synth_writer.cc
  synth_bgc.cc
)
target_link_libraries(hh_synth PUBLIC hh_planning hh_netcdf_io hh_netcdf)
