// Decoding helpers shared by the forecast readers: velocity units, packing and fill values,
// regular coordinate axes and CF time axes.
//
// Contract: pure functions over NetCDF C-API ids; nothing throws. Failures are IngestError
// statuses (errors.h) whose message names the file.
#ifndef HITCHHIKE_SERVER_INGEST_NC_DECODE_H_
#define HITCHHIKE_SERVER_INGEST_NC_DECODE_H_

#include <netcdf.h>

#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "server/ingest/netcdf/netcdf_util.h"

namespace hh::ingest {

using netcdf_util::DimName;
using netcdf_util::VarName;
// Lower case, whitespace collapsed to single spaces.
std::string Normalized(absl::string_view s);

// A variable's unit attribute, whatever its case: `units`, else any attribute named units or unit
// in another case (`Unit`, `UNITS`); nullopt if none is text.
std::optional<std::string> UnitsAtt(int ncid, int varid);

// Metres per second per unit of `units` (1 for m/s forms, 0.01 for cm/s forms), or nullopt.
std::optional<double> VelocityUnitScale(absl::string_view units);
// The velocity variable's unit scale from its unit attribute (UnitsAtt); missing or empty
// units are taken as m/s. UNKNOWN_UNITS otherwise.
absl::StatusOr<double> VelocityScale(int ncid, int varid, const std::string& path);

// raw*scale + offset in m/s (the unit scale folded in); `missing` raw values and NaN are land.
struct Packing {
  double scale = 1;
  double offset = 0;
  std::vector<double> missing;
};
Packing ReadPacking(int ncid, int varid, double unit_scale);
// NaN for fill; otherwise the decoded value.
double Decode(double raw, const Packing& p);

// A regular axis: node k is at x0 + k*dx (dx > 0) after an optional reversal of the file order.
// `keep` selects which file nodes are used (in file order; empty = all).
struct RegularAxis {
  double x0 = 0;
  double dx = 0;
  int n = 0;
  bool reversed = false;
  std::vector<int> file_index;  // axis node -> index in the file's dimension
};
// Longitudes are unwrapped (jumps of more than 180 deg are removed). Latitude nodes with
// |lat| > 89 are dropped. Spacing must be regular to 1e-3 of a cell (float32 coordinates stored
// as float64 pass) plus float32 rounding for float32 coordinates.
absl::StatusOr<RegularAxis> FitRegularAxis(std::vector<double> x, bool is_lon, bool is_float,
                                           const std::string& path, const char* what);

// Decoded times (unix s) of a time coordinate variable, unsorted and unchecked for order.
// The unit attribute is found by UnitsAtt, or replaced by units_override (--time-units);
// origin_unix_s (--time-origin) replaces the date of the units, keeping their unit. BAD_TIME if
// units or calendar cannot be decoded or a value is not finite; the message names the flags.
absl::StatusOr<std::vector<double>> ReadTimes(int ncid, int varid, const std::string& path,
                                              const std::string& units_override = "",
                                              std::optional<double> origin_unix_s = std::nullopt);

// Checks that times are strictly increasing: DUPLICATE_TIME or NON_MONOTONIC_TIME otherwise.
absl::Status CheckTimeOrder(const std::vector<double>& t, const std::string& what);

}  // namespace hh::ingest

#endif  // HITCHHIKE_SERVER_INGEST_NC_DECODE_H_
