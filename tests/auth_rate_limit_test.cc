#include <atomic>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "gtest/gtest.h"
#include "server/serving/auth/rate_limit.h"

namespace hh::auth {
namespace {

constexpr double kT0 = 1000.0;

RateLimiterConfig Config(RateLimit query, RateLimit poll = {0, 1}, RateLimit admin = {0, 1}) {
  RateLimiterConfig c;
  c.query = query;
  c.vessel_poll = poll;
  c.admin = admin;
  return c;
}

// Number of requests allowed at one instant before the first denial (capped).
int AllowedNow(RateLimiter& rl, const std::string& key, RateClass c, double now_s, int cap = 1000) {
  int n = 0;
  while (n < cap && rl.Acquire(key, c, now_s).allowed) ++n;
  return n;
}

TEST(RateLimiterTest, BurstAllowsExactlyBThenDeniesWithRetryAfterOneOverRate) {
  for (double rate : {0.5, 2.0, 10.0, 3.0}) {
    for (int burst : {1, 5, 20}) {
      RateLimiter rl(Config({rate, static_cast<double>(burst)}));
      for (int i = 0; i < burst; ++i) {
        Decision d = rl.Acquire("k1", RateClass::kQuery, kT0);
        ASSERT_TRUE(d.allowed) << "request " << i << " of burst " << burst;
        EXPECT_EQ(d.retry_after_s, 0);
      }
      Decision d = rl.Acquire("k1", RateClass::kQuery, kT0);
      EXPECT_FALSE(d.allowed) << "rate " << rate << " burst " << burst;
      EXPECT_NEAR(d.retry_after_s, 1.0 / rate, 1e-9);
      // Denials do not consume anything.
      Decision again = rl.Acquire("k1", RateClass::kQuery, kT0);
      EXPECT_FALSE(again.allowed);
      EXPECT_NEAR(again.retry_after_s, 1.0 / rate, 1e-9);
    }
  }
}

TEST(RateLimiterTest, RefillsAtTheConfiguredRate) {
  RateLimiter rl(Config({4.0, 8}));  // 4 tokens/s, burst 8
  ASSERT_EQ(AllowedNow(rl, "k", RateClass::kQuery, kT0), 8);
  // Half a token: denied, retry after the remaining half token (0.125 s).
  Decision d = rl.Acquire("k", RateClass::kQuery, kT0 + 0.125);
  EXPECT_FALSE(d.allowed);
  EXPECT_NEAR(d.retry_after_s, 0.125, 1e-9);
  // Waiting exactly retry_after_s suffices (no floating-point off-by-epsilon).
  EXPECT_TRUE(rl.Acquire("k", RateClass::kQuery, kT0 + 0.125 + d.retry_after_s).allowed);
  // 1 s later: 4 new tokens.
  EXPECT_EQ(AllowedNow(rl, "k", RateClass::kQuery, kT0 + 1.25), 4);
  // Long idle: capped at the burst, not more.
  EXPECT_EQ(AllowedNow(rl, "k", RateClass::kQuery, kT0 + 1000), 8);

  // Sustained: one request every 0.25 s is always allowed, one every 0.2 s is not.
  RateLimiter sustained(Config({4.0, 1}));
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(sustained.Acquire("s", RateClass::kQuery, kT0 + 0.25 * i).allowed) << i;
  }
  // Requests every 0.2 s (5/s) against 4/s with burst 2: burst + rate x duration get through.
  RateLimiter faster(Config({4.0, 2}));
  int allowed = 0;
  for (int i = 0; i < 100; ++i) {
    allowed += faster.Acquire("f", RateClass::kQuery, kT0 + 0.2 * i).allowed;
  }
  EXPECT_NEAR(allowed, 2 + 4.0 * 99 * 0.2, 1.0);
}

TEST(RateLimiterTest, TimeGoingBackwardsAddsNoTokens) {
  RateLimiter rl(Config({1.0, 2}));
  ASSERT_EQ(AllowedNow(rl, "k", RateClass::kQuery, kT0), 2);
  EXPECT_FALSE(rl.Acquire("k", RateClass::kQuery, kT0 - 100).allowed);
  EXPECT_FALSE(rl.Acquire("k", RateClass::kQuery, kT0 + 0.5).allowed);
  EXPECT_TRUE(rl.Acquire("k", RateClass::kQuery, kT0 + 1.0).allowed);
}

TEST(RateLimiterTest, ClassesAreIndependent) {
  RateLimiter rl(Config({1.0, 3}, {2.0, 5}, {0.5, 2}));
  ASSERT_EQ(AllowedNow(rl, "k", RateClass::kQuery, kT0), 3);
  EXPECT_EQ(AllowedNow(rl, "k", RateClass::kVesselPoll, kT0), 5);
  EXPECT_EQ(AllowedNow(rl, "k", RateClass::kAdmin, kT0), 2);
  Decision q = rl.Acquire("k", RateClass::kQuery, kT0);
  Decision p = rl.Acquire("k", RateClass::kVesselPoll, kT0);
  Decision a = rl.Acquire("k", RateClass::kAdmin, kT0);
  EXPECT_NEAR(q.retry_after_s, 1.0, 1e-9);
  EXPECT_NEAR(p.retry_after_s, 0.5, 1e-9);
  EXPECT_NEAR(a.retry_after_s, 2.0, 1e-9);
}

TEST(RateLimiterTest, KeysAreIndependent) {
  RateLimiter rl(Config({1.0, 2}));
  ASSERT_EQ(AllowedNow(rl, "alpha123", RateClass::kQuery, kT0), 2);
  EXPECT_EQ(AllowedNow(rl, "beta4567", RateClass::kQuery, kT0), 2);
  EXPECT_EQ(AllowedNow(rl, "alpha124", RateClass::kQuery, kT0), 2);
  EXPECT_FALSE(rl.Acquire("alpha123", RateClass::kQuery, kT0).allowed);
}

TEST(RateLimiterTest, RateZeroIsUnlimitedAndStoresNothing) {
  RateLimiter rl(Config({0, 1}, {5.0, 1}, {-1, 0}));
  EXPECT_EQ(AllowedNow(rl, "k", RateClass::kQuery, kT0, 10000), 10000);
  EXPECT_EQ(AllowedNow(rl, "k", RateClass::kAdmin, kT0, 10000), 10000);
  EXPECT_EQ(rl.size(), 0u);
  EXPECT_EQ(AllowedNow(rl, "k", RateClass::kVesselPoll, kT0), 1);
  EXPECT_EQ(rl.size(), 1u);
}

TEST(RateLimiterTest, BurstBelowOneIsRaisedToOne) {
  RateLimiter rl(Config({1.0, 0}));
  EXPECT_EQ(AllowedNow(rl, "k", RateClass::kQuery, kT0), 1);
}

TEST(RateLimiterTest, EvictionKeepsTheMapBounded) {
  RateLimiter rl(Config({10.0, 5}, {1.0, 2}));  // refill times 0.5 s and 2 s
  double t = kT0;
  size_t max_size = 0;
  // 200k distinct keys, 10k new ones per second: only keys seen within the last 2 s (<= 20k)
  // can still be refilling; everything older must have been evicted.
  for (int i = 0; i < 200000; ++i) {
    if (i % 1000 == 0) t += 0.1;
    const std::string key = "key" + std::to_string(i);
    ASSERT_TRUE(rl.Acquire(key, i % 2 ? RateClass::kQuery : RateClass::kVesselPoll, t).allowed);
    if (i % 997 == 0) max_size = std::max(max_size, rl.size());
  }
  max_size = std::max(max_size, rl.size());
  // Live keys: those used in the last 2 s = 20k; allow the 2x sweep slack plus per-shard minimum.
  EXPECT_LE(max_size, 2 * 20000 + 16 * RateLimiter::kMinSweepEntries + 2000);
  EXPECT_GT(max_size, 1000u);

  // After everything has refilled, the next sweeps drop it all (time-based sweep per shard).
  t += RateLimiter::kSweepInterval_s + 10;
  for (int i = 0; i < 1000; ++i) rl.Acquire("late" + std::to_string(i), RateClass::kQuery, t);
  EXPECT_LE(rl.size(), 1000u);
}

TEST(RateLimiterTest, EvictionNeverChangesDecisions) {
  // A key that is still refilling must not be evicted (that would give it a fresh burst).
  RateLimiter rl(Config({0.01, 3}));  // refill time 300 s
  ASSERT_EQ(AllowedNow(rl, "slow", RateClass::kQuery, kT0), 3);
  double t = kT0;
  for (int i = 0; i < 100000; ++i) {
    if (i % 10000 == 0) t += 10;  // also crosses several time-based sweeps
    rl.Acquire("churn" + std::to_string(i), RateClass::kQuery, t);
  }
  t += RateLimiter::kSweepInterval_s;
  rl.Acquire("trigger", RateClass::kQuery, t);
  // 160 s since the burst: 1.6 tokens regained, not 3.
  EXPECT_EQ(AllowedNow(rl, "slow", RateClass::kQuery, t), 1) << "t - t0 = " << t - kT0;
}

TEST(RateLimiterTest, ConcurrentAcquireCountsEveryToken) {
  RateLimiter rl(Config({1.0, 1000}));
  std::atomic<int> allowed{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 5000; ++i) {
        if (rl.Acquire("shared", RateClass::kQuery, kT0).allowed) allowed.fetch_add(1);
        rl.Acquire("own" + std::to_string(t * 100000 + i), RateClass::kQuery, kT0);
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(allowed.load(), 1000);
}

TEST(RateLimiterTest, ConcurrencyBudgetIsPerKeyAndFreedOnLeave) {
  RateLimiterConfig c = Config({0, 1});
  c.max_in_flight = 2;
  RateLimiter rl(c);
  EXPECT_TRUE(rl.TryEnter("a"));
  EXPECT_TRUE(rl.TryEnter("a"));
  EXPECT_FALSE(rl.TryEnter("a"));  // a third at once: over the budget, nothing taken
  EXPECT_EQ(rl.InFlight("a"), 2);
  EXPECT_TRUE(rl.TryEnter("b"));  // other keys are independent
  EXPECT_TRUE(rl.TryEnter("a2"));
  rl.Leave("a");
  EXPECT_EQ(rl.InFlight("a"), 1);
  EXPECT_TRUE(rl.TryEnter("a"));
  {
    InFlightSlot slot(&rl, "a");
    EXPECT_FALSE(slot.ok());  // full: a failed slot gives nothing back on destruction
  }
  EXPECT_EQ(rl.InFlight("a"), 2);
  rl.Leave("a");
  {
    InFlightSlot slot(&rl, "a");
    EXPECT_TRUE(slot.ok());
    EXPECT_EQ(rl.InFlight("a"), 2);
  }
  EXPECT_EQ(rl.InFlight("a"), 1);
  rl.Leave("a");
  rl.Leave("a");  // an extra Leave is harmless
  EXPECT_EQ(rl.InFlight("a"), 0);
  // The bucket sweep does not touch slots.
  EXPECT_TRUE(rl.TryEnter("c"));
  EXPECT_EQ(rl.InFlight("c"), 1);
}

TEST(RateLimiterTest, ConcurrencyBudgetZeroIsUnlimited) {
  RateLimiter rl(Config({0, 1}));
  for (int i = 0; i < 1000; ++i) EXPECT_TRUE(rl.TryEnter("a"));
  EXPECT_EQ(rl.InFlight("a"), 0);  // nothing stored
}

TEST(RateLimiterTest, ConcurrentSlotsNeverExceedTheBudget) {
  RateLimiterConfig c = Config({0, 1});
  c.max_in_flight = 3;
  RateLimiter rl(c);
  std::atomic<int> inside{0}, peak{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 2000; ++i) {
        InFlightSlot slot(&rl, "k");
        if (!slot.ok()) continue;
        const int now = inside.fetch_add(1) + 1;
        int p = peak.load();
        while (now > p && !peak.compare_exchange_weak(p, now)) {
        }
        inside.fetch_sub(1);
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_LE(peak.load(), 3);
  EXPECT_GE(peak.load(), 1);
  EXPECT_EQ(rl.InFlight("k"), 0);
}

TEST(RateLimiterTest, RetryAfterHeaderSeconds) {
  EXPECT_EQ(RetryAfterHeaderSeconds(0), 0);
  EXPECT_EQ(RetryAfterHeaderSeconds(-1), 0);
  EXPECT_EQ(RetryAfterHeaderSeconds(0.001), 1);
  EXPECT_EQ(RetryAfterHeaderSeconds(0.5), 1);
  EXPECT_EQ(RetryAfterHeaderSeconds(1.0), 1);
  EXPECT_EQ(RetryAfterHeaderSeconds(1.0 + 1e-12), 1);
  EXPECT_EQ(RetryAfterHeaderSeconds(1.01), 2);
  EXPECT_EQ(RetryAfterHeaderSeconds(1.0 / 0.3), 4);
  EXPECT_EQ(RetryAfterHeaderSeconds(NAN), 0);
}

TEST(RateLimiterTest, ClassNames) {
  EXPECT_STREQ(RateClassName(RateClass::kQuery), "query");
  EXPECT_STREQ(RateClassName(RateClass::kVesselPoll), "vessel_poll");
  EXPECT_STREQ(RateClassName(RateClass::kAdmin), "admin");
}

}  // namespace
}  // namespace hh::auth
