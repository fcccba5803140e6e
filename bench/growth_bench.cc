// Growth value function benchmarks (issue 15 §3, docs/performance.md "Growth"):
// - BM_CoarseGrowth/<u_max cm/s>: the coarse level, a 60 x 40 deg region (60 W - 0, 10 S - 30 N)
//   at 1/6 deg (361 x 241 nodes) over 90 days, on four monthly-mean eddy currents (peak 0.4 m/s)
//   with synthetic monthly BGC at 1/4 deg (upwelling zones), daily-mean light, output daily;
// - BM_FineGrowth/<u_max cm/s>: the fine level, a 10 deg box at 1/12 deg (121 x 121) over 5 days
//   on a 3-hourly eddy forecast (peak 1.5 m/s), clear-sky hourly light (steps <= 900 s),
//   terminal value from a coarse solve interpolated (included in the time);
// both on 2 threads; BM_FillPerSecond: one running-cost fill on the coarse grid, one thread.
// Counters: steps, the growth field's and the value's bytes, peak RSS of the
// process (setup included).
// Run: build/bench/growth_bench --benchmark_filter=Fine --benchmark_repetitions=5
//        --benchmark_report_aggregates_only=true
//      build/bench/growth_bench --benchmark_filter=Coarse   (one run each: about a minute)
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <memory>

#include "bench/eddy_field.h"
#include "server/planning/growth/growth_field.h"
#include "server/planning/hj/growth_solve.h"
#include "server/sim/synth/synth_bgc.h"

namespace hh {
namespace {

constexpr double kT0 = 1717200000;  // 2024-06-01T00:00:00Z
constexpr double kDay = 86400;

double PeakRssMb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;
}

// Monthly means: one eddy field per month (a different draw each), steady within the month and
// linear between the mid-month stamps.
FlowField MonthlyMeans(const LonLatGrid& g, int months, double peak_mps) {
  std::vector<double> times;
  std::vector<float> u, v;
  for (int m = 0; m < months; ++m) {
    const FlowField f = *bench::EddyField(g, kT0, 0.0, peak_mps, 300, 11 + m);
    times.push_back(kT0 + (m + 0.5) * 30 * kDay);
    u.insert(u.end(), f.u_slice(0), f.u_slice(0) + g.size());
    v.insert(v.end(), f.v_slice(0), f.v_slice(0) + g.size());
  }
  // Cover [T_FC, T_ext] entirely: first and last means held to the span's ends.
  times.front() = kT0;
  times.back() = std::max(times.back(), kT0 + 95 * kDay);
  return *FlowField::Create(g, std::move(times), std::move(u), std::move(v), "monthly-means");
}

std::shared_ptr<const growth::GrowthField> Field(const LonLatBox& box, double t0, double t1,
                                                 growth::LightModel light, const LonLatGrid& grid) {
  SynthBgcOptions o;
  o.lon0_deg = box.lon_min_deg;
  o.lon1_deg = box.lon_max_deg;
  o.lat0_deg = box.lat_min_deg;
  o.lat1_deg = box.lat_max_deg;
  o.resolution_deg = 0.25;
  o.start_unix_s = kT0;
  o.steps = 4;
  o.upwelling_zones = 12;
  const SynthBgc bgc = *SynthesizeBgc(o);
  growth::GrowthFieldOptions go;
  go.species = *growth::SpeciesPreset("tropical");
  go.light = light;
  go.t_start_unix_s = t0;
  go.t_end_unix_s = t1;
  return *growth::GrowthField::Build(
      grid, {&bgc.temperature_c, &bgc.nitrate_mmolpm3, &bgc.phosphate_mmolpm3, nullptr}, go);
}

void BM_CoarseGrowth(benchmark::State& state) {
  const LonLatBox region{-60, 0, -10, 30};
  const LonLatGrid g = *GrowthGrid(region, 1.0 / 6);
  const FlowField means = MonthlyMeans(g, 4, 0.4);
  TwoLevelGrowthSpec spec;
  spec.u_max_mps = state.range(0) / 100.0;
  spec.t_now_unix_s = kT0 - 5 * kDay;
  spec.t_forecast_end_unix_s = kT0;
  spec.t_harvest_unix_s = kT0 + 90 * kDay;
  auto field = Field(region, spec.t_forecast_end_unix_s, spec.t_harvest_unix_s,
                     growth::LightModel::kClearSkyDailyMean, g);
  SolverOptions o;
  o.threads = 2;
  o.output_interval_s = kDay;
  SolveStats st;
  size_t value_bytes = 0;
  for (auto _ : state) {
    auto vf = SolveCoarseGrowth(means, *field, spec, o, &st);
    if (!vf.ok()) {
      state.SkipWithError(std::string(vf.status().message()).c_str());
      break;
    }
    value_bytes = vf->values().size() * sizeof(float);
    benchmark::DoNotOptimize(vf);
  }
  state.counters["nodes"] = static_cast<double>(g.size());
  state.counters["steps"] = st.steps;
  state.counters["growth_field_mb"] = static_cast<double>(field->bytes()) / 1e6;
  state.counters["value_mb"] = static_cast<double>(value_bytes) / 1e6;
  state.counters["peak_rss_mb"] = PeakRssMb();
}

void BM_FineGrowth(benchmark::State& state) {
  const LonLatBox region{-35, -15, 0, 20};
  const LonLatBox window = *FineWindow(-25, 10, 10, region);
  const LonLatGrid g = *GrowthGrid(window, 1.0 / 12);
  TwoLevelGrowthSpec spec;
  spec.u_max_mps = state.range(0) / 100.0;
  spec.t_now_unix_s = kT0;
  spec.t_forecast_end_unix_s = kT0 + 5 * kDay;
  spec.t_harvest_unix_s = kT0 + 30 * kDay;
  // The terminal: a coarse value over a 20 deg region (set-up, not timed).
  const LonLatGrid cg = *GrowthGrid(region, 1.0 / 6);
  const FlowField means = MonthlyMeans(cg, 2, 0.4);
  SolverOptions co;
  co.threads = 2;
  co.output_interval_s = kDay;
  const ValueFunction coarse =
      *SolveCoarseGrowth(means,
                         *Field(region, spec.t_forecast_end_unix_s, spec.t_harvest_unix_s,
                                growth::LightModel::kClearSkyDailyMean, cg),
                         spec, co);
  const FlowField forecast = *bench::EddyField(g, kT0, 5.0, 1.5, 40, 3);
  auto field = Field(window, kT0, spec.t_forecast_end_unix_s, growth::LightModel::kClearSky, g);
  SolverOptions o;
  o.threads = 2;
  SolveStats st;
  size_t value_bytes = 0;
  for (auto _ : state) {
    auto vf = SolveFineGrowth(forecast, *field, &coarse, spec, o, &st);
    if (!vf.ok()) {
      state.SkipWithError(std::string(vf.status().message()).c_str());
      break;
    }
    value_bytes = vf->values().size() * sizeof(float);
    benchmark::DoNotOptimize(vf);
  }
  state.counters["nodes"] = static_cast<double>(g.size());
  state.counters["steps"] = st.steps;
  state.counters["growth_field_mb"] = static_cast<double>(field->bytes()) / 1e6;
  state.counters["value_mb"] = static_cast<double>(value_bytes) / 1e6;
  state.counters["peak_rss_mb"] = PeakRssMb();
}

// One running-cost fill (what the solver asks for at every RK stage) on the coarse grid: the
// light computed per node on the fly. Arg: 0 clear sky (diurnal), 1 daily mean.
void BM_FillPerSecond(benchmark::State& state) {
  const LonLatBox region{-60, 0, -10, 30};
  const LonLatGrid g = *GrowthGrid(region, 1.0 / 6);
  const auto light =
      state.range(0) == 0 ? growth::LightModel::kClearSky : growth::LightModel::kClearSkyDailyMean;
  auto field = Field(region, kT0, kT0 + 90 * kDay, light, g);
  std::vector<double> l(g.size());
  double t = kT0;
  for (auto _ : state) {
    field->FillPerSecond(t, l.data());
    t += 1800;
    benchmark::DoNotOptimize(l.data());
  }
  state.counters["ns_per_node"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(g.size()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(state.range(0) == 0 ? "clear sky" : "daily mean");
}

BENCHMARK(BM_FillPerSecond)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CoarseGrowth)
    ->Arg(10)
    ->Arg(50)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();
BENCHMARK(BM_FineGrowth)->Arg(10)->Arg(50)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace hh

BENCHMARK_MAIN();
