// Writes the synthetic ocean in real providers' file layouts, so the production readers ingest
// it unchanged.
//
// Layouts:
// - kHycom (NOAA RTOFS/HYCOM-like): classic 64-bit-offset NetCDF; dims time (UNLIMITED), depth
//   (1), lat, lon; time double "hours since 2000-01-01 00:00:00" (RTOFS itself uses days since
//   2000-12-31; both are CF) with GrADS attributes; lat/lon float without attributes; depth
//   double [0]; water_u/water_v float (time, depth, lat, lon) with _FillValue = missing_value =
//   1.26765e30 on land, long_name as RTOFS and the CF standard_name, no units (as RTOFS).
// - kCmems (Copernicus GLOBAL_ANALYSISFORECAST_PHY-like): NetCDF-4 with shuffle+deflate 1;
//   dims latitude, longitude, time; time int64 "hours since 1950-01-01 00:00:00"
//   (proleptic_gregorian); depth float scalar 0.494025 m; uo/vo float (time, latitude,
//   longitude), NaN fill, units m s-1, CF standard names, coordinates "depth".
//
// Directory layout under out_dir (paths in the manifest are relative to out_dir):
//   truth/<prefix>_truth_YYYYMMDD.nc       one file per day, steps 00Z..(24 - step)Z
//   forecasts/YYYYMMDD/<prefix>_fc_YYYYMMDD_000-HHHh.nc   one per day, issue time to horizon
//   manifest.json
// Contract: files carry no wall-clock times, so the same options give byte-identical files.
// Directories are created as needed; existing files are replaced.
#ifndef HITCHHIKE_SERVER_SIM_SYNTH_SYNTH_WRITER_H_
#define HITCHHIKE_SERVER_SIM_SYNTH_SYNTH_WRITER_H_

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"
#include "server/sim/synth/synthetic_ocean.h"

namespace hh {

enum class SynthFormat { kHycom, kCmems };

// "hycom" or "cmems" (case-insensitive).
absl::StatusOr<SynthFormat> ParseSynthFormat(std::string_view name);

struct SynthForecastFiles {
  double issue_unix_s = 0;
  std::vector<std::string> files;  // relative to out_dir
};

struct SynthManifest {
  std::vector<std::string> truth_files;  // relative to out_dir, in time order
  std::vector<SynthForecastFiles> forecasts;
  std::string manifest_path;  // out_dir/manifest.json
};

absl::StatusOr<SynthManifest> WriteSyntheticOcean(const SyntheticOceanOptions& options,
                                                  SynthFormat format, const std::string& out_dir);

// Writes time steps [k0, k1) of `flow` to one file in the given layout (land = fill values).
absl::Status WriteProviderFile(const FlowField& flow, int k0, int k1, SynthFormat format,
                               const std::string& path, const std::string& title);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_SIM_SYNTH_SYNTH_WRITER_H_
