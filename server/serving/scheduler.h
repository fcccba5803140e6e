// Scheduler: the in-process JobQueue (job_queue.h): a bounded pool of background worker threads
// for long jobs (value-function solves), separate from the threads that answer queries.
//
// Contract (beyond job_queue.h):
// - Ids are "operations/<n>-<random>" unless Submit is given one.
// - Worker threads run at a lower CPU priority (nice +`nice`, or the SCHED_IDLE class with
//   idle_class), so a solve never starves the query threads of a 2-core machine.
// - Jobs live in this process only: a queued job is lost when the process stops (the Backend
//   records solve jobs in the registry and submits them again at the next start).
#ifndef HITCHHIKE_SERVER_SERVING_SCHEDULER_H_
#define HITCHHIKE_SERVER_SERVING_SCHEDULER_H_

#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/serving/job_queue.h"

namespace hh::serving {

class Scheduler final : public JobQueue {
 public:
  explicit Scheduler(JobQueueOptions options, OnChange on_change = nullptr);
  ~Scheduler() override;

  using JobQueue::Submit;
  absl::StatusOr<std::string> Submit(const std::string& key, JobFn fn,
                                     const std::string& id) override;
  absl::Status Cancel(const std::string& id) override;
  absl::StatusOr<JobInfo> Get(const std::string& id) const override;
  int queue_depth() const override;
  int running() const override;
  void WaitIdle() override;
  void Shutdown() override;

 private:
  struct Job {
    JobInfo info;
    JobFn fn;
    std::atomic<bool> cancel{false};
    bool announced = false;  // its kQueued change was reported: a worker may start it
  };
  void Worker();
  void Notify(const JobInfo& info);

  JobQueueOptions options_;
  OnChange on_change_;
  mutable std::mutex mu_;
  std::condition_variable cv_, idle_cv_;
  std::deque<std::shared_ptr<Job>> queue_;
  std::map<std::string, std::shared_ptr<Job>> by_id_;
  std::map<std::string, std::string> active_by_key_;
  std::deque<std::string> finished_;
  int running_ = 0;
  bool stop_ = false;
  uint64_t next_ = 1;
  std::vector<std::thread> threads_;
};

// `factory`'s queue, or a Scheduler when the factory is empty.
std::unique_ptr<JobQueue> MakeJobQueue(const JobQueueFactory& factory, JobQueueOptions options,
                                       JobQueue::OnChange on_change);

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_SCHEDULER_H_
