// Realistic synthetic ocean: a seeded "truth" surface current and one forecast per
// day, each with a multi-day horizon and errors that grow with lead time.
//
// Contract:
// - The grid covers [lon0, lon1] x [lat0, lat1] with nodes every resolution_deg from (lon0,
//   lat0); nlon = floor((lon1 - lon0)/resolution + 1e-6) + 1 (same for lat).
// - Truth = meandering jet (peak ~1.5-2 m/s) + mesoscale eddies (radii 30-150 km, peak speeds
//   0.2-1.5 m/s, westward drift, smooth growth/decay) + inertial and M2 tidal oscillations +
//   smooth small-scale noise, multiplied by a coastal factor that is 0 on land and rises smoothly
//   to 1 at coast_fade_km from the nearest land node. Land nodes are land (NaN) in the fields.
// - Truth times: start + k*step for k in [0, days*24/step); forecast n (n in [0, days)) is issued
//   at start + n days and covers [issue, issue + horizon] at the same step.
// - Forecast errors: with normalise_errors (the default) the error model is first scaled per
//   seed and region so that the forecasts' mean vector RMSE over leads is 0.2 m/s
//   (error_normalisation.h; ForecastErrorNormalisation gives the factor); error_scale then
//   multiplies that (0 = every forecast is the truth, bit for bit, eddies born after issue
//   included). For leads < error_free_hours
//   a forecast is the truth bit for bit; after it the errors grow as if the lead were
//   lead - error_free_hours, and only eddies born after issue + error_free_hours are unknown.
// - Everything is a pure function of the options: the same options give identical fields.
#ifndef HITCHHIKE_SERVER_SIM_SYNTH_SYNTHETIC_OCEAN_H_
#define HITCHHIKE_SERVER_SIM_SYNTH_SYNTHETIC_OCEAN_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/geo/lonlat_grid.h"

namespace hh {

// Which parts of the truth to include (all by default; tests switch parts off to measure them).
struct SynthComponents {
  bool jet = true;
  bool eddies = true;
  bool oscillations = true;
  bool noise = true;
};

struct SyntheticOceanOptions {
  double lon0_deg = -90, lat0_deg = 22, lon1_deg = -85, lat1_deg = 26;
  double start_unix_s = 1704067200;  // 2024-01-01T00:00:00Z; should be a whole day (UTC)
  int days = 6;
  double resolution_deg = 0.0833;
  uint64_t seed = 1;
  // Optional land mask on SyntheticOceanGrid(options) (index j*nlon + i, 1 = land); empty = all
  // water.
  std::vector<uint8_t> land_mask;
  double coast_fade_km = 25;
  int forecast_horizon_days = 5;
  int output_step_hours = 3;
  SynthComponents components;
  double error_scale = 1.0;      // multiplies the (normalised) forecast errors; >= 0
  bool normalise_errors = true;  // false: the raw error model, whose RMSE varies with the ocean
  double error_free_hours = 0;   // forecasts equal the truth for leads below this; >= 0
};

absl::StatusOr<LonLatGrid> SyntheticOceanGrid(const SyntheticOceanOptions& options);

// The truth (hindcast) over the whole period.
absl::StatusOr<FlowField> SynthesizeTruth(const SyntheticOceanOptions& options);

// The factor the error model is scaled by before error_scale: 1 without normalise_errors. The
// last few answers are cached (by every option they depend on); a cached answer builds no ocean.
absl::StatusOr<double> ForecastErrorNormalisation(const SyntheticOceanOptions& options);

// Forecast number `issue_day` (0 <= issue_day < days), issued at start + issue_day days.
absl::StatusOr<FlowField> SynthesizeForecast(const SyntheticOceanOptions& options, int issue_day);

// Diagnostics: how many times this process built an ocean (drew the model and the coast factor
// of a grid), the costly set-up every field and uncached normalisation starts with.
int64_t SyntheticOceanBuilds();

}  // namespace hh

#endif  // HITCHHIKE_SERVER_SIM_SYNTH_SYNTHETIC_OCEAN_H_
