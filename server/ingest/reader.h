// Forecast readers: turn one or more NetCDF files of one forecast cycle into a Forecast.
//
// Contract:
// - ReadForecast opens every path, picks a reader (options.source, or the first reader whose
//   Recognises() accepts the file: HYCOM = water_u/water_v, CMEMS = uo/vo or utotal/vtotal, else
//   generic CF), reads each file and merges them along time (same grid; duplicate times are
//   errors; time steps are sorted).
// - The result satisfies forecast.h: regular grid (rows south to north, longitudes increasing,
//   unwrapped across 0/360 or the antimeridian), surface level only, u/v in m/s, fill and NaN
//   as land, strictly increasing times, |u|,|v| <= 10 m/s, at least one ocean node.
// - Rows poleward of +-89 deg are dropped (LonLatGrid does not represent them).
// - Curvilinear files (2-D lon/lat on the u/v points) are regridded bilinearly (regrid.h);
//   other staggered C-grids (u and v on different dimensions) are STAGGERED_GRID; so are u and v on
//   the same dimensions but different coordinates, unless T-point coordinates let them be
//   averaged onto the T points (grid_reader.h). Grids given by a CF grid_mapping over 1-D
//   projected or rotated axes, and POP's ULONG/ULAT, get 2-D lon/lat computed (mapped_grid.h)
//   and are read the same way. ingest_meta records "ingest.native_resolution_deg" and
//   "ingest.stored_resolution_deg".
// - Issue time: options.issued_unix_s if given; else a forecast reference time in the file
//   (a `forecast_reference_time`, `time_run` or `reftime` variable, or a global attribute
//   `forecast_reference_time`, `time_origin` or `field_date`); else the first valid time.
// - Land stored as exact zeros (NEMO): a node whose u and v are both exactly 0 at every time
//   step is land, unless options.zero_is_water. The count is recorded in the forecast's
//   ingest_meta ("ingest.zero_land_nodes", "ingest.zero_land_rule"). On regular grids the test
//   runs over the merged cycle; on curvilinear grids over each file, before regridding. Files
//   with the global attribute land_encoding = "fill" (WriteCfCurrents writes it) are exempt.
// - Vectors come out east/north. The components' frame is their standard_name's (eastward_ /
//   northward_ as is; x_ / y_ / grid_eastward_ grid-relative) or options.vector_frame. On a
//   regular lon/lat grid grid-relative is east/north (CF: positive towards increasing x/y
//   coordinate values, whatever the storage order). On a
//   curvilinear grid grid-relative components are rotated by a ROMS/CROCO `angle` variable
//   (radians unless its units say degrees; the angle from east to the i axis) when present,
//   else by the local direction of the i axis computed from the 2-D lon/lat on the sphere
//   (central differences, second-order one-sided at edges; a left-handed grid flips v).
//   Components without a standard_name on a curvilinear grid are grid-relative if an `angle`
//   variable exists, else refused (UNSUPPORTED naming the attribute and --vector-frame).
// - C-grids (cgrid.h): ROMS/CROCO u/v points beside 2-D lon_rho/lat_rho are averaged onto the
//   interior rho points; NEMO U and V in their own files (options.v_file) and/or with a mesh file
//   (options.mesh_file) onto the T points. A mask (options.mask_*, land_mask.h) makes land.
// - Limits (limits.h): before reading a file's velocity data, its declared sizes are checked
//   against options.max_decoded_bytes (TOO_LARGE, nothing allocated or read), and so is the
//   merged cycle after each file of several (at most one file over), and a velocity variable's
//   declared chunk size (one chunk is decompressed whole); between files and before every read
//   of velocity data (a slice is read in bands of at most options.max_cells_per_read values)
//   the clock is checked against options.deadline (DEADLINE_EXCEEDED).
// - Every failure carries an IngestReason (errors.h); no exception escapes.
#ifndef HITCHHIKE_SERVER_INGEST_READER_H_
#define HITCHHIKE_SERVER_INGEST_READER_H_

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "server/planning/flow/forecast.h"

namespace hh {

struct ReadOptions {
  std::string source = "auto";         // hycom|cmems|cf|auto
  std::string u_var = "", v_var = "";  // explicit variable names (optional)
  std::optional<double> issued_unix_s = std::nullopt;
  double regrid_deg = 0;       // target spacing for curvilinear grids; 0 = native (regrid.h)
  bool zero_is_water = false;  // true: u = v = 0 at every time is calm water, not land
  // The components' frame: auto (from their standard_name), east-north, or grid (along the
  // grid's i and j axes, rotated to east/north).
  std::string vector_frame = "auto";
  // The time axis, for files whose own is missing or wrong: `time_units` replaces the time
  // variable's units attribute (CF "UNIT since DATE"); `time_origin_unix_s` replaces the date of
  // its units, keeping the unit ("days", or "days since ..."); `valid_time_unix_s` is the one
  // valid time of a file without a time coordinate (a mean field: then steady).
  std::string time_units = "";
  std::optional<double> time_origin_unix_s = std::nullopt;
  std::optional<double> valid_time_unix_s = std::nullopt;
  // C-grids in several files (cgrid.h): `v_file` holds v when the path holds only u (NEMO
  // grid_V beside grid_U); `mesh_file` the T-point coordinates and masks (NEMO mesh_mask or
  // coordinates file: glamt/gphit, tmask/umask/vmask). Either one selects the NEMO C-grid reader.
  std::string v_file = "", mesh_file = "";
  // A land/sea mask (land_mask.h): variable `mask_var` (empty: found by name) of `mask_file`
  // (empty: the forecast file itself); off when both are empty.
  std::string mask_file = "", mask_var = "";
  // Most bytes one file's velocity pair may take once decoded (limits.h DecodedBytes); 0 = half
  // the memory limit (limits.h DefaultDecodeBudgetBytes), < 0 = no limit.
  int64_t max_decoded_bytes = 0;
  // The ingest fails with DEADLINE_EXCEEDED past this time, by the clock `now` (empty:
  // absl::Now; a test may pass its own).
  absl::Time deadline = absl::InfiniteFuture();
  std::function<absl::Time()> now = nullptr;
  // Values one NetCDF read of a velocity slice may ask for at most (the deadline is checked
  // between reads; 8 MiB of doubles by default); 0 = the whole slice in one read.
  size_t max_cells_per_read = size_t{1} << 20;
};

absl::StatusOr<Forecast> ReadForecast(const std::vector<std::string>& paths,
                                      const ReadOptions& options);

// The currents alone, ReadForecast(paths, options).flow, for callers that need no metadata.
absl::StatusOr<FlowField> ReadCurrents(const std::vector<std::string>& paths,
                                       const ReadOptions& options = {});

// One file family. Read() reads one already opened file into a single-file Forecast.
class ForecastReader {
 public:
  virtual ~ForecastReader() = default;
  virtual std::string name() const = 0;
  virtual bool Recognises(int ncid) const = 0;
  virtual absl::StatusOr<Forecast> Read(int ncid, const std::string& path,
                                        const ReadOptions& options) const = 0;
};

// The readers, one per family (static instances).
const ForecastReader& HycomReader();
const ForecastReader& CmemsReader();
const ForecastReader& CfReader();

}  // namespace hh

#endif  // HITCHHIKE_SERVER_INGEST_READER_H_
