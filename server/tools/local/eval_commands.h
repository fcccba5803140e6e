// `hitchhike eval navigation`: the closed-loop evaluation of heading controllers
// over generated missions; see server/sim/eval/navigation.h and docs/results.md. `hitchhike eval
// pool` pools finished runs. `hitchhike eval safety`: the stranding benchmark (safety.h), with
// the same run flags, files and resumption. Exit codes as
// cli_errors.h (2 for anything the user can fix).
#ifndef HITCHHIKE_SERVER_TOOLS_LOCAL_EVAL_COMMANDS_H_
#define HITCHHIKE_SERVER_TOOLS_LOCAL_EVAL_COMMANDS_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"
#include "server/sim/simulator.h"

namespace CLI {
class App;
}

namespace hh::cli {

struct EvalNavigationArgs {
  std::string truth, forecast, region, start_window, out;
  int missions = 10;
  uint64_t seed = 1;
  std::string controllers = "mtr,naive,floating,waypoint,classic";
  int threads = 2;
  double u_max_mps = 0.1;
  double target_radius_deg = 0.1;
  double t_max_hours = 150;
  std::string lead_hours = "20,120";
  double min_land_distance_km = 20;
  double dt_s = 600;
  int forecast_hour_utc = 0;
  double forecast_horizon_hours = 120;  // persistence forecasts only
  std::string scheme = "weno3";
  double output_interval_s = 3600;
  double hindsight_min_target_cells = 4;
  std::string mission_draw = "forward";  // forward | paths (server/sim/eval/missions.h)
  bool quiet = false;
};

// `hitchhike eval pool RUN... [--out DIR]` (server/sim/eval/pool.h): prints the pooled markdown;
// with --out also writes DIR/pooled.json (PooledResults) and DIR/pooled.md.
struct EvalPoolArgs {
  std::vector<std::string> runs;
  std::string out;
};

// `hitchhike eval safety` (server/sim/eval/safety.h): the stranding benchmark. The run flags of
// eval navigation with the benchmark's defaults (T_max 240 h, starts 5-9 days out on the true
// backward tube, no distance from obstacles required, its five controllers), plus the obstacles
// and the risk query.
struct EvalSafetyArgs {
  EvalNavigationArgs run = [] {
    EvalNavigationArgs a;
    a.controllers = "mtr,mtr-no-obstacles,switching,switching-obstacles,floating";
    a.t_max_hours = 240;
    a.lead_hours = "120,216";
    a.min_land_distance_km = 0;
    return a;
  }();
  std::string bathymetry;  // empty: the truth data dir's imported bathymetry
  double obstacles_min_depth_m = 150;
  std::string target_obstacle_deg = "0.025,3";
  double escape_distance_km = 20;
  int risk_members = 64;
  double risk_horizon_hours = 72;
  double risk_error_rmse_mps = 0.2;
};

struct EvalCommands {
  CLI::App* eval = nullptr;        // `eval`, for more subcommands (eval_fleet_commands.h)
  CLI::App* navigation = nullptr;  // parsed() after app.parse()
  CLI::App* pool = nullptr;
  CLI::App* safety = nullptr;
};

// Shared by the eval commands: `count` comma-separated finite numbers (InvalidArgument naming
// the flag otherwise), and a duration as HH:MM:SS ("--:--:--" when unknown).
absl::StatusOr<std::vector<double>> ParseNumberList(const std::string& flag,
                                                    const std::string& text, size_t count);
std::string ClockText(double seconds);

// The truth over [the issue of the first start's daily cycle, w1 + t_max] and the forecasts,
// from --truth and --forecast texts (server/sim/eval/sources.h).
struct EvalSources {
  std::shared_ptr<const hh::FlowField> truth;
  std::shared_ptr<hh::sim::ForecastSource> forecasts;
};
absl::StatusOr<EvalSources> LoadEvalSources(const std::string& truth, const std::string& forecast,
                                            double w0_unix_s, double w1_unix_s, double t_max_s,
                                            int forecast_hour_utc, double horizon_s);

// Adds `eval navigation`, `eval pool` and `eval safety` to app.
EvalCommands AddEvalCommands(CLI::App& app, EvalNavigationArgs* nav, EvalPoolArgs* pool,
                             EvalSafetyArgs* safety);
int RunEvalNavigation(const EvalNavigationArgs& args);
int RunEvalPool(const EvalPoolArgs& args);
int RunEvalSafety(const EvalSafetyArgs& args);

}  // namespace hh::cli

#endif  // HITCHHIKE_SERVER_TOOLS_LOCAL_EVAL_COMMANDS_H_
