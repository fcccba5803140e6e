// The growth value function (issue 15 §2, seed eq. 4.6 and §6.2): single-level and two-level
// (coarse long-horizon + fine regional) backward solves of the running-cost HJ problem with the
// Net Growth Rate as running cost, and growth-optimal headings from them.
//
// Sign convention: J is MAXIMISED and positive means growth.
//   J(x, t) = max_u [ int_t^T e^{-(s-t)/tau} NGR(x(s), s) ds + e^{-(T-t)/tau} J_T(x(T)) ]
// with NGR in s^-1, |u| <= u_max, dx/dt = v(x, t) + u. Without discount (tau = infinity) J is the
// log of the mass ratio: the expected final mass under the optimal policy is m0 * exp(J(x0, t0)),
// and a constant NGR g gives J = g * (T - t) (the "V = -g T" is the same value under the
// minimisation convention; here J = +g T). With a discount J is the discounted objective, not a
// mass; the mass along the policy comes from simulating it.
//
// Two levels (seed Fig. 6.1):
// - coarse: the growth region at ~1/6 deg on monthly-average currents, from the forecast end T_FC
//   to the harvest T_ext, terminal value 0;
// - fine: a window (default 10 deg box) at ~1/12 deg on the forecast, from now to T_FC, terminal
//   value = the coarse value at T_FC, bilinear over the coarse water nodes.
// With a discount the coarse value is discounted from T_FC and the fine solve discounts it by
// e^{-(T_FC - t)/tau}, so the two levels compose into one discounted objective from t.
//
// Boundaries: the solver's domain edge is a wall where the optimal motion points out of the
// domain (the values beyond are taken equal to the edge node's: no information enters from
// outside) and linear extrapolation of the interior where it points in (solver.h). A vessel is
// thus kept inside the window: the value neither gains growth from outside the window nor loses
// any it could earn inside it. A constant NGR g gives J = g (T - t) exactly at every node, edge
// nodes included, and a spatially uniform, time-varying NGR the same value at every node (its
// time integral, to the accuracy of RK3's quadrature) (tests/hj_growth_test.cc). Steps are capped
// to resolve a diurnal light cycle (SolveGrowth).
#ifndef HITCHHIKE_SERVER_PLANNING_HJ_GROWTH_SOLVE_H_
#define HITCHHIKE_SERVER_PLANNING_HJ_GROWTH_SOLVE_H_

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/geo/lonlat_grid.h"
#include "server/planning/growth/growth_field.h"
#include "server/planning/hj/reach_problem.h"
#include "server/planning/hj/solver.h"
#include "server/planning/hj/value_function.h"

namespace hh {

struct GrowthProblemSpec {
  double u_max_mps = 0;
  double t_start_unix_s = 0;
  double t_end_unix_s = 0;
  double discount_tau_s = std::numeric_limits<double>::infinity();
  std::vector<double> terminal_value;  // J_T per node of the flow's grid; empty: 0
};

// The growth field of a solve on `flow`'s grid, its land taken from the flow (land needs no
// input data): GrowthField::Build with options.land = flow.land_mask().
absl::StatusOr<std::shared_ptr<const growth::GrowthField>> GrowthFieldFor(
    const FlowField& flow, const growth::GrowthInputs& inputs, growth::GrowthFieldOptions options);

// The running-cost problem (kind "running-cost", kMaximize) on the flow's grid: obstacles = the
// flow's land, l = growth.RunningCost(cost_threads). Fails when the growth field is not on the
// flow's grid or its span does not cover [t_start, t_end], the flow does not cover it, u_max < 0,
// tau <= 0, or the terminal value has the wrong size or a non-finite water node.
absl::StatusOr<HjProblem> MakeGrowthProblem(const FlowField& flow,
                                            const growth::GrowthField& growth,
                                            const GrowthProblemSpec& spec, int cost_threads = 1);

// MakeGrowthProblem + SolveBackward (the running cost uses options.threads threads). Unless
// options.max_step_s is set, steps are at most growth.max_step_s() (900 s under a diurnal light
// cycle, unlimited for daily-mean light).
absl::StatusOr<ValueFunction> SolveGrowth(const FlowField& flow, const growth::GrowthField& growth,
                                          const GrowthProblemSpec& spec,
                                          const SolverOptions& options,
                                          SolveStats* stats = nullptr);

// A regular grid over `box` at `spacing_deg` (the box's corners are nodes when the spacing
// divides it; otherwise the grid stops at the last node inside).
absl::StatusOr<LonLatGrid> GrowthGrid(const LonLatBox& box, double spacing_deg);

// A farm cluster's fine window: a square box of side `side_deg` centred on (lon, lat), clipped
// to `region` (the coarse growth region) so that the coarse value covers it.
absl::StatusOr<LonLatBox> FineWindow(double lon_deg, double lat_deg, double side_deg,
                                     const LonLatBox& region);

// J of `vf` at time t on every node of `dst` (bilinear over vf's water nodes, value_function.h).
// Water nodes of dst (dst_obstacle == 0) whose corners are all obstacles in vf take the nearest vf
// water node within two of vf's cells; beyond that, or outside vf's grid or times, it fails.
absl::StatusOr<std::vector<double>> InterpolateValueOnto(const ValueFunction& vf, double t_unix_s,
                                                         const LonLatGrid& dst,
                                                         const std::vector<uint8_t>& dst_obstacle);

struct TwoLevelGrowthSpec {
  double u_max_mps = 0;
  double t_now_unix_s = 0;
  double t_forecast_end_unix_s = 0;  // T_FC
  double t_harvest_unix_s = 0;       // T_ext
  double discount_tau_s = std::numeric_limits<double>::infinity();
};

// Checks a spec: harvest after now (InvalidArgument "harvest time ... is not after now"), forecast
// end after now, positive tau, u_max >= 0.
absl::Status ValidateTwoLevelSpec(const TwoLevelGrowthSpec& spec);

// The coarse level: on `averages` (on the coarse grid; a steady monthly mean or a series of
// means covering [T_FC, T_ext]), from T_FC to the harvest, terminal 0. FailedPrecondition when the
// harvest is not after T_FC (then the fine solve alone reaches the harvest).
absl::StatusOr<ValueFunction> SolveCoarseGrowth(const FlowField& averages,
                                                const growth::GrowthField& growth,
                                                const TwoLevelGrowthSpec& spec,
                                                const SolverOptions& options,
                                                SolveStats* stats = nullptr);

// The fine level: on `forecast` (on the fine window's grid), from now to min(T_FC, harvest).
// Terminal value: the coarse value at T_FC interpolated onto the window when the harvest is
// after T_FC (coarse required; InvalidArgument if null, or if its span does not start at or
// before T_FC), else 0.
absl::StatusOr<ValueFunction> SolveFineGrowth(
    const FlowField& forecast, const growth::GrowthField& growth, const ValueFunction* coarse,
    const TwoLevelGrowthSpec& spec, const SolverOptions& options, SolveStats* stats = nullptr);

struct GrowthAnswer {
  double value = 0;       // J at the point and time (log mass ratio without discount)
  double mass_ratio = 0;  // exp(J): expected final mass / current mass (no discount)
  std::optional<double> heading_deg;
  double thrust_fraction = 0;
  std::string level;  // "fine" or "coarse": which value answered
  std::string note;
};

// The growth-optimal heading u* = +u_max * grad J / |grad J| (heading.h, maximisation) and the
// value at (lon, lat, t): from `fine` while t is inside its span and the point inside its grid,
// else from `coarse` (may be null); a point outside the fine window before the coarse value's
// start (T_FC) is answered from the coarse value at T_FC, and `note` says so (the value then
// leaves out the growth until T_FC). OutOfRange when neither covers the point and time.
absl::StatusOr<GrowthAnswer> QueryGrowth(const ValueFunction& fine, const ValueFunction* coarse,
                                         double lon_deg, double lat_deg, double t_unix_s);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_HJ_GROWTH_SOLVE_H_
