// Forbidden zones (ZoneService, serving/api_zones.cc) on a real Backend and Api: create, get, list,
// update (versions), delete; bad geometries refused naming the ring; a mission's zones are
// obstacles (inside, on the edge, not in a hole), conservatively on its planning grid too; a zone
// over the target is refused; editing or deleting a zone solves its missions again; zones
// survive a restart.
#include <gtest/gtest.h>

#include <cmath>

#include "google/protobuf/empty.pb.h"
#include "google/protobuf/util/json_util.h"
#include "server/planning/flow/analytic.h"
#include "server/planning/geo/polygon.h"
#include "server/serving/api.h"
#include "server/serving/names.h"
#include "tests/serving_test_util.h"
#include "tests/temp_dir.h"
#include "tests/test_util.h"

namespace hh::serving {
namespace {

namespace v1 = hitchhike::v1;
using test::kT0;

// A 0.2 x 0.4 deg box with a 0.1 x 0.1 deg hole, 1 deg east of the target.
constexpr char kHoled[] =
    R"({"type":"Polygon","coordinates":[[[-88.6,24.8],[-88.4,24.8],[-88.4,25.2],[-88.6,25.2],)"
    R"([-88.6,24.8]],[[-88.55,24.95],[-88.45,24.95],[-88.45,25.05],[-88.55,25.05],)"
    R"([-88.55,24.95]]]})";
// Over the target (-89.5, 25).
constexpr char kOverTarget[] =
    R"({"type":"MultiPolygon","coordinates":[[[[-89.6,24.9],[-89.4,24.9],[-89.4,25.1],)"
    R"([-89.6,25.1],[-89.6,24.9]]]]})";
// Near the target, inside its planning box.
constexpr char kNear[] =
    R"({"type":"Polygon","coordinates":[[[-89.03,24.91],[-88.93,24.93],[-88.95,25.06],)"
    R"([-89.03,24.91]]]})";

google::protobuf::Struct Geometry(const std::string& json) {
  google::protobuf::Struct g;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(json, &g).ok()) << json;
  return g;
}

class ZonesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::FreshTestDir("zones");
    auto grid = LonLatGrid::FromBounds(-90, -86, 24, 26, 81, 41);  // 0.05 deg
    ASSERT_TRUE(grid.ok());
    auto flow = SampleFlow(UniformFlow(0.05, 0), *grid, EvenTimes(kT0, 48 * 3600.0, 6 * 3600.0));
    ASSERT_TRUE(flow.ok());
    const absl::Status opened = test_rig::Open(dir_, *flow, BackendOptions{}, &rig_);
    ASSERT_TRUE(opened.ok()) << opened;
  }

  absl::StatusOr<v1::Zone> CreateZone(const std::string& id, const std::string& json) {
    v1::CreateZoneRequest r;
    r.set_parent("operators/acme");
    r.set_zone_id(id);
    *r.mutable_zone()->mutable_geometry() = Geometry(json);
    v1::Zone z;
    if (absl::Status s = rig_.api->CreateZone(acme_, r, &z); !s.ok()) return s;
    return z;
  }

  absl::StatusOr<v1::Zone> UpdateZone(const std::string& id, const std::string& json,
                                      int64_t version = 0) {
    v1::UpdateZoneRequest r;
    r.mutable_zone()->set_name("operators/acme/zones/" + id);
    *r.mutable_zone()->mutable_geometry() = Geometry(json);
    r.mutable_zone()->set_version(version);
    v1::Zone z;
    if (absl::Status s = rig_.api->UpdateZone(acme_, r, &z); !s.ok()) return s;
    return z;
  }

  absl::StatusOr<v1::Mission> CreateMission(const std::string& id,
                                            const std::vector<std::string>& zones,
                                            double radius_m = 15000) {
    v1::CreateMissionRequest r =
        test_rig::MissionRequest("operators/acme", id, -89.5, 25.0, radius_m, 0.5);
    for (const std::string& z : zones) r.add_zones("operators/acme/zones/" + z);
    v1::Mission m;
    if (absl::Status s = rig_.api->CreateMission(acme_, r, &m); !s.ok()) return s;
    rig_.backend->WaitIdle();
    return GetMission(m.name());
  }

  v1::Mission GetMission(const std::string& name) {
    v1::GetMissionRequest g;
    g.set_name(name);
    v1::Mission m;
    EXPECT_TRUE(rig_.api->GetMission(acme_, g, &m).ok());
    return m;
  }

  std::shared_ptr<const MissionValue> Value(const std::string& mission) {
    return rig_.backend->snapshot()->values.Get(mission);
  }

  std::string dir_;
  test_rig::Rig rig_;
  Caller acme_{"k1", "acme", false};
};

TEST_F(ZonesTest, CreateGetListUpdateDelete) {
  auto z = CreateZone("z1", kHoled);
  ASSERT_TRUE(z.ok()) << z.status();
  EXPECT_EQ(z->name(), "operators/acme/zones/z1");
  EXPECT_EQ(z->version(), 1);
  EXPECT_TRUE(z->has_create_time());
  ASSERT_TRUE(CreateZone("z2", kNear).ok());
  EXPECT_EQ(CreateZone("z1", kNear).status().code(), absl::StatusCode::kAlreadyExists);

  v1::GetZoneRequest g;
  g.set_name("operators/acme/zones/z1");
  v1::Zone got;
  ASSERT_TRUE(rig_.api->GetZone(acme_, g, &got).ok());
  EXPECT_EQ(got.geometry().fields().at("type").string_value(), "Polygon");

  v1::ListZonesRequest l;
  l.set_parent("operators/acme");
  l.set_page_size(1);
  v1::ListZonesResponse page;
  ASSERT_TRUE(rig_.api->ListZones(acme_, l, &page).ok());
  ASSERT_EQ(page.zones_size(), 1);
  EXPECT_EQ(page.zones(0).name(), "operators/acme/zones/z1");
  EXPECT_EQ(page.next_page_token(), "o1");
  l.set_page_token(page.next_page_token());
  page.Clear();
  ASSERT_TRUE(rig_.api->ListZones(acme_, l, &page).ok());
  ASSERT_EQ(page.zones_size(), 1);
  EXPECT_EQ(page.zones(0).name(), "operators/acme/zones/z2");
  EXPECT_TRUE(page.next_page_token().empty());

  auto updated = UpdateZone("z1", kNear, /*version=*/1);
  ASSERT_TRUE(updated.ok()) << updated.status();
  EXPECT_EQ(updated->version(), 2);
  auto stale = UpdateZone("z1", kHoled, /*version=*/1);
  EXPECT_EQ(stale.status().code(), absl::StatusCode::kAborted) << stale.status();
  EXPECT_EQ(UpdateZone("nope", kHoled).status().code(), absl::StatusCode::kNotFound);

  v1::DeleteZoneRequest d;
  d.set_name("operators/acme/zones/z1");
  google::protobuf::Empty e;
  ASSERT_TRUE(rig_.api->DeleteZone(acme_, d, &e).ok());
  EXPECT_EQ(rig_.api->GetZone(acme_, g, &got).code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(rig_.api->DeleteZone(acme_, d, &e).code(), absl::StatusCode::kNotFound);
}

TEST_F(ZonesTest, BadGeometriesAreRefusedNamingTheRing) {
  auto msg = [&](const std::string& json) {
    auto z = CreateZone("bad", json);
    EXPECT_EQ(z.status().code(), absl::StatusCode::kInvalidArgument) << json;
    return std::string(z.status().message());
  };
  const std::string unclosed =
      msg(R"({"type":"Polygon","coordinates":[[[-88,25],[-87.9,25],[-87.9,25.1],[-88,25.1]]]})");
  EXPECT_NE(unclosed.find("zone operators/acme/zones/bad polygon 0 ring 0 is not closed"),
            std::string::npos)
      << unclosed;
  EXPECT_NE(msg(R"({"type":"Polygon","coordinates":[[[-88,25],[-87.9,25.1],[-87.9,25],)"
                R"([-88,25.1],[-88,25]]]})")
                .find("ring 0 crosses itself"),
            std::string::npos);
  EXPECT_NE(msg(R"({"type":"Polygon","coordinates":[[[-88,25],[-87.9,25],[-88,25]]]})")
                .find("at least 4 positions"),
            std::string::npos);
  EXPECT_NE(msg(R"({"type":"Polygon","coordinates":[[[-88,25],["-87.9",25],[-87.9,25.1],)"
                R"([-88,25]]]})")
                .find("ring 0: position 1 must be [lon, lat] numbers"),
            std::string::npos);
  EXPECT_NE(msg(R"({"type":"Polygon","coordinates":[[[-88,25],[-87.9,95],[-87.9,25.1],)"
                R"([-88,25]]]})")
                .find("latitude in [-90, 90]"),
            std::string::npos);
  EXPECT_NE(msg(R"({"type":"MultiPolygon","coordinates":[[[[-88,25],[-87.9,25],[-87.9,25.1],)"
                R"([-88,25]]],[[[-86,25],[-86.1,25],[-86,25]]]]})")
                .find("polygon 1 ring 0"),
            std::string::npos);
  EXPECT_NE(msg(R"({"type":"LineString","coordinates":[[-88,25],[-87.9,25]]})")
                .find("Polygon or MultiPolygon"),
            std::string::npos);
  v1::CreateZoneRequest r;
  r.set_parent("operators/acme");
  r.set_zone_id("nogeo");
  v1::Zone z;
  EXPECT_EQ(rig_.api->CreateZone(acme_, r, &z).code(), absl::StatusCode::kInvalidArgument);
  r.set_zone_id("Bad_Id");
  *r.mutable_zone()->mutable_geometry() = Geometry(kNear);
  EXPECT_EQ(rig_.api->CreateZone(acme_, r, &z).code(), absl::StatusCode::kInvalidArgument);
}

TEST_F(ZonesTest, AMissionsZonesAreObstaclesInsideOnTheEdgeAndNotInHoles) {
  ASSERT_TRUE(CreateZone("z1", kHoled).ok());
  auto m = CreateMission("m1", {"z1"});
  ASSERT_TRUE(m.ok()) << m.status();
  ASSERT_EQ(m->value_state(), v1::Mission::READY) << m->value_error();
  EXPECT_EQ(m->zones_size(), 1);
  EXPECT_EQ(m->obstacles(), "land only (no bathymetry imported) + zone z1 v1");
  EXPECT_EQ(m->value_provenance().obstacles(), m->obstacles());
  auto v = Value(m->name());
  ASSERT_TRUE(v && v->flow);
  const FlowField& f = *v->flow;
  EXPECT_TRUE(f.IsLandAt(-88.5, 24.85));   // inside
  EXPECT_TRUE(f.IsLandAt(-88.6, 25.1));    // on the outer edge
  EXPECT_FALSE(f.IsLandAt(-88.65, 25.1));  // outside (its cell ends at -88.625)
  EXPECT_TRUE(f.IsLandAt(-88.55, 25.0));   // on the hole's edge
  EXPECT_FALSE(f.IsLandAt(-88.5, 25.0));   // in the hole, its cell clear of the hole's edge
  EXPECT_FALSE(f.IsLandAt(-88.5, 25.25));  // north of it

  // The zone shows the missions that use it.
  v1::GetZoneRequest g;
  g.set_name("operators/acme/zones/z1");
  v1::Zone z;
  ASSERT_TRUE(rig_.api->GetZone(acme_, g, &z).ok());
  ASSERT_EQ(z.missions_size(), 1);
  EXPECT_EQ(z.missions(0), m->name());

  // Unknown, repeated and foreign zones are refused.
  EXPECT_EQ(CreateMission("m2", {"nope"}).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(CreateMission("m2", {"z1", "z1"}).status().code(), absl::StatusCode::kInvalidArgument);
  v1::CreateMissionRequest r =
      test_rig::MissionRequest("operators/acme", "m2", -89.5, 25.0, 15000, 0.5);
  r.add_zones("operators/other/zones/z1");
  v1::Mission out;
  EXPECT_EQ(rig_.api->CreateMission(acme_, r, &out).code(), absl::StatusCode::kPermissionDenied);
}

TEST_F(ZonesTest, ThePlanningGridIsConservativeToo) {
  ASSERT_TRUE(CreateZone("near", kNear).ok());
  // A 4 km target needs a planning grid twice as fine as the forecast's.
  auto m = CreateMission("fine", {"near"}, 4000);
  ASSERT_TRUE(m.ok()) << m.status();
  ASSERT_EQ(m->value_state(), v1::Mission::READY) << m->value_error();
  auto v = Value(m->name());
  ASSERT_TRUE(v);
  const LonLatGrid& g = v->vf.grid();
  ASSERT_LT(g.dlon_deg, 0.03);
  Polygon p{{{{-89.03, 24.91}, {-88.93, 24.93}, {-88.95, 25.06}, {-89.03, 24.91}}}};
  ASSERT_TRUE(NormalizePolygon("near", &p).ok());
  const std::vector<uint8_t> touching = RasterisePolygons({p}, g);
  int n = 0;
  for (size_t q = 0; q < g.size(); ++q) {
    if (touching[q]) {
      ++n;
      EXPECT_NE(v->vf.obstacle()[q], 0) << q;
    }
  }
  EXPECT_GT(n, 20);
}

TEST_F(ZonesTest, AZoneOverTheTargetIsRefused) {
  ASSERT_TRUE(CreateZone("over", kOverTarget).ok());
  auto m = CreateMission("m1", {"over"});
  EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(m.status().message().find("inside zone operators/acme/zones/over"), std::string::npos)
      << m.status();
  ASSERT_TRUE(CreateZone("z1", kHoled).ok());
  ASSERT_TRUE(CreateMission("m1", {"z1"}).ok());
  auto moved = UpdateZone("z1", kOverTarget);
  EXPECT_EQ(moved.status().code(), absl::StatusCode::kFailedPrecondition) << moved.status();
  EXPECT_NE(moved.status().message().find("operators/acme/missions/m1"), std::string::npos);
}

TEST_F(ZonesTest, EditingOrDeletingAZoneSolvesItsMissionsAgain) {
  ASSERT_TRUE(CreateZone("z1", kHoled).ok());
  ASSERT_TRUE(CreateZone("other", kNear).ok());
  auto m = CreateMission("m1", {"z1"});
  ASSERT_TRUE(m.ok()) << m.status();
  auto bystander = CreateMission("m2", {"other"});
  ASSERT_TRUE(bystander.ok());
  ASSERT_EQ(m->value_version(), 1);
  EXPECT_TRUE(Value(m->name())->flow->IsLandAt(-88.5, 24.85));

  ASSERT_TRUE(UpdateZone("z1", kNear).ok());
  rig_.backend->WaitIdle();
  v1::Mission after = GetMission(m->name());
  EXPECT_EQ(after.value_version(), 2);
  EXPECT_EQ(after.value_provenance().obstacles(),
            "land only (no bathymetry imported) + zone z1 v2");
  EXPECT_FALSE(Value(m->name())->flow->IsLandAt(-88.5, 24.85));
  EXPECT_TRUE(Value(m->name())->flow->IsLandAt(-88.98, 24.95));
  auto op = rig_.backend->GetOperation(after.latest_operation());
  ASSERT_TRUE(op.ok());
  v1::SolveMetadata md;
  ASSERT_TRUE(op->metadata().UnpackTo(&md));
  EXPECT_EQ(md.trigger(), "zone-updated");
  // A mission that does not use the zone is not solved again.
  EXPECT_EQ(GetMission(bystander->name()).value_version(), 1);

  v1::DeleteZoneRequest d;
  d.set_name("operators/acme/zones/z1");
  google::protobuf::Empty e;
  ASSERT_TRUE(rig_.api->DeleteZone(acme_, d, &e).ok());
  rig_.backend->WaitIdle();
  after = GetMission(m->name());
  EXPECT_EQ(after.value_version(), 3);
  EXPECT_EQ(after.value_provenance().obstacles(),
            "land only (no bathymetry imported) (deleted, not applied: z1)");
  EXPECT_FALSE(Value(m->name())->flow->IsLandAt(-88.98, 24.95));
}

TEST_F(ZonesTest, ZonesSurviveARestart) {
  ASSERT_TRUE(CreateZone("z1", kHoled).ok());
  ASSERT_TRUE(UpdateZone("z1", kNear).ok());
  rig_.api.reset();
  rig_.backend.reset();
  BackendOptions o;
  o.data_dir = dir_ + "/data";
  o.now = [] { return kT0 + 3600; };
  auto b = Backend::Open(o);
  ASSERT_TRUE(b.ok()) << b.status();
  Api api(b->get(), ApiLimits{});
  v1::GetZoneRequest g;
  g.set_name("operators/acme/zones/z1");
  v1::Zone z;
  ASSERT_TRUE(api.GetZone(acme_, g, &z).ok());
  EXPECT_EQ(z.version(), 2);
  EXPECT_EQ(
      z.geometry().fields().at("coordinates").list_value().values(0).list_value().values_size(), 4);
}

}  // namespace
}  // namespace hh::serving
