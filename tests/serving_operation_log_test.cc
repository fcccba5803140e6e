// OperationLog: solve and import metadata as Operations show it, bounded to keep_finished
// finished entries per kind (the first to finish forgotten first, unfinished ones never), with
// triggers consumed on finish and the last error and latest-failed state per mission, with a
// generation that changes exactly when those states do.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "server/serving/operation_log.h"

namespace hh::serving {
namespace {

using hitchhike::v1::SolveMetadata;

JobInfo Solve(int n, JobState state, const std::string& mission = "operators/a/missions/m") {
  JobInfo j;
  j.id = "operations/" + std::to_string(n);
  j.key = mission + "@f" + std::to_string(n);
  j.state = state;
  j.create_unix_s = 1000 + n;
  if (state == JobState::kFailed) j.error = "boom " + std::to_string(n);
  return j;
}

bool Has(const std::vector<std::string>& ids, int n) {
  return std::count(ids.begin(), ids.end(), "operations/" + std::to_string(n)) == 1;
}

TEST(OperationLog, KeepsExactlyTheNewestFinishedSolvesAndEveryUnfinishedOne) {
  OperationLog log({.keep_finished = 3});
  // 1 and 2 stay queued/running throughout; 3..9 finish in order; 10 is queued.
  log.RecordSolve(Solve(1, JobState::kQueued), 0);
  log.RecordSolve(Solve(2, JobState::kRunning), 0);
  for (int n = 3; n <= 9; ++n) {
    log.RecordSolve(Solve(n, JobState::kQueued), 0);
    log.RecordSolve(Solve(n, n % 2 ? JobState::kSucceeded : JobState::kFailed), 4);
  }
  log.RecordSolve(Solve(10, JobState::kQueued), 0);
  const std::vector<std::string> ids = log.Ids("");
  EXPECT_EQ(ids.size(), 6u);
  for (int n : {1, 2, 7, 8, 9, 10}) EXPECT_TRUE(Has(ids, n)) << n;
  for (int n = 3; n <= 6; ++n) {
    EXPECT_FALSE(Has(ids, n)) << n;
    EXPECT_TRUE(absl::IsNotFound(log.Get("operations/" + std::to_string(n), JobInfo{}).status()));
  }
  auto op = log.Get("operations/9", absl::NotFoundError("not live"));
  ASSERT_TRUE(op.ok()) << op.status();
  EXPECT_TRUE(op->done());
  SolveMetadata md;
  ASSERT_TRUE(op->metadata().UnpackTo(&md));
  EXPECT_EQ(md.state(), SolveMetadata::SUCCEEDED);
  EXPECT_EQ(md.value_version(), 4);
  EXPECT_EQ(md.forecast_id(), "f9");
  EXPECT_FALSE(log.Get("operations/1", JobInfo{})->done());
  int64_t ok = 0, failed = 0;
  log.Counts(&ok, &failed);
  EXPECT_EQ(ok, 4);  // 3, 5, 7, 9: counted although some were pruned
  EXPECT_EQ(failed, 3);

  // The order is the order of finishing: 1 (queued first) finishes now and is the newest.
  log.RecordSolve(Solve(1, JobState::kCancelled), 0);
  const std::vector<std::string> later = log.Ids("");
  EXPECT_EQ(later.size(), 5u);
  for (int n : {1, 2, 8, 9, 10}) EXPECT_TRUE(Has(later, n)) << n;
}

TEST(OperationLog, NeverPrunesUnfinishedEntriesAndBoundsLoadedOnes) {
  OperationLog log({.keep_finished = 1});
  for (int n = 1; n <= 5; ++n) log.RecordSolve(Solve(n, JobState::kRunning), 0);
  EXPECT_EQ(log.Ids("").size(), 5u);
  // Loaded at startup: finished rows beyond the bound are forgotten, unfinished ones kept.
  SolveMetadata done;
  done.set_mission("operators/a/missions/m");
  done.set_state(SolveMetadata::SUCCEEDED);
  SolveMetadata queued = done;
  queued.set_state(SolveMetadata::QUEUED);
  log.LoadSolve("operations/20", done);
  log.LoadSolve("operations/21", done);
  log.LoadSolve("operations/22", queued);
  const std::vector<std::string> ids = log.Ids("operators/a/missions/m");
  EXPECT_EQ(ids.size(), 7u);
  EXPECT_FALSE(Has(ids, 20));
  EXPECT_TRUE(Has(ids, 21));
  EXPECT_TRUE(Has(ids, 22));
  EXPECT_TRUE(log.Ids("operators/a/missions/other").empty());
  EXPECT_EQ(log.UnfinishedSolves("operators/a/missions/m").size(), 6u);
}

TEST(OperationLog, BoundsImportsAndAnswersThemFromTheLiveJob) {
  OperationLog log({.keep_finished = 2});
  for (int n = 1; n <= 4; ++n) {
    const std::string id = "operations/import-" + std::to_string(n);
    log.AddImport(id, "f" + std::to_string(n) + ".nc", 1000);
    JobInfo live;
    live.id = id;
    live.key = "import:" + id;
    live.state = n == 4 ? JobState::kRunning : JobState::kSucceeded;
    live.progress = n == 4 ? 0.5 : 1;
    if (n != 4) {
      hitchhike::v1::ImportForecastResponse r;
      r.mutable_forecast()->set_name("forecasts/f" + std::to_string(n));
      log.SetImportResponse(id, r);
    }
    log.RecordImport(live);
  }
  const std::vector<std::string> ids = log.Ids("");
  ASSERT_EQ(ids.size(), 3u);  // 2 and 3 finished last, 4 still running
  EXPECT_EQ(std::count(ids.begin(), ids.end(), "operations/import-1"), 0);
  JobInfo live;
  live.state = JobState::kSucceeded;
  auto op = log.Get("operations/import-3", live);
  ASSERT_TRUE(op.ok()) << op.status();
  EXPECT_TRUE(op->done());
  EXPECT_TRUE(op->has_response());
  // An import is answered only while the importer still knows the job.
  EXPECT_TRUE(
      absl::IsNotFound(log.Get("operations/import-3", absl::NotFoundError("forgotten")).status()));
  EXPECT_TRUE(absl::IsNotFound(log.Get("operations/import-1", live).status()));
  // Solves only for a mission filter.
  EXPECT_TRUE(log.Ids("operators/a/missions/m").empty());
}

TEST(OperationLog, TriggersAreConsumedAndTheLatestFailureIsTracked) {
  OperationLog log;
  const std::string m = "operators/a/missions/m";
  log.SetTrigger(m + "@f1", "new-forecast");
  log.SetTrigger(m + "@f1", "startup");  // a pending trigger is kept
  EXPECT_EQ(log.RecordSolve(Solve(1, JobState::kQueued, m), 0).trigger(), "new-forecast");
  EXPECT_EQ(log.RecordSolve(Solve(1, JobState::kFailed, m), 0).trigger(), "new-forecast");
  auto states = log.MissionStates();
  ASSERT_TRUE(states[m].error.has_value());
  EXPECT_EQ(*states[m].error, "boom 1");
  EXPECT_TRUE(states[m].latest_solve_failed);
  // The trigger was consumed: a later job on the same key has none.
  EXPECT_EQ(log.RecordSolve(Solve(1, JobState::kQueued, m), 0).trigger(), "new-forecast");
  JobInfo again = Solve(2, JobState::kQueued, m);
  again.key = m + "@f1";
  EXPECT_EQ(log.RecordSolve(again, 0).trigger(), "");
  // A queued retry: the error stays, the latest solve is no longer a failure.
  states = log.MissionStates();
  EXPECT_TRUE(states[m].error.has_value());
  EXPECT_FALSE(states[m].latest_solve_failed);
  EXPECT_EQ(log.SolveMission("operations/2"), m);
  EXPECT_EQ(log.SolveMission("operations/404"), "");
  log.ClearError(m);
  EXPECT_FALSE(log.MissionStates()[m].error.has_value());
  log.SetError(m, "queue full");
  log.ForgetMission(m);
  EXPECT_TRUE(log.MissionStates().empty());
}

TEST(OperationLog, MissionStatesSinceAnswersOnlyWhenTheStatesChanged) {
  OperationLog log;
  const std::string m = "operators/a/missions/m";
  uint64_t gen = 0;
  auto first = log.MissionStatesSince(&gen);
  ASSERT_TRUE(first.has_value());  // generation 0 is never current
  EXPECT_TRUE(first->empty());
  EXPECT_GE(gen, 1u);
  EXPECT_FALSE(log.MissionStatesSince(&gen).has_value());
  // Job changes that leave the states as they are: no new generation.
  log.RecordSolve(Solve(1, JobState::kQueued, m), 0);  // latest_failed false: a first entry
  ASSERT_TRUE(log.MissionStatesSince(&gen).has_value());
  log.RecordSolve(Solve(1, JobState::kRunning, m), 0);
  log.ClearError(m);  // no error to clear
  EXPECT_FALSE(log.MissionStatesSince(&gen).has_value());
  // A failure, an error, a cleared error and a forgotten mission each do.
  log.RecordSolve(Solve(1, JobState::kFailed, m), 0);
  auto failed = log.MissionStatesSince(&gen);
  ASSERT_TRUE(failed.has_value());
  EXPECT_TRUE((*failed)[m].latest_solve_failed);
  EXPECT_EQ(*(*failed)[m].error, "boom 1");
  log.SetError(m, "queue full");
  auto error = log.MissionStatesSince(&gen);
  ASSERT_TRUE(error.has_value());
  EXPECT_EQ(*(*error)[m].error, "queue full");
  log.ClearError(m);
  ASSERT_TRUE(log.MissionStatesSince(&gen).has_value());
  log.ForgetMission(m);
  auto forgotten = log.MissionStatesSince(&gen);
  ASSERT_TRUE(forgotten.has_value());
  EXPECT_TRUE(forgotten->empty());
  EXPECT_FALSE(log.MissionStatesSince(&gen).has_value());
}

}  // namespace
}  // namespace hh::serving
