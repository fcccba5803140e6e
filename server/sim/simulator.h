// Closed-loop simulator: one vessel integrated on the TRUE currents while its
// controller sees only the forecasts issued so far.
//
// Contract:
// - State: lon/lat in degrees, time in unix seconds (UTC), a status, and an optional seaweed
//   mass (carried, not modelled here).
// - Integration: classic RK4 on the truth at a fixed step (default 600 s), the control (heading,
//   thrust fraction of u_max) held constant over the step. Thrust and current add as velocities
//   in the local east/north frame; positions advance on the sphere (R = 6371 km).
// - Forecasts: cycles are issued at `forecast_hour_utc` every `forecast_interval_s`. The cycle
//   issued at or before the start is delivered before the first decision; every later cycle is
//   delivered before the first decision at a time >= its issue time, never earlier. Each
//   delivery calls Controller::OnForecast (a replan); Decide is called at every step. A cycle
//   with the same id as the one delivered last (a source that lacks a cycle returns the newest
//   older one) is not delivered again.
// - Status, checked after every step, in this order: stranded when the new position is land or
//   an obstacle of the truth (the first step that enters land, not later); out of domain when
//   the truth cannot be sampled there (outside its grid or time span); success when the
//   great-circle distance to the target centre is <= its radius (the arrival time is
//   interpolated linearly in distance along the step); timeout at start + t_max.
// - Deterministic: no randomness, no threads; the same inputs give the same track bit for bit.
#ifndef HITCHHIKE_SERVER_SIM_SIMULATOR_H_
#define HITCHHIKE_SERVER_SIM_SIMULATOR_H_

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/hj/reach_problem.h"

namespace hh::sim {

// How a track ended, or kRunning while it has not: the one status of the simulator and the closed
// loop (closed_loop.h). The ends come first, so that static_cast<int> of an end indexes an array
// of four.
enum class Status { kSuccess, kTimeout, kStranded, kOutOfDomain, kRunning };
std::string StatusName(Status s);  // "success", "timeout", "stranded", "out-of-domain", "running"

struct VesselState {
  double lon_deg = 0, lat_deg = 0, t_unix_s = 0;
  Status status = Status::kRunning;
  double seaweed_mass = std::numeric_limits<double>::quiet_NaN();
};

struct Control {
  double heading_deg = 0;      // clockwise from true north
  double thrust_fraction = 0;  // of u_max, in [0, 1]
};

struct Mission {
  double start_lon_deg = 0, start_lat_deg = 0, start_unix_s = 0;
  TargetDisk target;
  double u_max_mps = 0.1;
  double t_max_s = 150 * 3600.0;
};

// One forecast cycle as the controller sees it.
struct ForecastCycle {
  std::string id;
  double issue_unix_s = 0;
  std::shared_ptr<const FlowField> flow;
};

// Gives the cycle issued at a time (the simulator asks only for times on the schedule).
class ForecastSource {
 public:
  virtual ~ForecastSource() = default;
  virtual absl::StatusOr<ForecastCycle> CycleIssuedAt(double issue_unix_s) = 0;
};

// The persistence forecast: the truth's field at issue time held constant over
// [issue, issue + horizon], on the truth's grid and land mask, with slices every step_s.
absl::StatusOr<FlowField> PersistenceForecast(const FlowField& truth, double issue_unix_s,
                                              double horizon_s, double step_s = 3 * 3600.0);

// Persistence forecasts derived from a truth, one per issue time.
class PersistenceSource : public ForecastSource {
 public:
  PersistenceSource(std::shared_ptr<const FlowField> truth, double horizon_s)
      : truth_(std::move(truth)), horizon_s_(horizon_s) {}
  absl::StatusOr<ForecastCycle> CycleIssuedAt(double issue_unix_s) override;

 private:
  std::shared_ptr<const FlowField> truth_;
  double horizon_s_;
};

// Every issue time equals the truth ("perfect forecast"): for tests and best-in-hindsight.
class TruthSource : public ForecastSource {
 public:
  explicit TruthSource(std::shared_ptr<const FlowField> truth) : truth_(std::move(truth)) {}
  absl::StatusOr<ForecastCycle> CycleIssuedAt(double issue_unix_s) override;

 private:
  std::shared_ptr<const FlowField> truth_;
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual std::string name() const = 0;
  // A new forecast cycle arrived; replan on it.
  virtual absl::Status OnForecast(const ForecastCycle& cycle, const Mission& mission) = 0;
  // The control to hold over the next step.
  virtual Control Decide(const VesselState& state, const Mission& mission) = 0;
};

struct SimOptions {
  double dt_s = 600;
  int forecast_hour_utc = 0;
  double forecast_interval_s = 86400;
};

struct TrackSample {
  double lon_deg = 0, lat_deg = 0, t_unix_s = 0;
  Control control;  // applied over the step that starts here (zero at the last sample)
};

struct Result {
  Status status = Status::kRunning;
  std::vector<TrackSample> track;
  double arrival_unix_s = std::numeric_limits<double>::quiet_NaN();
  // Closest great-circle distance to the target disk's edge (0 once inside).
  double min_distance_m = std::numeric_limits<double>::infinity();
  std::vector<double> forecast_issues_seen;  // issue times of the cycles delivered, in order
};

// What the evaluation's records and the what-if results keep of a run: its end (the arrival,
// else the last sample) and its track thinned to one sample every interval_s (0: every sample),
// the first and last samples always kept.
struct RunOutline {
  double end_unix_s = 0;
  std::vector<TrackSample> track;
};
RunOutline OutlineRun(const Result& result, double interval_s);

// Issue times of the schedule from the last one at or before t0 up to t1.
std::vector<double> IssueTimes(double t0_unix_s, double t1_unix_s, const SimOptions& options);

absl::StatusOr<Result> Simulate(const Mission& mission, const FlowField& truth,
                                ForecastSource& forecasts, Controller& controller,
                                const SimOptions& options = {});

}  // namespace hh::sim

#endif  // HITCHHIKE_SERVER_SIM_SIMULATOR_H_
