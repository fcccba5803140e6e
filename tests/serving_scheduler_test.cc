// Scheduler: deduplication, bounded workers and queue, cancellation, failure states.
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "server/serving/scheduler.h"
#include "tests/wait_util.h"

namespace hh::serving {
namespace {

using namespace std::chrono_literals;

TEST(Scheduler, DeduplicatesQueuedAndRunningJobsByKey) {
  std::atomic<bool> release{false};
  std::atomic<int> runs{0};
  Scheduler s(JobQueueOptions{.workers = 1});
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

TEST(Scheduler, NeverRunsMoreThanWorkersAtOnce) {
  std::atomic<int> running{0}, peak{0};
  Scheduler s(JobQueueOptions{.workers = 2});
  for (int i = 0; i < 8; ++i) {
    ASSERT_TRUE(s.Submit(absl::StrCat("k", i), [&](const JobContext&) {
                   const int now = ++running;
                   int p = peak.load();
                   while (now > p && !peak.compare_exchange_weak(p, now)) {
                   }
                   std::this_thread::sleep_for(5ms);
                   --running;
                   return absl::OkStatus();
                 }).ok());
  }
  s.WaitIdle();
  EXPECT_EQ(peak.load(), 2);
}

TEST(Scheduler, BoundedQueueRejectsWithResourceExhausted) {
  std::atomic<bool> release{false};
  Scheduler s(JobQueueOptions{.workers = 1, .max_queue = 2});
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

TEST(Scheduler, CancelDropsQueuedJobsAndSignalsRunningOnes) {
  std::atomic<bool> ran_queued{false};
  Scheduler s(JobQueueOptions{.workers = 1});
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

TEST(Scheduler, FailureStateCarriesTheMessageAndProgressIsVisible) {
  std::vector<JobState> states;
  std::mutex mu;
  std::atomic<bool> release{false};  // outlives the scheduler and its job
  Scheduler s(JobQueueOptions{.workers = 1}, [&](const JobInfo& j) {
    std::lock_guard<std::mutex> l(mu);
    states.push_back(j.state);
  });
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

TEST(Scheduler, WorkersRunNicedAndOptionallyInTheIdleClass) {
  for (bool idle : {false, true}) {
    std::atomic<int> policy{-1}, nice{-100};
    Scheduler s(JobQueueOptions{.workers = 1, .nice = 7, .idle_class = idle});
    ASSERT_TRUE(s.Submit("k", [&](const JobContext&) {
                   policy = sched_getscheduler(0);
                   nice = getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)));
                   return absl::OkStatus();
                 }).ok());
    s.WaitIdle();
    EXPECT_EQ(policy.load(), idle ? SCHED_IDLE : SCHED_OTHER) << "idle_class " << idle;
    // The process may already run niced (CI); the worker is at least 7 and never below it.
    EXPECT_GE(nice.load(), 7);
  }
}

}  // namespace
}  // namespace hh::serving
