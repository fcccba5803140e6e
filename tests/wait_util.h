// Waiting in tests without hanging: every wait for another thread or process has a deadline, and
// a wait that times out fails the test with a message (instead of blocking ctest until its
// global timeout). Use from the test thread or from threads the test started (gtest's
// ADD_FAILURE is thread-safe); callers usually ASSERT_TRUE the result.
#ifndef HITCHHIKE_TESTS_WAIT_UTIL_H_
#define HITCHHIKE_TESTS_WAIT_UTIL_H_

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace hh::test {

// Long enough for a loaded CI machine or a sanitizer build, short enough to fail a hung test.
inline constexpr std::chrono::seconds kWaitTimeout{30};

// Polls pred() every `poll` until it is true (returns true) or `timeout` has passed (adds a
// failure naming `what` and returns false). pred() is evaluated once more at the deadline.
template <typename Pred>
bool WaitUntil(Pred pred, const std::string& what,
               std::chrono::steady_clock::duration timeout = kWaitTimeout,
               std::chrono::steady_clock::duration poll = std::chrono::milliseconds(1)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() >= deadline) {
      if (pred()) return true;
      ADD_FAILURE() << "timed out after " << std::chrono::duration<double>(timeout).count()
                    << " s waiting for " << what;
      return false;
    }
    std::this_thread::sleep_for(poll);
  }
  return true;
}

// cv.wait(lock, pred) with a deadline: true once pred() holds, false (and a failure naming
// `what`) after `timeout`. `lock` must hold the mutex pred() reads under.
template <typename Pred>
bool WaitFor(std::condition_variable& cv, std::unique_lock<std::mutex>& lock, Pred pred,
             const std::string& what, std::chrono::steady_clock::duration timeout = kWaitTimeout) {
  if (cv.wait_for(lock, timeout, pred)) return true;
  ADD_FAILURE() << "timed out after " << std::chrono::duration<double>(timeout).count()
                << " s waiting for " << what;
  return false;
}

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_WAIT_UTIL_H_
