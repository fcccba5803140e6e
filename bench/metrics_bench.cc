// Metrics hot-path benchmarks (issue 4): updates on a resolved series, single and multi-threaded
// (all threads hit the same series: the worst case for cache-line contention), plus the cost of
// resolving a labelled series per call and of a scrape. Run: build/bench/metrics_bench
#include <benchmark/benchmark.h>

#include <string>

#include "absl/strings/str_cat.h"
#include "server/serving/metrics/metrics.h"

namespace hh::metrics {
namespace {

Registry& Shared() {
  static Registry* registry = new Registry();
  return *registry;
}

Counter& SharedCounter() {
  static Counter& c =
      (*Shared().AddCounter("hh_bench_requests_total", "Bench.", {"method", "code"}))
          ->WithLabels({"ComputeHeading", "OK"});
  return c;
}

Histogram& SharedHistogram() {
  static Histogram& h = (*Shared().AddHistogram("hh_bench_duration_seconds", "Bench.",
                                                {0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05,
                                                 0.1, 0.25, 0.5, 1, 2.5, 5, 10},
                                                {"method"}))
                            ->WithLabels({"ComputeHeading"});
  return h;
}

void BM_CounterInc(benchmark::State& state) {
  Counter& c = SharedCounter();
  for (auto _ : state) c.Inc();
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CounterInc)->Threads(1)->Threads(2)->Threads(4);

void BM_HistogramObserve(benchmark::State& state) {
  Histogram& h = SharedHistogram();
  double v = 0.0001 * (state.thread_index() + 1);
  for (auto _ : state) {
    h.Observe(v);
    v = v < 20 ? v * 1.5 : 0.0001;  // walk across all buckets
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_HistogramObserve)->Threads(1)->Threads(2)->Threads(4);

void BM_ScopedTimer(benchmark::State& state) {
  Histogram& h = SharedHistogram();
  for (auto _ : state) {
    ScopedTimer timer(h);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ScopedTimer)->Threads(1)->Threads(2);

// What a caller pays for resolving the series on every request instead of keeping a reference.
void BM_WithLabelsLookup(benchmark::State& state) {
  static CounterFamily* f =
      *Shared().AddCounter("hh_bench_lookup_total", "Bench.", {"method", "code"});
  const std::string method = "ComputeHeading";
  for (auto _ : state) f->WithLabels({method, "OK"}).Inc();
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_WithLabelsLookup)->Threads(1)->Threads(2);

// A scrape of 100 counter series and 10 histogram series of 14 buckets.
void BM_Render(benchmark::State& state) {
  Registry r;
  CounterFamily* c = *r.AddCounter("hh_render_total", "Render bench.", {"method", "code"});
  HistogramFamily* h = *r.AddHistogram(
      "hh_render_seconds", "Render bench.",
      {0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10}, {"method"});
  for (int m = 0; m < 10; ++m) {
    const std::string method = absl::StrCat("Method", m);
    h->WithLabels({method}).Observe(0.01 * m);
    for (int code = 0; code < 10; ++code) {
      c->WithLabels({method, std::to_string(code)}).Inc(m * code);
    }
  }
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string text = r.Render();
    bytes += text.size();
    benchmark::DoNotOptimize(text.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
}
BENCHMARK(BM_Render);

}  // namespace
}  // namespace hh::metrics
