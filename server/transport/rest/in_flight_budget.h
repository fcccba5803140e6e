// InFlightBudget: request slots per key (an API key, or an unauthenticated client address) for
// the HTTP front end's backpressure: a connection whose key has no free slot is parked (neither
// read nor answered) until one of that key's requests ends, instead of being read and refused.
//
// Contract:
// - max_per_key <= 0 means no limit: every Acquire succeeds at once (slots are still counted).
// - Acquire(key, waiter) takes a slot and returns 0 when `key` holds fewer than max_per_key;
//   otherwise it queues `waiter` behind the key's other waiters (FIFO) and returns its ticket
//   (> 0). A queued waiter is called exactly once, with a slot already taken for it, from the
//   thread whose Release freed the slot, and never under the budget's lock; unless Cancel took it
//   out first.
// - Release(key) ends one slot of `key`. When the key has waiters the slot passes to the oldest
//   one (it stays taken) and that waiter is called; otherwise the slot is free.
// - Cancel(ticket) removes a waiter that was not yet called and returns true (the waiter is then
//   destroyed outside the lock, never called); false when it was already called or is unknown.
// - Thread-safe. A key with no slot taken and no waiter has no entry, so memory follows what is
//   in flight or parked. waited_total counts the Acquire calls that had to queue.
#ifndef HITCHHIKE_SERVER_TRANSPORT_REST_IN_FLIGHT_BUDGET_H_
#define HITCHHIKE_SERVER_TRANSPORT_REST_IN_FLIGHT_BUDGET_H_

#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <unordered_map>
#include <utility>

namespace hh::rest {

class InFlightBudget {
 public:
  using Waiter = std::function<void()>;

  explicit InFlightBudget(int max_per_key) : max_(max_per_key) {}

  uint64_t Acquire(const std::string& key, Waiter waiter);
  void Release(const std::string& key);
  bool Cancel(uint64_t ticket);

  int max_per_key() const { return max_; }
  int in_flight(const std::string& key) const;
  int waiting(const std::string& key) const;
  int waiting() const;  // All keys.
  int64_t waited_total() const;

 private:
  struct Entry {
    int taken = 0;
    std::deque<std::pair<uint64_t, Waiter>> waiters;
  };

  const int max_;
  mutable std::mutex mu_;
  std::unordered_map<std::string, Entry> keys_;           // Guarded by mu_.
  std::unordered_map<uint64_t, std::string> ticket_key_;  // Queued tickets; guarded by mu_.
  uint64_t next_ticket_ = 0;
  int waiting_ = 0;
  int64_t waited_total_ = 0;
};

}  // namespace hh::rest

#endif  // HITCHHIKE_SERVER_TRANSPORT_REST_IN_FLIGHT_BUDGET_H_
