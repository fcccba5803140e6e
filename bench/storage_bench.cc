// Ingest and catalog benchmarks (issue: forecast ingest and storage, section 7):
//  - reading + validating the 1441 x 661 CMEMS sample (target <= 1 s),
//  - a full ingest of it into a fresh data dir (read, hash, blob write + fsync, catalog row),
//  - the latest-covering lookup with 1000 forecasts catalogued (target <= 10 us), and its worst
//    case, a full scan without a hit,
//  - memory-mapped load of a stored forecast, checksum verified (target <= 50 ms), and of an
//    8-step blob of the same grid (62 MB) with and without the checksum.
// Run: build/bench/storage_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// The real sample is read from ../shared/data (HH_SHARED_DATA_DIR); it is never copied here.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>
#include <random>

#include "server/ingest/reader.h"
#include "server/planning/flow/analytic.h"
#include "storage/blob.h"
#include "storage/catalog.h"
#include "storage/forecast_blob.h"
#include "storage/hash.h"

namespace hh {
namespace {

const std::string kCmems =
    std::string(HH_SHARED_DATA_DIR) +
    "/cmems/cmems_mod_glo_phy-cur_anfc_0.083deg_P1D-m_20240101_100W-020E_10N-65N.nc";

std::string FreshDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("hh_bench_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

void BM_ReadCmems(benchmark::State& state) {
  for (auto _ : state) {
    auto fc = ReadForecast({kCmems}, ReadOptions{});
    if (!fc.ok()) state.SkipWithError(std::string(fc.status().message()).c_str());
    benchmark::DoNotOptimize(fc);
  }
}
BENCHMARK(BM_ReadCmems)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_IngestCmems(benchmark::State& state) {
  int k = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const std::string dir = FreshDir("ingest" + std::to_string(k++));
    auto catalog = storage::Catalog::Open(dir);
    state.ResumeTiming();
    auto fc = ReadForecast({kCmems}, ReadOptions{});
    auto hash = storage::HashFiles({kCmems});
    if (!fc.ok() || !hash.ok() || !catalog.ok()) {
      state.SkipWithError("ingest failed");
      break;
    }
    auto r = (*catalog)->Ingest(*fc, *hash);
    if (!r.ok()) state.SkipWithError(std::string(r.status().message()).c_str());
  }
}
BENCHMARK(BM_IngestCmems)->Unit(benchmark::kMillisecond)->UseRealTime();

// 1000 small synthetic forecasts: 4 sources x 250 daily issues over random boxes.
storage::Catalog& ThousandForecastCatalog() {
  static std::unique_ptr<storage::Catalog> catalog = [] {
    const std::string dir = FreshDir("thousand");
    auto c = storage::Catalog::Open(dir);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> U(0, 1);
    const char* sources[] = {"hycom", "cmems", "cf", "synth"};
    for (int k = 0; k < 1000; ++k) {
      const double lon0 = -180 + 300 * U(rng), lat0 = -60 + 100 * U(rng);
      auto g = LonLatGrid::Create(lon0, lat0, 0.5, 0.5, 8, 8);
      const double t0 = 1704067200.0 + (k / 4) * 86400.0;
      Forecast fc;
      fc.source = sources[k % 4];
      fc.product = "bench";
      fc.issue_unix_s = t0;
      fc.flow = *SampleFlow(UniformFlow(0.1, 0.0), *g, EvenTimes(t0, 5 * 86400.0, 86400.0));
      (void)(*c)->Ingest(fc, storage::HashToHex(storage::Xxh64(&k, sizeof(k))));
    }
    return std::move(*c);
  }();
  return *catalog;
}

void BM_LatestCovering1000(benchmark::State& state) {
  storage::Catalog& c = ThousandForecastCatalog();
  const auto snap = c.snapshot();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(0, 1);
  int found = 0;
  for (auto _ : state) {
    const double lon = -170 + 300 * U(rng), lat = -55 + 95 * U(rng);
    const double t = 1704067200.0 + 250 * 86400.0 * U(rng);
    const storage::ForecastEntry* e =
        snap->LatestCovering(storage::Region{lon, lon + 0.5, lat, lat + 0.5}, t);
    found += e != nullptr;
    benchmark::DoNotOptimize(e);
  }
  state.counters["forecasts"] = static_cast<double>(snap->entries().size());
  state.counters["hit_fraction"] = static_cast<double>(found) / state.iterations();
}
BENCHMARK(BM_LatestCovering1000)->Unit(benchmark::kMicrosecond);

// The worst case: a region inside every forecast's latitudes but east of all their longitudes,
// at times when about 20 of them are valid, so the whole key array is scanned without a hit
// (the bound tests/storage_sqlite_catalog_test.cc used to assert, measured here instead).
void BM_LatestCoveringMiss1000(benchmark::State& state) {
  storage::Catalog& c = ThousandForecastCatalog();
  const auto snap = c.snapshot();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(0, 1);
  int found = 0;
  for (auto _ : state) {
    const double t = 1704067200.0 + 250 * 86400.0 * U(rng);
    const storage::ForecastEntry* e = snap->LatestCovering(storage::Region{175, 175.5, 0, 0.5}, t);
    found += e != nullptr;
    benchmark::DoNotOptimize(e);
  }
  if (found > 0) state.SkipWithError("a forecast covers the miss region");
}
BENCHMARK(BM_LatestCoveringMiss1000)->Unit(benchmark::kMicrosecond);

void BM_MmapLoadCmems(benchmark::State& state) {
  static std::string blob_path = [] {
    const std::string dir = FreshDir("mmap");
    auto c = storage::Catalog::Open(dir);
    auto fc = ReadForecast({kCmems}, ReadOptions{});
    auto r = (*c)->Ingest(*fc, *storage::HashFiles({kCmems}));
    return (*c)->snapshot()->Get(r->id)->blob_path;
  }();
  for (auto _ : state) {
    auto blob = storage::MappedBlob::Open(blob_path, /*verify_payload=*/true);
    if (!blob.ok()) state.SkipWithError(std::string(blob.status().message()).c_str());
    benchmark::DoNotOptimize(blob);
  }
}
BENCHMARK(BM_MmapLoadCmems)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same grid with 8 time steps (a 62 MB blob), checksum verified, and without the checksum.
void BM_MmapLoad8Steps1441x661(benchmark::State& state) {
  static std::string blob_path = [] {
    const std::string path = FreshDir("mmap8") + "/big.hhb";
    const LonLatGrid grid = *LonLatGrid::Create(-100, -30, 0.25, 0.08, 1441, 661);
    const int nt = 8;
    std::vector<float> u(grid.size() * nt), v(grid.size() * nt);
    for (size_t c = 0; c < u.size(); ++c) {
      u[c] = static_cast<float>(c % 1000) * 1e-3f;
      v[c] = -u[c];
    }
    Forecast fc;
    fc.source = "hycom";
    fc.issue_unix_s = 1704067200.0;
    fc.flow = *FlowField::Create(grid, EvenTimes(fc.issue_unix_s, 3600.0 * (nt - 1), 3600.0), u, v);
    if (!storage::WriteForecastBlob(path, fc).ok()) return std::string();
    return path;
  }();
  const bool verify = state.range(0) != 0;
  for (auto _ : state) {
    auto blob = storage::MappedBlob::Open(blob_path, verify);
    if (!blob.ok()) state.SkipWithError(std::string(blob.status().message()).c_str());
    benchmark::DoNotOptimize(blob);
  }
}
BENCHMARK(BM_MmapLoad8Steps1441x661)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace hh

BENCHMARK_MAIN();
