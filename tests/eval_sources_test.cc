// Tests for the evaluation's truth and forecast sources (server/sim/eval/sources.h): the SRC
// grammar and its errors, the synthetic-ocean directory (truth files merged, the forecast cycle
// issued at or before the asked time), persistence, and the catalogue (a hindcast assembled from
// cycles, the newest-at-or-before rule, one source of several).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "gtest/gtest.h"
#include "server/planning/flow/flow_field.h"
#include "server/sim/eval/sources.h"
#include "server/sim/synth/synth_writer.h"
#include "server/sim/synth/synthetic_ocean.h"
#include "storage/catalog.h"
#include "tests/temp_dir.h"

namespace hh::eval {
namespace {

namespace fs = std::filesystem;
constexpr double kDay = 86400.0;
constexpr double kHour = 3600.0;

// This test's own directory (tests/temp_dir.h: per test and process, removed when it passes).
std::string FreshDir(const std::string& name) { return test::FreshTestDir(name); }

// 2 x 2 degrees at 0.1 degree, 3 days, 2-day forecasts.
SyntheticOceanOptions Ocean(uint64_t seed = 3) {
  SyntheticOceanOptions o;
  o.lon0_deg = -88;
  o.lat0_deg = 24;
  o.lon1_deg = -86;
  o.lat1_deg = 26;
  o.resolution_deg = 0.1;
  o.days = 3;
  o.forecast_horizon_days = 2;
  o.seed = seed;
  return o;
}

// Written once for the whole suite.
const std::string& SynthDir() {
  static const std::string* dir = [] {
    auto* d = new std::string(test::SharedTempDir("synth"));
    const absl::StatusOr<SynthManifest> m = WriteSyntheticOcean(Ocean(), SynthFormat::kHycom, *d);
    EXPECT_TRUE(m.ok()) << m.status();
    return d;
  }();
  return *dir;
}

// Velocity of node (i, j) at time index k.
Velocity At(const FlowField& f, int i, int j, int k) {
  const size_t q = f.grid().index(i, j);
  return {f.u_slice(k)[q], f.v_slice(k)[q]};
}

int TimeIndex(const FlowField& f, double t) {
  const auto& ts = f.times_unix_s();
  const auto it = std::find(ts.begin(), ts.end(), t);
  return it == ts.end() ? -1 : static_cast<int>(it - ts.begin());
}

// Ingests forecast `day` of `o` as source `source` into the catalogue of `dir`.
void IngestCycle(storage::Catalog& cat, const SyntheticOceanOptions& o, int day,
                 const std::string& source) {
  Forecast fc;
  fc.source = source;
  fc.product = "synthetic";
  fc.flow = *SynthesizeForecast(o, day);
  fc.issue_unix_s = fc.flow.times_unix_s().front();
  fc.files = {absl::StrFormat("%s_%d.nc", source, day)};
  const std::string hash =
      absl::StrFormat("%08x%08x", static_cast<unsigned>(o.seed * 131 + day),
                      static_cast<unsigned>(std::hash<std::string>{}(source)&0xffffffffu));
  const absl::StatusOr<storage::IngestResult> r = cat.Ingest(fc, hash);
  ASSERT_TRUE(r.ok()) << r.status();
}

TEST(EvalSourcesTest, ParsesEveryFormAndRejectsTheRest) {
  const absl::StatusOr<SourceSpec> p = ParseSourceSpec("persistence");
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->kind, SourceSpec::Kind::kPersistence);

  const absl::StatusOr<SourceSpec> s = ParseSourceSpec(SynthDir());
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->kind, SourceSpec::Kind::kSynthDir);
  EXPECT_EQ(s->dir, SynthDir());
  EXPECT_EQ(ParseSourceSpec(SynthDir() + ":hycom").status().code(),
            absl::StatusCode::kInvalidArgument);

  EXPECT_EQ(ParseSourceSpec("").status().code(), absl::StatusCode::kInvalidArgument);
  const absl::Status missing = ParseSourceSpec("/nonexistent/hh_eval_dir").status();
  EXPECT_EQ(missing.code(), absl::StatusCode::kNotFound);
  EXPECT_NE(missing.message().find("no such directory"), absl::string_view::npos) << missing;
  const std::string empty = FreshDir("neither");
  const absl::Status neither = ParseSourceSpec(empty).status();
  EXPECT_EQ(neither.code(), absl::StatusCode::kNotFound);
  EXPECT_NE(neither.message().find("neither"), absl::string_view::npos) << neither;

  // A data dir with one source, then two.
  const std::string data = FreshDir("parse_data");
  {
    auto cat = *storage::Catalog::Open(data);
    IngestCycle(*cat, Ocean(), 0, "hycom");
  }
  absl::StatusOr<SourceSpec> c = ParseSourceSpec(data);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->kind, SourceSpec::Kind::kCatalog);
  EXPECT_EQ(c->source, "hycom");  // the only one
  EXPECT_EQ(ParseSourceSpec(data + ":cmems").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(ParseSourceSpec(data + ":Bad-Name").status().code(),
            absl::StatusCode::kInvalidArgument);
  {
    auto cat = *storage::Catalog::Open(data);
    IngestCycle(*cat, Ocean(), 1, "cmems");
  }
  const absl::Status ambiguous = ParseSourceSpec(data).status();
  EXPECT_EQ(ambiguous.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(ambiguous.message().find("cmems, hycom"), absl::string_view::npos) << ambiguous;
  c = ParseSourceSpec(data + ":cmems");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->source, "cmems");
  EXPECT_EQ(c->dir, data);

  // An empty catalogue.
  const std::string none = FreshDir("parse_none");
  { auto cat = *storage::Catalog::Open(none); }
  EXPECT_EQ(ParseSourceSpec(none).status().code(), absl::StatusCode::kNotFound);
  // Locked by another Catalog: a clear FailedPrecondition.
  {
    auto cat = *storage::Catalog::Open(data);
    const absl::Status locked = ParseSourceSpec(data + ":hycom").status();
    EXPECT_EQ(locked.code(), absl::StatusCode::kFailedPrecondition);
    EXPECT_NE(locked.message().find("server"), absl::string_view::npos) << locked;
  }
  fs::remove_all(data);
  fs::remove_all(none);
  fs::remove_all(empty);
}

TEST(EvalSourcesTest, BrokenManifestsAreClearErrors) {
  const std::string dir = FreshDir("broken");
  auto truth_error = [&](const std::string& manifest) {
    std::ofstream(dir + "/manifest.json") << manifest;
    auto spec = ParseSourceSpec(dir);
    if (!spec.ok()) return spec.status();
    return LoadTruth(*spec, 0, 1).status();
  };
  absl::Status s = truth_error(R"({"start": "2024-01-01T00:00:00Z", )");
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << s;
  EXPECT_NE(s.message().find("not JSON"), std::string::npos) << s;
  EXPECT_EQ(s.message().find('\n'), std::string::npos) << s;  // one line
  s = truth_error(R"({"start": 3, "days": 1, "truth": [], "forecasts": []})");
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << s;
  EXPECT_NE(s.message().find("not a synthetic-ocean manifest"), std::string::npos) << s;
  s = truth_error(
      R"({"start": "2024-01-01T00:00:00Z", "days": 2, "truth": ["a.nc"], "forecasts": []})");
  EXPECT_NE(s.message().find("1 truth files for 2 days"), std::string::npos) << s;
}

TEST(EvalSourcesTest, SynthDirTruthIsTheSynthesizedTruth) {
  const SourceSpec spec = *ParseSourceSpec(SynthDir());
  const SyntheticOceanOptions o = Ocean();
  const FlowField want = *SynthesizeTruth(o);
  const absl::StatusOr<std::shared_ptr<const FlowField>> got =
      LoadTruth(spec, o.start_unix_s, o.start_unix_s + 2 * kDay + 12 * kHour);
  ASSERT_TRUE(got.ok()) << got.status();
  const FlowField& f = **got;
  ASSERT_TRUE(f.grid().SameNodes(want.grid(), 1e-5));
  EXPECT_EQ(f.times_unix_s(), want.times_unix_s());
  for (int k : {0, 7, 8, 13, 23}) {
    for (auto [i, j] : {std::pair{0, 0}, {5, 17}, {20, 20}, {11, 3}}) {
      const Velocity a = At(f, i, j, k), b = At(want, i, j, k);
      EXPECT_NEAR(a.u_mps, b.u_mps, 1e-6) << k << " " << i << "," << j;
      EXPECT_NEAR(a.v_mps, b.v_mps, 1e-6) << k << " " << i << "," << j;
    }
  }
  // Only the days needed are read: one day in the middle still covers the range.
  const auto mid =
      LoadTruth(spec, o.start_unix_s + kDay + 3 * kHour, o.start_unix_s + kDay + 6 * kHour);
  ASSERT_TRUE(mid.ok()) << mid.status();
  EXPECT_TRUE((*mid)->CoversTime(o.start_unix_s + kDay + 3 * kHour));
  // Outside the period, and persistence as a truth.
  EXPECT_EQ(LoadTruth(spec, o.start_unix_s, o.start_unix_s + 4 * kDay).status().code(),
            absl::StatusCode::kOutOfRange);
  const absl::Status p = LoadTruth(*ParseSourceSpec("persistence"), 0, 1).status();
  EXPECT_EQ(p.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(p.message().find("not a truth"), absl::string_view::npos);
}

TEST(EvalSourcesTest, SynthDirForecastIsTheCycleIssuedAtOrBefore) {
  const SourceSpec spec = *ParseSourceSpec(SynthDir());
  const SyntheticOceanOptions o = Ocean();
  auto src = OpenForecastSource(spec, nullptr, 2 * kDay);
  ASSERT_TRUE(src.ok()) << src.status();
  const double day1 = o.start_unix_s + kDay;
  const absl::StatusOr<sim::ForecastCycle> at = (*src)->CycleIssuedAt(day1);
  ASSERT_TRUE(at.ok()) << at.status();
  EXPECT_EQ(at->issue_unix_s, day1);
  EXPECT_EQ(at->id, "synth-2024-01-02T00:00:00Z");
  const FlowField want = *SynthesizeForecast(o, 1);
  ASSERT_EQ(at->flow->times_unix_s(), want.times_unix_s());
  for (int k : {0, 5, 16}) {
    const Velocity a = At(*at->flow, 7, 9, k), b = At(want, 7, 9, k);
    EXPECT_NEAR(a.u_mps, b.u_mps, 1e-6);
    EXPECT_NEAR(a.v_mps, b.v_mps, 1e-6);
  }
  // Between issues: the older cycle, never the next one; the same object (loaded once).
  const absl::StatusOr<sim::ForecastCycle> between = (*src)->CycleIssuedAt(day1 + 23 * kHour);
  ASSERT_TRUE(between.ok());
  EXPECT_EQ(between->issue_unix_s, day1);
  EXPECT_EQ(between->id, at->id);
  EXPECT_EQ(between->flow.get(), at->flow.get());
  // After the last issue: the last cycle; before the first: NotFound.
  EXPECT_EQ((*src)->CycleIssuedAt(o.start_unix_s + 10 * kDay)->issue_unix_s,
            o.start_unix_s + 2 * kDay);
  EXPECT_EQ((*src)->CycleIssuedAt(o.start_unix_s)->issue_unix_s, o.start_unix_s);
  EXPECT_EQ((*src)->CycleIssuedAt(o.start_unix_s - 1).status().code(), absl::StatusCode::kNotFound);

  // Shared by several threads: every caller gets the one loaded cycle.
  auto fresh = *OpenForecastSource(spec, nullptr, 2 * kDay);
  std::vector<const FlowField*> seen(6, nullptr);
  std::vector<std::thread> threads;
  for (int w = 0; w < 6; ++w) {
    threads.emplace_back([&, w] {
      auto c = fresh->CycleIssuedAt(o.start_unix_s + 2 * kDay + w * kHour);
      if (c.ok()) seen[w] = c->flow.get();
    });
  }
  for (std::thread& t : threads) t.join();
  for (const FlowField* f : seen) {
    ASSERT_NE(f, nullptr);
    EXPECT_EQ(f, seen[0]);
  }
}

TEST(EvalSourcesTest, PersistenceHoldsTheTruthAtIssue) {
  const SyntheticOceanOptions o = Ocean();
  auto truth = std::make_shared<const FlowField>(*SynthesizeTruth(o));
  auto src = OpenForecastSource(*ParseSourceSpec("persistence"), truth, kDay);
  ASSERT_TRUE(src.ok()) << src.status();
  const double issue = o.start_unix_s + kDay;
  const absl::StatusOr<sim::ForecastCycle> c = (*src)->CycleIssuedAt(issue);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->issue_unix_s, issue);
  EXPECT_EQ(c->flow->times_unix_s().front(), issue);
  EXPECT_EQ(c->flow->times_unix_s().back(), issue + kDay);
  const int kt = TimeIndex(*truth, issue);
  ASSERT_GE(kt, 0);
  for (int k = 0; k < c->flow->num_times(); ++k) {
    const Velocity a = At(*c->flow, 4, 6, k), b = At(*truth, 4, 6, kt);
    EXPECT_NEAR(a.u_mps, b.u_mps, 1e-6);
    EXPECT_NEAR(a.v_mps, b.v_mps, 1e-6);
  }
  EXPECT_EQ((*src)->CycleIssuedAt(issue)->flow.get(), c->flow.get());  // cached
  EXPECT_FALSE(OpenForecastSource(*ParseSourceSpec("persistence"), nullptr, kDay).ok());
}

TEST(EvalSourcesTest, CatalogHindcastAndNewestAtOrBefore) {
  const SyntheticOceanOptions o = Ocean(5);
  const std::string data = FreshDir("catalog");
  {
    auto cat = *storage::Catalog::Open(data);
    for (int d : {0, 1, 2}) IngestCycle(*cat, o, d, "hycom");
  }
  const SourceSpec spec = *ParseSourceSpec(data);
  ASSERT_EQ(spec.kind, SourceSpec::Kind::kCatalog);
  const double day1 = o.start_unix_s + kDay, day2 = o.start_unix_s + 2 * kDay;
  const absl::StatusOr<std::shared_ptr<const FlowField>> truth =
      LoadTruth(spec, o.start_unix_s, day2 + 12 * kHour);
  ASSERT_TRUE(truth.ok()) << truth.status();
  const FlowField& h = **truth;
  EXPECT_EQ(h.times_unix_s().front(), o.start_unix_s);
  EXPECT_EQ(h.times_unix_s().back(), day2 + 12 * kHour);
  const FlowField fc0 = *SynthesizeForecast(o, 0), fc1 = *SynthesizeForecast(o, 1),
                  fc2 = *SynthesizeForecast(o, 2);
  // Each time comes from the newest cycle issued at or before it.
  struct Case {
    double t;
    const FlowField* from;
  };
  for (const Case& c : {Case{o.start_unix_s, &fc0}, Case{day1 - 3 * kHour, &fc0}, Case{day1, &fc1},
                        Case{day1 + 3 * kHour, &fc1}, Case{day2 - 3 * kHour, &fc1},
                        Case{day2, &fc2}, Case{day2 + 12 * kHour, &fc2}}) {
    const int kh = TimeIndex(h, c.t), kc = TimeIndex(*c.from, c.t);
    ASSERT_GE(kh, 0) << c.t;
    ASSERT_GE(kc, 0) << c.t;
    for (auto [i, j] : {std::pair{3, 3}, {10, 12}, {18, 7}}) {
      EXPECT_EQ(At(h, i, j, kh).u_mps, At(*c.from, i, j, kc).u_mps) << c.t;
      EXPECT_EQ(At(h, i, j, kh).v_mps, At(*c.from, i, j, kc).v_mps) << c.t;
    }
  }
  // The cycles differ at the boundary (else the test above proves nothing).
  const int k1 = TimeIndex(fc0, day1);
  EXPECT_NE(At(fc0, 10, 12, k1).u_mps, At(fc1, 10, 12, 0).u_mps);
  // A window inside one cycle keeps only the bracketing slices.
  const auto inner = LoadTruth(spec, day1 + 1 * kHour, day1 + 5 * kHour);
  ASSERT_TRUE(inner.ok()) << inner.status();
  EXPECT_EQ((*inner)->times_unix_s(),
            (std::vector<double>{day1, day1 + 3 * kHour, day1 + 6 * kHour}));
  // Beyond the last cycle's horizon, and before the first issue.
  EXPECT_EQ(LoadTruth(spec, o.start_unix_s, day2 + 3 * kDay).status().code(),
            absl::StatusCode::kOutOfRange);
  EXPECT_EQ(LoadTruth(spec, o.start_unix_s - kHour, day1).status().code(),
            absl::StatusCode::kOutOfRange);

  // Forecasts: the newest cycle issued at or before the asked time.
  auto src = OpenForecastSource(spec, nullptr, 2 * kDay);
  ASSERT_TRUE(src.ok()) << src.status();
  const absl::StatusOr<sim::ForecastCycle> a = (*src)->CycleIssuedAt(day1);
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->issue_unix_s, day1);
  EXPECT_EQ(a->id.rfind("fc-hycom-20240102T0000Z-", 0), 0u) << a->id;
  EXPECT_EQ(At(*a->flow, 10, 12, 0).u_mps, At(fc1, 10, 12, 0).u_mps);
  EXPECT_EQ((*src)->CycleIssuedAt(day2 - 1)->issue_unix_s, day1);
  EXPECT_EQ((*src)->CycleIssuedAt(day2 + 5 * kDay)->issue_unix_s, day2);
  EXPECT_EQ((*src)->CycleIssuedAt(o.start_unix_s - 1).status().code(), absl::StatusCode::kNotFound);

  // A second source: its cycles never leak into the first; the bare dir is now ambiguous.
  {
    auto cat = *storage::Catalog::Open(data);
    IngestCycle(*cat, Ocean(6), 0, "cmems");
  }
  EXPECT_EQ(ParseSourceSpec(data).status().code(), absl::StatusCode::kInvalidArgument);
  const SourceSpec cm = *ParseSourceSpec(data + ":cmems");
  auto cms = *OpenForecastSource(cm, nullptr, kDay);
  EXPECT_EQ(cms->CycleIssuedAt(day2)->issue_unix_s, o.start_unix_s);
  const SourceSpec hy = *ParseSourceSpec(data + ":hycom");
  EXPECT_EQ((*OpenForecastSource(hy, nullptr, kDay))->CycleIssuedAt(day2)->issue_unix_s, day2);
  fs::remove_all(data);
}

TEST(EvalSourcesTest, CatalogHindcastNeedsOneGrid) {
  SyntheticOceanOptions o = Ocean(7);
  const std::string data = FreshDir("grids");
  {
    auto cat = *storage::Catalog::Open(data);
    IngestCycle(*cat, o, 0, "hycom");
    SyntheticOceanOptions other = o;
    other.lon1_deg = -86.5;  // a smaller grid for the second cycle
    IngestCycle(*cat, other, 1, "hycom");
  }
  const SourceSpec spec = *ParseSourceSpec(data);
  const absl::Status s = LoadTruth(spec, o.start_unix_s, o.start_unix_s + 30 * kHour).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition) << s;
  // Inside the first cycle's window only one grid is involved.
  EXPECT_TRUE(LoadTruth(spec, o.start_unix_s, o.start_unix_s + 12 * kHour).ok());
  fs::remove_all(data);
}

TEST(EvalSourcesTest, ACatalogOfOneDailyMeanIsASteadyTruth) {
  const SyntheticOceanOptions o = Ocean(8);
  const FlowField full = *SynthesizeForecast(o, 0);
  // The first slice alone, as a daily-mean product stores it.
  const size_t n = full.grid().size();
  std::vector<float> u(full.u_slice(0), full.u_slice(0) + n),
      v(full.v_slice(0), full.v_slice(0) + n);
  for (size_t q = 0; q < n; ++q) {
    if (full.land_mask()[q]) u[q] = v[q] = std::numeric_limits<float>::quiet_NaN();
  }
  Forecast fc;
  fc.source = "cmems";
  fc.product = "daily mean";
  fc.flow = *FlowField::Create(full.grid(), {o.start_unix_s}, u, v);
  fc.issue_unix_s = o.start_unix_s;
  fc.files = {"mean.nc"};
  const std::string data = FreshDir("steady");
  {
    auto cat = *storage::Catalog::Open(data);
    ASSERT_TRUE(cat->Ingest(fc, "0123456789abcdef").ok());
  }
  const SourceSpec spec = *ParseSourceSpec(data);
  // Any window, also days after the mean's time stamp.
  const auto truth = LoadTruth(spec, o.start_unix_s + 2 * kDay, o.start_unix_s + 8 * kDay);
  ASSERT_TRUE(truth.ok()) << truth.status();
  EXPECT_TRUE((*truth)->steady());
  EXPECT_TRUE((*truth)->CoversTime(o.start_unix_s + 8 * kDay));
  EXPECT_EQ(At(**truth, 10, 12, 0).u_mps, At(full, 10, 12, 0).u_mps);
  fs::remove_all(data);
}

}  // namespace
}  // namespace hh::eval
