// ValueFunction: the stored output of a backward HJ solve, as float32 slices at fixed times,
// and point queries on it (value, time-to-reach, metric gradient).
//
// Contract:
// - slices are (time, lat, lon) float32, times ascending from t_start to t_end (the horizon T);
//   4 bytes per node per slice, nothing else per slice.
// - obstacle nodes hold +infinity.
// - For reachability, J <= 0 means reachable and TTR(x, t) = T + J(x, t) - t; J > 0 means the
//   target is out of reach by T and J * meta().gap_speed_mps is the closest approach in metres.
// - Point queries interpolate bilinearly in space (over non-obstacle corners only) and linearly
//   in time. A point is an obstacle only if every node it interpolates from is one, so a vessel
//   in a cell that touches the coast still gets an answer from the water nodes of that cell.
#ifndef HITCHHIKE_SERVER_PLANNING_HJ_VALUE_FUNCTION_H_
#define HITCHHIKE_SERVER_PLANNING_HJ_VALUE_FUNCTION_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/geo/lonlat_grid.h"
#include "server/planning/hj/reach_problem.h"

namespace hh {

struct ValueMeta {
  std::string kind = "reach";
  Objective objective = Objective::kMinimize;
  TargetDisk target;
  double u_max_mps = 0;
  // Reachability: J > 0 is the closest approach over this speed (reach_problem.h). Files written
  // before it existed read back as u_max.
  double gap_speed_mps = 0;
  std::string spatial_scheme;
  std::string time_scheme;
  double cfl = 0;
  std::string forecast_id;
  double created_unix_s = 0;
  double discount_tau_s = 0;  // 0 or inf: none
  // How the planning grid was chosen (box, spacing, refinement), empty if the forecast's own.
  std::string planning_grid;
  // The forecast's node hull when the grid is a planning box cut from it: a point inside it but
  // outside the box cannot reach the target within the horizon (or leaves the operating area).
  std::optional<LonLatBox> forecast_box;
  // The forecast had one time step (a daily mean) and was held steady over the horizon.
  bool steady_currents = false;
  // The obstacles it was solved with besides the forecast's land, in words (the server's
  // per-mission settings: depth threshold, margin, zones); empty when not recorded.
  std::string obstacles;
};

struct MetricGradient {
  double east_per_m = 0;   // dJ/dx_east, value units per metre
  double north_per_m = 0;  // dJ/dy_north
};

class ValueFunction {
 public:
  ValueFunction() = default;
  ValueFunction(LonLatGrid grid, std::vector<double> times_unix_s, std::vector<float> values,
                std::vector<uint8_t> obstacle, ValueMeta meta);
  // A view of arrays owned elsewhere (e.g. a memory-mapped blob); `keepalive` owns them and
  // lives as long as this object. values holds times.size() * grid.size() floats, obstacle
  // grid.size() bytes.
  ValueFunction(LonLatGrid grid, std::vector<double> times_unix_s, std::span<const float> values,
                std::span<const uint8_t> obstacle, ValueMeta meta,
                std::shared_ptr<const void> keepalive);

  const LonLatGrid& grid() const { return grid_; }
  const std::vector<double>& times_unix_s() const { return times_; }
  int num_slices() const { return static_cast<int>(times_.size()); }
  const float* slice(int k) const { return values_.data() + k * grid_.size(); }
  std::span<const float> values() const { return values_; }
  std::span<const uint8_t> obstacle() const { return obstacle_; }
  const ValueMeta& meta() const { return meta_; }
  // The same data (shared, not copied) with other metadata.
  ValueFunction WithMeta(ValueMeta meta) const;
  double t_start() const { return times_.front(); }
  double t_end() const { return times_.back(); }
  bool IsObstacleNode(int i, int j) const { return obstacle_[grid_.index(i, j)] != 0; }

  // Checks that (lon, lat) is in the grid and t in [t_start, t_end].
  absl::Status CheckQuery(double lon_deg, double lat_deg, double t_unix_s) const;
  bool IsObstacleAt(double lon_deg, double lat_deg) const;
  // Interpolated J. +infinity at obstacles. Requires CheckQuery() to pass.
  double ValueAt(double lon_deg, double lat_deg, double t_unix_s) const;
  // Interpolated metric gradient (see docs/numerics.md for the upwind-consistent node rule).
  MetricGradient GradientAt(double lon_deg, double lat_deg, double t_unix_s) const;
  // Node gradient on slice k.
  MetricGradient NodeGradient(int k, int i, int j) const;

 private:
  LonLatGrid grid_;
  std::vector<double> times_;
  // Owns the (immutable) memory the spans point into: the vectors given to the first
  // constructor, or e.g. a mapping. Copies share it.
  std::shared_ptr<const void> keepalive_;
  std::span<const float> values_;
  std::span<const uint8_t> obstacle_;
  ValueMeta meta_;
};

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_HJ_VALUE_FUNCTION_H_
