// What-if operations (serving/whatif.h) on a real Backend and Api: validation, results,
// determinism, progress, cancel, the per-operator limit and the global queue bound, tenancy.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <thread>

#include "absl/strings/str_cat.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "server/planning/flow/analytic.h"
#include "server/serving/api.h"
#include "server/serving/names.h"
#include "server/serving/whatif.h"
#include "tests/serving_test_util.h"
#include "tests/temp_dir.h"
#include "tests/test_util.h"
#include "tests/wait_util.h"

namespace hh::serving {
namespace {

namespace fs = std::filesystem;
namespace v1 = hitchhike::v1;
using test::kT0;

constexpr char kMission[] = "operators/acme/missions/m1";
// 2.7 cells of the 0.05 deg ocean below: the planning grid is the ocean's own (a 10 km target
// needed a 2x refinement, 8x the work of every MTR run).
constexpr double kTargetRadiusM = 15000;

class WhatIfTest : public ::testing::Test {
 protected:
  void SetUp() override { Open(WhatIfRunnerOptions{}); }

  void Open(WhatIfRunnerOptions ro) {
    rig_.api.reset();
    rig_.backend.reset();
    dir_ = test::FreshTestDir("whatif");
    BackendOptions o;
    o.whatif = std::move(ro);
    // SCHED_IDLE threads get no CPU while parallel tests keep both cores busy (a cancel test
    // took 59 s under ctest -j2, 5 s alone). The class itself is tested in the scheduler's test.
    o.whatif.idle_class = false;
    o.whatif_limits.max_runs = 12;
    o.whatif_limits.max_members = 6;
    o.whatif_limits.max_t_max_hours = 100;
    // A 0.1 m/s northward current over 90..87 W, 24..26.5 N for 72 h, with land in
    // 88.5..88.2 W, 24.5..24.8 N.
    auto grid = LonLatGrid::FromBounds(-90, -87, 24, 26.5, 61, 51);
    ASSERT_TRUE(grid.ok());
    auto flow = SampleFlow(UniformFlow(0, 0.1), *grid, EvenTimes(kT0, 72 * 3600.0, 3 * 3600.0));
    ASSERT_TRUE(flow.ok());
    const absl::Status opened = test_rig::Open(
        dir_, *flow, std::move(o), &rig_,
        test_rig::LandBox{
            .lon_min_deg = -88.5, .lon_max_deg = -88.2, .lat_min_deg = 24.5, .lat_max_deg = 24.8});
    ASSERT_TRUE(opened.ok()) << opened;
    ASSERT_NO_FATAL_FAILURE(AddMission("m1", -88.0, 25.5, 0.5));
    rig_.backend->WaitIdle();
  }

  void AddMission(const std::string& id, double lon, double lat, double u_max) {
    const v1::CreateMissionRequest r = test_rig::MissionRequest(
        "operators/acme", id, lon, lat, kTargetRadiusM, u_max, v1::Mission::NAVIGATION);
    v1::Mission m;
    ASSERT_TRUE(rig_.api->CreateMission(acme_, r, &m).ok());
  }

  // Two starts south of the target (120 km and 55 km away), 2024-01-01T02:00Z, t_max 66 h.
  static v1::CreateWhatIfRequest Request(const std::string& controller = "mtr", int members = 0) {
    v1::CreateWhatIfRequest r;
    r.set_mission(kMission);
    for (auto [lon, lat] : {std::pair{-88.7, 24.6}, std::pair{-88.1, 25.0}}) {
      v1::WhatIfStart* s = r.add_starts();
      s->set_lon_deg(lon);
      s->set_lat_deg(lat);
      *s->mutable_start_time() = FromUnixSeconds(kT0 + 2 * 3600);
    }
    r.set_controller(controller);
    r.set_t_max_hours(66);
    r.mutable_ensemble()->set_members(members);
    if (members > 1) r.mutable_ensemble()->set_error_rmse_mps(0.05);
    r.mutable_ensemble()->set_seed(17);
    return r;
  }

  absl::StatusOr<v1::Operation> Create(const v1::CreateWhatIfRequest& r, const Caller& c) {
    v1::Operation op;
    absl::Status s = rig_.api->CreateWhatIf(c, r, &op);
    if (!s.ok()) return s;
    return op;
  }

  v1::Operation Get(const std::string& name) {
    v1::GetOperationRequest g;
    g.set_name(name);
    v1::Operation op;
    absl::Status s = rig_.api->GetOperation(acme_, g, &op);
    EXPECT_TRUE(s.ok()) << s;
    return op;
  }

  v1::Operation WaitDone(const std::string& name) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    v1::Operation op;
    while (std::chrono::steady_clock::now() < end) {
      op = Get(name);
      if (op.done()) return op;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ADD_FAILURE() << "what-if " << name << " not done after 60 s";
    return op;
  }

  // The backend's catalogue, loading flows from the published value function of m1.
  WhatIfCatalog Catalog() {
    WhatIfCatalog cat;
    cat.entries = rig_.backend->snapshot()->catalog->entries();
    Backend* b = rig_.backend.get();
    cat.load = [b](const std::string& id) -> absl::StatusOr<std::shared_ptr<const FlowField>> {
      auto snap = b->snapshot();
      std::shared_ptr<const MissionValue> v = snap->values.Get(kMission);
      if (!v || !v->flow) return absl::InternalError(id);
      return v->flow;
    };
    return cat;
  }

  static v1::WhatIfMetadata Meta(const v1::Operation& op) {
    v1::WhatIfMetadata md;
    EXPECT_TRUE(op.metadata().UnpackTo(&md));
    return md;
  }

  std::string dir_;
  test_rig::Rig rig_;
  Caller acme_{"k1", "acme", false};
  Caller other_{"k2", "other", false};
};

void ExpectInvalid(const absl::StatusOr<v1::Operation>& op, const std::string& field) {
  ASSERT_FALSE(op.ok()) << field;
  EXPECT_TRUE(absl::IsInvalidArgument(op.status())) << op.status();
  EXPECT_NE(op.status().message().find(field), absl::string_view::npos) << op.status();
}

TEST_F(WhatIfTest, ValidatesEveryField) {
  auto r = Request();
  r.set_controller("nope");
  ExpectInvalid(Create(r, acme_), "controller");
  r = Request();
  r.clear_starts();
  ExpectInvalid(Create(r, acme_), "starts");
  r = Request();
  r.mutable_ensemble()->set_members(6);  // 2 starts x 6 members = 12: the limit
  r.mutable_ensemble()->set_error_rmse_mps(0.05);
  EXPECT_TRUE(Create(r, acme_).ok());
  r.add_starts()->CopyFrom(r.starts(0));  // 18 runs
  ExpectInvalid(Create(r, acme_), "runs");
  r = Request();
  r.mutable_ensemble()->set_members(7);
  ExpectInvalid(Create(r, acme_), "ensemble.members");
  r = Request();
  r.mutable_starts(1)->set_lon_deg(-80);
  ExpectInvalid(Create(r, acme_), "starts[1]");
  r = Request();
  r.mutable_starts(1)->set_lat_deg(95);
  ExpectInvalid(Create(r, acme_), "starts[1]");
  r = Request();
  r.mutable_starts(0)->set_lon_deg(-88.35);
  r.mutable_starts(0)->set_lat_deg(24.65);
  ExpectInvalid(Create(r, acme_), "starts[0] (-88.35, 24.65) is on land");
  r = Request();
  *r.mutable_starts(0)->mutable_start_time() = FromUnixSeconds(kT0 + 80 * 3600);
  ExpectInvalid(Create(r, acme_), "starts[0].start_time");
  r = Request();
  r.set_u_max_mps(-1);
  ExpectInvalid(Create(r, acme_), "u_max_mps");
  r = Request();
  r.set_t_max_hours(101);
  ExpectInvalid(Create(r, acme_), "t_max_hours");
  r.set_t_max_hours(-1);
  ExpectInvalid(Create(r, acme_), "t_max_hours");
  r = Request();
  r.set_dt_s(5);
  ExpectInvalid(Create(r, acme_), "dt_s");
  r = Request();
  r.mutable_ensemble()->set_members(0);
  r.mutable_ensemble()->set_error_rmse_mps(0.1);
  ExpectInvalid(Create(r, acme_), "ensemble.error_rmse_mps");

  r = Request();
  r.set_mission("operators/acme/missions/nope");
  EXPECT_TRUE(absl::IsNotFound(Create(r, acme_).status()));
  r.set_mission("bad name");
  EXPECT_TRUE(absl::IsInvalidArgument(Create(r, acme_).status()));
  EXPECT_TRUE(absl::IsPermissionDenied(Create(Request(), other_).status()));
  // A mission whose target no forecast covers has no value function: FAILED_PRECONDITION.
  ASSERT_NO_FATAL_FAILURE(AddMission("far", -60.0, 10.0, 0.5));
  r = Request();
  r.set_mission("operators/acme/missions/far");
  EXPECT_TRUE(absl::IsFailedPrecondition(Create(r, acme_).status())) << Create(r, acme_).status();
}

TEST_F(WhatIfTest, UMaxZeroAfterDefaultsIsInvalid) {
  v1::CreateWhatIfRequest r = Request();
  WhatIfCatalog cat;
  cat.entries = rig_.backend->snapshot()->catalog->entries();
  cat.load = [](const std::string&) -> absl::StatusOr<std::shared_ptr<const FlowField>> {
    return absl::InternalError("not loaded");
  };
  auto p = PrepareWhatIf(r, WhatIfTarget{"m", -88.0, 25.5, kTargetRadiusM, 0.0}, cat,
                         WhatIfLimits{}, kT0);
  ASSERT_FALSE(p.ok());
  EXPECT_TRUE(absl::IsInvalidArgument(p.status())) << p.status();
  EXPECT_NE(p.status().message().find("u_max_mps"), absl::string_view::npos);
}

TEST_F(WhatIfTest, RunsGiveSaneDeterministicResults) {
  for (const std::string controller : {"mtr", "naive", "floating"}) {
    SCOPED_TRACE(controller);
    auto a = Create(Request(controller, 3), acme_);
    ASSERT_TRUE(a.ok()) << a.status();
    EXPECT_FALSE(a->done());
    EXPECT_EQ(Meta(*a).runs_total(), 6);
    auto b = Create(Request(controller, 3), acme_);
    ASSERT_TRUE(b.ok()) << b.status();
    const v1::Operation da = WaitDone(a->name()), db = WaitDone(b->name());
    ASSERT_TRUE(da.has_response()) << da.ShortDebugString();
    v1::WhatIfResult ra, rb;
    ASSERT_TRUE(da.response().UnpackTo(&ra));
    ASSERT_TRUE(db.response().UnpackTo(&rb));
    EXPECT_EQ(ra.SerializeAsString(), rb.SerializeAsString());  // deterministic
    EXPECT_EQ(Meta(da).state(), v1::SolveMetadata::SUCCEEDED);
    EXPECT_EQ(Meta(da).progress_percent(), 100);
    EXPECT_EQ(Meta(da).runs_done(), 6);
    ASSERT_EQ(ra.runs_size(), 6);
    EXPECT_EQ(ra.summary().runs(), 6);
    EXPECT_EQ(ra.u_max_mps(), 0.5);  // the mission's
    EXPECT_EQ(ra.mission(), kMission);
    EXPECT_FALSE(ra.truth_forecast_id().empty());
    int successes = 0;
    for (int k = 0; k < 6; ++k) {
      const v1::WhatIfRun& run = ra.runs(k);
      EXPECT_EQ(run.member(), k / 2);
      EXPECT_EQ(run.start_index(), k % 2);
      EXPECT_FALSE(run.has_growth());
      EXPECT_GE(run.duration_hours(), 0);
      EXPECT_LE(run.duration_hours(), 66 + 1e-9);
      EXPECT_GE(run.min_distance_m(), 0);
      if (run.status() == "success") {
        ++successes;
        EXPECT_EQ(run.min_distance_m(), 0);
        EXPECT_NEAR(ToUnixSeconds(run.arrival_time()), kT0 + 2 * 3600 + 3600 * run.duration_hours(),
                    1e-3);
      } else {
        EXPECT_FALSE(run.has_arrival_time());
        EXPECT_TRUE(run.status() == "timeout" || run.status() == "stranded" ||
                    run.status() == "out-of-domain")
            << run.status();
      }
      google::protobuf::Struct geo;
      ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(run.track_geojson(), &geo).ok())
          << run.track_geojson();
      EXPECT_EQ(geo.fields().at("type").string_value(), "Feature");
      const auto& coords =
          geo.fields().at("geometry").struct_value().fields().at("coordinates").list_value();
      ASSERT_GE(coords.values_size(), 2);
      const auto& first = coords.values(0).list_value();
      EXPECT_NEAR(first.values(0).number_value(), Request().starts(k % 2).lon_deg(), 1e-6);
      EXPECT_NEAR(first.values(1).number_value(), Request().starts(k % 2).lat_deg(), 1e-6);
      const auto& props = geo.fields().at("properties").struct_value().fields();
      EXPECT_EQ(props.at("status").string_value(), run.status());
      EXPECT_EQ(props.at("times_unix_s").list_value().values_size(), coords.values_size());
    }
    EXPECT_EQ(ra.summary().successes(), successes);
    EXPECT_DOUBLE_EQ(ra.summary().success_fraction(), successes / 6.0);
    if (controller == "mtr") {
      // 0.5 m/s with a 0.1 m/s tail current: both starts arrive, on every member.
      EXPECT_EQ(successes, 6);
      // Member 0 is the unperturbed truth; others differ.
      EXPECT_NE(ra.runs(0).arrival_time().seconds(), ra.runs(2).arrival_time().seconds());
    }
    if (controller == "floating") {
      EXPECT_EQ(successes, 0);
    }
  }
}

TEST_F(WhatIfTest, ProgressRisesMonotonicallyTo100) {
  auto plan =
      PrepareWhatIf(Request("mtr", 2), WhatIfTarget{kMission, -88.0, 25.5, kTargetRadiusM, 0.5},
                    Catalog(), WhatIfLimits{}, kT0);
  ASSERT_TRUE(plan.ok()) << plan.status();
  std::vector<double> seen;
  auto r = RunWhatIf(*plan, nullptr, [&](int done, double f) { seen.push_back(done + f); });
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_GT(seen.size(), 20u);
  for (size_t i = 1; i < seen.size(); ++i) ASSERT_GE(seen[i], seen[i - 1]) << i;
  EXPECT_EQ(seen.back(), 4.0);

  // Through the operation: polled progress never decreases and ends at 100.
  auto op = Create(Request("mtr", 3), acme_);
  ASSERT_TRUE(op.ok());
  double last = -1;
  int rises = 0;
  ASSERT_TRUE(test::WaitUntil(
      [&] {
        const v1::Operation o = Get(op->name());
        const double p = Meta(o).progress_percent();
        EXPECT_GE(p, last);
        if (p > last && last >= 0) ++rises;
        last = p;
        return o.done();
      },
      "the what-if to finish"));
  EXPECT_EQ(last, 100);
  EXPECT_GE(rises, 1);
}

TEST_F(WhatIfTest, OtherTenantsCannotSeeOrCancel) {
  auto op = Create(Request("naive"), acme_);
  ASSERT_TRUE(op.ok()) << op.status();
  v1::GetOperationRequest g;
  g.set_name(op->name());
  v1::Operation got;
  EXPECT_TRUE(absl::IsPermissionDenied(rig_.api->GetOperation(other_, g, &got)));
  v1::CancelOperationRequest c;
  c.set_name(op->name());
  EXPECT_TRUE(absl::IsPermissionDenied(rig_.api->CancelOperation(other_, c, &got)));
  v1::ListOperationsRequest l;
  v1::ListOperationsResponse mine, theirs;
  ASSERT_TRUE(rig_.api->ListOperations(acme_, l, &mine).ok());
  ASSERT_TRUE(rig_.api->ListOperations(other_, l, &theirs).ok());
  bool listed = false;
  for (const v1::Operation& o : mine.operations()) listed |= o.name() == op->name();
  EXPECT_TRUE(listed);
  for (const v1::Operation& o : theirs.operations()) EXPECT_NE(o.name(), op->name());
  l.set_mission(kMission);
  mine.Clear();
  ASSERT_TRUE(rig_.api->ListOperations(acme_, l, &mine).ok());
  listed = false;
  for (const v1::Operation& o : mine.operations()) listed |= o.name() == op->name();
  EXPECT_TRUE(listed);
  EXPECT_TRUE(WaitDone(op->name()).has_response());
}

// A run hook that reports progress and then blocks until released (or cancelled).
struct Gate {
  std::mutex mu;
  std::condition_variable cv;
  bool open = false;
  int started = 0;
  absl::StatusOr<v1::WhatIfResult> Run(const WhatIfPlan& p, const std::atomic<bool>* cancel,
                                       const WhatIfProgress& progress) {
    {
      std::unique_lock<std::mutex> l(mu);
      ++started;
      cv.notify_all();
    }
    progress(0, 0.5);
    test::WaitUntil(
        [&] {
          std::lock_guard<std::mutex> l(mu);
          return open || cancel->load();
        },
        "the gate to open or the what-if to be cancelled");
    if (cancel->load()) return absl::CancelledError("cancelled");
    v1::WhatIfResult r;
    r.set_mission(p.mission);
    return r;
  }
  bool WaitStarted(int n) {
    std::unique_lock<std::mutex> l(mu);
    return test::WaitFor(
        cv, l, [&] { return started >= n; }, absl::StrCat(n, " runs to start"));
  }
  void Open() {
    std::lock_guard<std::mutex> l(mu);
    open = true;
    cv.notify_all();
  }
};

TEST_F(WhatIfTest, PerTenantLimitAndGlobalQueueBound) {
  auto gate = std::make_shared<Gate>();
  WhatIfRunnerOptions ro;
  ro.workers = 1;
  ro.max_queue = 1;
  ro.per_tenant = 2;
  ro.run = [gate](const WhatIfPlan& p, const std::atomic<bool>* c, const WhatIfProgress& pr) {
    return gate->Run(p, c, pr);
  };
  ASSERT_NO_FATAL_FAILURE(Open(ro));
  auto a1 = Create(Request(), acme_);
  ASSERT_TRUE(a1.ok()) << a1.status();
  ASSERT_TRUE(gate->WaitStarted(1));   // running
  auto a2 = Create(Request(), acme_);  // queued
  ASSERT_TRUE(a2.ok()) << a2.status();
  EXPECT_EQ(Meta(Get(a2->name())).state(), v1::SolveMetadata::QUEUED);
  EXPECT_EQ(rig_.backend->whatif()->active("acme"), 2);
  auto a3 = Create(Request(), acme_);
  ASSERT_TRUE(absl::IsResourceExhausted(a3.status())) << a3.status();
  EXPECT_NE(a3.status().message().find("--whatif-per-tenant"), absl::string_view::npos);
  // Another operator has its own limit, but the queue (1) is full.
  auto plan = PrepareWhatIf(Request(), WhatIfTarget{kMission, -88.0, 25.5, kTargetRadiusM, 0.5},
                            Catalog(), WhatIfLimits{}, kT0);
  ASSERT_TRUE(plan.ok()) << plan.status();
  auto other = rig_.backend->whatif()->Submit("other", *std::move(plan));
  ASSERT_TRUE(absl::IsResourceExhausted(other.status())) << other.status();
  EXPECT_NE(other.status().message().find("--whatif-max-queue"), absl::string_view::npos);
  EXPECT_EQ(rig_.backend->whatif()->active("other"), 0);
  // Cancelling the queued one frees a slot of acme's limit at once.
  v1::CancelOperationRequest c;
  c.set_name(a2->name());
  v1::Operation cancelled;
  ASSERT_TRUE(rig_.api->CancelOperation(acme_, c, &cancelled).ok());
  EXPECT_TRUE(cancelled.done());
  EXPECT_EQ(cancelled.error().code(), static_cast<int>(absl::StatusCode::kCancelled));
  EXPECT_EQ(rig_.backend->whatif()->active("acme"), 1);
  auto a4 = Create(Request(), acme_);
  ASSERT_TRUE(a4.ok()) << a4.status();
  gate->Open();
  EXPECT_TRUE(WaitDone(a1->name()).has_response());
  EXPECT_TRUE(WaitDone(a4->name()).has_response());
  EXPECT_EQ(rig_.backend->whatif()->active("acme"), 0);
  EXPECT_TRUE(Create(Request(), acme_).ok());
}

TEST_F(WhatIfTest, CancelMidRunEndsCancelledWithoutResults) {
  // The real engine, paused after its first finished run until the test has cancelled.
  auto mu = std::make_shared<std::mutex>();
  auto cv = std::make_shared<std::condition_variable>();
  auto reached = std::make_shared<bool>(false);
  WhatIfRunnerOptions ro;
  ro.run = [mu, cv, reached](const WhatIfPlan& p, const std::atomic<bool>* cancel,
                             const WhatIfProgress& progress) {
    return RunWhatIf(p, cancel, [&](int done, double f) {
      progress(done, f);
      if (done < 1) return;
      {
        std::lock_guard<std::mutex> l(*mu);
        *reached = true;
        cv->notify_all();
      }
      test::WaitUntil([&] { return cancel->load(); }, "the test to cancel the what-if");
    });
  };
  ASSERT_NO_FATAL_FAILURE(Open(ro));
  auto op = Create(Request("mtr", 3), acme_);
  ASSERT_TRUE(op.ok()) << op.status();
  {
    std::unique_lock<std::mutex> l(*mu);
    ASSERT_TRUE(cv->wait_for(l, std::chrono::seconds(60), [&] { return *reached; }));
  }
  const v1::WhatIfMetadata mid = Meta(Get(op->name()));
  EXPECT_EQ(mid.state(), v1::SolveMetadata::RUNNING);
  EXPECT_GT(mid.progress_percent(), 0);
  EXPECT_LT(mid.progress_percent(), 100);
  v1::CancelOperationRequest c;
  c.set_name(op->name());
  v1::Operation after;
  ASSERT_TRUE(rig_.api->CancelOperation(acme_, c, &after).ok());
  const v1::Operation done = WaitDone(op->name());
  EXPECT_TRUE(done.done());
  EXPECT_FALSE(done.has_response());
  ASSERT_TRUE(done.has_error());
  EXPECT_EQ(done.error().code(), static_cast<int>(absl::StatusCode::kCancelled));
  const v1::WhatIfMetadata md = Meta(done);
  EXPECT_EQ(md.state(), v1::SolveMetadata::CANCELLED);
  EXPECT_GE(md.runs_done(), 1);
  EXPECT_LT(md.runs_done(), 6);
  EXPECT_EQ(rig_.backend->whatif()->active("acme"), 0);
}

TEST(WhatIfGeoJsonTest, OneFeaturePerTrack) {
  const std::string g =
      TrackGeoJson({-88.5, -88.4}, {24.1, 24.2}, {kT0, kT0 + 600}, 1, 2, "success");
  google::protobuf::Struct s;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(g, &s).ok()) << g;
  EXPECT_EQ(s.fields().at("geometry").struct_value().fields().at("type").string_value(),
            "LineString");
  EXPECT_EQ(s.fields().at("properties").struct_value().fields().at("member").number_value(), 2);
}

}  // namespace
}  // namespace hh::serving
