// Fair sharing between keys (issue 13 §2): the per-key round-robin queue (fair_queue.h) and the
// worker pool built on it (worker_pool.h): another key's item is not stuck behind a flooding
// key's backlog, a key with nothing running goes first, a capped key cannot hold every worker,
// per-key and total queue bounds.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include "server/transport/rest/fair_queue.h"
#include "server/transport/rest/http_server.h"
#include "server/transport/rest/worker_pool.h"

namespace hh::rest {
namespace {

using Queue = FairQueue<std::string>;

std::vector<std::string> PopAll(Queue& q) {
  std::vector<std::string> out;
  std::string item;
  Queue::Ticket ticket;
  while (q.Pop(&item, &ticket)) {
    out.push_back(item);
    q.Done(ticket);
  }
  return out;
}

TEST(FairQueue, AnotherKeysItemIsNotBehindABacklog) {
  Queue q;
  for (int i = 0; i < 1000; ++i) q.Push("A", "a" + std::to_string(i));
  q.Push("B", "b0");
  EXPECT_EQ(q.size(), 1001u);
  EXPECT_EQ(q.lanes(), 2u);
  std::vector<std::string> order = PopAll(q);
  ASSERT_EQ(order.size(), 1001u);
  EXPECT_EQ(order[0], "a0");
  EXPECT_EQ(order[1], "b0");  // B's turn comes right after A's first item.
  for (int i = 1; i < 1000; ++i) EXPECT_EQ(order[i + 1], "a" + std::to_string(i));  // A in order.
  EXPECT_EQ(q.size(), 0u);
  EXPECT_EQ(q.lanes(), 0u);  // Lanes with nothing queued or running are dropped.
}

TEST(FairQueue, KeysTakeTurnsOneItemEach) {
  Queue q;
  for (int i = 0; i < 3; ++i) q.Push("A", "a" + std::to_string(i));
  for (int i = 0; i < 2; ++i) q.Push("B", "b" + std::to_string(i));
  q.Push("", "e0");  // The empty key is a key like any other.
  EXPECT_EQ(PopAll(q), (std::vector<std::string>{"a0", "b0", "e0", "a1", "b1", "a2"}));
}

// A key with nothing running is served before the keys in turn ahead of it that have work
// running (e.g. one light client among floods).
TEST(FairQueue, AKeyWithNothingRunningGoesFirst) {
  Queue q;
  for (int i = 0; i < 3; ++i) q.Push("A", "a" + std::to_string(i));
  for (int i = 0; i < 2; ++i) q.Push("B", "b" + std::to_string(i));
  std::string item;
  Queue::Ticket ta, tb, tc;
  ASSERT_TRUE(q.Pop(&item, &ta));
  EXPECT_EQ(item, "a0");
  ASSERT_TRUE(q.Pop(&item, &tb));
  EXPECT_EQ(item, "b0");
  q.Push("C", "c0");  // Last in turn order, behind A and B, which both have an item running.
  ASSERT_TRUE(q.Pop(&item, &tc));
  EXPECT_EQ(item, "c0");
  q.Done(tc);
  q.Done(tb);  // B has nothing running now, A still has a0.
  ASSERT_TRUE(q.Pop(&item, &tb));
  EXPECT_EQ(item, "b1");
  q.Done(tb);
  ASSERT_TRUE(q.Pop(&item, &tb));  // Only A is left: its own turn, although a0 still runs.
  EXPECT_EQ(item, "a1");
  q.Done(ta);
  q.Done(tb);
}

TEST(FairQueue, RunningCapSkipsAKeyUntilDoneAndKeepsItsTurn) {
  Queue q(/*max_running_per_key=*/2);
  for (int i = 0; i < 4; ++i) q.Push("A", "a" + std::to_string(i));
  std::string item;
  Queue::Ticket t1, t2, t3;
  ASSERT_TRUE(q.Pop(&item, &t1));
  EXPECT_EQ(item, "a0");
  ASSERT_TRUE(q.Pop(&item, &t2));
  EXPECT_EQ(item, "a1");
  EXPECT_EQ(q.running("A"), 2);
  EXPECT_FALSE(q.HasEligible());  // A is at its cap; nothing else is queued.
  EXPECT_FALSE(q.Pop(&item, &t3));
  q.Push("B", "b0");
  EXPECT_TRUE(q.HasEligible());
  ASSERT_TRUE(q.Pop(&item, &t3));
  EXPECT_EQ(item, "b0");  // Served although A's items were queued first.
  q.Push("B", "b1");
  EXPECT_TRUE(q.Done(t1));  // A is eligible again...
  ASSERT_TRUE(q.Pop(&item, &t1));
  EXPECT_EQ(item, "a2");  // ...and was waiting, so it goes before B's newer item.
  EXPECT_FALSE(q.Done(t3));
  EXPECT_EQ(q.queued("A"), 1u);
  EXPECT_EQ(q.queued("B"), 1u);
}

// With 1000 tasks of key A queued behind a busy worker, then one of key B: B's task is the
// second to run (one worker, so the order the tasks run in is the order they were taken in).
TEST(WorkerPool, AnotherKeysTaskRunsRightAfterTheCurrentOne) {
  WorkerPool pool(WorkerPoolOptions{.threads = 1, .max_queued = 0});
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::promise<void> started;
  std::vector<std::string> order;  // Only the one worker writes it.
  ASSERT_EQ(pool.TrySubmit("A",
                           [&] {
                             started.set_value();
                             released.wait();
                           }),
            WorkerPool::Submit::kQueued);
  started.get_future().wait();
  for (int i = 0; i < 1000; ++i) {
    ASSERT_EQ(pool.TrySubmit("A", [&order, i] { order.push_back("a" + std::to_string(i)); }),
              WorkerPool::Submit::kQueued);
  }
  ASSERT_EQ(pool.TrySubmit("B", [&order] { order.push_back("b"); }), WorkerPool::Submit::kQueued);
  EXPECT_EQ(pool.queued(), 1001u);
  EXPECT_EQ(pool.queued("B"), 1u);
  release.set_value();
  pool.Stop();
  ASSERT_EQ(order.size(), 1001u);
  EXPECT_EQ(order[0], "a0");
  EXPECT_EQ(order[1], "b");  // A FIFO would run it last.
}

// A key at its worker cap leaves the other workers to the other keys: B's task runs while every
// one of A's running tasks is still blocked.
TEST(WorkerPool, CappedKeyCannotHoldEveryWorker) {
  constexpr int kWorkers = 4;
  WorkerPool pool(WorkerPoolOptions{
      .threads = kWorkers, .max_queued = 0, .max_queued_per_key = 0, .max_running_per_key = 3});
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::atomic<int> a_running{0};
  for (int i = 0; i < 10; ++i) {
    ASSERT_EQ(pool.TrySubmit("A",
                             [&] {
                               ++a_running;
                               released.wait();
                             }),
              WorkerPool::Submit::kQueued);
  }
  std::promise<int> b_saw;
  ASSERT_EQ(pool.TrySubmit("B", [&] { b_saw.set_value(a_running.load()); }),
            WorkerPool::Submit::kQueued);
  std::future<int> b = b_saw.get_future();
  // No timing assumption: B either runs (on the 4th worker) or the test times out below.
  ASSERT_EQ(b.wait_for(std::chrono::seconds(30)), std::future_status::ready)
      << "B never ran while A held its workers";
  EXPECT_LE(b.get(), 3);
  // B may run before A's third task has left the queue: wait for three A tasks to run, then A's
  // other tasks must still wait (never more than 3 of them run at once).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (a_running.load() < 3 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::yield();
  }
  ASSERT_EQ(a_running.load(), 3);
  EXPECT_EQ(pool.queued("A"), 7u);
  release.set_value();
  pool.Stop();
  EXPECT_EQ(a_running.load(), 10);  // Stop ran every queued task.
}

TEST(WorkerPool, PerKeyAndTotalQueueBounds) {
  WorkerPool pool(WorkerPoolOptions{
      .threads = 1, .max_queued = 6, .max_queued_per_key = 2, .max_running_per_key = 0});
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::promise<void> started;
  std::atomic<int> ran{0};
  ASSERT_EQ(pool.TrySubmit("A",
                           [&] {
                             started.set_value();
                             released.wait();
                             ++ran;
                           }),
            WorkerPool::Submit::kQueued);
  started.get_future().wait();  // The only worker is busy; nothing queued.
  for (const char* key : {"A", "B", "C"}) {
    EXPECT_EQ(pool.TrySubmit(key, [&] { ++ran; }), WorkerPool::Submit::kQueued) << key;
    EXPECT_EQ(pool.TrySubmit(key, [&] { ++ran; }), WorkerPool::Submit::kQueued) << key;
    EXPECT_EQ(pool.TrySubmit(key, [&] { ran += 100; }), WorkerPool::Submit::kKeyFull) << key;
  }
  EXPECT_EQ(pool.queued(), 6u);
  EXPECT_EQ(pool.TrySubmit("D", [&] { ran += 100; }), WorkerPool::Submit::kPoolFull);
  release.set_value();
  pool.Stop();
  EXPECT_EQ(ran.load(), 7);
  EXPECT_EQ(pool.TrySubmit("D", [&] { ++ran; }), WorkerPool::Submit::kStopping);
}

TEST(WorkerPool, OneKeyNeverFillsTheWholeQueue) {
  WorkerPool pool(WorkerPoolOptions{.threads = 1, .max_queued = 8});  // No per-key bound given.
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::promise<void> started;
  ASSERT_EQ(pool.TrySubmit("A",
                           [&] {
                             started.set_value();
                             released.wait();
                           }),
            WorkerPool::Submit::kQueued);
  started.get_future().wait();
  int queued = 0;
  while (pool.TrySubmit("A", [] {}) == WorkerPool::Submit::kQueued) ++queued;
  EXPECT_EQ(queued, 4);  // Half of max_queued.
  EXPECT_EQ(pool.TrySubmit("A", [] {}), WorkerPool::Submit::kKeyFull);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(pool.TrySubmit("B", [] {}), WorkerPool::Submit::kQueued);
  EXPECT_EQ(pool.TrySubmit("C", [] {}), WorkerPool::Submit::kPoolFull);  // Two keys fill it.
  release.set_value();
  pool.Stop();
}

TEST(WorkersPerKey, DefaultLeavesAWorkerToOtherKeys) {
  EXPECT_EQ(WorkersPerKey(-1, 1), 1);
  EXPECT_EQ(WorkersPerKey(-1, 2), 1);
  EXPECT_EQ(WorkersPerKey(-1, 8), 6);
  EXPECT_EQ(WorkersPerKey(-1, 16), 12);
  EXPECT_EQ(WorkersPerKey(0, 16), 0);  // No cap.
  EXPECT_EQ(WorkersPerKey(5, 16), 5);
}

}  // namespace
}  // namespace hh::rest
