// `hitchhike eval fleet`: the fleet coordination evaluation (server/sim/eval/fleet.h; the seed's
// Table 8.1): generated fleet missions under HC-HC / FC-HC and uncoordinated / reactive / LISIC,
// with the flags, resumability and report files of `eval navigation` (docs/cli.md). Exit codes
// as cli_errors.h (2 for anything the user can fix).
#ifndef HITCHHIKE_SERVER_TOOLS_LOCAL_EVAL_FLEET_COMMANDS_H_
#define HITCHHIKE_SERVER_TOOLS_LOCAL_EVAL_FLEET_COMMANDS_H_

#include <cstdint>
#include <limits>
#include <string>

namespace CLI {
class App;
}

namespace hh::cli {

struct EvalFleetArgs {
  std::string truth, forecast, region, start_window, out;
  int missions = 10;
  uint64_t seed = 1;
  int vessels = 30;
  std::string coordinations = "uncoordinated,reactive,lisic";
  std::string settings = "hc-hc,fc-hc";
  int threads = 2;
  double u_max_mps = 0.1;
  double target_radius_deg = 0.1;
  double t_max_hours = 144;
  std::string lead_hours = "72,144";
  double min_land_distance_km = 40;
  std::string spacing_km = "2,6";
  double dt_s = 600;
  int forecast_hour_utc = 0;
  double forecast_horizon_hours = 120;
  std::string scheme = "weno3";
  double output_interval_s = 3600;
  double hindsight_min_target_cells = 4;
  double r_com_m = 9000, r_coll_m = 100, epsilon_m = 300, kappa = 2;
  double rho = std::numeric_limits<double>::quiet_NaN();
  double track_interval_hours = 3;
  bool quiet = false;
};

// Adds `fleet` to the `eval` command; parsed() after app.parse().
CLI::App* AddEvalFleetCommand(CLI::App& eval, EvalFleetArgs* args);
int RunEvalFleet(const EvalFleetArgs& args);

}  // namespace hh::cli

#endif  // HITCHHIKE_SERVER_TOOLS_LOCAL_EVAL_FLEET_COMMANDS_H_
