// The Prometheus metrics registry (serving/metrics/metrics.h): exact text format 0.0.4 output,
// value formatting, exact counts under concurrent updates, stable series references, name, label
// and bucket checks, escaping, callback gauges and the scoped timer.
#include <atomic>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/serving/metrics/metrics.h"

namespace hh::metrics {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// Runs fn(t) on `n` threads released together, so that their updates really overlap (without the
// gate each thread can finish its loop before the next one starts, hiding lost updates).
template <typename Fn>
void RunConcurrently(int n, Fn fn) {
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < n; ++t) {
    threads.emplace_back([&, t] {
      ready.fetch_add(1);
      while (ready.load() < n) std::this_thread::yield();
      fn(t);
    });
  }
  for (auto& t : threads) t.join();
}

template <typename T>
T* Ok(absl::StatusOr<T*> s) {
  EXPECT_TRUE(s.ok()) << s.status();
  return s.ok() ? *s : nullptr;
}

// Written by hand from the text format 0.0.4 spec, not from the implementation's output.
TEST(MetricsTest, RendersSmallRegistryExactly) {
  Registry r;
  CounterFamily* requests =
      Ok(r.AddCounter("hh_rpc_requests_total", "RPCs handled.", {"method", "code"}));
  GaugeFamily* inflight = Ok(r.AddGauge("hh_inflight_requests", "Requests in flight."));
  HistogramFamily* latency =
      Ok(r.AddHistogram("hh_rpc_duration_seconds", "RPC latency.", {0.1, 0.5, 2.5}, {"method"}));
  ASSERT_TRUE(requests && inflight && latency);

  // Created out of order: output must be sorted by label values.
  requests->WithLabels({"PlanRoute", "OK"}).Inc(2);
  Counter& heading_ok = requests->WithLabels({"ComputeHeading", "OK"});
  heading_ok.Inc();
  heading_ok.Inc();
  requests->WithLabels({"ComputeHeading", "OK"}).Inc();

  Gauge& g = inflight->WithLabels({});
  g.Set(3);
  g.Dec();
  g.Inc(0.5);

  Histogram& h = latency->WithLabels({"ComputeHeading"});
  for (double v : {0.0625, 0.25, 0.5, 1.0, 4.0}) h.Observe(v);  // 0.5 sits on a bound: le is <=

  EXPECT_EQ(r.Render(),
            "# HELP hh_rpc_requests_total RPCs handled.\n"
            "# TYPE hh_rpc_requests_total counter\n"
            "hh_rpc_requests_total{method=\"ComputeHeading\",code=\"OK\"} 3\n"
            "hh_rpc_requests_total{method=\"PlanRoute\",code=\"OK\"} 2\n"
            "# HELP hh_inflight_requests Requests in flight.\n"
            "# TYPE hh_inflight_requests gauge\n"
            "hh_inflight_requests 2.5\n"
            "# HELP hh_rpc_duration_seconds RPC latency.\n"
            "# TYPE hh_rpc_duration_seconds histogram\n"
            "hh_rpc_duration_seconds_bucket{method=\"ComputeHeading\",le=\"0.1\"} 1\n"
            "hh_rpc_duration_seconds_bucket{method=\"ComputeHeading\",le=\"0.5\"} 3\n"
            "hh_rpc_duration_seconds_bucket{method=\"ComputeHeading\",le=\"2.5\"} 4\n"
            "hh_rpc_duration_seconds_bucket{method=\"ComputeHeading\",le=\"+Inf\"} 5\n"
            "hh_rpc_duration_seconds_sum{method=\"ComputeHeading\"} 5.8125\n"
            "hh_rpc_duration_seconds_count{method=\"ComputeHeading\"} 5\n");
}

TEST(MetricsTest, UnlabelledHistogramAndEmptyFamilies) {
  Registry r;
  // A labelled family with no series is omitted; an unlabelled one renders zeros from the start.
  ASSERT_TRUE(r.AddCounter("hh_unused_total", "Never touched.", {"kind"}).ok());
  HistogramFamily* h = Ok(r.AddHistogram("hh_solve_seconds", "", {1, 10, 100}));
  ASSERT_NE(h, nullptr);
  EXPECT_EQ(r.Render(),
            "# HELP hh_solve_seconds\n"
            "# TYPE hh_solve_seconds histogram\n"
            "hh_solve_seconds_bucket{le=\"1\"} 0\n"
            "hh_solve_seconds_bucket{le=\"10\"} 0\n"
            "hh_solve_seconds_bucket{le=\"100\"} 0\n"
            "hh_solve_seconds_bucket{le=\"+Inf\"} 0\n"
            "hh_solve_seconds_sum 0\n"
            "hh_solve_seconds_count 0\n");
  h->WithLabels({}).Observe(150);
  h->WithLabels({}).Observe(-1);  // below every bound: lands in the first bucket
  EXPECT_THAT(r.Render(), HasSubstr("hh_solve_seconds_bucket{le=\"1\"} 1\n"
                                    "hh_solve_seconds_bucket{le=\"10\"} 1\n"
                                    "hh_solve_seconds_bucket{le=\"100\"} 1\n"
                                    "hh_solve_seconds_bucket{le=\"+Inf\"} 2\n"
                                    "hh_solve_seconds_sum 149\n"
                                    "hh_solve_seconds_count 2\n"));
}

TEST(MetricsTest, HistogramNanGoesToInfBucketAndTrailingInfBoundIsDropped) {
  Registry r;
  HistogramFamily* f =
      Ok(r.AddHistogram("hh_x_seconds", "x", {1, std::numeric_limits<double>::infinity()}));
  ASSERT_NE(f, nullptr);
  Histogram& h = f->WithLabels({});
  EXPECT_EQ(h.bounds().size(), 1u);
  h.Observe(std::nan(""));
  EXPECT_EQ(h.CumulativeCounts(), (std::vector<std::uint64_t>{0, 1}));
  EXPECT_EQ(r.Render(),
            "# HELP hh_x_seconds x\n"
            "# TYPE hh_x_seconds histogram\n"
            "hh_x_seconds_bucket{le=\"1\"} 0\n"
            "hh_x_seconds_bucket{le=\"+Inf\"} 1\n"
            "hh_x_seconds_sum NaN\n"
            "hh_x_seconds_count 1\n");
}

TEST(MetricsTest, FormatsValues) {
  EXPECT_EQ(FormatValue(0), "0");
  EXPECT_EQ(FormatValue(-0.0), "0");
  EXPECT_EQ(FormatValue(3), "3");
  EXPECT_EQ(FormatValue(-42), "-42");
  EXPECT_EQ(FormatValue(1e6), "1000000");  // no exponent for integers
  EXPECT_EQ(FormatValue(1e15), "1000000000000000");
  EXPECT_EQ(FormatValue(0x1p62), "4611686018427387904");
  EXPECT_EQ(FormatValue(0.1), "0.1");
  EXPECT_EQ(FormatValue(2.5), "2.5");
  EXPECT_EQ(FormatValue(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(FormatValue(1e-5), "1e-05");
  EXPECT_EQ(FormatValue(std::numeric_limits<double>::infinity()), "+Inf");
  EXPECT_EQ(FormatValue(-std::numeric_limits<double>::infinity()), "-Inf");
  EXPECT_EQ(FormatValue(std::nan("")), "NaN");
  // Round trip.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> exponent(-300, 300);
  for (int i = 0; i < 10000; ++i) {
    const double v = std::pow(10.0, exponent(rng)) * (i % 2 ? -1 : 1);
    const std::string s = FormatValue(v);
    EXPECT_EQ(std::strtod(s.c_str(), nullptr), v) << s;
  }
}

TEST(MetricsTest, CounterIntegerAndFractionalParts) {
  Registry r;
  CounterFamily* f = Ok(r.AddCounter("hh_a_total", "a", {"k"}));
  ASSERT_NE(f, nullptr);
  Counter& big = f->WithLabels({"big"});
  big.Inc(std::numeric_limits<std::uint64_t>::max());  // exact, no double rounding
  Counter& c = f->WithLabels({"c"});
  c.Inc(2);
  c.Inc(-5);            // ignored
  c.Add(-1);            // ignored
  c.Add(std::nan(""));  // ignored
  c.Add(0.5);
  EXPECT_EQ(c.Value(), 2.5);
  EXPECT_EQ(r.Render(),
            "# HELP hh_a_total a\n"
            "# TYPE hh_a_total counter\n"
            "hh_a_total{k=\"big\"} 18446744073709551615\n"
            "hh_a_total{k=\"c\"} 2.5\n");
}

// Lost updates only show when the threads really overlap, which a loaded 2-core machine does not
// guarantee in one round; hence several rounds. (The TSan build is the systematic check.)
constexpr int kRounds = 5;

TEST(MetricsTest, ConcurrentCounterIncrementsAreExact) {
  Registry r;
  CounterFamily* f = Ok(r.AddCounter("hh_hits_total", "hits", {"round"}));
  ASSERT_NE(f, nullptr);
  for (int round = 0; round < kRounds; ++round) {
    Counter& c = f->WithLabels({std::to_string(round)});
    std::thread scraper([&] {
      // Scrape concurrently with the writers: must not crash or block them.
      for (int i = 0; i < 20; ++i) (void)r.Render();
    });
    RunConcurrently(4, [&](int) {
      for (int i = 0; i < 100000; ++i) c.Inc();
    });
    scraper.join();
    EXPECT_EQ(c.IntegerValue(), 400000u);
    EXPECT_THAT(r.Render(),
                HasSubstr(absl::StrCat("hh_hits_total{round=\"", round, "\"} 400000\n")));
  }
}

TEST(MetricsTest, ConcurrentGaugeIncrementsAreExact) {
  Registry r;
  GaugeFamily* f = Ok(r.AddGauge("hh_level", "level"));
  ASSERT_NE(f, nullptr);
  Gauge& g = f->WithLabels({});
  RunConcurrently(4, [&](int t) {
    for (int i = 0; i < 100000; ++i) t % 2 ? g.Inc(3) : g.Dec(1);
  });
  EXPECT_EQ(g.Value(), 2 * 100000 * 3 - 2 * 100000);
}

TEST(MetricsTest, ConcurrentHistogramObservationsCountExactly) {
  Registry r;
  HistogramFamily* f = Ok(r.AddHistogram("hh_op_seconds", "op", {0.5, 1, 2}, {"round"}));
  ASSERT_NE(f, nullptr);
  const double values[4] = {0.25, 1.0, 1.5, 8.0};  // one per bucket; sums stay exact
  for (int round = 0; round < kRounds; ++round) {
    Histogram& h = f->WithLabels({std::to_string(round)});
    std::thread scraper([&] {
      for (int i = 0; i < 20; ++i) {
        // Mid-flight scrapes: buckets stay cumulative.
        const std::vector<std::uint64_t> counts = h.CumulativeCounts();
        for (std::size_t k = 1; k < counts.size(); ++k) EXPECT_LE(counts[k - 1], counts[k]);
      }
    });
    // Every thread hits every bucket and the sum.
    RunConcurrently(4, [&](int t) {
      for (int i = 0; i < 100000; ++i) h.Observe(values[(i + t) % 4]);
    });
    scraper.join();
    EXPECT_EQ(h.CumulativeCounts(), (std::vector<std::uint64_t>{100000, 200000, 300000, 400000}));
    EXPECT_EQ(h.Count(), 400000u);
    EXPECT_EQ(h.Sum(), 100000 * (0.25 + 1.0 + 1.5 + 8.0));
    EXPECT_THAT(r.Render(), HasSubstr(absl::StrCat("hh_op_seconds_bucket{round=\"", round,
                                                   "\",le=\"+Inf\"} 400000\n"
                                                   "hh_op_seconds_sum{round=\"",
                                                   round,
                                                   "\"} 1075000\n"
                                                   "hh_op_seconds_count{round=\"",
                                                   round, "\"} 400000\n")));
  }
}

TEST(MetricsTest, ConcurrentWithLabelsReturnsOneSeries) {
  Registry r;
  CounterFamily* f = Ok(r.AddCounter("hh_c_total", "c", {"a"}));
  ASSERT_NE(f, nullptr);
  std::vector<Counter*> seen(4);
  RunConcurrently(4, [&](int t) {
    for (int i = 0; i < 1000; ++i) {
      Counter& c = f->WithLabels({absl::StrCat("x", i % 50)});
      c.Inc();
      if (i == 7) seen[t] = &c;
    }
  });
  for (int t = 1; t < 4; ++t) EXPECT_EQ(seen[t], seen[0]);
  EXPECT_EQ(seen[0]->IntegerValue(), 4u * 20u);
}

TEST(MetricsTest, SeriesReferencesStayValid) {
  Registry r;
  GaugeFamily* f = Ok(r.AddGauge("hh_g", "g", {"i"}));
  ASSERT_NE(f, nullptr);
  Gauge* first = &f->WithLabels({"first"});
  first->Set(5);
  for (int i = 0; i < 10000; ++i) f->WithLabels({std::to_string(i)}).Set(i);
  EXPECT_EQ(&f->WithLabels({"first"}), first);
  EXPECT_EQ(first->Value(), 5);
}

TEST(MetricsTest, RejectsInvalidNames) {
  Registry r;
  for (const char* bad : {"", "1abc", "a-b", "a b", "caf\xC3\xA9", "a.b", "a{b}"}) {
    EXPECT_EQ(r.AddGauge(bad, "h").status().code(), absl::StatusCode::kInvalidArgument) << bad;
  }
  for (const char* bad_label : {"", "1a", "a:b", "a-b", "__reserved", "\xC3\xA9"}) {
    EXPECT_EQ(r.AddGauge("hh_ok", "h", {bad_label}).status().code(),
              absl::StatusCode::kInvalidArgument)
        << bad_label;
  }
  EXPECT_EQ(r.AddGauge("hh_ok", "h", {"a", "a"}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(r.AddHistogram("hh_h_seconds", "h", {1}, {"le"}).status().code(),
            absl::StatusCode::kInvalidArgument);
  // "le" is fine outside histograms; colons are fine in metric names.
  EXPECT_TRUE(r.AddGauge("hh:ok_le", "h", {"le", "_x", "a1"}).ok());
  EXPECT_TRUE(r.AddGauge("_private", "h").ok());
  // Rejected registrations reserved nothing.
  EXPECT_TRUE(r.AddGauge("hh_ok", "h").ok());
  EXPECT_TRUE(r.AddHistogram("hh_h_seconds", "h", {1}).ok());
}

TEST(MetricsTest, CounterNameMustEndInTotal) {
  Registry r;
  EXPECT_EQ(r.AddCounter("hh_requests", "h").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(r.AddCounter("hh_requests_totals", "h").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(r.AddCounter("_total", "h").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(r.AddCounter("hh_requests_total", "h").ok());
}

TEST(MetricsTest, RejectsDuplicateAndCollidingNames) {
  Registry r;
  ASSERT_TRUE(r.AddHistogram("hh_rpc_seconds", "h", {1}).ok());
  EXPECT_EQ(r.AddHistogram("hh_rpc_seconds", "h", {1}).status().code(),
            absl::StatusCode::kAlreadyExists);
  EXPECT_EQ(r.AddGauge("hh_rpc_seconds_count", "h").status().code(),
            absl::StatusCode::kAlreadyExists);
  EXPECT_EQ(r.AddGauge("hh_rpc_seconds_bucket", "h").status().code(),
            absl::StatusCode::kAlreadyExists);
  ASSERT_TRUE(r.AddGauge("hh_q_sum", "h").ok());
  EXPECT_EQ(r.AddHistogram("hh_q", "h", {1}).status().code(), absl::StatusCode::kAlreadyExists);
}

TEST(MetricsTest, RejectsBadBuckets) {
  Registry r;
  EXPECT_EQ(r.AddHistogram("hh_a_seconds", "h", {1, 1}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(r.AddHistogram("hh_a_seconds", "h", {2, 1}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(r.AddHistogram("hh_a_seconds", "h", {1, std::nan("")}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(r.AddHistogram("hh_a_seconds", "h", {-std::numeric_limits<double>::infinity(), 1})
                .status()
                .code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(r.AddHistogram("hh_a_seconds", "h", {}).ok());
}

TEST(MetricsTest, EscapesLabelValuesAndHelp) {
  Registry r;
  GaugeFamily* f =
      Ok(r.AddGauge("hh_e", "Line one\nback\\slash \"quoted\" stays", {"path", "bad"}));
  ASSERT_NE(f, nullptr);
  f->WithLabels({"C:\\dir\n\"x\"",
                 "ok\xFF"
                 "end"})
      .Set(1);
  EXPECT_EQ(r.Render(),
            "# HELP hh_e Line one\\nback\\\\slash \"quoted\" stays\n"
            "# TYPE hh_e gauge\n"
            "hh_e{path=\"C:\\\\dir\\n\\\"x\\\"\",bad=\"ok\xEF\xBF\xBD"
            "end\"} 1\n");
  // The sanitised value names the same series.
  EXPECT_EQ(&f->WithLabels({"C:\\dir\n\"x\"",
                            "ok\xFF"
                            "end"}),
            &f->WithLabels({"C:\\dir\n\"x\"",
                            "ok\xEF\xBF\xBD"
                            "end"}));
}

TEST(MetricsTest, WrongLabelArityIsDetached) {
  Registry r;
  CounterFamily* f = Ok(r.AddCounter("hh_w_total", "w", {"a", "b"}));
  ASSERT_NE(f, nullptr);
  f->WithLabels({"only_one"}).Inc();
  EXPECT_EQ(r.Render(), "");
  EXPECT_EQ(f->TryWithLabels({"x"}).status().code(), absl::StatusCode::kInvalidArgument);
  absl::StatusOr<Counter*> ok = f->TryWithLabels({"x", "y"});
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(*ok, &f->WithLabels({"x", "y"}));
}

TEST(MetricsTest, CallbackGaugeIsEvaluatedAtRenderTime) {
  Registry r;
  CallbackGaugeFamily* f = Ok(r.AddCallbackGauge("hh_queue_depth", "Queued jobs.", {"pool"}));
  ASSERT_NE(f, nullptr);
  int calls = 0;
  double depth = 1;
  f->WithLabels({"solver"}).Set([&] {
    ++calls;
    return depth;
  });
  // A callback may use the registry (no lock is held while it runs).
  f->WithLabels({"io"}).Set([&] { return f->WithLabels({"solver"}).callback() ? 7.0 : -1.0; });
  f->WithLabels({"unset"});  // no callback: not rendered
  EXPECT_EQ(calls, 0);
  depth = 42;
  const std::string expected =
      "# HELP hh_queue_depth Queued jobs.\n"
      "# TYPE hh_queue_depth gauge\n"
      "hh_queue_depth{pool=\"io\"} 7\n"
      "hh_queue_depth{pool=\"solver\"} 42\n";
  EXPECT_EQ(r.Render(), expected);
  EXPECT_EQ(calls, 1);
  depth = 0.25;
  EXPECT_THAT(r.Render(), HasSubstr("hh_queue_depth{pool=\"solver\"} 0.25\n"));
  EXPECT_EQ(calls, 2);
  f->WithLabels({"solver"}).Set(nullptr);
  EXPECT_THAT(r.Render(), Not(HasSubstr("solver")));
  EXPECT_EQ(calls, 2);
}

TEST(MetricsTest, ScopedTimerObservesOnce) {
  Registry r;
  HistogramFamily* f = Ok(r.AddHistogram("hh_t_seconds", "t", {0.001, 10}));
  ASSERT_NE(f, nullptr);
  Histogram& h = f->WithLabels({});
  {
    ScopedTimer timer(h);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(h.Count(), 1u);
  EXPECT_GE(h.Sum(), 0.020);
  EXPECT_LT(h.Sum(), 10);
  EXPECT_EQ(h.CumulativeCounts(), (std::vector<std::uint64_t>{0, 1, 1}));
  {
    ScopedTimer timer(h);
    timer.Cancel();
  }
  EXPECT_EQ(h.Count(), 1u);
}

}  // namespace
}  // namespace hh::metrics
