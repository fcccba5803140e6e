// One LISIC query (issue 16 §3: <= 2 ms for 30 vessels, <= 50 ms for 300 on one core): pair
// geometry, edge state with hysteresis, blend and the fleet's lambda2; and its parts. Vessels are
// spread on a jittered lattice 4 km apart (a connected fleet), each with its own u_perf; the
// edge state is carried from one query to the next, as the server would.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "server/planning/fleet/flocking.h"
#include "server/planning/fleet/graph_metrics.h"
#include "server/planning/fleet/reactive.h"
#include "server/planning/geo/sphere.h"

namespace {

std::vector<hh::fleet::FleetVesselInput> Fleet(int n) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-800, 800), heading(0, 360);
  const int side = static_cast<int>(std::ceil(std::sqrt(n)));
  std::vector<hh::fleet::FleetVesselInput> v;
  for (int k = 0; k < n; ++k) {
    double lon, lat, lon2, lat2;
    hh::DestinationPoint(-88, 26, 90, (k % side) * 4000 + jitter(rng), &lon, &lat);
    hh::DestinationPoint(lon, lat, 0, (k / side) * 4000 + jitter(rng), &lon2, &lat2);
    v.push_back({.id = "vessel-" + std::to_string(k),
                 .lon_deg = lon2,
                 .lat_deg = lat2,
                 .perf_heading_deg = heading(rng),
                 .perf_thrust_fraction = 1.0,
                 .position_age_s = 600});
  }
  return v;
}

void BM_LisicStep(benchmark::State& state) {
  const auto fleet = Fleet(static_cast<int>(state.range(0)));
  hh::fleet::FlockingOptions o;
  hh::fleet::EdgeState edges;
  double t = 1.8e9;
  for (auto _ : state) {
    auto ans = hh::fleet::LisicHeadings(fleet, t, o, &edges);
    benchmark::DoNotOptimize(ans);
    t += 600;
  }
}
BENCHMARK(BM_LisicStep)->Arg(30)->Arg(300)->Arg(1000)->Unit(benchmark::kMillisecond);

void BM_ReactiveStep(benchmark::State& state) {
  const auto fleet = Fleet(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto ans = hh::fleet::ReactiveHeadings(fleet, 0.1, hh::fleet::ReactiveOptions{});
    benchmark::DoNotOptimize(ans);
  }
}
BENCHMARK(BM_ReactiveStep)->Arg(30)->Arg(300)->Unit(benchmark::kMillisecond);

void BM_PairGeometry(benchmark::State& state) {
  const auto fleet = Fleet(static_cast<int>(state.range(0)));
  std::vector<double> lon, lat;
  for (const auto& v : fleet) {
    lon.push_back(v.lon_deg);
    lat.push_back(v.lat_deg);
  }
  for (auto _ : state) benchmark::DoNotOptimize(hh::fleet::ComputePairGeometry(lon, lat));
}
BENCHMARK(BM_PairGeometry)->Arg(30)->Arg(300)->Unit(benchmark::kMillisecond);

void BM_FiedlerValue(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::vector<hh::fleet::Edge> edges;  // a connected band graph of degree ~8
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < std::min(n, i + 5); ++j) edges.emplace_back(i, j);
  }
  for (auto _ : state) benchmark::DoNotOptimize(hh::fleet::FiedlerValue(n, edges));
}
BENCHMARK(BM_FiedlerValue)->Arg(30)->Arg(300)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
