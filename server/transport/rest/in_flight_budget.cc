#include "server/transport/rest/in_flight_budget.h"

namespace hh::rest {

uint64_t InFlightBudget::Acquire(const std::string& key, Waiter waiter) {
  std::lock_guard<std::mutex> lock(mu_);
  Entry& e = keys_[key];
  if (max_ <= 0 || e.taken < max_) {
    ++e.taken;
    return 0;
  }
  const uint64_t ticket = ++next_ticket_;
  e.waiters.emplace_back(ticket, std::move(waiter));
  ticket_key_.emplace(ticket, key);
  ++waiting_;
  ++waited_total_;
  return ticket;
}

void InFlightBudget::Release(const std::string& key) {
  Waiter next;
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = keys_.find(key);
    if (it == keys_.end() || it->second.taken <= 0) return;
    Entry& e = it->second;
    if (e.waiters.empty()) {
      if (--e.taken == 0) keys_.erase(it);
      return;
    }
    // The slot passes to the oldest waiter: `taken` does not change.
    next = std::move(e.waiters.front().second);
    ticket_key_.erase(e.waiters.front().first);
    e.waiters.pop_front();
    --waiting_;
  }
  next();
}

bool InFlightBudget::Cancel(uint64_t ticket) {
  Waiter dropped;  // Destroyed after the lock is released.
  std::lock_guard<std::mutex> lock(mu_);
  auto t = ticket_key_.find(ticket);
  if (t == ticket_key_.end()) return false;
  auto it = keys_.find(t->second);
  ticket_key_.erase(t);
  if (it == keys_.end()) return false;
  auto& waiters = it->second.waiters;
  for (auto w = waiters.begin(); w != waiters.end(); ++w) {
    if (w->first != ticket) continue;
    dropped = std::move(w->second);
    waiters.erase(w);
    --waiting_;
    return true;
  }
  return false;
}

int InFlightBudget::in_flight(const std::string& key) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = keys_.find(key);
  return it == keys_.end() ? 0 : it->second.taken;
}

int InFlightBudget::waiting(const std::string& key) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = keys_.find(key);
  return it == keys_.end() ? 0 : static_cast<int>(it->second.waiters.size());
}

int InFlightBudget::waiting() const {
  std::lock_guard<std::mutex> lock(mu_);
  return waiting_;
}

int64_t InFlightBudget::waited_total() const {
  std::lock_guard<std::mutex> lock(mu_);
  return waited_total_;
}

}  // namespace hh::rest
