// Arguments of `hitchhike forecasts list|show|delete`, shared by its two modes: local on a data
// directory (local/data_commands.h, RunForecasts) and remote against a server
// (remote/client_commands.h), which main.cc picks between.
#ifndef HITCHHIKE_SERVER_TOOLS_COMMON_FORECASTS_ARGS_H_
#define HITCHHIKE_SERVER_TOOLS_COMMON_FORECASTS_ARGS_H_

#include <string>

namespace hh::cli {

struct ForecastsArgs {
  std::string action;  // list|show|delete
  std::string data_dir;
  std::string id;
  bool json = false;
};

}  // namespace hh::cli

#endif  // HITCHHIKE_SERVER_TOOLS_COMMON_FORECASTS_ARGS_H_
