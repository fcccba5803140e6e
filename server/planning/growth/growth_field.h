// GrowthField: the Net Growth Rate (ngr.h) precomputed on a planning grid and a time axis, for
// the growth value function's running cost (HjProblem::running_cost_at).
//
// Contract:
// - Built from gridded temperature (required), nitrate and phosphate (optional: without them the
//   zonal climatology of climatology.h is used and provenance() says so; or an error when
//   allow_climatology is false) and an optional irradiance field that replaces the clear-sky
//   model. Inputs on any grid are resampled onto the planning grid (scalar_field.h). The
//   irradiance field must have data at every water node and time (else an error naming one).
// - Memory: only the slow factors are cached, per node and per "slow time" (every input time
//   inside [t_start, t_end], plus the two ends; one slice if every input is steady):
//   gain = mu_max * f_T * f_NP and respiration, two float32 each. Light changes hourly and is
//   evaluated per node on the fly from the solar position (clear sky: one table lookup in sin of
//   the elevation). Between slow times gain and respiration are linear in time.
//   A 60 x 40 deg region at 1/6 deg with daily inputs over 90 days holds about 64 MB.
// - NGR(x, t) = gain(x, t) * f_I(x, t) - respiration(x, t), per day; FillPerSecond divides by
//   86400. Land nodes (options.land) hold 0. A water node without input data takes the mean of
//   the water nodes with data within fill_cells cells (coastline mismatch between products);
//   farther from any data it is an error naming the node.
// - Light models: kClearSky (the I_s from the solar elevation at the node and instant),
//   kClearSkyDailyMean (f_I averaged over a full day at the node's latitude and the day's
//   declination: no diurnal cycle, for coarse long-horizon solves whose steps are hours long).
// - Immutable after Build; FillPerSecond and the point queries are safe from any thread (each
//   RunningCost callback owns its threads).
#ifndef HITCHHIKE_SERVER_PLANNING_GROWTH_GROWTH_FIELD_H_
#define HITCHHIKE_SERVER_PLANNING_GROWTH_GROWTH_FIELD_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/common/thread_pool.h"
#include "server/planning/flow/scalar_field.h"
#include "server/planning/geo/lonlat_grid.h"
#include "server/planning/growth/ngr.h"

namespace hh::growth {

enum class LightModel { kClearSky, kClearSkyDailyMean };

struct GrowthInputs {
  const ScalarField* temperature_c = nullptr;      // required (deg C)
  const ScalarField* nitrate_mmolpm3 = nullptr;    // optional
  const ScalarField* phosphate_mmolpm3 = nullptr;  // optional
  const ScalarField* irradiance_wpm2 = nullptr;    // optional: replaces the clear-sky model
};

struct GrowthFieldOptions {
  SpeciesParams species;
  LightModel light = LightModel::kClearSky;
  double t_start_unix_s = 0;
  double t_end_unix_s = 0;
  std::vector<uint8_t> land;  // optional, one per node (1 = land: needs no data)
  int fill_cells = 3;
  bool allow_climatology = true;
};

struct GrowthProvenance {
  std::string species;
  std::string temperature;  // source ids, or the climatology's name
  std::string nitrate;
  std::string phosphate;
  std::string light;
  bool nutrients_from_climatology = false;
  size_t filled_nodes = 0;  // water nodes filled from neighbours
  int slow_times = 0;
};

class GrowthField {
 public:
  static absl::StatusOr<std::shared_ptr<const GrowthField>> Build(
      const LonLatGrid& grid, const GrowthInputs& inputs, const GrowthFieldOptions& options);

  const LonLatGrid& grid() const { return grid_; }
  const GrowthProvenance& provenance() const { return provenance_; }
  const SpeciesParams& species() const { return species_; }
  const std::vector<double>& slow_times_unix_s() const { return times_; }
  // The span it was built for (options.t_start_unix_s, t_end_unix_s).
  double t_start_unix_s() const { return t_start_; }
  double t_end_unix_s() const { return t_end_; }
  size_t bytes() const;

  // NGR in s^-1 at every node at time t (l[c], c = grid index; land 0). With a pool, rows are
  // split over its threads.
  void FillPerSecond(double t_unix_s, double* l, ThreadPool* pool = nullptr) const;
  double NgrPerDayAtNode(int i, int j, double t_unix_s) const;
  // At a point: gain and respiration bilinear over the water nodes around it, light exact there.
  // NaN outside the grid or on land.
  double NgrPerDayAt(double lon_deg, double lat_deg, double t_unix_s) const;
  // The light factor f_I at a point and time under this field's light model.
  double LightFactorAt(double lon_deg, double lat_deg, double t_unix_s) const;

  // The longest solver step (s) that resolves this field's light: 900 s when light has a diurnal
  // cycle (clear sky, or an irradiance field with more than one time per day), where RK3's
  // Simpson rule over a step of the cycle's kinks (sunrise, I_s reaching 0 at 9.6 deg) errs by
  // about 0.05 % of the day's growth (0.5 % at 47 min); 0 (no limit) for daily-mean light.
  double max_step_s() const;

  // For HjProblem::running_cost_at: FillPerSecond on `threads` threads of its own (copies of the
  // callback share them; safe to call from concurrent solves).
  std::function<void(double, double*)> RunningCost(int threads) const;

 private:
  GrowthField() = default;
  void FillRows(double t, int j0, int j1, double* l) const;
  double FastLight(double sin_elevation) const;

  std::shared_ptr<const GrowthField> self() const { return self_.lock(); }

  LonLatGrid grid_;
  SpeciesParams species_;
  LightModel light_ = LightModel::kClearSky;
  std::vector<double> times_;
  double t_start_ = 0, t_end_ = 0;
  std::vector<float> gain_, resp_;  // (slow time, node), per day
  std::vector<uint8_t> land_;
  std::vector<double> sin_lat_, cos_lat_;
  std::vector<double> light_table_;
  std::vector<double> cos_day_;  // cos of the daily-mean light's hour angles  // f_I at
                                 // sin(elevation) = k / (size - 1)
  std::shared_ptr<const ScalarField> irradiance_;  // on grid_, if given
  GrowthProvenance provenance_;
  std::weak_ptr<const GrowthField> self_;
};

}  // namespace hh::growth

#endif  // HITCHHIKE_SERVER_PLANNING_GROWTH_GROWTH_FIELD_H_
