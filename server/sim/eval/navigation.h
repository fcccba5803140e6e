// The navigation evaluation: generated missions simulated under each controller
// and best in hindsight, resumable, with the per-controller statistics of metrics.h.
//
// Contract:
// - Mission i is generated and simulated independently of every other (missions.h), so results
//   do not depend on the thread count or on how often the run was interrupted.
// - The run directory (options.json, journal.jsonl, resumption) is run_journal.h's.
// - DIR/options.json records the run's options. A run on a DIR whose options.json differs
//   fails with FailedPrecondition (use a new --out); the same options resume it. The options
//   (controllers, CheckMissionGenOptions, StartNodes) are checked before anything is written,
//   and a run that fails before its first mission is journaled removes the options.json (and
//   empty journal, and directory) it created, so a corrected rerun on the same DIR starts.
// - DIR/journal.jsonl: one MissionRecord (proto/hitchhike/eval/v1/navigation.proto, JSON) per
//   finished mission, appended and flushed as each finishes. On resume, complete lines are kept
//   (a torn last line from a kill is dropped) and only the missing missions run.
// - The mission's forecast RMSE: the forecast in force at each 3-hourly time from the start to
//   best in hindsight's arrival, against the truth, over the truth's water nodes in the box
//   spanned by start and target (+0.5 deg), as sqrt(mean(du^2 + dv^2)).
// - Forecast error of the run: ForecastErrorByLead of every cycle issued in [window start,
//   window end + t_max], averaged lead by lead (synth/forecast_error.h).
// - A mission index for which generation finds no feasible mission (IsInfeasibleMission) is
//   skipped: journaled as {index, attempts, infeasible: true}, so a resumed run skips it too
//   without redrawing; counted in Results.skipped_infeasible / skipped_missions and left out of
//   the records and statistics.
// - Any other mission error stops the run (finished missions stay in the journal).
#ifndef HITCHHIKE_SERVER_SIM_EVAL_NAVIGATION_H_
#define HITCHHIKE_SERVER_SIM_EVAL_NAVIGATION_H_

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "hitchhike/eval/v1/navigation.pb.h"
#include "server/planning/flow/flow_field.h"
#include "server/sim/controller_factory.h"
#include "server/sim/eval/missions.h"
#include "server/sim/eval/run_journal.h"
#include "server/sim/simulator.h"

namespace hh::eval {

namespace evalpb = ::hitchhike::eval::v1;

struct NavigationRun {
  evalpb::RunOptions options;  // as recorded in options.json (identity of the run)
  std::shared_ptr<const FlowField> truth;
  std::shared_ptr<sim::ForecastSource> forecasts;  // thread-safe
  MissionGenOptions generation;
  std::vector<std::string> controllers;
  sim::ControllerConfig controller_config;
  int missions = 10;
  int threads = 1;
  std::string out_dir;
  double track_interval_s = 3600;  // track samples kept in records and GeoJSON
};

// Runs (or resumes) the evaluation and returns the summary; the report files are written by
// WriteReports (report.h). *records: the evaluated missions (skipped ones are not included).
absl::StatusOr<evalpb::Results> RunNavigation(
    const NavigationRun& run, std::vector<evalpb::MissionRecord>* records,
    const std::function<void(const Progress&)>& on_progress = {});

// The mission's forecast RMSE (see the contract).
absl::StatusOr<double> MissionForecastRmse(const FlowField& truth, sim::ForecastSource& forecasts,
                                           const sim::Mission& mission, double end_unix_s,
                                           const sim::SimOptions& sim);

// The complete MissionRecords of a journal (index in [0, missions)), skipping a torn line;
// *kept (optional) gets those lines. NotFound when there is no journal.
absl::StatusOr<std::map<int, evalpb::MissionRecord>> ReadJournal(const std::string& path,
                                                                 int missions,
                                                                 std::string* kept = nullptr);

// Best in hindsight first, then `controllers`, over the records (metrics.h's Summarize), with
// z-tests of success against "naive" when it was run.
absl::StatusOr<std::vector<evalpb::ControllerSummary>> SummarizeRecords(
    const std::vector<evalpb::MissionRecord>& records, const std::vector<std::string>& controllers);

evalpb::LeadDistribution LeadDistributionOf(const std::vector<evalpb::MissionRecord>& records);

// Sets results->controllers (SummarizeRecords), hindsight_consistency and leads from the
// records: the statistics a run and a pool (pool.h) both report.
absl::Status SetRecordStatistics(const std::vector<evalpb::MissionRecord>& records,
                                 const std::vector<std::string>& controllers,
                                 evalpb::Results* results);

// Best in hindsight's consistency over the records (the message's contract). Quantiles as
// Quantile (metrics.h); NaN fields where no mission qualifies.
evalpb::HindsightConsistency HindsightConsistencyOf(
    const std::vector<evalpb::MissionRecord>& records);

// The distribution of the records' lead_hours (type-7 quantiles; NaN fields when empty).
evalpb::LeadDistribution LeadDistributionOf(const std::vector<evalpb::MissionRecord>& records);

// The run both evaluations share (eval navigation and eval safety): RunJournaled
// (run_journal.h) of `evaluate` over `missions` mission records in out_dir, then the Results
// fields they fill alike: options, missions and skipped ones, threads, wall time and rate, mean
// forecast RMSE, forecast error by lead. *records: the evaluated ones.
absl::StatusOr<evalpb::Results> RunMissionRecords(
    const evalpb::RunOptions& options, const std::string& out_dir, int missions, int threads,
    const FlowField& truth, sim::ForecastSource& forecasts, const MissionGenOptions& generation,
    const std::function<absl::StatusOr<evalpb::MissionRecord>(int index)>& evaluate,
    const std::function<void(const Progress&)>& on_progress,
    std::vector<evalpb::MissionRecord>* records);

// A run's record of one controller: status, travel time, closest distance, forecasts seen and
// the track thinned to track_interval_s; and a mission's record with best in hindsight's run.
evalpb::ControllerRun ToControllerRun(const std::string& name, const sim::Result& result,
                                      const sim::Mission& mission, double track_interval_s);
evalpb::MissionRecord StartRecord(const GeneratedMission& mission, double track_interval_s);

// SummarizeRecords with the z-tests against `baseline` (success, H1 higher; stranding, H1 lower)
// in the *_vs_baseline fields, and the stranding rate's Wilson interval; the *_vs_naive fields
// only when baseline is "naive".
absl::StatusOr<std::vector<evalpb::ControllerSummary>> SummarizeRecordsAgainst(
    const std::vector<evalpb::MissionRecord>& records, const std::vector<std::string>& controllers,
    const std::string& baseline);

}  // namespace hh::eval

#endif  // HITCHHIKE_SERVER_SIM_EVAL_NAVIGATION_H_
