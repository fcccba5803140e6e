// JobQueue (job_queue.h): the contract every implementation keeps (deduplication, bounded
// workers and queue, cancellation, failure states, given ids, forgetting finished jobs,
// shutdown), written against the interface and instantiated for each implementation: today the
// in-process Scheduler. A new implementation (e.g. a queue shared by several nodes) adds a
// factory to Implementations below. serving_scheduler_test.cc has what only Scheduler promises.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "server/serving/job_queue.h"
#include "server/serving/scheduler.h"
#include "tests/contract_test_util.h"
#include "tests/wait_util.h"

namespace hh::serving {
namespace {

using namespace std::chrono_literals;

struct SchedulerQueue {
  static constexpr char kName[] = "Scheduler";
  static std::unique_ptr<JobQueue> Make(JobQueueOptions options, JobQueue::OnChange on_change) {
    return std::make_unique<Scheduler>(options, std::move(on_change));
  }
};

template <typename Impl>
class JobQueueContract : public ::testing::Test {
 protected:
  static std::unique_ptr<JobQueue> Make(JobQueueOptions options,
                                        JobQueue::OnChange on_change = nullptr) {
    return Impl::Make(options, std::move(on_change));
  }
};

using Implementations = ::testing::Types<SchedulerQueue>;
TYPED_TEST_SUITE(JobQueueContract, Implementations, test::ImplName);

TYPED_TEST(JobQueueContract, DeduplicatesQueuedAndRunningJobsByKey) {
  std::atomic<bool> release{false};
  std::atomic<int> runs{0};
  auto q = this->Make(JobQueueOptions{.workers = 1});
  JobQueue& s = *q;
  auto blocker = [&](const JobContext&) {
    ++runs;
    test::WaitUntil([&] { return release.load(); }, "the test to release the job");
    return absl::OkStatus();
  };
  auto a = s.Submit("k", blocker);
  auto b = s.Submit("k", blocker);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(*a, *b);
  auto c = s.Submit("other", blocker);
  ASSERT_TRUE(c.ok());
  EXPECT_NE(*a, *c);
  release = true;
  s.WaitIdle();
  EXPECT_EQ(runs.load(), 2);
  // A finished key can be submitted again.
  auto d = s.Submit("k", [](const JobContext&) { return absl::OkStatus(); });
  ASSERT_TRUE(d.ok());
  EXPECT_NE(*d, *a);
  s.WaitIdle();
  EXPECT_EQ(s.Get(*a)->state, JobState::kSucceeded);
}

TYPED_TEST(JobQueueContract, NeverRunsMoreThanWorkersAtOnce) {
  std::atomic<int> running{0}, peak{0};
  auto q = this->Make(JobQueueOptions{.workers = 2});
  JobQueue& s = *q;
  for (int i = 0; i < 8; ++i) {
    ASSERT_TRUE(s.Submit(absl::StrCat("k", i), [&](const JobContext&) {
                   const int now = ++running;
                   int p = peak.load();
                   while (now > p && !peak.compare_exchange_weak(p, now)) {
                   }
                   // Hold until two run at once (not a sleep that a loaded machine may
                   // outlast): a queue that ran one at a time fails by the timeout below.
                   test::WaitUntil([&] { return peak.load() >= 2; }, "a second job to run");
                   std::this_thread::sleep_for(1ms);
                   --running;
                   return absl::OkStatus();
                 }).ok());
  }
  s.WaitIdle();
  EXPECT_EQ(peak.load(), 2);
}

TYPED_TEST(JobQueueContract, BoundedQueueRejectsWithResourceExhausted) {
  std::atomic<bool> release{false};
  auto q = this->Make(JobQueueOptions{.workers = 1, .max_queue = 2});
  JobQueue& s = *q;
  auto wait = [&](const JobContext&) {
    test::WaitUntil([&] { return release.load(); }, "the test to release the job");
    return absl::OkStatus();
  };
  ASSERT_TRUE(s.Submit("running", wait).ok());
  ASSERT_TRUE(test::WaitUntil([&] { return s.running() > 0; }, "the first job to run"));
  ASSERT_TRUE(s.Submit("q1", wait).ok());
  ASSERT_TRUE(s.Submit("q2", wait).ok());
  auto full = s.Submit("q3", wait);
  EXPECT_TRUE(absl::IsResourceExhausted(full.status())) << full.status();
  EXPECT_EQ(s.queue_depth(), 2);
  release = true;
  s.WaitIdle();
}

TYPED_TEST(JobQueueContract, CancelDropsQueuedJobsAndSignalsRunningOnes) {
  std::atomic<bool> ran_queued{false};
  auto q = this->Make(JobQueueOptions{.workers = 1});
  JobQueue& s = *q;
  std::vector<JobState> seen;
  auto running = s.Submit("r", [](const JobContext& ctx) {
    test::WaitUntil([&] { return ctx.cancel->load(); }, "the job's cancel flag");
    return absl::CancelledError("saw the flag");
  });
  ASSERT_TRUE(running.ok());
  ASSERT_TRUE(test::WaitUntil([&] { return s.running() > 0; }, "the job to run"));
  auto queued = s.Submit("q", [&](const JobContext&) {
    ran_queued = true;
    return absl::OkStatus();
  });
  ASSERT_TRUE(queued.ok());
  ASSERT_TRUE(s.Cancel(*queued).ok());
  EXPECT_EQ(s.Get(*queued)->state, JobState::kCancelled);
  ASSERT_TRUE(s.Cancel(*running).ok());
  s.WaitIdle();
  EXPECT_EQ(s.Get(*running)->state, JobState::kCancelled);
  EXPECT_FALSE(ran_queued.load());
  EXPECT_TRUE(absl::IsNotFound(s.Cancel("operations/none")));
}

TYPED_TEST(JobQueueContract, FailureStateCarriesTheMessageAndProgressIsVisible) {
  std::vector<JobState> states;
  std::mutex mu;
  std::atomic<bool> release{false};  // outlives the scheduler and its job
  auto q = this->Make(JobQueueOptions{.workers = 1}, [&](const JobInfo& j) {
    std::lock_guard<std::mutex> l(mu);
    states.push_back(j.state);
  });
  JobQueue& s = *q;
  auto id = s.Submit("f", [&](const JobContext& ctx) {
    ctx.progress(0.5);
    test::WaitUntil([&] { return release.load(); }, "the test to release the job");
    return absl::InternalError("solver exploded");
  });
  ASSERT_TRUE(id.ok());
  ASSERT_TRUE(test::WaitUntil([&] { return s.Get(*id)->progress >= 0.5; }, "progress 0.5"));
  EXPECT_EQ(s.Get(*id)->state, JobState::kRunning);
  release = true;
  s.WaitIdle();
  const JobInfo info = *s.Get(*id);
  EXPECT_EQ(info.state, JobState::kFailed);
  EXPECT_EQ(info.error, "solver exploded");
  std::lock_guard<std::mutex> l(mu);
  EXPECT_EQ(states,
            (std::vector<JobState>{JobState::kQueued, JobState::kRunning, JobState::kFailed}));
}

TYPED_TEST(JobQueueContract, AGivenIdIsUsedAndSuccessIsSeenBeforeWaitIdleReturns) {
  std::vector<JobInfo> seen;
  std::mutex mu;
  auto q = this->Make(JobQueueOptions{.workers = 1}, [&](const JobInfo& j) {
    std::lock_guard<std::mutex> l(mu);
    seen.push_back(j);
  });
  auto id = q->Submit(
      "k",
      [](const JobContext& ctx) {
        ctx.progress(0.25);
        return absl::OkStatus();
      },
      "operations/given-1");
  ASSERT_TRUE(id.ok()) << id.status();
  EXPECT_EQ(*id, "operations/given-1");
  q->WaitIdle();
  {
    std::lock_guard<std::mutex> l(mu);
    ASSERT_FALSE(seen.empty());
    EXPECT_EQ(seen.back().id, "operations/given-1");
    EXPECT_EQ(seen.back().key, "k");
    EXPECT_EQ(seen.back().state, JobState::kSucceeded);
  }
  const JobInfo info = *q->Get(*id);
  EXPECT_EQ(info.state, JobState::kSucceeded);
  EXPECT_EQ(info.progress, 1);
  EXPECT_EQ(info.error, "");
  EXPECT_LE(info.create_unix_s, info.start_unix_s);
  EXPECT_LE(info.start_unix_s, info.end_unix_s);
  EXPECT_TRUE(absl::IsNotFound(q->Get("operations/none").status()));
  // Fresh ids are operation names, distinct per job.
  auto a = q->Submit("a", [](const JobContext&) { return absl::OkStatus(); });
  auto b = q->Submit("b", [](const JobContext&) { return absl::OkStatus(); });
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(absl::StartsWith(*a, "operations/")) << *a;
  EXPECT_NE(*a, *b);
  q->WaitIdle();
}

TYPED_TEST(JobQueueContract, ForgetsFinishedJobsBeyondKeepFinishedOldestFirst) {
  auto q = this->Make(JobQueueOptions{.workers = 1, .keep_finished = 2});
  std::vector<std::string> ids;
  for (int i = 0; i < 3; ++i) {
    auto id = q->Submit(absl::StrCat("k", i), [](const JobContext&) { return absl::OkStatus(); });
    ASSERT_TRUE(id.ok());
    ids.push_back(*id);
    q->WaitIdle();  // one at a time: they finish in submission order
  }
  EXPECT_TRUE(absl::IsNotFound(q->Get(ids[0]).status()));
  EXPECT_EQ(q->Get(ids[1])->state, JobState::kSucceeded);
  EXPECT_EQ(q->Get(ids[2])->state, JobState::kSucceeded);
}

TYPED_TEST(JobQueueContract, ShutdownCancelsTheRunningJobAndRefusesNewOnes) {
  std::atomic<bool> saw_cancel{false};
  auto q = this->Make(JobQueueOptions{.workers = 1});
  ASSERT_TRUE(q->Submit("r", [&](const JobContext& ctx) {
                 test::WaitUntil([&] { return ctx.cancel->load(); }, "the job's cancel flag");
                 saw_cancel = ctx.cancel->load();
                 return absl::CancelledError("shut down");
               }).ok());
  ASSERT_TRUE(test::WaitUntil([&] { return q->running() > 0; }, "the job to run"));
  q->Shutdown();  // returns once the running job has returned
  EXPECT_TRUE(saw_cancel.load());
  EXPECT_EQ(q->running(), 0);
  auto late = q->Submit("late", [](const JobContext&) { return absl::OkStatus(); });
  EXPECT_TRUE(absl::IsUnavailable(late.status())) << late.status();
}
}  // namespace
}  // namespace hh::serving
