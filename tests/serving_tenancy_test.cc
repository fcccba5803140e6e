// Tenancy of every RPC of the Api's method table (tests/tenancy_cases.h): operators "acme" and
// "acme2" (ids that are prefixes of each other) each own m1 and v1 with a fix and a solve
// operation; every cross-tenant case, both ways, is PERMISSION_DENIED and changes nothing.
#include <gtest/gtest.h>

#include <set>

#include "google/protobuf/descriptor.h"
#include "server/ingest/netcdf/netcdf_currents.h"
#include "server/planning/flow/analytic.h"
#include "server/serving/api.h"
#include "server/serving/names.h"
#include "tests/serving_test_util.h"
#include "tests/temp_dir.h"
#include "tests/tenancy_cases.h"
#include "tests/test_util.h"

namespace hh::serving {
namespace {

namespace pb = google::protobuf;
namespace v1 = hitchhike::v1;
using test::kT0;

class TenancyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::FreshTestDir("tenancy");
    auto grid = LonLatGrid::FromBounds(-127, -123, 46, 49, 41, 31);  // as tenancy_cases.h
    ASSERT_TRUE(grid.ok());
    auto flow = SampleFlow(UniformFlow(0, 0.1), *grid, EvenTimes(kT0, 48 * 3600.0, 6 * 3600.0));
    ASSERT_TRUE(flow.ok());
    test_rig::Rig rig;
    const absl::Status s = test_rig::Open(dir_, *flow, BackendOptions{}, &rig);
    ASSERT_TRUE(s.ok()) << s;
    backend_ = std::move(rig.backend);
    api_ = std::move(rig.api);
    for (const Caller* c : {&acme_, &acme2_}) {
      const std::string parent = "operators/" + c->operator_id;
      const v1::CreateMissionRequest r =
          test_rig::MissionRequest(parent, "m1", -125.0, 47.6, 20000, 0.5);
      v1::Mission m;
      ASSERT_TRUE(api_->CreateMission(*c, r, &m).ok());
      v1::CreateZoneRequest zr;
      zr.set_parent(parent);
      zr.set_zone_id("z1");
      *zr.mutable_zone()->mutable_geometry() = test::TenancyZoneGeometry();
      v1::Zone z;
      const absl::Status zs = api_->CreateZone(*c, zr, &z);
      ASSERT_TRUE(zs.ok()) << zs;
      v1::RegisterVesselRequest reg;
      reg.set_parent(parent);
      reg.set_vessel_id("v1");
      reg.set_mission(parent + "/missions/m1");
      v1::Vessel v;
      ASSERT_TRUE(api_->RegisterVessel(*c, reg, &v).ok());
      handles_[c->operator_id] = v.sbd_handle();
      v1::ReportPositionRequest rep;
      rep.set_name(v.name());
      rep.mutable_position()->set_lon_deg(-125.6);
      rep.mutable_position()->set_lat_deg(47.4);
      *rep.mutable_time() = FromUnixSeconds(kT0 + 1800);
      v1::ReportPositionResponse rr;
      ASSERT_TRUE(api_->ReportPosition(*c, rep, &rr).ok());
    }
    backend_->WaitIdle();
  }

  // What the victim owns, as a string to compare before and after the attacks.
  std::string VictimState(const Caller& victim) {
    const std::string p = "operators/" + victim.operator_id;
    v1::ListMissionsRequest lm;
    lm.set_parent(p);
    v1::ListMissionsResponse missions;
    EXPECT_TRUE(api_->ListMissions(victim, lm, &missions).ok());
    v1::ListVesselsRequest lv;
    lv.set_parent(p);
    v1::ListVesselsResponse vessels;
    EXPECT_TRUE(api_->ListVessels(victim, lv, &vessels).ok());
    std::string s;
    for (const auto& m : missions.missions()) s += m.name() + ";";
    for (const auto& v : vessels.vessels()) {
      s += v.name() + "@" + v.last_position().ShortDebugString() +
           v.last_position_time().ShortDebugString() + ";";
    }
    return s;
  }

  void AttackAll(const Caller& attacker, const Caller& victim) {
    test::TenancyNames n;
    n.victim = victim.operator_id;
    n.attacker = attacker.operator_id;
    n.victim_sbd_handle = handles_[victim.operator_id];
    const auto ops = backend_->ListOperations("operators/" + victim.operator_id + "/missions/m1");
    ASSERT_FALSE(ops.empty());
    n.victim_operation = ops.front().name();
    n.fix_time_unix_s = kT0 + 2400;
    const std::string before = VictimState(victim);
    ASSERT_NE(before.find("vessels/v1@"), std::string::npos) << before;
    const auto cases = test::CrossTenantCases(n);
    std::set<std::string> covered;
    for (const test::CrossTenantCase& tc : cases) {
      covered.insert(tc.method);
      const Api::Method* method = api_->Find(tc.method);
      ASSERT_NE(method, nullptr) << tc.method << " is in the cases but not in the method table";
      const pb::MethodDescriptor* md = pb::DescriptorPool::generated_pool()->FindMethodByName(
          tc.method.substr(1, tc.method.rfind('/') - 1) + "." +
          tc.method.substr(tc.method.rfind('/') + 1));
      ASSERT_NE(md, nullptr) << tc.method;
      std::unique_ptr<pb::Message> resp(
          pb::MessageFactory::generated_factory()->GetPrototype(md->output_type())->New());
      const absl::Status s = (*method)(attacker, *tc.request, resp.get());
      EXPECT_EQ(s.code(), absl::StatusCode::kPermissionDenied)
          << attacker.operator_id << " -> " << victim.operator_id << ": " << tc.method << " ("
          << tc.what << "): " << s;
    }
    EXPECT_EQ(VictimState(victim), before) << "a cross-tenant call changed the victim's state";
    const auto exempt = test::TenancyExempt();
    for (const std::string& m : api_->MethodNames()) {
      EXPECT_TRUE(covered.count(m) || exempt.count(m))
          << m << " has no cross-tenant case in tests/tenancy_cases.h (nor an exemption)";
    }
  }

  std::string dir_;
  std::unique_ptr<Backend> backend_;
  std::unique_ptr<Api> api_;
  Caller acme_{"k1", "acme", false};
  Caller acme2_{"k2", "acme2", false};
  std::map<std::string, uint32_t> handles_;
};

TEST_F(TenancyTest, Acme2CannotTouchAcmesResources) {
  ASSERT_NO_FATAL_FAILURE(AttackAll(acme2_, acme_));
}

TEST_F(TenancyTest, AcmeCannotTouchAcme2sResources) {
  ASSERT_NO_FATAL_FAILURE(AttackAll(acme_, acme2_));
}

// The cases are real: the owner's own call of the same kind is not denied (so a denial above is
// the tenancy check, not a malformed request).
TEST_F(TenancyTest, OwnersAreNotDeniedTheirOwnResources) {
  for (const char* method :
       {"/hitchhike.v1.MissionService/GetMission", "/hitchhike.v1.VesselService/GetVessel",
        "/hitchhike.v1.VesselService/ListVessels", "/hitchhike.v1.OperationsService/GetOperation",
        "/hitchhike.v1.PlanningService/ComputeHeading"}) {
    test::TenancyNames n;
    n.victim = n.attacker = "acme";
    n.victim_sbd_handle = handles_["acme"];
    n.victim_operation = backend_->ListOperations("operators/acme/missions/m1").front().name();
    n.fix_time_unix_s = kT0 + 2400;
    for (const test::CrossTenantCase& tc : test::CrossTenantCases(n)) {
      if (tc.method != method) continue;
      const pb::MethodDescriptor* md = pb::DescriptorPool::generated_pool()->FindMethodByName(
          tc.method.substr(1, tc.method.rfind('/') - 1) + "." +
          tc.method.substr(tc.method.rfind('/') + 1));
      ASSERT_NE(md, nullptr);
      std::unique_ptr<pb::Message> resp(
          pb::MessageFactory::generated_factory()->GetPrototype(md->output_type())->New());
      const absl::Status s = (*api_->Find(tc.method))(acme_, *tc.request, resp.get());
      EXPECT_TRUE(s.ok()) << tc.method << " (" << tc.what << "): " << s;
    }
  }
}

}  // namespace
}  // namespace hh::serving
