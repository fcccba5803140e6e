// Registry (registry.h): the contract every implementation keeps (rows replace by key, loads
// by name, zones, sequences seen once, the newest value versions and the old ones for retention,
// jobs with their last metadata, everything durable across a reopen), written against the interface
// and instantiated for each implementation: today SqliteRegistry. A new implementation (e.g. a
// database shared by several nodes) adds an opener to Implementations below.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "server/serving/registry.h"
#include "server/serving/sqlite_registry.h"
#include "tests/contract_test_util.h"

namespace hh::serving {
namespace {

using hitchhike::v1::Mission;
using hitchhike::v1::SolveMetadata;
using hitchhike::v1::Vessel;

struct SqliteStore {
  static constexpr char kName[] = "Sqlite";
  // Opens the store behind `dir` (the same store again on a second call).
  static absl::StatusOr<std::unique_ptr<Registry>> Open(const std::string& dir) {
    return SqliteRegistry::Open(dir);
  }
};

template <typename Impl>
class RegistryContract : public test::StoreContract<Registry, Impl> {};

using Implementations = ::testing::Types<SqliteStore>;
TYPED_TEST_SUITE(RegistryContract, Implementations, test::ImplName);

Mission MakeMission(const std::string& name, double radius_m) {
  Mission m;
  m.set_name(name);
  m.set_target_radius_m(radius_m);
  return m;
}

Vessel MakeVessel(const std::string& name, uint32_t handle) {
  Vessel v;
  v.set_name(name);
  v.set_sbd_handle(handle);
  return v;
}

std::vector<std::string> Names(const std::vector<Mission>& ms) {
  std::vector<std::string> out;
  for (const Mission& m : ms) out.push_back(m.name());
  return out;
}

TYPED_TEST(RegistryContract, MissionsReplaceByNameLoadByNameAndSurviveAReopen) {
  {
    auto r = this->Open();
    ASSERT_NE(r, nullptr);
    ASSERT_TRUE(r->PutMission(MakeMission("operators/b/missions/z", 1), "b").ok());
    ASSERT_TRUE(r->PutMission(MakeMission("operators/a/missions/m", 2), "a").ok());
    ASSERT_TRUE(r->PutMission(MakeMission("operators/a/missions/x", 3), "a").ok());
    ASSERT_TRUE(r->PutMission(MakeMission("operators/a/missions/m", 20), "a").ok());  // replaces
    ASSERT_TRUE(r->DeleteMission("operators/a/missions/x").ok());
    EXPECT_TRUE(r->DeleteMission("operators/a/missions/never").ok());
    auto ms = r->LoadMissions();
    ASSERT_TRUE(ms.ok()) << ms.status();
    EXPECT_EQ(Names(*ms),
              (std::vector<std::string>{"operators/a/missions/m", "operators/b/missions/z"}));
  }
  auto r = this->Open();
  ASSERT_NE(r, nullptr);
  auto ms = r->LoadMissions();
  ASSERT_TRUE(ms.ok()) << ms.status();
  ASSERT_EQ(ms->size(), 2u);
  EXPECT_EQ((*ms)[0].name(), "operators/a/missions/m");
  EXPECT_EQ((*ms)[0].target_radius_m(), 20);
  EXPECT_EQ((*ms)[1].target_radius_m(), 1);
}

TYPED_TEST(RegistryContract, VesselsReplaceByNameAndSurviveAReopen) {
  {
    auto r = this->Open();
    ASSERT_NE(r, nullptr);
    ASSERT_TRUE(r->PutVessel(MakeVessel("operators/a/vessels/v2", 2), "a").ok());
    ASSERT_TRUE(r->PutVessel(MakeVessel("operators/a/vessels/v1", 1), "a").ok());
    Vessel moved = MakeVessel("operators/a/vessels/v2", 2);
    moved.mutable_last_position()->set_lon_deg(-88.5);
    ASSERT_TRUE(r->PutVessel(moved, "a").ok());
  }
  auto r = this->Open();
  ASSERT_NE(r, nullptr);
  auto vs = r->LoadVessels();
  ASSERT_TRUE(vs.ok()) << vs.status();
  ASSERT_EQ(vs->size(), 2u);
  EXPECT_EQ((*vs)[0].name(), "operators/a/vessels/v1");
  EXPECT_EQ((*vs)[1].sbd_handle(), 2u);
  EXPECT_EQ((*vs)[1].last_position().lon_deg(), -88.5);
}

TYPED_TEST(RegistryContract, ZonesReplaceByNameDeleteAndSurviveAReopen) {
  auto zone = [](const std::string& name, int64_t version) {
    hitchhike::v1::Zone z;
    z.set_name(name);
    z.set_version(version);
    return z;
  };
  {
    auto r = this->Open();
    ASSERT_NE(r, nullptr);
    ASSERT_TRUE(r->PutZone(zone("operators/b/zones/z", 1), "b").ok());
    ASSERT_TRUE(r->PutZone(zone("operators/a/zones/y", 1), "a").ok());
    ASSERT_TRUE(r->PutZone(zone("operators/a/zones/x", 1), "a").ok());
    ASSERT_TRUE(r->PutZone(zone("operators/a/zones/y", 2), "a").ok());  // replaces
    ASSERT_TRUE(r->DeleteZone("operators/a/zones/x").ok());
    EXPECT_TRUE(r->DeleteZone("operators/a/zones/never").ok());
  }
  auto r = this->Open();
  ASSERT_NE(r, nullptr);
  auto zs = r->LoadZones();
  ASSERT_TRUE(zs.ok()) << zs.status();
  ASSERT_EQ(zs->size(), 2u);
  EXPECT_EQ((*zs)[0].name(), "operators/a/zones/y");
  EXPECT_EQ((*zs)[0].version(), 2);
  EXPECT_EQ((*zs)[1].name(), "operators/b/zones/z");
}

TYPED_TEST(RegistryContract, ASequenceIsFreshOncePerVesselAcrossAReopen) {
  {
    auto r = this->Open();
    ASSERT_NE(r, nullptr);
    EXPECT_EQ(*r->MarkSequence("v", 1), true);
    EXPECT_EQ(*r->MarkSequence("v", 1), false);
    EXPECT_EQ(*r->MarkSequence("v", 2), true);
    EXPECT_EQ(*r->MarkSequence("w", 1), true);  // per vessel
  }
  auto r = this->Open();
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(*r->MarkSequence("v", 1), false);
  EXPECT_EQ(*r->MarkSequence("v", 3), true);
}

TYPED_TEST(RegistryContract, DeleteVesselRemovesItsRowAndSequencesDurably) {
  {
    auto r = this->Open();
    ASSERT_NE(r, nullptr);
    ASSERT_TRUE(r->PutVessel(MakeVessel("operators/a/vessels/v1", 1), "a").ok());
    ASSERT_TRUE(r->PutVessel(MakeVessel("operators/a/vessels/v2", 2), "a").ok());
    EXPECT_EQ(*r->MarkSequence("operators/a/vessels/v1", 7), true);
    EXPECT_EQ(*r->MarkSequence("operators/a/vessels/v2", 7), true);
    ASSERT_TRUE(r->DeleteVessel("operators/a/vessels/v1").ok());
    EXPECT_TRUE(r->DeleteVessel("operators/a/vessels/none").ok());  // OK when there is none
  }
  auto r = this->Open();
  ASSERT_NE(r, nullptr);
  auto vs = r->LoadVessels();
  ASSERT_TRUE(vs.ok()) << vs.status();
  ASSERT_EQ(vs->size(), 1u);
  EXPECT_EQ((*vs)[0].name(), "operators/a/vessels/v2");
  EXPECT_EQ(*r->MarkSequence("operators/a/vessels/v1", 7), true);   // forgotten with the vessel
  EXPECT_EQ(*r->MarkSequence("operators/a/vessels/v2", 7), false);  // the other vessel's kept
}

TYPED_TEST(RegistryContract, LatestValuesOldValuesForRetentionAndDelete) {
  auto r = this->Open();
  ASSERT_NE(r, nullptr);
  for (int v = 1; v <= 3; ++v) {
    ASSERT_TRUE(r->AddValue({"m/a", v, "fc-" + std::to_string(v), 100.0 * v, 1000.0 + v,
                             "/values/a" + std::to_string(v)})
                    .ok());
  }
  ASSERT_TRUE(r->AddValue({"m/b", 1, "fc-1", 100, 1001, "/values/b1"}).ok());
  auto latest = r->LatestValues();
  ASSERT_TRUE(latest.ok()) << latest.status();
  ASSERT_EQ(latest->size(), 2u);
  const ValueRecord& a = (*latest)[0];
  EXPECT_EQ(a.mission, "m/a");
  EXPECT_EQ(a.version, 3);
  EXPECT_EQ(a.forecast_id, "fc-3");
  EXPECT_EQ(a.forecast_issue_unix_s, 300);
  EXPECT_EQ(a.computed_unix_s, 1003);
  EXPECT_EQ(a.path, "/values/a3");
  EXPECT_EQ((*latest)[1].mission, "m/b");
  auto old = r->OldValues("m/a", 1);
  ASSERT_TRUE(old.ok()) << old.status();
  ASSERT_EQ(old->size(), 2u);
  EXPECT_EQ((*old)[0].version, 2);  // newest first
  EXPECT_EQ((*old)[1].version, 1);
  EXPECT_EQ((*old)[1].path, "/values/a1");
  EXPECT_TRUE(r->OldValues("m/a", 3)->empty());
  EXPECT_TRUE(r->OldValues("m/none", 1)->empty());
  ASSERT_TRUE(r->DeleteValue("m/a", 3).ok());
  EXPECT_EQ(r->LatestValues()->at(0).version, 2);
}

TYPED_TEST(RegistryContract, JobsKeepTheirLastMetadataInTheOrderOfTheirLastWrite) {
  auto job = [](const std::string& id, SolveMetadata::State state) {
    JobRecord j;
    j.id = id;
    j.meta.set_mission("m/a");
    j.meta.set_state(state);
    return j;
  };
  {
    auto r = this->Open();
    ASSERT_NE(r, nullptr);
    ASSERT_TRUE(r->PutJob(job("operations/1", SolveMetadata::QUEUED)).ok());
    ASSERT_TRUE(r->PutJob(job("operations/2", SolveMetadata::QUEUED)).ok());
    ASSERT_TRUE(r->PutJob(job("operations/1", SolveMetadata::SUCCEEDED)).ok());
  }
  auto r = this->Open();
  ASSERT_NE(r, nullptr);
  auto jobs = r->LoadJobs();
  ASSERT_TRUE(jobs.ok()) << jobs.status();
  ASSERT_EQ(jobs->size(), 2u);
  EXPECT_EQ((*jobs)[0].id, "operations/2");
  EXPECT_EQ((*jobs)[0].meta.state(), SolveMetadata::QUEUED);
  EXPECT_EQ((*jobs)[1].id, "operations/1");
  EXPECT_EQ((*jobs)[1].meta.state(), SolveMetadata::SUCCEEDED);
}

}  // namespace
}  // namespace hh::serving
