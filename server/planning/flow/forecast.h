// Forecast: one accepted ocean-current forecast (or hindcast) as the rest of Hitchhike sees it,
// whatever file family it came from.
//
// Contract: `flow` holds the grid (regular lon/lat, rows south to north), float32 u/v in m/s
// laid out (time, lat, lon), the land mask (a node that is NaN or fill at any time is land for
// the whole forecast) and strictly increasing valid times. Readers (reader.h) fill every field;
// `issue_unix_s` is the forecast reference time from the file's attributes, else the first valid
// time, else the user's --issued value. `ingest_meta` records the readers' decisions about the
// data (e.g. land taken from exact zeros) as key/value pairs with keys "ingest.*"; it is stored
// with the forecast (storage/forecast_blob.h) and empty when no such decision was made.
#ifndef HITCHHIKE_SERVER_PLANNING_FLOW_FORECAST_H_
#define HITCHHIKE_SERVER_PLANNING_FLOW_FORECAST_H_

#include <string>
#include <utility>
#include <vector>

#include "server/planning/flow/flow_field.h"

namespace hh {

struct Forecast {
  std::string source;   // reader family: "hycom", "cmems" or "cf"
  std::string product;  // provider's product name when the file says it, e.g. "RTOFS-Global"
  double issue_unix_s = 0;
  std::vector<std::string> files;  // the input files, in time order
  std::vector<std::pair<std::string, std::string>> ingest_meta;
  FlowField flow;

  double valid_start_unix_s() const { return flow.times_unix_s().front(); }
  double valid_end_unix_s() const { return flow.times_unix_s().back(); }
};

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_FLOW_FORECAST_H_
