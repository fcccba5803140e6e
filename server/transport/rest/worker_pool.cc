#include "server/transport/rest/worker_pool.h"

#include <utility>

namespace hh::rest {

namespace {

// The bound of one key's queue: max_queued_per_key, and never more than half of the pool's queue.
size_t KeyBound(const WorkerPoolOptions& o) {
  size_t bound = o.max_queued_per_key;
  if (o.max_queued >= 2 && (bound == 0 || bound > o.max_queued / 2)) bound = o.max_queued / 2;
  return bound;
}

}  // namespace

WorkerPool::WorkerPool(WorkerPoolOptions options)
    : options_(options), key_bound_(KeyBound(options)), queue_(options.max_running_per_key) {
  const int threads = options_.threads < 1 ? 1 : options_.threads;
  threads_.reserve(threads);
  for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { Run(); });
}

WorkerPool::~WorkerPool() { Stop(); }

WorkerPool::Submit WorkerPool::Add(std::string_view key, bool keyed, std::function<void()> task) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopping_) return Submit::kStopping;
    if (keyed && key_bound_ > 0 && queue_.queued(key) >= key_bound_) {
      return Submit::kKeyFull;
    }
    if (options_.max_queued > 0 && queue_.size() >= options_.max_queued) return Submit::kPoolFull;
    queue_.Push(key, std::move(task));
  }
  cv_.notify_one();
  return Submit::kQueued;
}

size_t WorkerPool::queued() const {
  std::lock_guard<std::mutex> lock(mu_);
  return queue_.size();
}

size_t WorkerPool::queued(std::string_view key) const {
  std::lock_guard<std::mutex> lock(mu_);
  return queue_.queued(key);
}

void WorkerPool::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
  threads_.clear();
}

void WorkerPool::Run() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    // Capped keys' tasks wait for one of their running tasks to finish (a worker that then
    // loops back here), so waiting for "eligible" cannot strand a task.
    cv_.wait(lock, [this] { return queue_.HasEligible() || (stopping_ && queue_.size() == 0); });
    std::function<void()> task;
    FairQueue<std::function<void()>>::Ticket ticket;
    if (!queue_.Pop(&task, &ticket)) return;  // Stopping and drained.
    lock.unlock();
    try {
      task();
    } catch (...) {
    }
    task = nullptr;  // Destroy captures outside the lock.
    lock.lock();
    if (queue_.Done(ticket) || (stopping_ && queue_.size() == 0)) cv_.notify_all();
  }
}

}  // namespace hh::rest
