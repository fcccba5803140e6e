// RateLimiter: token buckets per (API key id, request class), and a concurrency budget per key.
//
// Contract:
// - Each class (kQuery: dashboards and scripts, kVesselPoll: vessel polls, kAdmin) has its own
//   RateLimit {rate_per_s, burst}; a bucket holds at most `burst` tokens (>= 1; smaller values
//   are raised to 1), starts full, gains rate_per_s tokens per second and each allowed request
//   takes one. So a burst of B requests at one instant is allowed exactly B times, the next is
//   denied with retry_after_s = (1 - tokens) / rate_per_s (1 / rate_per_s right after the burst),
//   the time until one token is available. rate_per_s <= 0 (or NaN) means unlimited: always
//   allowed, nothing stored.
// - Buckets of different keys, and of different classes of one key, are independent.
// - Time is the caller's `now_s` (any monotonic seconds, e.g. steady_clock). Time going
//   backwards never adds tokens (the bucket keeps its latest time).
// - Memory is bounded: a key whose buckets have all refilled (idle for burst / rate_per_s
//   seconds) behaves exactly like a fresh one and is dropped lazily. Each of the 16 shards
//   sweeps such entries when it has grown to twice its size after the previous sweep (at least
//   kMinSweepEntries) or when kSweepInterval_s has passed, so the cost is amortised O(1) per
//   call and the map holds at most about 2 x (keys active within the longest refill time) +
//   16 x kMinSweepEntries entries (~150 bytes each).
// - Concurrency budget: besides its rate, each key may have at most
//   RateLimiterConfig::max_in_flight calls in flight at once, across classes (<= 0: unlimited).
//   TryEnter takes a slot (false, nothing taken, when the key already holds max_in_flight) and
//   Leave gives it back; InFlightSlot does both (RAII). Keys are independent, so a flooding
//   key cannot hold more than its budget of the server's threads. Slots are counted in a map
//   apart from the buckets (an entry exists only while a key has calls in flight), so the
//   bucket sweep never forgets a slot.
// - Thread safety: Acquire, TryEnter and Leave may be called concurrently from any thread; each
// shard has its own
//   mutex, held for one hash-map lookup (no allocation for an existing key).
#ifndef HITCHHIKE_SERVER_SERVING_AUTH_RATE_LIMIT_H_
#define HITCHHIKE_SERVER_SERVING_AUTH_RATE_LIMIT_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>

namespace hh::auth {

enum class RateClass : uint8_t { kQuery = 0, kVesselPoll = 1, kAdmin = 2 };
inline constexpr int kNumRateClasses = 3;

const char* RateClassName(RateClass c);  // "query", "vessel_poll", "admin"

struct RateLimit {
  double rate_per_s = 0;  // <= 0: unlimited
  double burst = 1;       // bucket capacity, >= 1
};

struct RateLimiterConfig {
  RateLimit query{5, 20};
  RateLimit vessel_poll{1, 10};
  RateLimit admin{1, 5};
  // Calls in flight per key at once (all classes together); <= 0: unlimited.
  int max_in_flight = 0;
  // The retry delay a caller over its concurrency budget is told (RetryInfo).
  double in_flight_retry_after_s = 1;

  const RateLimit& For(RateClass c) const;
};

struct RateDecision {
  bool allowed = true;
  double retry_after_s = 0;  // 0 when allowed
};
using Decision = RateDecision;

// Whole seconds for an HTTP Retry-After header: ceil(retry_after_s), at least 1 for a denial
// (0 for retry_after_s <= 0); values within 1e-9 of an integer are not rounded up past it.
int64_t RetryAfterHeaderSeconds(double retry_after_s);

class RateLimiter {
 public:
  static constexpr int kNumShards = 16;
  static constexpr size_t kMinSweepEntries = 1024;
  static constexpr double kSweepInterval_s = 60;

  explicit RateLimiter(const RateLimiterConfig& config = {});
  RateLimiter(const RateLimiter&) = delete;
  RateLimiter& operator=(const RateLimiter&) = delete;

  Decision Acquire(std::string_view key_id, RateClass c, double now_s);

  // Keys currently stored (all shards); for tests and metrics.
  size_t size() const;

  // Concurrency budget (see the contract).
  bool TryEnter(std::string_view key_id);
  void Leave(std::string_view key_id);
  // Calls of the key in flight now; for tests and metrics.
  int InFlight(std::string_view key_id) const;
  int max_in_flight() const { return max_in_flight_; }
  double in_flight_retry_after_s() const { return in_flight_retry_after_s_; }

 private:
  struct Bucket {
    double tokens = 0;
    double last_s = 0;
  };
  struct Entry {
    std::array<Bucket, kNumRateClasses> buckets;
  };
  struct Hash {
    using is_transparent = void;
    size_t operator()(std::string_view s) const { return std::hash<std::string_view>()(s); }
  };
  struct alignas(64) Shard {
    mutable std::mutex mu;
    std::unordered_map<std::string, Entry, Hash, std::equal_to<>> map;
    std::unordered_map<std::string, int, Hash, std::equal_to<>> in_flight;
    size_t next_sweep_size = kMinSweepEntries;
    double last_sweep_s = 0;
    bool swept_once = false;
  };

  bool IsFull(const Entry& e, double now_s) const;
  void SweepLocked(Shard& shard, double now_s);
  Shard& ShardOf(std::string_view key_id);

  std::array<RateLimit, kNumRateClasses> limits_;
  int max_in_flight_ = 0;
  double in_flight_retry_after_s_ = 1;
  std::array<Shard, kNumShards> shards_;
};

// Holds one concurrency slot of a key for its lifetime (ok() false when none was free).
class InFlightSlot {
 public:
  InFlightSlot(RateLimiter* limiter, std::string_view key_id)
      : limiter_(limiter), key_id_(key_id), ok_(limiter->TryEnter(key_id)) {}
  ~InFlightSlot() {
    if (ok_) limiter_->Leave(key_id_);
  }
  InFlightSlot(const InFlightSlot&) = delete;
  InFlightSlot& operator=(const InFlightSlot&) = delete;
  bool ok() const { return ok_; }

 private:
  RateLimiter* limiter_;
  std::string key_id_;
  bool ok_;
};

}  // namespace hh::auth

#endif  // HITCHHIKE_SERVER_SERVING_AUTH_RATE_LIMIT_H_
