// Fleet publish cost on the SBD path: one vessel fix through Backend::ReportFix (the fleet
// store's write, its publish and the ServingSnapshot publish that follows), with 10, 100 and 1000
// registered vessels and 100 missions (no forecast catalogued, so no solve runs).
//  - BM_FixPublish/<vessels>: the registry is an in-memory stand-in that keeps nothing, so the
//    figure is the publish alone;
//  - BM_FixPublishSqlite/<vessels>: the default SQLite registry (one fsynced write per fix), the
//    whole path as the server runs it.
// Run: build/bench/serving_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "server/serving/backend.h"
#include "server/serving/registry.h"

namespace hh::serving {
namespace {

constexpr int kMissions = 100;

// Keeps nothing: every write succeeds, every load is empty, every sequence is fresh.
class NullRegistry final : public Registry {
 public:
  absl::Status PutMission(const hitchhike::v1::Mission&, const std::string&) override {
    return absl::OkStatus();
  }
  absl::Status DeleteMission(const std::string&) override { return absl::OkStatus(); }
  absl::StatusOr<std::vector<hitchhike::v1::Mission>> LoadMissions() override {
    return std::vector<hitchhike::v1::Mission>{};
  }
  absl::Status PutVessel(const hitchhike::v1::Vessel&, const std::string&) override {
    return absl::OkStatus();
  }
  absl::StatusOr<std::vector<hitchhike::v1::Vessel>> LoadVessels() override {
    return std::vector<hitchhike::v1::Vessel>{};
  }
  absl::Status DeleteVessel(const std::string&) override { return absl::OkStatus(); }
  absl::StatusOr<bool> MarkSequence(const std::string&, uint32_t) override { return true; }
  absl::Status PutZone(const hitchhike::v1::Zone&, const std::string&) override {
    return absl::OkStatus();
  }
  absl::Status DeleteZone(const std::string&) override { return absl::OkStatus(); }
  absl::StatusOr<std::vector<hitchhike::v1::Zone>> LoadZones() override {
    return std::vector<hitchhike::v1::Zone>{};
  }
  absl::Status AddValue(const ValueRecord&) override { return absl::OkStatus(); }
  absl::StatusOr<std::vector<ValueRecord>> LatestValues() override {
    return std::vector<ValueRecord>{};
  }
  absl::StatusOr<std::vector<ValueRecord>> OldValues(const std::string&, int) override {
    return std::vector<ValueRecord>{};
  }
  absl::Status DeleteValue(const std::string&, int64_t) override { return absl::OkStatus(); }
  absl::Status PutJob(const JobRecord&) override { return absl::OkStatus(); }
  absl::StatusOr<std::vector<JobRecord>> LoadJobs() override { return std::vector<JobRecord>{}; }
};

std::string FreshDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   absl::StrCat("hh_bench_serving_", name, "_", ::getpid());
  std::filesystem::remove_all(dir);
  return dir.string();
}

// A backend with kMissions missions (targets on a lattice in the Gulf of Mexico) and `vessels`
// vessels spread over them, each with one fix.
std::unique_ptr<Backend> MakeFleet(const std::string& dir, int vessels, bool sqlite) {
  BackendOptions o;
  o.data_dir = dir;
  if (!sqlite) {
    o.stores.open_registry = [](const std::string&) -> absl::StatusOr<std::unique_ptr<Registry>> {
      return std::make_unique<NullRegistry>();
    };
  }
  o.now = [] { return 1704067200.0; };
  auto b = Backend::Open(o);
  if (!b.ok()) return nullptr;
  for (int i = 0; i < kMissions; ++i) {
    hitchhike::v1::Mission m;
    m.set_name(absl::StrCat("operators/acme/missions/m", i));
    m.mutable_target()->set_lon_deg(-95 + (i % 10));
    m.mutable_target()->set_lat_deg(20 + (i / 10) * 0.5);
    m.set_target_radius_m(25000);
    m.set_u_max_mps(0.5);
    m.set_objective(hitchhike::v1::Mission::NAVIGATION);
    if (!(*b)->CreateMission("acme", std::move(m)).ok()) return nullptr;
  }
  for (int i = 0; i < vessels; ++i) {
    hitchhike::v1::Vessel v;
    v.set_name(absl::StrCat("operators/acme/vessels/v", i));
    v.set_mission(absl::StrCat("operators/acme/missions/m", i % kMissions));
    v.set_u_max_mps(0.5);
    if (!(*b)->RegisterVessel("acme", std::move(v)).ok()) return nullptr;
    if (!(*b)->ReportFix(absl::StrCat("operators/acme/vessels/v", i), -90, 25, 1704067200, 0.4,
                         std::nullopt)
             .ok()) {
      return nullptr;
    }
  }
  return *std::move(b);
}

void FixPublish(benchmark::State& state, bool sqlite) {
  const int vessels = static_cast<int>(state.range(0));
  const std::string dir = FreshDir(absl::StrCat(sqlite ? "sqlite" : "null", vessels));
  std::unique_ptr<Backend> b = MakeFleet(dir, vessels, sqlite);
  if (!b) {
    state.SkipWithError("fleet set-up failed");
    return;
  }
  std::vector<std::string> names;
  for (int i = 0; i < vessels; ++i) names.push_back(absl::StrCat("operators/acme/vessels/v", i));
  double t = 1704067200;
  size_t k = 0;
  for (auto _ : state) {
    t += 60;  // newer than every stored fix: the fix is applied and published
    auto r = b->ReportFix(names[k++ % names.size()], -90.01, 25.01, t, 0.4, std::nullopt);
    if (!r.ok()) {
      state.SkipWithError(std::string(r.status().message()).c_str());
      break;
    }
  }
  b.reset();
  std::filesystem::remove_all(dir);
}

void BM_FixPublish(benchmark::State& state) { FixPublish(state, false); }
BENCHMARK(BM_FixPublish)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

void BM_FixPublishSqlite(benchmark::State& state) { FixPublish(state, true); }
BENCHMARK(BM_FixPublishSqlite)->Arg(10)->Arg(1000)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
}  // namespace hh::serving

BENCHMARK_MAIN();
