// FairQueue: items queued per key (an API key, a tenant) and taken round-robin over the keys, so
// that one key's backlog never sits ahead of another key's next item.
//
// Contract:
// - Push appends an item to its key's lane. Pop takes the front item of the first eligible lane
//   in turn order whose key has nothing running, or when every eligible key has something
//   running, of the first eligible lane in turn order; that lane moves to the back of the turn
//   order. So a key with no work in flight goes first: with lanes A (1000 items, one running)
//   and B (1 item, pushed last), the next Pop returns B's item. Within a lane items keep their
//   order.
// - A lane is eligible when it has items and fewer than max_running_per_key of its items are
//   running (0 = no cap). An item counts as running from its Pop until the matching Done(ticket),
//   so with a cap below the number of consumers one key can never occupy them all. A key keeps
//   its turn position while it is capped: when Done makes it eligible again it is served before
//   lanes that were not waiting.
// - Keys are compared as exact strings ("" is a key like any other). A lane is dropped when it
//   has neither queued nor running items, so memory follows what is queued or running.
// - Not thread-safe: the owner (WorkerPool) holds its mutex around every call.
#ifndef HITCHHIKE_SERVER_TRANSPORT_REST_FAIR_QUEUE_H_
#define HITCHHIKE_SERVER_TRANSPORT_REST_FAIR_QUEUE_H_

#include <cstddef>
#include <deque>
#include <list>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>

namespace hh::rest {

template <class T>
class FairQueue {
  struct Lane;

 public:
  // Identifies the lane of a popped item; pass it to Done once the item has run.
  using Ticket = Lane*;

  explicit FairQueue(int max_running_per_key = 0) : cap_(max_running_per_key) {}

  void Push(std::string_view key, T item) {
    auto it = lanes_.find(key);
    if (it == lanes_.end()) it = lanes_.emplace(std::string(key), Lane{}).first;
    Lane& lane = it->second;
    lane.key = &it->first;
    lane.items.push_back(std::move(item));
    ++size_;
    if (!lane.in_turn) {
      lane.in_turn = true;
      lane.turn = turns_.insert(turns_.end(), &lane);
    }
  }

  // The next item in turn, or false when no lane is eligible (empty, or every key capped).
  bool Pop(T* item, Ticket* ticket) {
    auto pick = turns_.end();
    for (auto it = turns_.begin(); it != turns_.end(); ++it) {
      const Lane* lane = *it;
      if (cap_ > 0 && lane->running >= cap_) continue;
      if (pick == turns_.end()) pick = it;
      if (lane->running == 0) {
        pick = it;
        break;
      }
    }
    if (pick == turns_.end()) return false;
    Lane* lane = *pick;
    *item = std::move(lane->items.front());
    lane->items.pop_front();
    --size_;
    ++lane->running;
    turns_.erase(pick);
    if (lane->items.empty()) {
      lane->in_turn = false;
    } else {
      lane->turn = turns_.insert(turns_.end(), lane);
    }
    *ticket = lane;
    return true;
  }

  // The item popped with `ticket` has run; returns true when that made its lane eligible again.
  bool Done(Ticket ticket) {
    Lane* lane = ticket;
    const bool was_capped = cap_ > 0 && lane->running >= cap_;
    --lane->running;
    if (lane->running == 0 && lane->items.empty()) {
      auto it = lanes_.find(*lane->key);
      lanes_.erase(it);
      return false;
    }
    return was_capped && !lane->items.empty();
  }

  bool HasEligible() const {
    for (const Lane* lane : turns_) {
      if (cap_ <= 0 || lane->running < cap_) return true;
    }
    return false;
  }
  size_t size() const { return size_; }
  size_t lanes() const { return lanes_.size(); }
  size_t queued(std::string_view key) const {
    auto it = lanes_.find(key);
    return it == lanes_.end() ? 0 : it->second.items.size();
  }
  int running(std::string_view key) const {
    auto it = lanes_.find(key);
    return it == lanes_.end() ? 0 : it->second.running;
  }

 private:
  struct Lane {
    const std::string* key = nullptr;  // The map's own key (stable: map nodes never move).
    std::deque<T> items;
    int running = 0;
    bool in_turn = false;
    typename std::list<Lane*>::iterator turn;  // Valid while in_turn.
  };
  struct Hash {
    using is_transparent = void;
    size_t operator()(std::string_view s) const { return std::hash<std::string_view>()(s); }
  };

  const int cap_;
  std::unordered_map<std::string, Lane, Hash, std::equal_to<>> lanes_;
  std::list<Lane*> turns_;  // Lanes with items, in turn order (capped ones keep their place).
  size_t size_ = 0;
};

}  // namespace hh::rest

#endif  // HITCHHIKE_SERVER_TRANSPORT_REST_FAIR_QUEUE_H_
