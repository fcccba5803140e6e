// Scheduler: what the in-process job queue promises beyond job_queue.h (whose contract test is
// serving_job_queue_contract_test.cc): its workers run niced, optionally in the SCHED_IDLE class.
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>

#include "server/serving/scheduler.h"

namespace hh::serving {
namespace {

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

TEST(Scheduler, MakeJobQueueIsASchedulerUnlessAFactoryIsGiven) {
  auto dflt = MakeJobQueue(nullptr, JobQueueOptions{}, nullptr);
  EXPECT_NE(dynamic_cast<Scheduler*>(dflt.get()), nullptr);
  int made = 0;
  JobQueueFactory factory = [&](const JobQueueOptions& o, JobQueue::OnChange c) {
    ++made;
    EXPECT_EQ(o.workers, 3);
    return std::make_unique<Scheduler>(o, std::move(c));
  };
  auto q = MakeJobQueue(factory, JobQueueOptions{.workers = 3}, nullptr);
  EXPECT_EQ(made, 1);
  ASSERT_NE(q, nullptr);
}

}  // namespace
}  // namespace hh::serving
