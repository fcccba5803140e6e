// JobQueue: the queue of long background jobs (value-function solves, imports, what-ifs), as an
// interface. The embedded default is Scheduler (scheduler.h: in-process worker threads); a
// queue shared by several nodes plugs in behind the same interface through a JobQueueFactory.
//
// Contract (every implementation; tests/serving_job_queue_contract_test.cc checks it):
// - Submit(key, fn, id) queues a job and returns its id (`id` when given, else a fresh
//   "operations/..." id); while a job with the same key is queued or running, Submit returns
//   that job's id instead and queues nothing (deduplication). More than max_queue queued jobs:
//   ResourceExhausted. After Shutdown: Unavailable.
// - At most `workers` jobs of one queue run at once.
// - A job sees a cancel flag and reports progress in [0, 1]. Cancel(id) sets the flag of a
//   running job and drops a queued one (state kCancelled); NotFound for an unknown id. A job's
//   final state is kSucceeded (progress 1) when fn returns OK, kCancelled when it returns
//   Cancelled, else kFailed with the message in `error`.
// - Get(id) is the job's current JobInfo; finished jobs beyond keep_finished are forgotten,
//   oldest first (NotFound then).
// - on_change (optional) is called after every state change, outside the queue's lock; the call
//   for a job's final state happens before WaitIdle() can return.
// - Shutdown() cancels everything and waits for the running jobs; destruction shuts down.
// - Thread-safe.
#ifndef HITCHHIKE_SERVER_SERVING_JOB_QUEUE_H_
#define HITCHHIKE_SERVER_SERVING_JOB_QUEUE_H_

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <utility>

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

struct JobQueueOptions {
  int workers = 1;
  int max_queue = 1000;
  // Priority of the workers: nice +`nice`, or with idle_class the Linux SCHED_IDLE class (they
  // run only on CPU time nothing else wants: what-ifs) instead of merely a lower nice (solves,
  // which must finish).
  int nice = 10;
  bool idle_class = false;
  // Finished jobs kept for Get (oldest forgotten first).
  int keep_finished = 1000;
};

class JobQueue {
 public:
  using OnChange = std::function<void(const JobInfo&)>;
  virtual ~JobQueue() = default;

  // Returns the id of the new job, or of the queued/running job with this key.
  virtual absl::StatusOr<std::string> Submit(const std::string& key, JobFn fn,
                                             const std::string& id) = 0;
  absl::StatusOr<std::string> Submit(const std::string& key, JobFn fn) {
    return Submit(key, std::move(fn), "");
  }
  virtual absl::Status Cancel(const std::string& id) = 0;
  virtual absl::StatusOr<JobInfo> Get(const std::string& id) const = 0;
  // Jobs queued (not yet running) / running now, on this queue.
  virtual int queue_depth() const = 0;
  virtual int running() const = 0;
  // Blocks until no job is queued or running (tests and shutdown).
  virtual void WaitIdle() = 0;
  virtual void Shutdown() = 0;
};

// Makes a job queue; an empty factory means the default (MakeJobQueue, scheduler.h).
using JobQueueFactory =
    std::function<std::unique_ptr<JobQueue>(const JobQueueOptions&, JobQueue::OnChange)>;

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_JOB_QUEUE_H_
