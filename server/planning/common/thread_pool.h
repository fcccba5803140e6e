// ThreadPool: a fixed set of worker threads that run ParallelFor over index ranges.
//
// Contract: ParallelFor(n, fn) calls fn(begin, end) on disjoint chunks covering [0, n) and
// returns when all are done. Chunking depends only on n and the thread count, and fn must only
// write its own chunk's outputs, so results are independent of scheduling. With 1 thread
// everything runs on the caller. Not reentrant: one ParallelFor at a time per pool.
#ifndef HITCHHIKE_SERVER_PLANNING_COMMON_THREAD_POOL_H_
#define HITCHHIKE_SERVER_PLANNING_COMMON_THREAD_POOL_H_

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace hh {

class ThreadPool {
 public:
  explicit ThreadPool(int num_threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int num_threads() const { return num_threads_; }
  void ParallelFor(int n, const std::function<void(int begin, int end)>& fn);

 private:
  void WorkerLoop(int worker);

  int num_threads_;
  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable start_cv_, done_cv_;
  const std::function<void(int, int)>* job_ = nullptr;
  int job_n_ = 0;
  long generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
};

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_COMMON_THREAD_POOL_H_
