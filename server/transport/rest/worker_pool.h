// WorkerPool: a fixed set of threads running submitted tasks in order, with a bounded queue, for
// the HTTP front end's handlers (which may block) so that they never run on the event loop.
//
// Contract:
// - TrySubmit queues the task and returns true, or returns false (the task is dropped, never
//   run) when max_queued tasks already wait or the pool is stopping. max_queued 0 = no bound.
// - Tasks run on one of `threads` threads; a task must not throw (an exception is swallowed).
// - Stop (idempotent; also run by the destructor) refuses new tasks, runs every queued one, and
//   joins the threads. It must not be called from a task.
#ifndef HITCHHIKE_SERVER_TRANSPORT_REST_WORKER_POOL_H_
#define HITCHHIKE_SERVER_TRANSPORT_REST_WORKER_POOL_H_

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace hh::rest {

class WorkerPool {
 public:
  WorkerPool(int threads, size_t max_queued);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  bool TrySubmit(std::function<void()> task);
  void Stop();
  size_t queued() const;

 private:
  void Run();

  const size_t max_queued_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> queue_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace hh::rest

#endif  // HITCHHIKE_SERVER_TRANSPORT_REST_WORKER_POOL_H_
