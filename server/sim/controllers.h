// Heading controllers for the closed-loop simulator, behind sim::Controller.
//
// Contract:
// - NaiveController: full thrust along the initial great-circle bearing to the target centre,
//   recomputed at every step; ignores forecasts.
// - FloatingController: no thrust (drift with the current).
// - ConstantController ("constant"): the same heading and thrust fraction at every step;
//   ignores forecasts. An admissible control: eval's path draw walks a mission's recorded path
//   with it (eval/missions.h), and its test walks it again.
// - MtrController ("ours"): on every forecast arrival, solves multi-time reachability to the
//   target on that forecast from max(issue, now) to the forecast's end; at every step the
//   heading and thrust come from the gradient of that value function (hj/heading.h). Where the
//   value function cannot answer (a time outside it, or no forecast yet) it falls back to the
//   naive heading. With TruthSource it is the best-in-hindsight controller.
// - WaypointController ("waypoint", HJ + tracking): on every forecast arrival, the same
//   multi-time solve as MtrController (one solve per arrival; a forecast with under an hour left
//   keeps the previous plan), then the time-optimal path on that forecast: RK4 at a fixed 600 s
//   step on the FORECAST currents with the thrust from the value function's gradient (naive
//   bearing where it has none), from the last state seen by Decide (the mission start before
//   the first Decide) until the path is inside the target, leaves the forecast's water or the
//   value function ends; waypoints() are its (lon, lat, t) points. At every step it steers at
//   the path point at now + lookahead (linear in time between waypoints, clamped to the path's
//   ends) with full thrust: the heading that makes forecast current + u_max * thrust point the
//   ground velocity at that point (CrabHeadingDeg), or straight at it when none does. Naive
//   without a plan or when the point is within 1 m of the vessel.
// - ClassicHjController ("classic", fixed terminal time): on every forecast arrival, from the
//   last state seen by Decide (the mission start before the first Decide): (a) a multi-time
//   solve gives the earliest arrival T* (QueryPoint arrival_unix_s; the forecast's end when not
//   reachable on it; at least 600 s after the plan's start); (b) a fixed-terminal-time solve
//   backward from T* to the plan's start with terminal value = signed great-circle distance to
//   the target disk's edge (m, negative inside), no frozen set, obstacles kept, kind
//   "running-cost" (zero running cost). Two solves per plan. At every step the heading comes
//   from that value function's gradient (full thrust). A step that starts after T* (not
//   arrived: the forecast was wrong) first re-plans from the current state on the latest
//   forecast (two more solves). Naive where no plan answers: a flat gradient (e.g. J = -r when
//   the centre is reachable before T*), no forecast, or a forecast with under an hour left.
// The HJ controllers take an optional SolveCache (solve_cache.h) shared by the controllers of one
// mission; "solves" counts include cache hits.
// Controllers are single-threaded objects: one per simulated vessel.
#ifndef HITCHHIKE_SERVER_SIM_CONTROLLERS_H_
#define HITCHHIKE_SERVER_SIM_CONTROLLERS_H_

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "server/planning/hj/solver.h"
#include "server/planning/hj/value_function.h"
#include "server/sim/simulator.h"
#include "server/sim/solve_cache.h"

namespace hh::sim {

class NaiveController : public Controller {
 public:
  std::string name() const override { return "naive"; }
  absl::Status OnForecast(const ForecastCycle&, const Mission&) override {
    return absl::OkStatus();
  }
  Control Decide(const VesselState& s, const Mission& m) override;
};

class FloatingController : public Controller {
 public:
  std::string name() const override { return "floating"; }
  absl::Status OnForecast(const ForecastCycle&, const Mission&) override {
    return absl::OkStatus();
  }
  Control Decide(const VesselState&, const Mission&) override { return Control{}; }
};

class ConstantController : public Controller {
 public:
  explicit ConstantController(Control control) : control_(control) {}
  std::string name() const override { return "constant"; }
  absl::Status OnForecast(const ForecastCycle&, const Mission&) override {
    return absl::OkStatus();
  }
  Control Decide(const VesselState&, const Mission&) override { return control_; }

 private:
  Control control_;
};

// The multi-time reachability solve every HJ controller plans with on a forecast arrival: to the
// mission's target on the cycle's forecast, from max(issue, the forecast's start, now) to the
// forecast's end (a steady forecast: to the mission's end). nullptr (and OK) when less than an
// hour is left to plan on. Looked up in / added to `cache` when given. The stranding risk of a
// controller's policy (eval safety) reads the same value function.
absl::StatusOr<std::shared_ptr<const ValueFunction>> PlanMultiTime(const ForecastCycle& cycle,
                                                                   const Mission& m,
                                                                   double now_unix_s,
                                                                   const SolverOptions& solver,
                                                                   SolveCache* cache);

// The heading and thrust from a value function's gradient at the vessel (hj/heading.h); the
// naive control where there is no value function or it gives no heading there.
Control GradientControl(const ValueFunction* vf, const VesselState& s, const Mission& m);

class MtrController : public Controller {
 public:
  explicit MtrController(SolverOptions solver = {}, std::string name = "mtr")
      : solver_(std::move(solver)), name_(std::move(name)) {}
  std::string name() const override { return name_; }
  absl::Status OnForecast(const ForecastCycle& cycle, const Mission& m) override;
  Control Decide(const VesselState& s, const Mission& m) override;
  // Number of plans so far (one per forecast arrival).
  int replans() const { return replans_; }
  void set_solve_cache(std::shared_ptr<SolveCache> cache) { cache_ = std::move(cache); }

 private:
  SolverOptions solver_;
  std::string name_;
  std::shared_ptr<const ValueFunction> vf_;
  std::shared_ptr<SolveCache> cache_;
  double now_unix_s_ = 0;
  int replans_ = 0;
};

// The thrust heading (deg) that makes current (east, north, m/s) + speed * thrust point the
// ground velocity along bearing_deg (clockwise from north) with positive ground speed, taking
// the faster of the two solutions; nullopt when the cross-current exceeds the speed or the
// current pushes back harder than the thrust can make good.
std::optional<double> CrabHeadingDeg(double bearing_deg, double current_east_mps,
                                     double current_north_mps, double speed_mps);

struct Waypoint {
  double lon_deg = 0, lat_deg = 0, t_unix_s = 0;
};

class WaypointController : public Controller {
 public:
  explicit WaypointController(SolverOptions solver = {}, double lookahead_s = 3 * 3600.0)
      : solver_(std::move(solver)), lookahead_s_(lookahead_s) {}
  std::string name() const override { return "waypoint"; }
  absl::Status OnForecast(const ForecastCycle& cycle, const Mission& m) override;
  Control Decide(const VesselState& s, const Mission& m) override;
  // The current plan (empty before the first successful one), first point = its start.
  const std::vector<Waypoint>& waypoints() const { return path_; }
  int solves() const { return solves_; }
  void set_solve_cache(std::shared_ptr<SolveCache> cache) { cache_ = std::move(cache); }

 private:
  SolverOptions solver_;
  std::shared_ptr<SolveCache> cache_;
  double lookahead_s_;
  std::shared_ptr<const FlowField> flow_;  // the forecast the plan was made on
  std::vector<Waypoint> path_;
  std::optional<VesselState> last_;
  int solves_ = 0;
};

class ClassicHjController : public Controller {
 public:
  explicit ClassicHjController(SolverOptions solver = {}) : solver_(std::move(solver)) {}
  std::string name() const override { return "classic"; }
  absl::Status OnForecast(const ForecastCycle& cycle, const Mission& m) override;
  Control Decide(const VesselState& s, const Mission& m) override;
  // T* of the current plan (NaN before the first), and its fixed-terminal-time value function.
  double planned_arrival_unix_s() const { return t_star_; }
  const ValueFunction* fixed_time_value() const { return vf_ ? &*vf_ : nullptr; }
  int solves() const { return solves_; }
  int plans() const { return plans_; }
  void set_solve_cache(std::shared_ptr<SolveCache> cache) { cache_ = std::move(cache); }

 private:
  std::shared_ptr<SolveCache> cache_;
  absl::Status Plan(const VesselState& s, const Mission& m);

  SolverOptions solver_;
  std::optional<ForecastCycle> cycle_;  // the latest forecast
  std::optional<ValueFunction> vf_;
  double t_star_ = std::numeric_limits<double>::quiet_NaN();
  bool spent_ = false;  // the latest forecast cannot give a plan from now on: wait for the next
  std::optional<VesselState> last_;
  int solves_ = 0, plans_ = 0;
};

}  // namespace hh::sim

#endif  // HITCHHIKE_SERVER_SIM_CONTROLLERS_H_
