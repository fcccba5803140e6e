// Scheduler: a bounded pool of background workers for long jobs (value-function solves),
// separate from the threads that answer queries.
//
// Contract:
// - Submit(key, fn) queues a job; while a job with the same key is queued or running, Submit
//   returns that job's id instead (deduplication). Ids are "operations/<n>-<random>".
// - At most `workers` jobs run at once; the queue holds at most `max_queue` jobs (more:
//   ResourceExhausted). Worker threads run at a lower CPU priority (nice +`nice`, or the
//   SCHED_IDLE class with idle_class), so a solve
//   never starves the query threads of a 2-core machine.
// - Jobs see a cancel flag and report progress in [0, 1]; Cancel(id) sets the flag of a
//   running job and drops a queued one (state kCancelled). A job's final state is kSucceeded
//   when fn returns OK, kCancelled when it returns Cancelled, else kFailed with the message.
// - on_change (optional) is called after every state change, outside the scheduler's lock; the
//   call for a job's final state happens before WaitIdle() can return.
// - Shutdown() cancels everything and joins the workers; it is called by the destructor.
#ifndef HITCHHIKE_SERVER_SERVING_SCHEDULER_H_
#define HITCHHIKE_SERVER_SERVING_SCHEDULER_H_

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace hh::serving {

enum class JobState { kQueued, kRunning, kSucceeded, kFailed, kCancelled };

struct JobContext {
  const std::atomic<bool>* cancel = nullptr;
  std::function<void(double fraction)> progress;
};

using JobFn = std::function<absl::Status(const JobContext&)>;

struct JobInfo {
  std::string id;
  std::string key;
  JobState state = JobState::kQueued;
  double progress = 0;
  std::string error;
  double create_unix_s = 0, start_unix_s = 0, end_unix_s = 0;
};

struct SchedulerOptions {
  int workers = 1;
  int max_queue = 1000;
  int nice = 10;
  // Linux SCHED_IDLE for the workers: they run only on CPU time nothing else wants (what-ifs),
  // instead of merely at a lower nice (solves, which must finish).
  bool idle_class = false;
  // Finished jobs kept for Get/List (oldest forgotten first).
  int keep_finished = 1000;
};

class Scheduler {
 public:
  using OnChange = std::function<void(const JobInfo&)>;
  Scheduler(SchedulerOptions options, OnChange on_change = nullptr);
  ~Scheduler();

  // Returns the id of the new job, or of the queued/running job with this key.
  absl::StatusOr<std::string> Submit(const std::string& key, JobFn fn, const std::string& id = "");
  absl::Status Cancel(const std::string& id);
  absl::StatusOr<JobInfo> Get(const std::string& id) const;
  std::vector<JobInfo> List() const;
  int queue_depth() const;
  int running() const;
  // Blocks until no job is queued or running (tests and shutdown).
  void WaitIdle();
  void Shutdown();

 private:
  struct Job {
    JobInfo info;
    JobFn fn;
    std::atomic<bool> cancel{false};
  };
  void Worker();
  void Notify(const JobInfo& info);

  SchedulerOptions options_;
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

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_SCHEDULER_H_
