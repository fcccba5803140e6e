// Stranding-risk latency (docs/performance.md, "Stranding risk"): one GetStrandingRisk's work on
// a Gulf-of-Mexico-size grid (240 x 150 at 1/12 deg, 5 days of eddies, its eastern fifth land),
// 64 members x 72 h at 10-minute steps from random water starts, with the policy's value function
// already solved: the closed loop (a heading per step) and floating. One thread.
// Run: build/bench/risk_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "bench/eddy_field.h"
#include "server/planning/hj/reach_problem.h"
#include "server/planning/hj/solver.h"
#include "server/sim/stranding.h"

namespace hh {
namespace {

constexpr double kT0 = 1704067200.0;

struct Case {
  FlowField flow;
  ValueFunction vf;
};

const Case& GetCase() {
  static const Case* c = [] {
    const double d = 1.0 / 12.0;
    const LonLatGrid g = *LonLatGrid::Create(-98.0, 18.0, d, d, 240, 150);
    FlowField flow = *bench::EddyField(g, kT0, 5.0, 2.0, 40, 7);
    std::vector<uint8_t> coast(g.size(), 0);
    for (int j = 0; j < g.nlat; ++j) {
      for (int i = g.nlon * 4 / 5; i < g.nlon; ++i) coast[g.index(i, j)] = 1;
    }
    if (!flow.AddObstacles(coast).ok()) std::abort();
    const TargetDisk target{g.lon_deg(g.nlon / 3), g.lat_deg(g.nlat / 2), 20e3};
    const HjProblem p = *MakeReachProblem(flow, target, 0.1, kT0, 5 * 86400.0);
    SolverOptions o;
    o.scheme = SpatialScheme::kWeno3;
    ValueFunction vf = *SolveBackward(p, flow, o);
    return new Case{std::move(flow), std::move(vf)};
  }();
  return *c;
}

void BM_StrandingRisk(benchmark::State& state) {
  const Case& c = GetCase();
  const bool closed_loop = state.range(0) == 1;
  const LonLatGrid& g = c.flow.grid();
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> I(0, g.nlon * 4 / 5 - 1), J(0, g.nlat - 1);
  const sim::ThrustPolicy policy =
      closed_loop ? sim::ValueFunctionPolicy(c.vf, 0.1) : sim::ThrustPolicy();
  int stranded = 0, left = 0, runs = 0;
  for (auto _ : state) {
    const double lon = g.lon_deg(I(rng)), lat = g.lat_deg(J(rng));
    const sim::ErrorModel errors = sim::FourierErrorModel(0.2, runs, lon, lat, kT0 + 3600, 64);
    auto r = sim::EstimateStrandingRisk(c.flow, policy, errors, lon, lat, kT0 + 3600,
                                        sim::StrandingOptions{});
    if (!r.ok()) state.SkipWithError(std::string(r.status().message()).c_str());
    stranded += r->stranded;
    left += r->left_domain;
    ++runs;
    benchmark::DoNotOptimize(r);
  }
  state.counters["stranded_share"] = runs > 0 ? double(stranded) / (64.0 * runs) : 0;
  state.counters["left_domain_share"] = runs > 0 ? double(left) / (64.0 * runs) : 0;
  state.SetLabel(closed_loop ? "closed-loop 64x72h" : "floating 64x72h");
}
BENCHMARK(BM_StrandingRisk)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hh

BENCHMARK_MAIN();
