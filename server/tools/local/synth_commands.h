// `hitchhike synth ocean` and `hitchhike forecast-error`. Exit codes as commands.h.
#ifndef HITCHHIKE_SERVER_TOOLS_LOCAL_SYNTH_COMMANDS_H_
#define HITCHHIKE_SERVER_TOOLS_LOCAL_SYNTH_COMMANDS_H_

#include <cstdint>
#include <string>
#include <vector>

namespace hh::cli {

struct SynthOceanArgs {
  std::string region = "-90,22,-85,26";  // LON0,LAT0,LON1,LAT1
  std::string start = "2024-01-01T00:00:00Z";
  int days = 6;
  double resolution_deg = 0.0833;
  std::string bathymetry;  // optional: land from this file (elevation >= 0)
  std::string format = "hycom";
  uint64_t seed = 1;
  double error_scale = 1.0;     // multiplies the calibrated forecast errors; >= 0
  double error_free_hours = 0;  // forecasts equal the truth for leads below this; >= 0
  std::string out_dir;
};
int RunSynthOcean(const SynthOceanArgs& a);

struct ForecastErrorArgs {
  std::vector<std::string> truth;     // hindcast files (merged along time)
  std::vector<std::string> forecast;  // one file per forecast
  bool json = false;
};
int RunForecastError(const ForecastErrorArgs& a);

}  // namespace hh::cli

#endif  // HITCHHIKE_SERVER_TOOLS_LOCAL_SYNTH_COMMANDS_H_
