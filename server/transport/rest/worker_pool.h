// WorkerPool: a fixed set of threads running submitted tasks, queued per key and served
// round-robin over the keys (fair_queue.h), with bounded queues, for the handlers of both
// transports (which may block) so that they never run on an event loop or a gRPC poller thread.
//
// Contract:
// - TrySubmit(key, task) queues the task under `key` (the caller's Authorization value; "" is a
//   key like any other) and returns kQueued, or drops it (never run) and says why: kKeyFull when
//   max_queued_per_key tasks of that key already wait, kPoolFull when max_queued tasks wait in
//   all, kStopping after Stop. A 0 bound means none. One key's queue is also bounded by half of
//   max_queued (when max_queued >= 2), so a single flooding key can never fill the pool's queue
//   and make another key's task kPoolFull.
// - Fairness: a worker takes the next task of the next key in turn, a key with no task running
//   first (fair_queue.h), so a key's backlog never delays another key's task by more than one
//   task per waiting key, and a light key's task never waits behind a busy key's; and at most
//   max_running_per_key tasks of one key run at once (0 = no cap), so with a cap below `threads`
//   one key can never hold every worker: another key's task starts as soon as it is queued
//   whenever fewer than `threads` tasks run.
// - Tasks run on one of `threads` threads; a task must not throw (an exception is swallowed).
// - Stop (idempotent; also run by the destructor) refuses new tasks, runs every queued one, and
//   joins the threads. It must not be called from a task.
#ifndef HITCHHIKE_SERVER_TRANSPORT_REST_WORKER_POOL_H_
#define HITCHHIKE_SERVER_TRANSPORT_REST_WORKER_POOL_H_

#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <string_view>
#include <thread>
#include <vector>

#include "server/transport/rest/fair_queue.h"

namespace hh::rest {

struct WorkerPoolOptions {
  int threads = 8;
  size_t max_queued = 1024;       // All keys together; 0 = no bound.
  size_t max_queued_per_key = 0;  // 0 = no bound.
  int max_running_per_key = 0;    // 0 = no cap.
};

class WorkerPool {
 public:
  enum class Submit { kQueued, kKeyFull, kPoolFull, kStopping };

  explicit WorkerPool(WorkerPoolOptions options);
  WorkerPool(int threads, size_t max_queued)
      : WorkerPool(WorkerPoolOptions{.threads = threads, .max_queued = max_queued}) {}
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  Submit TrySubmit(std::string_view key, std::function<void()> task) {
    return Add(key, /*keyed=*/true, std::move(task));
  }
  // Without a key: one shared lane, bounded by max_queued only (a plain FIFO pool).
  bool TrySubmit(std::function<void()> task) {
    return Add("", /*keyed=*/false, std::move(task)) == Submit::kQueued;
  }
  void Stop();
  size_t queued() const;
  size_t queued(std::string_view key) const;

 private:
  Submit Add(std::string_view key, bool keyed, std::function<void()> task);
  void Run();

  const WorkerPoolOptions options_;
  const size_t key_bound_;  // Effective max_queued_per_key.
  mutable std::mutex mu_;
  std::condition_variable cv_;
  FairQueue<std::function<void()>> queue_;  // Guarded by mu_.
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace hh::rest

#endif  // HITCHHIKE_SERVER_TRANSPORT_REST_WORKER_POOL_H_
