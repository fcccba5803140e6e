#include "server/serving/auth/rate_limit.h"

#include <algorithm>
#include <cmath>

namespace hh::auth {
namespace {

// Slack for floating-point refill arithmetic: waiting exactly retry_after_s always suffices.
constexpr double kEps = 1e-9;

RateLimit Normalise(RateLimit l) {
  if (!(l.rate_per_s > 0) || std::isinf(l.rate_per_s)) return RateLimit{0, 1};  // unlimited
  if (!(l.burst >= 1)) l.burst = 1;
  return l;
}

}  // namespace

const char* RateClassName(RateClass c) {
  switch (c) {
    case RateClass::kQuery:
      return "query";
    case RateClass::kVesselPoll:
      return "vessel_poll";
    case RateClass::kAdmin:
      return "admin";
  }
  return "unknown";
}

const RateLimit& RateLimiterConfig::For(RateClass c) const {
  switch (c) {
    case RateClass::kVesselPoll:
      return vessel_poll;
    case RateClass::kAdmin:
      return admin;
    case RateClass::kQuery:
      break;
  }
  return query;
}

int64_t RetryAfterHeaderSeconds(double retry_after_s) {
  if (!(retry_after_s > 0)) return 0;
  const double s = std::ceil(retry_after_s - 1e-9);
  if (s > 1e9) return 1000000000;
  return std::max<int64_t>(1, static_cast<int64_t>(s));
}

RateLimiter::RateLimiter(const RateLimiterConfig& config)
    : max_in_flight_(std::max(0, config.max_in_flight)),
      in_flight_retry_after_s_(config.in_flight_retry_after_s > 0 ? config.in_flight_retry_after_s
                                                                  : 1) {
  for (int i = 0; i < kNumRateClasses; ++i) {
    limits_[i] = Normalise(config.For(static_cast<RateClass>(i)));
  }
}

bool RateLimiter::IsFull(const Entry& e, double now_s) const {
  for (int i = 0; i < kNumRateClasses; ++i) {
    const RateLimit& l = limits_[i];
    if (l.rate_per_s <= 0) continue;
    const Bucket& b = e.buckets[i];
    const double tokens = b.tokens + std::max(0.0, now_s - b.last_s) * l.rate_per_s;
    if (tokens < l.burst - kEps) return false;
  }
  return true;
}

void RateLimiter::SweepLocked(Shard& shard, double now_s) {
  std::erase_if(shard.map, [&](const auto& kv) { return IsFull(kv.second, now_s); });
  shard.next_sweep_size = std::max(kMinSweepEntries, 2 * shard.map.size());
  shard.last_sweep_s = now_s;
}

Decision RateLimiter::Acquire(std::string_view key_id, RateClass c, double now_s) {
  const int ci = static_cast<int>(c);
  if (ci < 0 || ci >= kNumRateClasses) return Decision{true, 0};
  const RateLimit& limit = limits_[ci];
  if (limit.rate_per_s <= 0) return Decision{true, 0};

  Shard& shard = ShardOf(key_id);
  std::lock_guard<std::mutex> lock(shard.mu);
  if (!shard.swept_once) {
    shard.swept_once = true;
    shard.last_sweep_s = now_s;
  }
  if (shard.map.size() >= shard.next_sweep_size || now_s - shard.last_sweep_s >= kSweepInterval_s) {
    SweepLocked(shard, now_s);
  }
  auto it = shard.map.find(key_id);
  if (it == shard.map.end()) {
    Entry fresh;
    for (int i = 0; i < kNumRateClasses; ++i) fresh.buckets[i] = Bucket{limits_[i].burst, now_s};
    it = shard.map.emplace(std::string(key_id), fresh).first;
  }
  Bucket& b = it->second.buckets[ci];
  if (now_s > b.last_s) {
    b.tokens = std::min(limit.burst, b.tokens + (now_s - b.last_s) * limit.rate_per_s);
    b.last_s = now_s;
  }
  if (b.tokens >= 1 - kEps) {
    b.tokens -= 1;
    return Decision{true, 0};
  }
  return Decision{false, (1 - b.tokens) / limit.rate_per_s};
}

RateLimiter::Shard& RateLimiter::ShardOf(std::string_view key_id) {
  const size_t h = Hash()(key_id);
  return shards_[(h >> 7) % kNumShards];  // not the low bits the map's buckets use
}

bool RateLimiter::TryEnter(std::string_view key_id) {
  if (max_in_flight_ <= 0) return true;
  Shard& shard = ShardOf(key_id);
  std::lock_guard<std::mutex> lock(shard.mu);
  auto it = shard.in_flight.find(key_id);
  if (it == shard.in_flight.end()) {
    shard.in_flight.emplace(std::string(key_id), 1);
    return true;
  }
  if (it->second >= max_in_flight_) return false;
  ++it->second;
  return true;
}

void RateLimiter::Leave(std::string_view key_id) {
  if (max_in_flight_ <= 0) return;
  Shard& shard = ShardOf(key_id);
  std::lock_guard<std::mutex> lock(shard.mu);
  auto it = shard.in_flight.find(key_id);
  if (it == shard.in_flight.end()) return;
  if (--it->second <= 0) shard.in_flight.erase(it);
}

int RateLimiter::InFlight(std::string_view key_id) const {
  const size_t h = Hash()(key_id);
  const Shard& shard = shards_[(h >> 7) % kNumShards];
  std::lock_guard<std::mutex> lock(shard.mu);
  auto it = shard.in_flight.find(key_id);
  return it == shard.in_flight.end() ? 0 : it->second;
}

size_t RateLimiter::size() const {
  size_t n = 0;
  for (const Shard& s : shards_) {
    std::lock_guard<std::mutex> lock(s.mu);
    n += s.map.size();
  }
  return n;
}

}  // namespace hh::auth
