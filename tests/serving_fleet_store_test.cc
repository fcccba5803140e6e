// FleetStore: missions and vessels persist through the registry, every write publishes a new
// immutable view, readers never wait for a writer; and the Backend's snapshot carries the fleet
// (a snapshot from before a change does not show it, one from after does).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "server/serving/backend.h"
#include "server/serving/fleet_store.h"
#include "server/serving/names.h"
#include "server/serving/registry.h"
#include "tests/temp_dir.h"

namespace hh::serving {
namespace {

using hitchhike::v1::Mission;
using hitchhike::v1::Vessel;

Mission TestMission(const std::string& name) {
  Mission m;
  m.set_name(name);
  m.mutable_target()->set_lon_deg(-88.6);
  m.mutable_target()->set_lat_deg(25.0);
  m.set_target_radius_m(10000);
  m.set_u_max_mps(0.5);
  m.set_objective(Mission::NAVIGATION);
  return m;
}

Vessel TestVessel(const std::string& name) {
  Vessel v;
  v.set_name(name);
  v.set_mission("operators/acme/missions/m1");
  v.set_u_max_mps(0.5);
  return v;
}

TEST(FleetStore, MissionsAndVesselsPersistAndEveryWritePublishesANewView) {
  const std::string dir = test::FreshTestDir("fleet");
  {
    auto reg = Registry::Open(dir);
    ASSERT_TRUE(reg.ok()) << reg.status();
    int changes = 0;
    std::unique_ptr<FleetStore> store;
    auto opened = FleetStore::Open(reg->get(), {.on_change = [&] {
                                     ++changes;
                                     // Called after the publish: the view already shows it.
                                     EXPECT_FALSE(store->view()->missions.empty());
                                   }});
    ASSERT_TRUE(opened.ok()) << opened.status();
    store = *std::move(opened);
    const auto empty = store->view();
    Mission m = TestMission("operators/acme/missions/m1");
    m.set_value_state(Mission::READY);  // never stored
    auto created = store->CreateMission("acme", m);
    ASSERT_TRUE(created.ok()) << created.status();
    EXPECT_EQ(created->value_state(), Mission::VALUE_STATE_UNSPECIFIED);
    EXPECT_EQ(changes, 1);
    EXPECT_TRUE(empty->missions.empty());  // the old view is immutable
    const auto one = store->view();
    ASSERT_EQ(one->missions.count(m.name()), 1u);
    EXPECT_EQ(one->mission_operator.at(m.name()), "acme");
    EXPECT_TRUE(absl::IsAlreadyExists(store->CreateMission("acme", m).status()));
    EXPECT_EQ(changes, 1);  // a failed write publishes nothing
    EXPECT_EQ(store->view(), one);

    auto a = store->RegisterVessel("acme", TestVessel("operators/acme/vessels/a"), 1000);
    auto b = store->RegisterVessel("acme", TestVessel("operators/acme/vessels/b"), 1000);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(a->sbd_handle(), 1u);
    EXPECT_EQ(b->sbd_handle(), 2u);
    EXPECT_EQ(a->last_sog_mps(), -1);
    EXPECT_TRUE(absl::IsAlreadyExists(
        store->RegisterVessel("acme", TestVessel("operators/acme/vessels/a"), 1000).status()));
    EXPECT_EQ(store->view()->vessel_by_handle.at(2), "operators/acme/vessels/b");

    // Newest fix wins; a repeated sequence is reported and changes nothing.
    EXPECT_EQ(*store->ReportFix(a->name(), -89, 25, 2000, 1.5, 7), FixOutcome::kStored);
    EXPECT_EQ(*store->ReportFix(a->name(), -80, 20, 3000, 1.5, 7), FixOutcome::kDuplicateSequence);
    // Older: kept in the history, not the last position.
    EXPECT_EQ(*store->ReportFix(a->name(), -70, 20, 1500, 1.5, std::nullopt), FixOutcome::kStored);
    EXPECT_EQ(*store->ReportFix(a->name(), -60, 20, 1500, 1.5, std::nullopt),
              FixOutcome::kDropped);  // same time as a kept fix
    const Vessel got = store->view()->vessels.at(a->name());
    EXPECT_EQ(got.last_position().lon_deg(), -89);
    EXPECT_EQ(ToUnixSeconds(got.last_position_time()), 2000);
    ASSERT_EQ(got.recent_fixes_size(), 2);
    EXPECT_EQ(got.recent_fixes(1).position().lon_deg(), -70);
    EXPECT_TRUE(absl::IsNotFound(
        store->ReportFix("operators/acme/vessels/zz", 0, 0, 1, 0, std::nullopt).status()));

    EXPECT_EQ(store->NextScheduleSequence(a->name()), 1u);
    EXPECT_EQ(store->NextScheduleSequence(a->name()), 2u);
    EXPECT_EQ(store->NextScheduleSequence(b->name()), 1u);

    EXPECT_TRUE(store->SetLatestOperation(m.name(), "operations/1"));
    EXPECT_FALSE(store->SetLatestOperation(m.name(), "operations/1"));
    EXPECT_FALSE(store->SetLatestOperation("operators/acme/missions/nope", "operations/1"));
    EXPECT_EQ(store->view()->missions.at(m.name()).latest_operation(), "operations/1");

    ASSERT_TRUE(store->CreateMission("acme", TestMission("operators/acme/missions/m2")).ok());
    EXPECT_TRUE(store->DeleteMission("operators/acme/missions/m2").ok());
    EXPECT_TRUE(absl::IsNotFound(store->DeleteMission("operators/acme/missions/m2")));
  }
  // Reopened: what was written is back, and new handles come after the stored ones.
  auto reg = Registry::Open(dir);
  ASSERT_TRUE(reg.ok()) << reg.status();
  auto store = FleetStore::Open(reg->get());
  ASSERT_TRUE(store.ok()) << store.status();
  const auto v = (*store)->view();
  EXPECT_EQ(v->missions.size(), 1u);
  EXPECT_EQ(v->mission_operator.at("operators/acme/missions/m1"), "acme");
  ASSERT_EQ(v->vessels.size(), 2u);
  EXPECT_EQ(v->vessels.at("operators/acme/vessels/a").last_position().lon_deg(), -89);
  EXPECT_EQ(v->vessels.at("operators/acme/vessels/a").recent_fixes_size(), 2);
  auto c = (*store)->RegisterVessel("acme", TestVessel("operators/acme/vessels/c"), 1000);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->sbd_handle(), 3u);
}

TEST(FleetStore, KeepsTheNewestFixesInTimeOrderAndRetractsOne) {
  const std::string dir = test::FreshTestDir("fixes");
  {
    auto reg = Registry::Open(dir);
    ASSERT_TRUE(reg.ok()) << reg.status();
    auto store_or = FleetStore::Open(reg->get());
    ASSERT_TRUE(store_or.ok()) << store_or.status();
    FleetStore& store = **store_or;
    const std::string a = "operators/acme/vessels/a";
    ASSERT_TRUE(store.RegisterVessel("acme", TestVessel(a), 1000).ok());
    // Out of order, kMaxKeptFixes + 4 distinct times 1001..1020 (lon = t - 1000).
    for (int i = 0; i < kMaxKeptFixes + 4; ++i) {
      const int t = 1001 + (i * 7) % (kMaxKeptFixes + 4);
      auto r = store.ReportFix(a, t - 1000, 0, t, 1, std::nullopt);
      ASSERT_TRUE(r.ok()) << r.status();
    }
    Vessel got = store.view()->vessels.at(a);
    ASSERT_EQ(got.recent_fixes_size(), kMaxKeptFixes);
    for (int i = 0; i < kMaxKeptFixes; ++i) {
      EXPECT_EQ(got.recent_fixes(i).time().seconds(), 1020 - i) << i;  // newest first
    }
    EXPECT_EQ(got.last_position_time().seconds(), 1020);
    // Older than every kept fix of a full list: dropped.
    EXPECT_EQ(*store.ReportFix(a, 0, 0, 1002, 1, std::nullopt), FixOutcome::kDropped);

    // Retracting the newest falls back to the next one; an unknown time is NOT_FOUND.
    auto r = store.RetractFix(a, FromUnixSeconds(1020));
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->last_position_time().seconds(), 1019);
    EXPECT_EQ(r->last_position().lon_deg(), 19);
    EXPECT_EQ(store.view()->vessels.at(a).recent_fixes_size(), kMaxKeptFixes - 1);
    EXPECT_TRUE(absl::IsNotFound(store.RetractFix(a, FromUnixSeconds(1020)).status()));
    EXPECT_TRUE(absl::IsNotFound(store.RetractFix(a + "x", FromUnixSeconds(1019)).status()));
    // Retracting a middle one keeps the last position.
    ASSERT_TRUE(store.RetractFix(a, FromUnixSeconds(1010)).ok());
    EXPECT_EQ(store.view()->vessels.at(a).last_position_time().seconds(), 1019);
  }
  {
    auto reg = Registry::Open(dir);
    ASSERT_TRUE(reg.ok()) << reg.status();
    auto store = FleetStore::Open(reg->get());
    ASSERT_TRUE(store.ok()) << store.status();
    const std::string a = "operators/acme/vessels/a";
    const Vessel got = (*store)->view()->vessels.at(a);
    EXPECT_EQ(got.recent_fixes_size(), kMaxKeptFixes - 2);  // retractions are durable
    EXPECT_EQ(got.last_position_time().seconds(), 1019);
    // Retract everything: no position left.
    for (const auto& f : got.recent_fixes()) ASSERT_TRUE((*store)->RetractFix(a, f.time()).ok());
    const Vessel none = (*store)->view()->vessels.at(a);
    EXPECT_FALSE(none.has_last_position());
    EXPECT_FALSE(none.has_last_position_time());
    EXPECT_EQ(none.last_sog_mps(), -1);
  }
}

TEST(FleetStore, DeleteVesselForgetsItsHandleAndSequencesDurably) {
  const std::string dir = test::FreshTestDir("delvessel");
  const std::string a = "operators/acme/vessels/a";
  uint32_t old_handle = 0;
  {
    auto reg = Registry::Open(dir);
    ASSERT_TRUE(reg.ok()) << reg.status();
    auto store = FleetStore::Open(reg->get());
    ASSERT_TRUE(store.ok()) << store.status();
    auto v = (*store)->RegisterVessel("acme", TestVessel(a), 1000);
    ASSERT_TRUE(v.ok());
    old_handle = v->sbd_handle();
    ASSERT_EQ(*(*store)->ReportFix(a, 1, 2, 1500, 1, 9), FixOutcome::kStored);
    ASSERT_TRUE((*store)->DeleteVessel(a).ok());
    EXPECT_EQ((*store)->view()->vessels.count(a), 0u);
    EXPECT_EQ((*store)->view()->vessel_by_handle.count(old_handle), 0u);
    EXPECT_TRUE(absl::IsNotFound((*store)->DeleteVessel(a)));
    EXPECT_TRUE(absl::IsNotFound((*store)->ReportFix(a, 1, 2, 1600, 1, std::nullopt).status()));
  }
  auto reg = Registry::Open(dir);
  ASSERT_TRUE(reg.ok()) << reg.status();
  auto store = FleetStore::Open(reg->get());
  ASSERT_TRUE(store.ok()) << store.status();
  EXPECT_EQ((*store)->view()->vessels.count(a), 0u);
  // Registered again: a fresh vessel (new handle, no fixes) whose sequence 9 is new.
  auto v = (*store)->RegisterVessel("acme", TestVessel(a), 2000);
  ASSERT_TRUE(v.ok());
  EXPECT_FALSE(v->has_last_position());
  EXPECT_EQ(*(*store)->ReportFix(a, 1, 2, 2500, 1, 9), FixOutcome::kStored);
}

TEST(FleetStore, ReadersNeverWaitForAWriterThatHoldsTheLock) {
  const std::string dir = test::FreshTestDir("noblock");
  auto reg = Registry::Open(dir);
  ASSERT_TRUE(reg.ok()) << reg.status();
  std::unique_ptr<FleetStore> store;
  std::atomic<bool> reader_done{false};
  std::atomic<int> missions_seen{-1};
  std::thread reader;
  auto opened = FleetStore::Open(
      reg->get(), {.while_writing = [&] {
        // The writer holds the store's lock here. A reader thread
        // must complete its reads before the writer goes on.
        reader = std::thread([&] {
          int n = 0;
          for (int i = 0; i < 1000; ++i) {
            n = static_cast<int>(store->view()->missions.size());
          }
          missions_seen = n;
          reader_done = true;
        });
        const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
        while (!reader_done && std::chrono::steady_clock::now() < until) {
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        EXPECT_TRUE(reader_done) << "a reader waited for the writer";
      }});
  ASSERT_TRUE(opened.ok()) << opened.status();
  store = *std::move(opened);
  ASSERT_TRUE(store->CreateMission("acme", TestMission("operators/acme/missions/m1")).ok());
  reader.join();
  EXPECT_TRUE(reader_done);
  EXPECT_EQ(missions_seen, 0);  // mid-write, the reader saw the view from before the write
  EXPECT_EQ(store->view()->missions.size(), 1u);
}

TEST(FleetStore, BackendSnapshotsShowTheFleetOfTheirMoment) {
  const std::string dir = test::FreshTestDir("snap");
  BackendOptions o;
  o.data_dir = dir + "/data";
  o.now = [] { return 1.7e9; };
  auto b = Backend::Open(o);
  ASSERT_TRUE(b.ok()) << b.status();
  const std::string name = "operators/acme/missions/m1";
  const auto before = (*b)->snapshot();
  ASSERT_TRUE((*b)->CreateMission("acme", TestMission(name)).ok());
  const auto after = (*b)->snapshot();
  EXPECT_FALSE(before->GetMission(name, 0).has_value());
  EXPECT_TRUE(before->ListMissions("acme", 0).empty());
  auto m = after->GetMission(name, 0);
  ASSERT_TRUE(m.has_value());
  // Composed as GetMission shows it: no forecast yet, so PENDING with the reason.
  EXPECT_EQ(m->value_state(), Mission::PENDING);
  EXPECT_NE(m->value_error().find("no catalogued forecast"), std::string::npos);
  EXPECT_EQ(after->ListMissions("acme", 0).size(), 1u);
  EXPECT_TRUE(after->ListMissions("other", 0).empty());
  EXPECT_EQ((*b)->GetMission(name)->value_state(), Mission::PENDING);

  auto v = (*b)->RegisterVessel("acme", TestVessel("operators/acme/vessels/a"));
  ASSERT_TRUE(v.ok()) << v.status();
  const auto registered = (*b)->snapshot();
  EXPECT_FALSE(after->GetVessel(v->name()).has_value());
  ASSERT_TRUE(registered->VesselByHandle(v->sbd_handle()).has_value());
  EXPECT_EQ(registered->VesselByHandle(v->sbd_handle())->name(), v->name());
  ASSERT_EQ(*(*b)->ReportFix(v->name(), -89, 25, 1.7e9, 1, std::nullopt), FixOutcome::kStored);
  EXPECT_FALSE(registered->GetVessel(v->name())->has_last_position());
  EXPECT_EQ((*b)->snapshot()->GetVessel(v->name())->last_position().lon_deg(), -89);
  EXPECT_EQ((*b)->ListVessels("acme").size(), 1u);

  ASSERT_TRUE((*b)->DeleteMission(name).ok());
  EXPECT_TRUE(after->GetMission(name, 0).has_value());
  EXPECT_FALSE((*b)->snapshot()->GetMission(name, 0).has_value());
  EXPECT_FALSE((*b)->GetMission(name).has_value());
}

}  // namespace
}  // namespace hh::serving
