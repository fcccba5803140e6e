// RiskCache: stranding-risk answers kept by what names them, so that polls with the same inputs
// (a vessel's last fix, the same value function and forecast, policy, horizon, members) do not
// run the ensemble again. The key holds every input, so a new fix or a new forecast is a new key:
// the old answer is never served for it, and ages out of the LRU.
//
// Contract: thread-safe; Get and Put are O(1); at most `capacity` entries (the least recently
// used goes first). Answers are stored without provenance (the caller adds its own, with the
// age at the time of the answer). capacity 0 keeps nothing.
#ifndef HITCHHIKE_SERVER_SERVING_RISK_CACHE_H_
#define HITCHHIKE_SERVER_SERVING_RISK_CACHE_H_

#include <cstddef>
#include <list>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>

#include "hitchhike/v1/planning.pb.h"

namespace hh::serving {

class RiskCache {
 public:
  explicit RiskCache(size_t capacity) : capacity_(capacity) {}

  std::optional<hitchhike::v1::StrandingRisk> Get(const std::string& key) {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = index_.find(key);
    if (it == index_.end()) return std::nullopt;
    order_.splice(order_.begin(), order_, it->second);
    return it->second->second;
  }

  void Put(const std::string& key, const hitchhike::v1::StrandingRisk& risk) {
    if (capacity_ == 0) return;
    std::lock_guard<std::mutex> lock(mu_);
    auto it = index_.find(key);
    if (it != index_.end()) {
      it->second->second = risk;
      order_.splice(order_.begin(), order_, it->second);
      return;
    }
    order_.emplace_front(key, risk);
    index_[key] = order_.begin();
    if (order_.size() > capacity_) {
      index_.erase(order_.back().first);
      order_.pop_back();
    }
  }

  size_t size() {
    std::lock_guard<std::mutex> lock(mu_);
    return order_.size();
  }

 private:
  using Entry = std::pair<std::string, hitchhike::v1::StrandingRisk>;
  const size_t capacity_;
  std::mutex mu_;
  std::list<Entry> order_;  // most recently used first
  std::unordered_map<std::string, std::list<Entry>::iterator> index_;
};

}  // namespace hh::serving

#endif  // HITCHHIKE_SERVER_SERVING_RISK_CACHE_H_
