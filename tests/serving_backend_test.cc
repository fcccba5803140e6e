// Backend: solves on new forecasts, publishes by atomic swap, never replaces a good value
// function with a failed solve, and serves stored versions after a restart without solving; its
// catalog, registry and job queues come from the injected factories (BackendStores).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>

#include "server/ingest/netcdf/netcdf_currents.h"
#include "server/planning/flow/analytic.h"
#include "server/planning/hj/heading.h"
#include "server/serving/backend.h"
#include "server/serving/names.h"
#include "server/serving/scheduler.h"
#include "tests/serving_test_util.h"
#include "tests/temp_dir.h"
#include "tests/test_util.h"

namespace hh::serving {
namespace {

namespace fs = std::filesystem;
using test::kT0;

std::string FreshDir(const std::string& name) { return test::FreshTestDir(name); }

// A uniform eastward current over 90..88 W, 24..26 N for 48 h from `t0`, as a CF file.
std::string WriteForecast(const std::string& dir, const std::string& name, double t0,
                          double u_mps) {
  auto grid = LonLatGrid::FromBounds(-90, -88, 24, 26, 41, 41);
  EXPECT_TRUE(grid.ok());
  auto flow = SampleFlow(UniformFlow(u_mps, 0), *grid, EvenTimes(t0, 48 * 3600.0, 3 * 3600.0));
  EXPECT_TRUE(flow.ok());
  const std::string path = dir + "/" + name;
  EXPECT_TRUE(WriteCfCurrents(*flow, path).ok());
  return path;
}

hitchhike::v1::Mission TestMission() {
  return test_rig::NavigationMission("operators/acme/missions/m1", -88.6, 25.0, 10000, 0.5);
}

BackendOptions Options(const std::string& dir) {
  BackendOptions o;
  o.data_dir = dir + "/data";
  return o;
}

TEST(Backend, SolvesPublishesAndSwapsOnANewerForecast) {
  const std::string dir = FreshDir("swap");
  auto b = Backend::Open(Options(dir));
  ASSERT_TRUE(b.ok()) << b.status();
  auto m = (*b)->CreateMission("acme", TestMission());
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->value_state(), hitchhike::v1::Mission::PENDING);  // no forecast yet

  auto first = (*b)->IngestFiles({WriteForecast(dir, "a.nc", kT0, 0.2)}, "", "", "");
  ASSERT_TRUE(first.ok()) << first.status();
  (*b)->WaitIdle();
  const auto before = (*b)->snapshot();
  ASSERT_EQ(before->values.count("operators/acme/missions/m1"), 1u);
  const MissionValue& v1 = before->values.at("operators/acme/missions/m1");
  EXPECT_EQ(v1.version, 1);
  EXPECT_EQ(v1.forecast_id, first->id);
  EXPECT_EQ((*b)->GetMission("operators/acme/missions/m1")->value_state(),
            hitchhike::v1::Mission::READY);
  // 0.2 m/s tailwind + 0.5 m/s thrust from 0.5 deg west of the target disk edge.
  auto a = QueryPoint(v1.vf, -89.2, 25.0, kT0);
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(a->reachable);
  const double dist_m = 0.6 * kEarthRadiusM * kDegToRad * std::cos(25 * kDegToRad) - 10000;
  EXPECT_NEAR(*a->ttr_s, dist_m / 0.7, 0.03 * dist_m / 0.7);
  EXPECT_NEAR(*a->heading_deg, 90, 2);

  auto second = (*b)->IngestFiles({WriteForecast(dir, "b.nc", kT0 + 86400, 0.1)}, "", "", "");
  ASSERT_TRUE(second.ok()) << second.status();
  (*b)->WaitIdle();
  const auto after = (*b)->snapshot();
  const MissionValue& v2 = after->values.at("operators/acme/missions/m1");
  EXPECT_EQ(v2.version, 2);
  EXPECT_EQ(v2.forecast_id, second->id);
  EXPECT_GT(after->epoch, before->epoch);
  // The old snapshot is immutable: a reader that holds it still sees version 1, intact.
  EXPECT_EQ(before->values.at("operators/acme/missions/m1").version, 1);
  EXPECT_TRUE(
      QueryPoint(before->values.at("operators/acme/missions/m1").vf, -89.2, 25.0, kT0).ok());
}

TEST(Backend, AFailedSolveNeverReplacesAGoodValueAndRestartServesStoredVersions) {
  const std::string dir = FreshDir("fail");
  BackendOptions o = Options(dir);
  bool fail = false;
  o.after_blob_written = [&fail]() {
    return fail ? absl::InternalError("injected crash after the blob write") : absl::OkStatus();
  };
  std::string good_forecast;
  {
    auto b = Backend::Open(o);
    ASSERT_TRUE(b.ok()) << b.status();
    ASSERT_TRUE((*b)->CreateMission("acme", TestMission()).ok());
    auto first = (*b)->IngestFiles({WriteForecast(dir, "a.nc", kT0, 0.2)}, "", "", "");
    ASSERT_TRUE(first.ok());
    good_forecast = first->id;
    (*b)->WaitIdle();
    fail = true;
    ASSERT_TRUE((*b)->IngestFiles({WriteForecast(dir, "b.nc", kT0 + 86400, 0.1)}, "", "", "").ok());
    (*b)->WaitIdle();
    const auto snap = (*b)->snapshot();
    EXPECT_EQ(snap->values.at("operators/acme/missions/m1").version, 1);
    EXPECT_EQ(snap->values.at("operators/acme/missions/m1").forecast_id, good_forecast);
    auto m = (*b)->GetMission("operators/acme/missions/m1");
    EXPECT_EQ(m->value_state(), hitchhike::v1::Mission::READY);  // still serving version 1
    EXPECT_NE(m->value_error().find("injected crash"), std::string::npos);
    auto op = (*b)->GetOperation(m->latest_operation());
    ASSERT_TRUE(op.ok());
    EXPECT_TRUE(op->done());
    EXPECT_TRUE(op->has_error());
  }
  // Restart: version 1 is served straight from storage, before any solve runs; then the
  // startup schedule solves the newest forecast again (this time it succeeds).
  o.after_blob_written = nullptr;
  auto b = Backend::Open(o);
  ASSERT_TRUE(b.ok()) << b.status();
  const auto snap = (*b)->snapshot();
  ASSERT_EQ(snap->values.count("operators/acme/missions/m1"), 1u);
  EXPECT_EQ(snap->values.at("operators/acme/missions/m1").forecast_id, good_forecast);
  EXPECT_EQ(snap->values.at("operators/acme/missions/m1").version, 1);
  (*b)->WaitIdle();
  const auto later = (*b)->snapshot();
  EXPECT_NE(later->values.at("operators/acme/missions/m1").forecast_id, good_forecast);
  // Version numbers never repeat, even though the failed job had taken version 2.
  EXPECT_GE(later->values.at("operators/acme/missions/m1").version, 2);
}

TEST(Backend, RestartWithNothingNewSolvesNothing) {
  const std::string dir = FreshDir("restart");
  {
    auto b = Backend::Open(Options(dir));
    ASSERT_TRUE(b.ok());
    ASSERT_TRUE((*b)->CreateMission("acme", TestMission()).ok());
    ASSERT_TRUE((*b)->IngestFiles({WriteForecast(dir, "a.nc", kT0, 0.2)}, "", "", "").ok());
    (*b)->WaitIdle();
  }
  auto b = Backend::Open(Options(dir));
  ASSERT_TRUE(b.ok());
  (*b)->WaitIdle();
  double last;
  int64_t ok, failed;
  (*b)->SolveStats(&last, &ok, &failed);
  EXPECT_EQ(ok, 0);
  EXPECT_EQ(failed, 0);
  EXPECT_EQ((*b)->snapshot()->values.at("operators/acme/missions/m1").version, 1);
}

TEST(Backend, DeletedMissionDisappearsFromTheSnapshot) {
  const std::string dir = FreshDir("delete");
  auto b = Backend::Open(Options(dir));
  ASSERT_TRUE(b.ok());
  ASSERT_TRUE((*b)->CreateMission("acme", TestMission()).ok());
  EXPECT_TRUE(absl::IsAlreadyExists((*b)->CreateMission("acme", TestMission()).status()));
  ASSERT_TRUE((*b)->IngestFiles({WriteForecast(dir, "a.nc", kT0, 0.2)}, "", "", "").ok());
  (*b)->WaitIdle();
  ASSERT_TRUE((*b)->DeleteMission("operators/acme/missions/m1").ok());
  EXPECT_EQ((*b)->snapshot()->values.count("operators/acme/missions/m1"), 0u);
  EXPECT_FALSE((*b)->GetMission("operators/acme/missions/m1").has_value());
  EXPECT_TRUE(absl::IsNotFound((*b)->DeleteMission("operators/acme/missions/m1")));
}

TEST(Backend, RetentionDropsOldForecastsButKeepsServing) {
  const std::string dir = FreshDir("retention");
  BackendOptions o = Options(dir);
  o.retention.max_cycles_per_source = 1;
  auto b = Backend::Open(o);
  ASSERT_TRUE(b.ok());
  ASSERT_TRUE((*b)->CreateMission("acme", TestMission()).ok());
  auto first = (*b)->IngestFiles({WriteForecast(dir, "a.nc", kT0, 0.2)}, "", "", "");
  ASSERT_TRUE(first.ok());
  (*b)->WaitIdle();
  auto second = (*b)->IngestFiles({WriteForecast(dir, "b.nc", kT0 + 86400, 0.1)}, "", "", "");
  ASSERT_TRUE(second.ok());
  (*b)->WaitIdle();
  const auto snap = (*b)->snapshot();
  EXPECT_EQ(snap->catalog->Get(first->id), nullptr);  // the older cycle is gone
  ASSERT_NE(snap->catalog->Get(second->id), nullptr);
  EXPECT_EQ(snap->values.at("operators/acme/missions/m1").version, 2);
  EXPECT_EQ(snap->values.at("operators/acme/missions/m1").forecast_id, second->id);
}

TEST(Backend, OpensItsStoresAndQueuesThroughTheInjectedFactories) {
  const std::string dir = FreshDir("stores");
  BackendOptions o = Options(dir);
  std::vector<std::string> opened;
  int queues = 0;
  std::atomic<int> job_changes{0};
  o.stores.open_catalog = [&](const std::string& data_dir) {
    opened.push_back("catalog " + data_dir);
    return storage::Catalog::Open(data_dir);
  };
  o.stores.open_registry = [&](const std::string& data_dir) {
    opened.push_back("registry " + data_dir);
    return Registry::Open(data_dir);
  };
  o.stores.make_job_queue = [&](const JobQueueOptions& qo, JobQueue::OnChange on_change) {
    ++queues;
    return MakeJobQueue(nullptr, qo, [&job_changes, on_change](const JobInfo& info) {
      ++job_changes;
      on_change(info);
    });
  };
  {
    auto b = Backend::Open(o);
    ASSERT_TRUE(b.ok()) << b.status();
    const std::string data = (*b)->options().data_dir;
    EXPECT_EQ(opened, (std::vector<std::string>{"catalog " + data, "registry " + data}));
    EXPECT_EQ(queues, 3);  // solves, imports, what-ifs
    ASSERT_TRUE((*b)->CreateMission("acme", TestMission()).ok());
    ASSERT_TRUE((*b)->IngestFiles({WriteForecast(dir, "a.nc", kT0, 0.2)}, "", "", "").ok());
    (*b)->WaitIdle();
    EXPECT_EQ((*b)->GetMission("operators/acme/missions/m1")->value_state(),
              hitchhike::v1::Mission::READY);
    EXPECT_GE(job_changes.load(), 3);  // the solve ran on an injected queue: queued, running, done
  }
  // A store that does not open stops the backend with its error.
  o.stores.open_registry = [](const std::string&) -> absl::StatusOr<std::unique_ptr<Registry>> {
    return absl::UnavailableError("registry down");
  };
  auto b = Backend::Open(o);
  EXPECT_TRUE(absl::IsUnavailable(b.status())) << b.status();
}

TEST(Backend, AFixPublishesASnapshotThatSharesTheComposedMissionsAndValues) {
  const std::string dir = FreshDir("fixshare");
  auto b = Backend::Open(Options(dir));
  ASSERT_TRUE(b.ok()) << b.status();
  const std::string m1 = "operators/acme/missions/m1";
  ASSERT_TRUE((*b)->CreateMission("acme", TestMission()).ok());
  ASSERT_TRUE((*b)->IngestFiles({WriteForecast(dir, "a.nc", kT0, 0.2)}, "", "", "").ok());
  (*b)->WaitIdle();
  hitchhike::v1::Vessel v;
  v.set_name("operators/acme/vessels/a");
  v.set_mission(m1);
  v.set_u_max_mps(0.5);
  ASSERT_TRUE((*b)->RegisterVessel("acme", v).ok());
  const auto ready = (*b)->snapshot();
  ASSERT_EQ(ready->GetMission(m1, 0)->value_version(), 1);
  ASSERT_EQ(*(*b)->ReportFix(v.name(), -89.5, 25, kT0, 0.3, std::nullopt), FixOutcome::kStored);
  const auto fixed = (*b)->snapshot();
  EXPECT_GT(fixed->epoch, ready->epoch);
  // Nothing a mission is composed from changed: the new snapshot shares them and the values.
  EXPECT_TRUE(fixed->fleet->missions.SameAs(ready->fleet->missions));
  EXPECT_TRUE(fixed->values.SameAs(ready->values));
  EXPECT_FALSE(fixed->fleet->vessels.SameAs(ready->fleet->vessels));
  EXPECT_EQ(fixed->GetVessel(v.name())->last_position().lon_deg(), -89.5);
  EXPECT_FALSE(ready->GetVessel(v.name())->has_last_position());
  // A newer forecast's solve is composed in, and a fix after it keeps showing it.
  ASSERT_TRUE((*b)->IngestFiles({WriteForecast(dir, "b.nc", kT0 + 86400, 0.1)}, "", "", "").ok());
  (*b)->WaitIdle();
  const auto resolved = (*b)->snapshot();
  EXPECT_FALSE(resolved->fleet->missions.SameAs(fixed->fleet->missions));
  EXPECT_EQ(resolved->GetMission(m1, 0)->value_version(), 2);
  ASSERT_EQ(*(*b)->ReportFix(v.name(), -89.4, 25, kT0 + 60, 0.3, std::nullopt),
            FixOutcome::kStored);
  const auto later = (*b)->snapshot();
  EXPECT_TRUE(later->fleet->missions.SameAs(resolved->fleet->missions));
  EXPECT_EQ(later->GetMission(m1, 0)->value_version(), 2);
  EXPECT_EQ(later->values.at(m1).version, 2);
  EXPECT_EQ(later->GetVessel(v.name())->last_position().lon_deg(), -89.4);
  // Deleting the mission recomposes: it is gone from the missions and the values.
  ASSERT_TRUE((*b)->DeleteMission(m1).ok());
  EXPECT_EQ((*b)->snapshot()->fleet->missions.count(m1), 0u);
  EXPECT_EQ((*b)->snapshot()->values.count(m1), 0u);
}

}  // namespace
}  // namespace hh::serving
