// Stranding-risk latency (docs/performance.md, "Stranding risk"): one GetStrandingRisk's work on
// a Gulf-of-Mexico-size grid (240 x 150 at 1/12 deg, 5 days of eddies, its eastern fifth land),
// 64 members x 72 h at 10-minute steps from random water starts, with the policy's value function
// already solved: the closed loop (a heading per step) and floating. One thread.
// Also the regional risk map (sim/regional_risk.h) on the same case and a floating answer from it.
// Run: build/bench/risk_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <map>
#include <random>
#include <vector>

#include "bench/eddy_field.h"
#include "server/planning/hj/reach_problem.h"
#include "server/planning/hj/solver.h"
#include "server/sim/regional_risk.h"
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

// The regional map a solve job computes after publishing, with the server's defaults (0.25 deg
// cells, 32 members, 3/5/10-day horizons, 1-hour RK4 steps, starts at 0 and 24 h), on an 8 x 8 deg
// mission box around the case's target (33 x 33 cells): range(0) threads.
LonLatBox MapBox() {
  const LonLatGrid& g = GetCase().flow.grid();
  const double lon = g.lon_deg(g.nlon / 3), lat = g.lat_deg(g.nlat / 2);
  return {lon - 4, lon + 4, lat - 4, lat + 4};
}

const RiskMap& GetMap(int threads) {
  static std::map<int, RiskMap>* maps = new std::map<int, RiskMap>;
  auto it = maps->find(threads);
  if (it != maps->end()) return it->second;
  const Case& c = GetCase();
  sim::RegionalRiskOptions o;
  o.threads = threads;
  auto m = sim::ComputeRiskMap(c.flow, MapBox(), kT0, kT0 + 86400.0, o);
  if (!m.ok()) std::abort();
  return maps->emplace(threads, *std::move(m)).first->second;
}

void BM_RiskMap(benchmark::State& state) {
  const Case& c = GetCase();
  sim::RegionalRiskOptions o;
  o.threads = static_cast<int>(state.range(0));
  size_t bytes = 0, cells = 0;
  for (auto _ : state) {
    auto m = sim::ComputeRiskMap(c.flow, MapBox(), kT0, kT0 + 86400.0, o);
    if (!m.ok()) state.SkipWithError(std::string(m.status().message()).c_str());
    cells = m->grid.size() * m->starts_unix_s.size();
    bytes = 4 * (m->probability.size() + 5 * m->time_to_strand_p50_s.size()) + m->obstacle.size();
    benchmark::DoNotOptimize(m);
  }
  state.counters["cell_starts"] = static_cast<double>(cells);
  state.counters["map_MB"] = bytes / 1e6;
}
BENCHMARK(BM_RiskMap)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

// A floating answer from the map as GetStrandingRisk computes it: the lookup, the unperturbed
// drift over 72 h (1-hour steps) and the nearest obstacle, from random starts in the map box
// (answered_share: those on water that the map answers).
void BM_FloatingRiskFromMap(benchmark::State& state) {
  const Case& c = GetCase();
  const RiskMap& map = GetMap(2);
  std::mt19937 rng(5);
  const LonLatBox box = MapBox();
  std::uniform_real_distribution<double> X(box.lon_min_deg, box.lon_max_deg),
      Y(box.lat_min_deg, box.lat_max_deg);
  int answered = 0, runs = 0;
  for (auto _ : state) {
    const double lon = X(rng), lat = Y(rng);
    auto a = LookupRisk(map, lon, lat, kT0 + 7200, 72 * 3600.0);
    auto tts = sim::ForecastTimeToStrand(
        c.flow, sim::ThrustPolicy(), lon, lat, kT0 + 7200,
        sim::StrandingOptions{.members = 1, .horizon_s = 72 * 3600.0, .dt_s = map.dt_s});
    auto near = sim::FindNearestObstacle(c.flow, lon, lat);
    answered += a.ok();
    ++runs;
    benchmark::DoNotOptimize(a);
    benchmark::DoNotOptimize(tts);
    benchmark::DoNotOptimize(near);
  }
  state.counters["answered_share"] = runs > 0 ? double(answered) / runs : 0;
}
BENCHMARK(BM_FloatingRiskFromMap)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace hh

BENCHMARK_MAIN();
