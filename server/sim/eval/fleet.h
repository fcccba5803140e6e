// The fleet evaluation (issue 16 §4, the seed's Table 8.1): generated fleet missions simulated
// under each setting (HC-HC: every vessel plans on the truth; FC-HC: on the forecasts) and each
// coordination (uncoordinated, reactive, LISIC; sim/fleet_sim.h), resumable, with the fleet
// metrics and their tests.
//
// Contract:
// - The run directory (options.json, journal.jsonl of FleetMissionRecord, resumption, cleanup
//   of a refused start) is run_journal.h's; mission i depends on i only (not on threads or
//   interruptions).
// - Mission i: GenerateMission (missions.h) draws the first start (>= min_land_distance_km from
//   land), a common target from the true forward reachable set at a lead in [lead_min,
//   lead_max] and the truth solve. DrawFleetStarts then places the other vessels from the
//   stream MixSeed(seed ^ kFleetStream, i): each new start lies at a uniform bearing and a
//   distance uniform in [spacing_min, spacing_max] from a uniformly chosen start placed before
//   (so, with spacing_max < R_com, the fleet starts connected), at least spacing_min from every
//   other (collision-free for spacing_min > R_coll), on water at least min_land_distance_km
//   from land, and with a TTR on the truth solve in [lead_min, t_max] (able to reach in
//   time). A fleet that cannot be placed in 200 draws per vessel makes the index infeasible
//   (journaled and skipped, as eval navigation's).
// - Policies: HC-HC, every vessel's u_perf comes from the truth solve (best in hindsight's
//   FixedValueController); FC-HC, each vessel runs MTR on the forecasts, the vessels of a
//   mission sharing one SolveCache (one solve per forecast arrival for the fleet, reused by the
//   three coordinations).
// - Statistics per (setting, coordination): collision and disconnection rates over missions
//   with Wilson intervals, means and SDs of IPM, lambda2_min and d_min (NaN values left out),
//   the vessels' arrival rate; against LISIC in the same setting, one-sided z-tests that the
//   rate is higher and two-sided Welch t-tests of the means (NaN when not computable).
#ifndef HITCHHIKE_SERVER_SIM_EVAL_FLEET_H_
#define HITCHHIKE_SERVER_SIM_EVAL_FLEET_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "hitchhike/eval/v1/fleet.pb.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/hj/value_function.h"
#include "server/sim/controller_factory.h"
#include "server/sim/eval/missions.h"
#include "server/sim/eval/run_journal.h"
#include "server/sim/fleet_sim.h"
#include "server/sim/kinematics.h"
#include "server/sim/synth/random.h"

namespace hh::eval {

namespace evalpb = ::hitchhike::eval::v1;

enum class FleetSetting { kHcHc, kFcHc };
std::string FleetSettingName(FleetSetting s);  // "hc-hc" | "fc-hc"
absl::StatusOr<FleetSetting> ParseFleetSetting(const std::string& name);

inline constexpr uint64_t kFleetStream = 0xF1EE7C0DEULL;

struct FleetEvalRun {
  evalpb::FleetRunOptions options;  // as recorded in options.json (identity of the run)
  std::shared_ptr<const FlowField> truth;
  std::shared_ptr<sim::ForecastSource> forecasts;  // FC-HC; thread-safe
  MissionGenOptions generation;  // first start, target, lead range, t_max, land distance
  int vessels = 30;
  double spacing_min_m = 2000, spacing_max_m = 6000;
  std::vector<FleetSetting> settings;
  std::vector<sim::Coordination> coordinations;
  sim::FleetSimOptions sim;  // flocking and reactive parameters (the coordination is set per run)
  sim::ControllerConfig controller_config;
  int missions = 10;
  int threads = 1;
  std::string out_dir;
  double track_interval_s = 3 * 3600.0;
};

// The fleet's starts (the first is `first`), or FailedPrecondition when they cannot be placed.
// `accept` decides water, land distance and reachability of a candidate.
absl::StatusOr<std::vector<sim::LonLat>> DrawFleetStarts(
    const sim::LonLat& first, int vessels, double spacing_min_m, double spacing_max_m,
    const std::function<bool(double lon_deg, double lat_deg)>& accept, synth::Rng& rng);

absl::StatusOr<evalpb::FleetResults> RunFleetEval(
    const FleetEvalRun& run, std::vector<evalpb::FleetMissionRecord>* records,
    const std::function<void(const Progress&)>& on_progress = {});

// The summaries of the contract from the records, in settings x coordinations order.
absl::StatusOr<std::vector<evalpb::FleetSummary>> SummarizeFleetRecords(
    const std::vector<evalpb::FleetMissionRecord>& records,
    const std::vector<std::string>& settings, const std::vector<std::string>& coordinations);

}  // namespace hh::eval

#endif  // HITCHHIKE_SERVER_SIM_EVAL_FLEET_H_
