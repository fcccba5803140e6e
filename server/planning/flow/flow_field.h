// FlowField: a time-varying surface current u (east), v (north) in m/s on a LonLatGrid.
//
// Contract:
// - Arrays are float32, laid out (time, lat, lon) with the grid's row-major index.
// - A node whose u or v is NaN (or non-finite) at ANY time step is land for the whole field; land
//   nodes are obstacles. Their stored velocity is set to 0 so that interpolation near the coast
//   fades to zero, but nothing ever treats land as water: never zero-fill a land mask.
// - Sampling is linear in time and bilinear in space. Times outside [first, last] are held at the
//   nearest slice; callers that must not extrapolate check CoversTime() first.
// - A single-slice field (a daily or monthly mean) is steady: it covers every time, and callers
//   that need a time span for it (a solve's horizon) choose one and say so in their answer.
#ifndef HITCHHIKE_SERVER_PLANNING_FLOW_FLOW_FIELD_H_
#define HITCHHIKE_SERVER_PLANNING_FLOW_FLOW_FIELD_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/geo/lonlat_grid.h"

namespace hh {

struct Velocity {
  double u_mps = 0;  // eastward
  double v_mps = 0;  // northward
};

// Interpolation weights between two time slices: value = (1-w)*slice[k0] + w*slice[k1].
struct TimeBracket {
  int k0 = 0;
  int k1 = 0;
  double w = 0;
};

class FlowField {
 public:
  // Takes ownership of the arrays. times_unix_s must be strictly increasing, sizes must match.
  static absl::StatusOr<FlowField> Create(LonLatGrid grid, std::vector<double> times_unix_s,
                                          std::vector<float> u_mps, std::vector<float> v_mps,
                                          std::string source_id = "");

  const LonLatGrid& grid() const { return grid_; }
  const std::vector<double>& times_unix_s() const { return times_; }
  int num_times() const { return static_cast<int>(times_.size()); }
  const std::string& source_id() const { return source_id_; }
  bool steady() const { return times_.size() == 1; }
  // True when steady, or t is within [first, last] time (to 1e-6 s).
  bool CoversTime(double t_unix_s) const;

  // Node accessors. k is a time index.
  const float* u_slice(int k) const { return u_.data() + k * grid_.size(); }
  const float* v_slice(int k) const { return v_.data() + k * grid_.size(); }
  const std::vector<uint8_t>& land_mask() const { return land_; }
  bool IsLandNode(int i, int j) const { return land_[grid_.index(i, j)] != 0; }
  double land_fraction() const;
  double max_speed_mps() const { return max_speed_mps_; }

  TimeBracket Bracket(double t_unix_s) const;
  // Bilinear/linear sample. Returns false outside the grid.
  bool Sample(double lon_deg, double lat_deg, double t_unix_s, Velocity* out) const;
  // True if the node nearest to (lon, lat) is land, or the point is outside the grid.
  bool IsLandAt(double lon_deg, double lat_deg) const;

  // Adds obstacle nodes (e.g. shallow water) to the land mask. Sizes must match the grid.
  absl::Status AddObstacles(const std::vector<uint8_t>& mask);

 private:
  LonLatGrid grid_;
  std::vector<double> times_;
  std::vector<float> u_, v_;
  std::vector<uint8_t> land_;
  std::string source_id_;
  double max_speed_mps_ = 0;
};

// Resamples onto a regular grid of spacing grid_deg covering the same box. Velocities are
// bilinear; a new node is land if any source node it is interpolated from is land (land may grow
// by up to one source cell, never shrink).
absl::StatusOr<FlowField> ResampleFlow(const FlowField& flow, double grid_deg);
// The flow on any grid inside its node hull, by the same rules (bilinear, land grows).
absl::StatusOr<FlowField> RegridFlow(const FlowField& flow, const LonLatGrid& dst);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_FLOW_FLOW_FIELD_H_
