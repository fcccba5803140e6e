// `hitchhike eval pool` (server/sim/eval/pool.h, issue 10 §5): the pooled statistics are those of
// the union of the runs' missions, with Wilson intervals; mismatched or unfinished runs are
// refused.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "server/planning/common/proto_json.h"
#include "server/sim/eval/metrics.h"
#include "server/sim/eval/pool.h"
#include "tests/temp_dir.h"

namespace hh::eval {
namespace {

namespace evalpb = ::hitchhike::eval::v1;

evalpb::ControllerRun Run(const std::string& name, bool success, double hours) {
  evalpb::ControllerRun r;
  r.set_controller(name);
  r.set_status(success ? "success" : "timeout");
  r.set_travel_time_hours(hours);
  return r;
}

// A finished run of `missions` missions in which naive succeeds on the first `naive_ok`, plus
// one skipped index; best in hindsight always arrives after 10 h, predicting `ttr_hours`.
std::string WriteRun(const std::string& name, int missions, int naive_ok, double ttr_hours,
                     const std::string& controllers = "naive") {
  const std::string dir = test::TestTempDir() + "/" + name;
  std::filesystem::create_directories(dir);
  evalpb::Results res;
  res.mutable_options()->set_missions(missions + 1);
  res.mutable_options()->add_controllers(controllers);
  res.mutable_options()->set_truth(name);
  res.set_missions(missions);
  res.set_skipped_infeasible(1);
  std::ofstream journal(dir + "/journal.jsonl");
  for (int i = 0; i <= missions; ++i) {
    evalpb::MissionRecord rec;
    rec.set_index(i);
    if (i == missions) {
      rec.set_infeasible(true);
    } else {
      rec.set_lead_hours(10);
      rec.set_hindsight_ttr_hours(ttr_hours);
      rec.set_forecast_rmse_mps(0.2);
      *rec.mutable_hindsight() = Run("hindsight", true, 10);
      *rec.add_runs() = Run(controllers, i < naive_ok, i < naive_ok ? 11 : 150);
    }
    std::string line;
    EXPECT_TRUE(MessageToJson(rec, &line).ok());
    journal << line << "\n";
  }
  std::string json;
  EXPECT_TRUE(MessageToJson(res, &json, JsonLayout::kIndented).ok());
  std::ofstream(dir + "/results.json") << json;
  return dir;
}

TEST(EvalPool, PoolsTheUnionOfMissions) {
  const std::string a = WriteRun("a", 10, 5, 10.0), b = WriteRun("b", 30, 30, 11.0);
  const absl::StatusOr<evalpb::PooledResults> p = PoolRuns({a, b});
  ASSERT_TRUE(p.ok()) << p.status();
  ASSERT_EQ(p->runs_size(), 2);
  EXPECT_EQ(p->per_run(0).missions(), 10);
  const evalpb::Results& pooled = p->pooled();
  EXPECT_EQ(pooled.missions(), 40);
  EXPECT_EQ(pooled.skipped_infeasible(), 2);
  ASSERT_EQ(pooled.controllers_size(), 2);  // hindsight, naive
  const evalpb::ControllerSummary& naive = pooled.controllers(1);
  EXPECT_EQ(naive.controller(), "naive");
  EXPECT_DOUBLE_EQ(naive.success_rate(), 35.0 / 40);
  const Interval w = *WilsonInterval(35, 40);
  EXPECT_DOUBLE_EQ(naive.success_ci95_lo(), w.lo);
  EXPECT_DOUBLE_EQ(naive.success_ci95_hi(), w.hi);
  EXPECT_LT(naive.success_ci95_lo(), 35.0 / 40);
  EXPECT_GT(naive.success_ci95_hi(), 35.0 / 40);
  // TTR / arrival: 10 missions at 1.0, 30 at 1.1.
  EXPECT_EQ(pooled.hindsight_consistency().missions(), 40);
  EXPECT_NEAR(pooled.hindsight_consistency().ttr_over_arrival_median(), 1.1, 1e-12);
  EXPECT_NEAR(pooled.hindsight_consistency().ttr_over_arrival_min(), 1.0, 1e-12);
  const std::string md = PoolMarkdown(*p);
  EXPECT_NE(md.find("| naive | 50.0 % | 100.0 % | 87.5 % |"), std::string::npos) << md;
  EXPECT_NE(md.find("pooled (40 missions)"), std::string::npos) << md;
}

TEST(EvalPool, RefusesMismatchedAndUnfinishedRuns) {
  const std::string a = WriteRun("a", 4, 2, 10.0);
  const std::string other = WriteRun("other", 4, 2, 10.0, "mtr");
  const absl::Status mismatch = PoolRuns({a, other}).status();
  EXPECT_EQ(mismatch.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(mismatch.message().find("same controllers"), std::string::npos) << mismatch;
  const std::string unfinished = test::TestTempDir() + "/unfinished";
  std::filesystem::create_directories(unfinished);
  EXPECT_EQ(PoolRuns({a, unfinished}).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(PoolRuns({}).status().code(), absl::StatusCode::kInvalidArgument);
  // A journal that lost missions (results.json counts more) is data loss, not a quiet pool.
  const std::string torn = WriteRun("torn", 4, 2, 10.0);
  std::ofstream(torn + "/journal.jsonl", std::ios::trunc) << "";
  EXPECT_EQ(PoolRuns({a, torn}).status().code(), absl::StatusCode::kDataLoss);
}

}  // namespace
}  // namespace hh::eval
