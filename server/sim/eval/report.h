// Report files of a navigation evaluation, written into the run's directory:
// - results.json: the Results message (proto/hitchhike/eval/v1/navigation.proto) as JSON;
// - missions.csv: one row per mission and controller (best in hindsight included), with rho;
//   a safety run (options.kind "safety") adds the risk query's probability, its interval and
//   whether the truth run stranded within the query's horizon (empty for best in hindsight);
// - table.md: for a safety run safety_report.h's table; otherwise a markdown table in the layout
//   of the seed's Table 5.1, preceded by the run's
//   setting, "Missions: M evaluated, skipped N infeasible (...)" when generation skipped missions,
//   and forecast error (RMSE and vector correlation at 0/24/48/72/96/120 h lead);
// - tracks.geojson: a FeatureCollection with one LineString per mission and controller
//   (properties: mission, controller, status, travel_time_hours) and one Point per target
//   (properties: mission, radius_m).
// Every file is written to a temporary name and renamed, so a reader never sees half a report.
#ifndef HITCHHIKE_SERVER_SIM_EVAL_REPORT_H_
#define HITCHHIKE_SERVER_SIM_EVAL_REPORT_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "server/sim/eval/navigation.h"

namespace hh::eval {

// Table cells shared with pool.h: "86.0 %", a p-value, "77.9–91.5 %" (the Wilson interval);
// "–" for NaN.
std::string Pct(double fraction);
std::string PValue(double p);
std::string SuccessInterval(const evalpb::ControllerSummary& c);

// The markdown table alone (also printed by the CLI).
std::string MarkdownTable(const evalpb::Results& results);

absl::Status WriteReports(const std::string& dir, const evalpb::Results& results,
                          const std::vector<evalpb::MissionRecord>& records);

}  // namespace hh::eval

#endif  // HITCHHIKE_SERVER_SIM_EVAL_REPORT_H_
