// ScalarField: a time-varying gridded scalar (sea temperature, nitrate, phosphate, irradiance) on
// a LonLatGrid, as the growth model's inputs arrive from ingest.
//
// Contract:
// - Values are float32, laid out (time, lat, lon) with the grid's row-major index; NaN means no
//   data at that node and time (land, or outside the product).
// - times_unix_s strictly increasing; a single-slice field (a monthly mean, a climatology) is
//   steady and covers every time. Sampling is linear in time, held at the nearest slice outside
//   [first, last], and bilinear in space over the corners that have data (weights renormalised),
//   NaN where none has.
// - `name` is the variable's role ("thetao", "no3", "po4", ...), `units` its unit after decoding
//   (deg C for temperature, mmol m-3 for nutrients, W m-2 for irradiance), `source_id` where it
//   came from (a file, "climatology", "synthetic").
#ifndef HITCHHIKE_SERVER_PLANNING_FLOW_SCALAR_FIELD_H_
#define HITCHHIKE_SERVER_PLANNING_FLOW_SCALAR_FIELD_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/geo/lonlat_grid.h"

namespace hh {

class ScalarField {
 public:
  ScalarField() = default;
  // Fails unless values.size() == times.size() * grid.size() and times strictly increase.
  static absl::StatusOr<ScalarField> Create(LonLatGrid grid, std::vector<double> times_unix_s,
                                            std::vector<float> values, std::string name,
                                            std::string units, std::string source_id = "");

  const LonLatGrid& grid() const { return grid_; }
  const std::vector<double>& times_unix_s() const { return times_; }
  int num_times() const { return static_cast<int>(times_.size()); }
  bool steady() const { return times_.size() == 1; }
  const float* slice(int k) const { return values_.data() + k * grid_.size(); }
  const std::string& name() const { return name_; }
  const std::string& units() const { return units_; }
  const std::string& source_id() const { return source_id_; }
  // Fraction of nodes with data in the first slice.
  double valid_fraction() const;

  TimeBracket Bracket(double t_unix_s) const;
  // NaN outside the grid's hull or where no corner has data.
  double Sample(double lon_deg, double lat_deg, double t_unix_s) const;
  // Spatial sample of slice k (no time interpolation).
  double SampleSlice(int k, double lon_deg, double lat_deg) const;

 private:
  LonLatGrid grid_;
  std::vector<double> times_;
  std::vector<float> values_;
  std::string name_, units_, source_id_;
};

// The same field on `dst` (every slice, bilinear over corners with data); NaN outside the
// source's hull.
absl::StatusOr<ScalarField> RegridScalar(const ScalarField& src, const LonLatGrid& dst);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_FLOW_SCALAR_FIELD_H_
