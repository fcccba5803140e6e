// ImportForecast through the Api and the Backend (issue 13): file names are validated, every
// import ends DONE or FAILED with a failed upload in DATA/failed/ with its reason, finished
// operations are answered after a restart, the resource limits of an ingest fail it cleanly
// with the last good forecast still serving, and forecasts in use show pinned and survive
// retention.
#include <gtest/gtest.h>
#include <netcdf.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>
#include <string>
#include <utility>

#include "hitchhike/v1/forecast.pb.h"
#include "server/ingest/netcdf/netcdf_currents.h"
#include "server/planning/flow/analytic.h"
#include "server/serving/api.h"
#include "server/serving/backend.h"
#include "server/serving/import_journal.h"
#include "server/serving/names.h"
#include "server/serving/whatif.h"
#include "tests/import_test_util.h"
#include "tests/serving_test_util.h"
#include "tests/temp_dir.h"
#include "tests/test_util.h"
#include "tests/wait_util.h"

namespace hh::serving {
namespace {

namespace fs = std::filesystem;
namespace v1 = hitchhike::v1;
using test::kT0;
using test::Names;

class ImportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::TestTempDir();
    Open();
  }
  void Open(BackendOptions o = {}) {
    api_.reset();
    backend_.reset();
    o.data_dir = dir_ + "/data";
    auto b = Backend::Open(o);
    ASSERT_TRUE(b.ok()) << b.status();
    backend_ = *std::move(b);
    api_ = std::make_unique<Api>(backend_.get(), ApiLimits{});
  }
  absl::Status Import(const std::string& filename, const std::string& content, v1::Operation* op) {
    v1::ImportForecastRequest r;
    r.set_filename(filename);
    r.set_content(content);
    return api_->ImportForecast(admin_, r, op);
  }
  // The operation once done (fails the test after the wait timeout).
  v1::Operation Done(const std::string& name) { return test::WaitDone(*api_, admin_, name); }
  std::string data() const { return dir_ + "/data"; }

  std::string dir_;
  std::unique_ptr<Backend> backend_;
  std::unique_ptr<Api> api_;
  Caller admin_{"k0", "ops", true};
};

TEST_F(ImportTest, FileNamesAreValidatedWithAClearMessage) {
  const std::string content = "CDF\x01 not really";
  const std::string nul("a\0b.nc", 6);
  for (const std::string& bad :
       {std::string(5000, 'a'), std::string(256, 'a'), std::string("a\nb.nc"), nul,
        std::string(".hidden.nc"), std::string("dir/x.nc"), std::string("sp ace.nc"),
        std::string("tab\t.nc")}) {
    v1::Operation op;
    const absl::Status s = Import(bad, content, &op);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << bad.substr(0, 40) << ": " << s;
    EXPECT_NE(s.message().find("A-Z a-z 0-9 . _ - +"), std::string::npos) << s;
    EXPECT_LT(s.message().size(), 300u) << "the message echoes the whole name";
    EXPECT_EQ(s.message().find('\n'), std::string::npos) << "a control character is echoed";
  }
  v1::Operation op;
  EXPECT_TRUE(Import(std::string(255, 'a'), content, &op).ok());
  EXPECT_TRUE(Import("HYCOM_glbv-2024+01.nc", content, &op).ok());
  // inbox_file: control characters and over-long names are refused the same way.
  for (const std::string& bad : {std::string("a\nb"), std::string(5000, 'a'),
                                 std::string(300, 'b') + "/x", std::string("x\x7f")}) {
    v1::ImportForecastRequest r;
    r.set_inbox_file(bad);
    const absl::Status s = api_->ImportForecast(admin_, r, &op);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << bad.substr(0, 40) << ": " << s;
    EXPECT_LT(s.message().size(), 300u) << s;
  }
}

TEST_F(ImportTest, ASucceededImportIsDoneAndStillAnsweredAfterARestart) {
  v1::Operation op;
  ASSERT_TRUE(Import("fc.nc", test::ForecastBytes(dir_, kT0), &op).ok());
  const v1::Operation done = Done(op.name());
  ASSERT_TRUE(done.has_response()) << done.DebugString();
  v1::ImportForecastResponse resp;
  ASSERT_TRUE(done.response().UnpackTo(&resp));
  EXPECT_FALSE(resp.already_present());
  EXPECT_EQ(backend_->snapshot()->catalog->entries().size(), 1u);
  // Nothing left behind but the finished record; nothing in failed/.
  for (const std::string& n : Names(data() + "/imports")) {
    EXPECT_TRUE(n.ends_with(".done")) << n;
  }
  EXPECT_TRUE(Names(data() + "/failed").empty());
  Open();
  const v1::Operation again = Done(op.name());
  EXPECT_EQ(again.SerializeAsString(), done.SerializeAsString());
}

TEST_F(ImportTest, AFailedUploadGoesToFailedWithItsReasonAndStaysFailedAfterARestart) {
  v1::Operation op;
  ASSERT_TRUE(Import("junk.nc", "this is not a NetCDF file", &op).ok());
  const v1::Operation done = Done(op.name());
  ASSERT_TRUE(done.has_error()) << done.DebugString();
  EXPECT_EQ(done.error().code(), static_cast<int>(absl::StatusCode::kInvalidArgument));
  EXPECT_EQ(Names(data() + "/failed"), (std::vector<std::string>{"junk.nc", "junk.nc.reason"}));
  EXPECT_TRUE(test::ReadWhole(data() + "/failed/junk.nc.reason").starts_with("NOT_NETCDF: "));
  for (const std::string& n : Names(data() + "/imports")) EXPECT_TRUE(n.ends_with(".done")) << n;
  Open();
  EXPECT_EQ(Done(op.name()).SerializeAsString(), done.SerializeAsString());
}

// A decompression bomb through ImportForecast: FAILED with TOO_LARGE, and the forecast imported
// before it keeps serving.
TEST_F(ImportTest, ABombFailsTooLargeAndTheLastGoodForecastKeepsServing) {
  BackendOptions o;
  o.max_decoded_bytes = 64 << 20;
  Open(o);
  v1::Operation op;
  ASSERT_TRUE(Import("good.nc", test::ForecastBytes(dir_, kT0), &op).ok());
  ASSERT_TRUE(Done(op.name()).has_response());
  const std::string bomb = dir_ + "/bomb.nc";
  int ncid = -1, d[3], t = -1, u = -1, v = -1;
  ASSERT_EQ(nc_create(bomb.c_str(), NC_CLOBBER | NC_NETCDF4, &ncid), NC_NOERR);
  ASSERT_EQ(nc_def_dim(ncid, "time", 41, &d[0]), NC_NOERR);
  ASSERT_EQ(nc_def_dim(ncid, "lat", 20000, &d[1]), NC_NOERR);
  ASSERT_EQ(nc_def_dim(ncid, "lon", 20000, &d[2]), NC_NOERR);
  ASSERT_EQ(nc_def_var(ncid, "time", NC_DOUBLE, 1, &d[0], &t), NC_NOERR);
  const std::string units = "hours since 2024-01-01";
  ASSERT_EQ(nc_put_att_text(ncid, t, "units", units.size(), units.data()), NC_NOERR);
  const size_t chunk[3] = {1, 1000, 1000};
  for (int* id : {&u, &v}) {
    ASSERT_EQ(nc_def_var(ncid, id == &u ? "u" : "v", NC_FLOAT, 3, d, id), NC_NOERR);
    ASSERT_EQ(nc_def_var_chunking(ncid, *id, NC_CHUNKED, chunk), NC_NOERR);
    ASSERT_EQ(nc_def_var_deflate(ncid, *id, 1, 1, 9), NC_NOERR);
  }
  ASSERT_EQ(nc_close(ncid), NC_NOERR);
  std::ifstream f(bomb, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  ASSERT_TRUE(Import("bomb.nc", ss.str(), &op).ok());
  const v1::Operation done = Done(op.name());
  ASSERT_TRUE(done.has_error()) << done.DebugString();
  EXPECT_EQ(done.error().code(), static_cast<int>(absl::StatusCode::kInvalidArgument));
  EXPECT_NE(done.error().message().find("too large"), std::string::npos) << done.error().message();
  EXPECT_TRUE(test::ReadWhole(data() + "/failed/bomb.nc.reason").starts_with("TOO_LARGE: "));
  EXPECT_EQ(backend_->snapshot()->catalog->entries().size(), 1u);  // the good one still serves
}

TEST_F(ImportTest, AnIngestPastItsDeadlineFailsCleanly) {
  v1::Operation op;
  ASSERT_TRUE(Import("good.nc", test::ForecastBytes(dir_, kT0), &op).ok());
  ASSERT_TRUE(Done(op.name()).has_response());
  BackendOptions o;
  o.ingest_deadline_s = 1e-9;  // over before the first file is opened
  Open(o);
  ASSERT_TRUE(Import("late.nc", test::ForecastBytes(dir_, kT0 + 86400), &op).ok());
  const v1::Operation done = Done(op.name());
  ASSERT_TRUE(done.has_error()) << done.DebugString();
  EXPECT_EQ(done.error().code(), static_cast<int>(absl::StatusCode::kDeadlineExceeded));
  EXPECT_NE(done.error().message().find("deadline"), std::string::npos);
  EXPECT_TRUE(
      test::ReadWhole(data() + "/failed/late.nc.reason").starts_with("DEADLINE_EXCEEDED: "));
  EXPECT_EQ(backend_->snapshot()->catalog->entries().size(), 1u);
}

// Retention keeps the forecast a served value was solved on and shows it pinned.
TEST_F(ImportTest, TheForecastOfAServedValueIsPinnedAndSurvivesRetention) {
  BackendOptions o;
  o.retention.max_cycles_per_source = 1;
  Open(o);
  v1::Operation op;
  ASSERT_TRUE(Import("a.nc", test::ForecastBytes(dir_, kT0), &op).ok());
  v1::ImportForecastResponse a;
  ASSERT_TRUE(Done(op.name()).response().UnpackTo(&a));
  ASSERT_TRUE(backend_
                  ->CreateMission("acme", test_rig::NavigationMission("operators/acme/missions/m1",
                                                                      -88.6, 25.0, 10000, 0.5))
                  .ok());
  backend_->WaitIdle();
  ASSERT_EQ(backend_->snapshot()->values.at("operators/acme/missions/m1").forecast_id,
            a.forecast().forecast_id());
  // A newer cycle of the same source that does not cover the mission: retention (1 cycle per
  // source) would drop the mission's forecast, but the served value needs it.
  ASSERT_TRUE(Import("b.nc", test::ForecastBytes(dir_, kT0 + 86400, -60), &op).ok());
  v1::ImportForecastResponse b;
  ASSERT_TRUE(Done(op.name()).response().UnpackTo(&b));
  EXPECT_FALSE(b.forecast().pinned());
  backend_->WaitIdle();
  ASSERT_NE(backend_->snapshot()->catalog->Get(a.forecast().forecast_id()), nullptr)
      << "retention removed the forecast the live value was solved on";
  v1::ListForecastsResponse list;
  ASSERT_TRUE(api_->ListForecasts(admin_, {}, &list).ok());
  ASSERT_EQ(list.forecasts_size(), 2);
  for (const v1::Forecast& f : list.forecasts()) {
    EXPECT_EQ(f.pinned(), f.forecast_id() == a.forecast().forecast_id()) << f.forecast_id();
  }
  v1::GetForecastRequest g;
  g.set_name("forecasts/" + a.forecast().forecast_id());
  v1::Forecast got;
  ASSERT_TRUE(api_->GetForecast(admin_, g, &got).ok());
  EXPECT_TRUE(got.pinned());
  // Once the mission is gone nothing needs it: the next ingest's retention removes it.
  ASSERT_TRUE(backend_->DeleteMission("operators/acme/missions/m1").ok());
  ASSERT_TRUE(Import("c.nc", test::ForecastBytes(dir_, kT0 + 2 * 86400, -60), &op).ok());
  ASSERT_TRUE(Done(op.name()).has_response());
  EXPECT_EQ(backend_->snapshot()->catalog->Get(a.forecast().forecast_id()), nullptr);
}

// A what-if that is queued or running still needs its truth forecast (and the cycles it may be
// delivered) after the mission's value has moved on to a newer cycle: retention keeps them, and
// they show pinned, until the what-if is done.
TEST_F(ImportTest, TheForecastsOfARunningWhatIfArePinnedAndSurviveRetention) {
  // The what-if is held until let go; whatever fails below, it is let go before the backend
  // shuts down (the gate outlives this test body if the worker still needs it).
  struct Gate {
    std::promise<void> release;
    std::shared_future<void> released = release.get_future().share();
    std::atomic<bool> running{false};
    std::atomic<bool> done{false};
    void LetGo() {
      if (!done.exchange(true)) release.set_value();
    }
  };
  auto gate = std::make_shared<Gate>();
  struct LetGoAtExit {
    std::shared_ptr<Gate> gate;
    ~LetGoAtExit() { gate->LetGo(); }
  } let_go_at_exit{gate};
  BackendOptions o;
  o.retention.max_cycles_per_source = 1;
  o.whatif.run = [gate](const WhatIfPlan&, const std::atomic<bool>*,
                        const WhatIfProgress&) -> absl::StatusOr<v1::WhatIfResult> {
    gate->running = true;
    gate->released.wait();
    return v1::WhatIfResult();
  };
  Open(o);
  v1::Operation op;
  ASSERT_TRUE(Import("a.nc", test::ForecastBytes(dir_, kT0), &op).ok());
  v1::ImportForecastResponse a;
  ASSERT_TRUE(Done(op.name()).response().UnpackTo(&a));
  const std::string mission = "operators/acme/missions/m1";
  ASSERT_TRUE(
      backend_->CreateMission("acme", test_rig::NavigationMission(mission, -88.6, 25.0, 10000, 0.5))
          .ok());
  backend_->WaitIdle();
  v1::CreateWhatIfRequest w;
  w.set_mission(mission);
  v1::WhatIfStart* start = w.add_starts();
  start->set_lon_deg(-89.2);
  start->set_lat_deg(24.8);
  *start->mutable_start_time() = FromUnixSeconds(kT0 + 3600);
  w.set_controller("floating");
  w.set_t_max_hours(2);
  v1::Operation whatif;
  const Caller acme{"k1", "acme", false};
  ASSERT_TRUE(api_->CreateWhatIf(acme, w, &whatif).ok());
  ASSERT_TRUE(test::WaitUntil([&] { return gate->running.load(); }, "the what-if running"));
  // A newer cycle of the same source that covers the mission: the mission's value moves to it,
  // and retention (1 cycle per source) would then drop cycle a, the what-if's truth.
  ASSERT_TRUE(Import("b.nc", test::ForecastBytes(dir_, kT0 + 86400), &op).ok());
  v1::ImportForecastResponse b;
  ASSERT_TRUE(Done(op.name()).response().UnpackTo(&b));
  backend_->WaitIdle();
  ASSERT_EQ(backend_->snapshot()->values.at(mission).forecast_id, b.forecast().forecast_id());
  ASSERT_NE(backend_->snapshot()->catalog->Get(a.forecast().forecast_id()), nullptr)
      << "retention removed the forecast a running what-if runs on";
  v1::ListForecastsResponse list;
  ASSERT_TRUE(api_->ListForecasts(admin_, {}, &list).ok());
  ASSERT_EQ(list.forecasts_size(), 2);
  for (const v1::Forecast& f : list.forecasts()) EXPECT_TRUE(f.pinned()) << f.forecast_id();
  // Once the what-if is done nothing needs cycle a: the next ingest's retention removes it.
  gate->LetGo();
  v1::GetOperationRequest g;
  g.set_name(whatif.name());
  v1::Operation got;
  ASSERT_TRUE(test::WaitUntil([&] { return api_->GetOperation(acme, g, &got).ok() && got.done(); },
                              "the what-if done"));
  ASSERT_TRUE(Import("c.nc", test::ForecastBytes(dir_, kT0 + 2 * 86400, -60), &op).ok());
  ASSERT_TRUE(Done(op.name()).has_response());
  EXPECT_EQ(backend_->snapshot()->catalog->Get(a.forecast().forecast_id()), nullptr);
  EXPECT_NE(backend_->snapshot()->catalog->Get(b.forecast().forecast_id()), nullptr);
}

// Ids are never reused, even by a restarted process with the same pid and a reset counter:
// Backend::Import skips every id the journal has a record of.
TEST(ImportJournalTest, RecordedIdsAreUsed) {
  auto j = ImportJournal::Open(test::TestTempDir());
  ASSERT_TRUE(j.ok()) << j.status();
  PendingImport p;
  p.id = "operations/import-1-2-3";
  p.path = "/x";
  EXPECT_FALSE((*j)->Used(p.id));
  ASSERT_TRUE((*j)->PutPending(p).ok());
  EXPECT_TRUE((*j)->Used(p.id));
  v1::Operation op;
  op.set_name(p.id);
  ASSERT_TRUE((*j)->Finish(p.id, op).ok());
  EXPECT_TRUE((*j)->Used(p.id));  // finished: still used
  EXPECT_FALSE((*j)->Used("operations/import-1-2-4"));
  auto rec = (*j)->Recover();
  ASSERT_TRUE(rec.ok());
  EXPECT_TRUE(rec->pending.empty());
}

}  // namespace
}  // namespace hh::serving
