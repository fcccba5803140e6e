// The offline `hitchhike` subcommands. Each Run* function takes parsed options, does the work,
// prints results on stdout and returns the process exit code: 0 on success, 2 on bad input (with
// one "error: ..." line on stderr), 1 on an internal failure.
#ifndef HITCHHIKE_SERVER_TOOLS_LOCAL_COMMANDS_H_
#define HITCHHIKE_SERVER_TOOLS_LOCAL_COMMANDS_H_

#include <string>
#include <vector>

#include "server/tools/local/reader_flags.h"

namespace hh::cli {

struct PlanArgs {
  std::vector<std::string> currents;
  std::string target;  // "LON,LAT"
  double target_radius_km = -1;
  double u_max_mps = -1;
  std::string start;  // RFC 3339
  double horizon_hours = -1;
  double grid_deg = 0;            // 0: the file's grid
  double min_target_cells = 2.0;  // the planning grid resolves the target radius this finely
  std::string operating_area;     // "LON0,LAT0,LON1,LAT1"; empty: the speed-bound box
  std::string scheme;             // empty: SolverPreset()'s (weno3)
  std::string time_scheme;        // empty: SolverPreset()'s (rk3)
  double cfl = 0.75;
  int threads = 1;
  double output_interval_minutes = 60;
  ReaderFlags reader;  // --currents
  std::string out;
  // Alternatively, a catalogued forecast: --data-dir DIR --forecast ID|latest.
  std::string data_dir;
  std::string forecast;
  double obstacles_min_depth_m = -1;  // < 0: the imported bathymetry's setting, if any
};
int RunPlan(const PlanArgs& a);

struct QueryArgs {
  std::string value;
  double lon = 0, lat = 0;
  std::string time;
  bool json = false;
};
int RunQuery(const QueryArgs& a);

struct SynthFlowArgs {
  std::string kind;
  std::string region = "-1,-1,1,1";  // LON0,LAT0,LON1,LAT1
  double resolution_deg = 0.02;
  std::string start = "2024-01-01T00:00:00Z";
  double hours = 48;
  double step_hours = 3;
  double u_mps = 0.5, v_mps = 0;      // uniform, highway
  double oscillation_mps = 0;         // uniform: amplitude added to u and v
  double period_hours = 24;           // uniform oscillation, periodic double gyre
  double speed_mps = 1.0;             // double-gyre peak speed
  double epsilon = 0;                 // double-gyre periodic amplitude (0 = steady)
  double omega_rad_per_s = 1e-5;      // rotation
  double shear_per_s = 1e-5;          // shear
  std::string band_lat = "-0.2,0.2";  // highway LAT0,LAT1
  std::string out;
};
int RunSynthFlow(const SynthFlowArgs& a);

struct DemoArgs {
  int threads = 2;
  std::string out_dir;  // where to keep the demo files; empty: a temporary directory
};
int RunDemo(const DemoArgs& a);

}  // namespace hh::cli

#endif  // HITCHHIKE_SERVER_TOOLS_LOCAL_COMMANDS_H_
