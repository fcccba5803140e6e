// Report files of a fleet evaluation (fleet.h), written into the run's directory, in the shape
// of eval navigation's (report.h):
// - results.json: the FleetResults message (proto/hitchhike/eval/v1/fleet.proto) as JSON;
// - missions.csv: one row per mission, setting and coordination (the fleet metrics);
// - table.md: the run's setting, skipped missions if any, and a markdown table in the layout of
//   the seed's Table 8.1 (one row per setting and coordination: collision and disconnection
//   rates with their Wilson intervals, mean IPM, lambda2_min and d_min with SDs, the vessels'
//   arrival rate, and the p-values against LISIC);
// - tracks.geojson: one LineString per mission, setting, coordination and vessel (properties:
//   mission, setting, coordination, vessel, status, hours) and one Point per target.
// Every file is written to a temporary name and renamed.
#ifndef HITCHHIKE_SERVER_SIM_EVAL_FLEET_REPORT_H_
#define HITCHHIKE_SERVER_SIM_EVAL_FLEET_REPORT_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "hitchhike/eval/v1/fleet.pb.h"

namespace hh::eval {

std::string FleetMarkdownTable(const ::hitchhike::eval::v1::FleetResults& results);

absl::Status WriteFleetReports(
    const std::string& dir, const ::hitchhike::eval::v1::FleetResults& results,
    const std::vector<::hitchhike::eval::v1::FleetMissionRecord>& records);

}  // namespace hh::eval

#endif  // HITCHHIKE_SERVER_SIM_EVAL_FLEET_REPORT_H_
