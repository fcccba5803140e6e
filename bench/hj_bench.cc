// Solver benchmarks (issue: planning core, section 6). Reports wall time per solve and
// cell-stage updates per second for the Gulf-of-Mexico-size case and the North-Atlantic-size
// case, per scheme and thread count. Run: build/bench/hj_bench --benchmark_repetitions=5
// --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <map>
#include <memory>
#include <random>
#include <tuple>

#include "absl/strings/str_format.h"
#include "bench/eddy_field.h"
#include "server/ingest/bathy/distance.h"
#include "server/planning/hj/avoid.h"
#include "server/planning/hj/heading.h"
#include "server/planning/hj/mission_solve.h"
#include "server/planning/hj/reach_problem.h"
#include "server/planning/hj/solver.h"

namespace hh {
namespace {

constexpr double kT0 = 1704067200.0;

struct Case {
  std::unique_ptr<FlowField> flow;
  std::unique_ptr<HjProblem> problem;
};

// 0: Gulf of Mexico size, 240 x 150 at 1/12 deg. 1: North Atlantic size, 1441 x 661.
const Case& GetCase(int which) {
  static std::map<int, Case> cache;
  auto it = cache.find(which);
  if (it != cache.end()) return it->second;
  const double d = 1.0 / 12.0;
  const LonLatGrid g = which == 0 ? *LonLatGrid::Create(-98.0, 18.0, d, d, 240, 150)
                                  : *LonLatGrid::Create(-100.0, 10.0, d, d, 1441, 661);
  Case c;
  c.flow =
      std::make_unique<FlowField>(*bench::EddyField(g, kT0, 5.0, 2.0, which == 0 ? 40 : 400, 7));
  const TargetDisk target{g.lon_deg(g.nlon / 2), g.lat_deg(g.nlat / 2), 20e3};
  c.problem =
      std::make_unique<HjProblem>(*MakeReachProblem(*c.flow, target, 0.1, kT0, 5 * 86400.0));
  return cache.emplace(which, std::move(c)).first->second;
}

void BM_Solve(benchmark::State& state) {
  const Case& c = GetCase(static_cast<int>(state.range(0)));
  SolverOptions o;
  o.scheme = static_cast<SpatialScheme>(state.range(1));
  o.time_scheme = o.scheme == SpatialScheme::kFirstOrder ? TimeScheme::kRk1 : TimeScheme::kRk3;
  o.threads = static_cast<int>(state.range(2));
  int64_t updates = 0;
  SolveStats st;
  size_t slice_bytes = 0;
  for (auto _ : state) {
    auto vf = SolveBackward(*c.problem, *c.flow, o, &st);
    if (!vf.ok()) state.SkipWithError(std::string(vf.status().message()).c_str());
    updates += st.cell_stage_updates;
    slice_bytes = vf->values().size() * sizeof(float) / vf->num_slices() / vf->grid().size();
    benchmark::DoNotOptimize(vf);
  }
  state.counters["cell_stage_updates_per_s"] =
      benchmark::Counter(static_cast<double>(updates), benchmark::Counter::kIsRate);
  state.counters["steps"] = st.steps;
  state.counters["bytes_per_cell_per_slice"] = static_cast<double>(slice_bytes);
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  state.counters["peak_rss_mb"] = static_cast<double>(ru.ru_maxrss) / 1024.0;
  state.SetLabel(SchemeName(o.scheme) + "/" + SchemeName(o.time_scheme) +
                 (state.range(0) == 0 ? " gom-240x150" : " natl-1441x661"));
}

// One heading/TTR answer from a solved GoM value function (what a server request will cost
// in-process): random water points and times.
void BM_QueryPoint(benchmark::State& state) {
  const Case& c = GetCase(0);
  static const ValueFunction vf = *SolveBackward(*c.problem, *c.flow, SolverOptions{});
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(0, 1);
  const LonLatGrid& g = vf.grid();
  for (auto _ : state) {
    const double lon = g.lon0_deg + U(rng) * (g.lon_max_deg() - g.lon0_deg);
    const double lat = g.lat0_deg + U(rng) * (g.lat_max_deg() - g.lat0_deg);
    const double t = vf.t_start() + U(rng) * (vf.t_end() - vf.t_start());
    auto a = QueryPoint(vf, lon, lat, t);
    benchmark::DoNotOptimize(a);
  }
}
BENCHMARK(BM_QueryPoint)->Unit(benchmark::kNanosecond);

// One mission as plan, the server and the evaluation solve it (SolveReach): the planning grid
// cut from the forecast by the speed bound and refined for the target, then the solve. Reports
// the planning grid's nodes and the value function's size: the memory a mission costs. Cases:
// range(0) as GetCase, range(1) the target radius in km, range(2) the horizon in hours,
// range(3) the planning grid's minimum target radius in cells, range(4) 1 with the nested TTR
// caps (the default), 0 without.
void BM_MissionSolve(benchmark::State& state) {
  const Case& c = GetCase(static_cast<int>(state.range(0)));
  const LonLatGrid& g = c.flow->grid();
  const TargetDisk target{g.lon_deg(g.nlon / 2), g.lat_deg(g.nlat / 2),
                          static_cast<double>(state.range(1)) * 1e3};
  SolverOptions o;
  o.scheme = SpatialScheme::kWeno3;
  o.nested_ttr_caps = state.range(4) != 0;
  PlanningGridOptions grid;
  grid.min_target_cells = static_cast<double>(state.range(3));
  size_t nodes = 0, value_bytes = 0;
  for (auto _ : state) {
    auto vf = SolveReach(*c.flow, target, 0.1, kT0, state.range(2) * 3600.0, o, grid);
    if (!vf.ok()) {
      state.SkipWithError(std::string(vf.status().message()).c_str());
      break;
    }
    nodes = vf->grid().size();
    value_bytes = vf->values().size() * sizeof(float);
    benchmark::DoNotOptimize(vf);
  }
  state.counters["planning_nodes"] = static_cast<double>(nodes);
  state.counters["value_mb"] = static_cast<double>(value_bytes) / 1e6;
  state.SetLabel(absl::StrFormat(
      "%s r=%d km %d h, >= %d cells%s", state.range(0) == 0 ? "gom" : "natl", state.range(1),
      state.range(2), state.range(3), state.range(4) ? ", nested caps" : ""));
}
BENCHMARK(BM_MissionSolve)
    ->ArgsProduct({{0}, {20}, {120}, {2}, {0, 1}})
    ->ArgsProduct({{1}, {20}, {120}, {2}, {0, 1}})
    ->ArgsProduct({{1}, {11}, {72}, {2}, {0, 1}})
    ->ArgsProduct({{0, 1}, {20}, {120}, {4}, {0}})
    ->Args({1, 11, 72, 4, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The inevitable set as the server adds it to every mission (solve_publisher.cc): the avoid
// solve on the forecast's spacing, first order, RK1, 3-hourly slices, 5 days; its eastern fifth
// land, so that the clearance is finite. Compare with BM_MissionSolve/0/20/120/2/1.
void BM_AvoidSolve(benchmark::State& state) {
  const Case& c = GetCase(0);
  const LonLatGrid& g = c.flow->grid();
  FlowField flow = *c.flow;
  std::vector<uint8_t> land(g.size(), 0);
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 4 * g.nlon / 5; i < g.nlon; ++i) land[g.index(i, j)] = 1;
  }
  if (!flow.AddObstacles(land).ok()) state.SkipWithError("obstacles");
  const std::vector<double> clearance = AvoidClearanceM(flow, DistanceToObstacleKm(g, land));
  SolverOptions o;
  o.scheme = SpatialScheme::kFirstOrder;
  o.time_scheme = TimeScheme::kRk1;
  o.output_interval_s = 3 * 3600.0;
  for (auto _ : state) {
    auto vf = SolveAvoid(flow, clearance, 0.1, kT0, 5 * 86400.0, o);
    if (!vf.ok()) state.SkipWithError(std::string(vf.status().message()).c_str());
    benchmark::DoNotOptimize(vf);
  }
  state.SetLabel("gom 240x150, first/rk1, 3-hourly");
}
BENCHMARK(BM_AvoidSolve)->Unit(benchmark::kMillisecond)->UseRealTime();

void GomArgs(benchmark::internal::Benchmark* b) {
  for (int s : {0, 2, 3}) {
    for (int t : {1, 2}) b->Args({0, s, t});
  }
}

BENCHMARK(BM_Solve)->Apply(GomArgs)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Solve)
    ->Args({1, 2, 2})
    ->Args({1, 3, 2})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace
}  // namespace hh

BENCHMARK_MAIN();
