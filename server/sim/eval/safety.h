// The stranding benchmark (`hitchhike eval safety`, the seed's §7.5 and Table 7.1): missions
// near obstacles simulated under obstacle-aware and obstacle-blind controllers, resumable, with
// stranding, success and rho per controller and the stranding-risk query's reliability.
//
// Contract:
// - The truth's land mask holds the obstacles (land and shallow water): a run strands on
//   entering one (simulator.h). `forecasts` are what a planner without obstacles sees (the
//   forecast's own land only); `obstacle_forecasts` the same cycles with the obstacles added
//   (sim/obstacle_source.h), under other cycle ids.
// - Controllers (SafetyControllerNames(), in this order):
//   - "mtr": MTR (sim::MtrController) planned on obstacle_forecasts (obstacles in the value
//     function, the product's default);
//   - "mtr-no-obstacles": MTR planned on `forecasts` (the baseline of the z-tests);
//   - "switching": mtr-no-obstacles inside a sim::SwitchingController (escape.h): full thrust
//     along the escape heading while closer than escape_distance_m to an obstacle of the truth's
//     mask (the vessel's chart);
//   - "switching-obstacles": the same escape around "mtr";
//   - "floating": no thrust.
//   The controllers of one mission share a SolveCache, so the switching ones reuse their inner
//   MTR's solves.
// - Missions: GenerateSafetyMission (safety_missions.h); records, journal, options.json and
//   resumption as eval navigation (navigation.h: RunJournaled); RunOptions.kind = "safety".
// - The stranding-risk query, per mission and controller (ControllerRun.risk): at the mission's
//   start, on the obstacle forecast of the cycle delivered before the first decision, the
//   controller's policy in closed loop (EstimateStrandingRisk, stranding.h): mtr and
//   mtr-no-obstacles follow their first plan's value function (the same solve the controller made,
//   from the cache); the switching ones add the escape rule (the current it sees is the
//   unperturbed forecast's); floating floats. risk.members members of FourierErrorModel at
//   risk_error_rmse_mps (the API's documented default, 0.2 m/s), seeded by (run seed, mission),
//   so every controller of a mission meets the same errors. Observed: the controller's truth run
//   stranded within the risk horizon.
// - Results: SummarizeRecordsAgainst(..., kSafetyBaseline), best in hindsight's consistency and
//   leads as navigation; reliability: ReliabilityTable (metrics.h, 5 bins) over every
//   (mission, controller) pair, and per controller its count, mean prediction, observed
//   frequency and Brier score. A pair whose truth run arrived within the risk horizon is left
//   out (censored: the run stopped at the target, while the query's tracks go on to the
//   horizon).
#ifndef HITCHHIKE_SERVER_SIM_EVAL_SAFETY_H_
#define HITCHHIKE_SERVER_SIM_EVAL_SAFETY_H_

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "hitchhike/eval/v1/navigation.pb.h"
#include "server/planning/flow/flow_field.h"
#include "server/sim/controller_factory.h"
#include "server/sim/escape.h"
#include "server/sim/eval/navigation.h"
#include "server/sim/eval/safety_missions.h"
#include "server/sim/simulator.h"
#include "server/sim/stranding.h"

namespace hh::eval {

inline constexpr char kSafetyBaseline[] = "mtr-no-obstacles";
inline constexpr double kDefaultRiskErrorRmseMps = 0.2;

const std::vector<std::string>& SafetyControllerNames();

// True for the controllers that plan on the obstacle forecasts.
bool PlansWithObstacles(std::string_view name);

// One of SafetyControllerNames() (InvalidArgument listing them otherwise). `obstacles` is the
// escape rule's chart (required by the switching ones).
absl::StatusOr<std::unique_ptr<sim::Controller>> MakeSafetyController(
    std::string_view name, const sim::ControllerConfig& config,
    std::shared_ptr<const FlowField> obstacles, const sim::EscapeOptions& escape);

struct SafetyRun {
  evalpb::RunOptions options;                      // as recorded in options.json (kind "safety")
  std::shared_ptr<const FlowField> truth;          // obstacles in its land mask
  std::shared_ptr<sim::ForecastSource> forecasts;  // thread-safe
  std::shared_ptr<sim::ForecastSource> obstacle_forecasts;  // thread-safe
  SafetyMissionOptions generation;
  std::vector<std::string> controllers;
  sim::ControllerConfig controller_config;
  sim::EscapeOptions escape;
  sim::StrandingOptions risk;
  double risk_error_rmse_mps = kDefaultRiskErrorRmseMps;
  int missions = 10;
  int threads = 1;
  std::string out_dir;
  double track_interval_s = 3600;
};

absl::StatusOr<evalpb::Results> RunSafety(
    const SafetyRun& run, std::vector<evalpb::MissionRecord>* records,
    const std::function<void(const Progress&)>& on_progress = {});

// The reliability fields of `results` from the records' risk queries (see the contract).
absl::Status SetReliability(const std::vector<evalpb::MissionRecord>& records,
                            const std::vector<std::string>& controllers, evalpb::Results* results);

}  // namespace hh::eval

#endif  // HITCHHIKE_SERVER_SIM_EVAL_SAFETY_H_
