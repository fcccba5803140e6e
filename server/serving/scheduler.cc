#include "server/serving/scheduler.h"

#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <random>

#include "absl/strings/str_format.h"
#include "absl/time/clock.h"

namespace hh::serving {
namespace {

double NowS() { return absl::ToDoubleSeconds(absl::Now() - absl::UnixEpoch()); }

}  // namespace

Scheduler::Scheduler(JobQueueOptions options, OnChange on_change)
    : options_(options), on_change_(std::move(on_change)) {
  for (int i = 0; i < std::max(1, options_.workers); ++i) {
    threads_.emplace_back([this] { Worker(); });
  }
}

Scheduler::~Scheduler() { Shutdown(); }

void Scheduler::Shutdown() {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (stop_ && threads_.empty()) return;
    stop_ = true;
    for (auto& [id, job] : by_id_) job->cancel.store(true);
  }
  cv_.notify_all();
  for (std::thread& t : threads_) t.join();
  threads_.clear();
}

absl::StatusOr<std::string> Scheduler::Submit(const std::string& key, JobFn fn,
                                              const std::string& id) {
  std::shared_ptr<Job> job;
  JobInfo queued;
  {
    std::lock_guard<std::mutex> l(mu_);
    if (stop_) return absl::UnavailableError("the scheduler is shutting down");
    if (auto it = active_by_key_.find(key); it != active_by_key_.end()) return it->second;
    if (static_cast<int>(queue_.size()) >= options_.max_queue) {
      return absl::ResourceExhaustedError(
          absl::StrFormat("the job queue is full (%d jobs)", options_.max_queue));
    }
    job = std::make_shared<Job>();
    static thread_local std::mt19937_64 rng{std::random_device{}()};
    job->info.id =
        id.empty() ? absl::StrFormat("operations/%d-%08x", next_++, static_cast<uint32_t>(rng()))
                   : id;
    job->info.key = key;
    job->info.create_unix_s = NowS();
    job->fn = std::move(fn);
    by_id_[job->info.id] = job;
    active_by_key_[key] = job->info.id;
    queue_.push_back(job);
    queued = job->info;
  }
  // Observers hear of the queued job (a copy taken under the lock) before a worker may start it:
  // workers wait until the job is announced, so kQueued is never reported after kRunning.
  Notify(queued);
  {
    std::lock_guard<std::mutex> l(mu_);
    job->announced = true;
  }
  cv_.notify_all();
  return queued.id;
}

absl::Status Scheduler::Cancel(const std::string& id) {
  JobInfo changed;
  {
    std::lock_guard<std::mutex> l(mu_);
    auto it = by_id_.find(id);
    if (it == by_id_.end()) return absl::NotFoundError("operation " + id + " not found");
    Job& job = *it->second;
    job.cancel.store(true);
    if (job.info.state != JobState::kQueued) return absl::OkStatus();
    for (auto q = queue_.begin(); q != queue_.end(); ++q) {
      if (q->get() == &job) {
        queue_.erase(q);
        break;
      }
    }
    job.info.state = JobState::kCancelled;
    job.info.end_unix_s = NowS();
    active_by_key_.erase(job.info.key);
    finished_.push_back(id);
    changed = job.info;
  }
  Notify(changed);
  idle_cv_.notify_all();
  return absl::OkStatus();
}

absl::StatusOr<JobInfo> Scheduler::Get(const std::string& id) const {
  std::lock_guard<std::mutex> l(mu_);
  auto it = by_id_.find(id);
  if (it == by_id_.end()) return absl::NotFoundError("operation " + id + " not found");
  return it->second->info;
}

int Scheduler::queue_depth() const {
  std::lock_guard<std::mutex> l(mu_);
  return static_cast<int>(queue_.size());
}

int Scheduler::running() const {
  std::lock_guard<std::mutex> l(mu_);
  return running_;
}

void Scheduler::WaitIdle() {
  std::unique_lock<std::mutex> l(mu_);
  idle_cv_.wait(l, [&] { return queue_.empty() && running_ == 0; });
}

void Scheduler::Notify(const JobInfo& info) {
  if (on_change_) on_change_(info);
}

void Scheduler::Worker() {
  // Per-thread nice value (Linux: setpriority on the thread id).
  setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), options_.nice);
  if (options_.idle_class) {
    // pid 0 = the calling thread. Failure (e.g. a kernel without it) leaves the nice value.
    sched_param param{};
    param.sched_priority = 0;
    sched_setscheduler(0, SCHED_IDLE, &param);
  }
  for (;;) {
    std::shared_ptr<Job> job;
    JobInfo started;
    {
      std::unique_lock<std::mutex> l(mu_);
      cv_.wait(l, [&] { return stop_ || (!queue_.empty() && queue_.front()->announced); });
      if (stop_) return;
      job = queue_.front();
      queue_.pop_front();
      job->info.state = JobState::kRunning;
      job->info.start_unix_s = NowS();
      ++running_;
      started = job->info;
    }
    Notify(started);
    JobContext ctx;
    ctx.cancel = &job->cancel;
    ctx.progress = [this, job](double f) {
      std::lock_guard<std::mutex> l(mu_);
      job->info.progress = std::clamp(f, 0.0, 1.0);
    };
    absl::Status s = job->fn(ctx);
    JobInfo done;
    {
      std::lock_guard<std::mutex> l(mu_);
      job->info.end_unix_s = NowS();
      if (s.ok()) {
        job->info.state = JobState::kSucceeded;
        job->info.progress = 1;
      } else if (s.code() == absl::StatusCode::kCancelled) {
        job->info.state = JobState::kCancelled;
      } else {
        job->info.state = JobState::kFailed;
      }
      job->info.error = s.ok() ? "" : std::string(s.message());
      active_by_key_.erase(job->info.key);
      finished_.push_back(job->info.id);
      while (static_cast<int>(finished_.size()) > options_.keep_finished) {
        by_id_.erase(finished_.front());
        finished_.pop_front();
      }
      job->fn = nullptr;
      done = job->info;
    }
    // Observers see the final state before WaitIdle() returns.
    Notify(done);
    {
      std::lock_guard<std::mutex> l(mu_);
      --running_;
    }
    idle_cv_.notify_all();
  }
}

std::unique_ptr<JobQueue> MakeJobQueue(const JobQueueFactory& factory, JobQueueOptions options,
                                       JobQueue::OnChange on_change) {
  if (factory) return factory(options, std::move(on_change));
  return std::make_unique<Scheduler>(options, std::move(on_change));
}

}  // namespace hh::serving
