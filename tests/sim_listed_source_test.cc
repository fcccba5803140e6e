// sim::ListedSource (server/sim/listed_source.h): the one catalogued-cycles source of the
// evaluation and the what-if engine.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "server/planning/flow/analytic.h"
#include "server/sim/listed_source.h"

namespace hh::sim {
namespace {

constexpr double kDay = 86400;

class ListedSourceTest : public ::testing::Test {
 protected:
  // Three cycles given newest first, as the catalogue lists them.
  std::vector<ListedCycle> Cycles() const { return {{"c", 2 * kDay}, {"a", 0}, {"b", kDay}}; }
  ListedSource::Loader CountingLoader() {
    return [this](size_t k) -> absl::StatusOr<std::shared_ptr<const FlowField>> {
      ++loads_[k];
      if (k == fail_index_) return absl::DataLossError("blob damaged");
      return flow_;
    };
  }
  std::shared_ptr<const FlowField> flow_ = std::make_shared<const FlowField>(*SampleFlow(
      UniformFlow(0.3, 0.0), *LonLatGrid::Create(0, 0, 0.1, 0.1, 4, 4), EvenTimes(0, kDay, kDay)));
  std::atomic<int> loads_[3] = {0, 0, 0};
  size_t fail_index_ = 99;
};

TEST_F(ListedSourceTest, NewestIssuedAtOrBeforeInAnyOrder) {
  ListedSource src("test", Cycles(), CountingLoader());
  EXPECT_EQ(src.CycleIssuedAt(0)->id, "a");
  EXPECT_EQ(src.CycleIssuedAt(kDay - 1)->id, "a");
  EXPECT_EQ(src.CycleIssuedAt(kDay)->id, "b");
  EXPECT_EQ(src.CycleIssuedAt(kDay)->issue_unix_s, kDay);
  EXPECT_EQ(src.CycleIssuedAt(10 * kDay)->id, "c");
  EXPECT_EQ(src.CycleIssuedAt(10 * kDay)->flow, flow_);
  // Loaded once each, although asked for several times.
  EXPECT_EQ(loads_[0], 1);
  EXPECT_EQ(loads_[1], 1);
  EXPECT_EQ(loads_[2], 1);
}

TEST_F(ListedSourceTest, BeforeTheFirstCycle) {
  ListedSource strict("the test catalogue", Cycles(), CountingLoader());
  const absl::Status s = strict.CycleIssuedAt(-kDay).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kNotFound);
  EXPECT_NE(s.message().find("the test catalogue"), std::string::npos) << s;
  EXPECT_NE(s.message().find("1970-01-01T00:00:00Z"), std::string::npos) << s;
  ListedSource oldest("test", Cycles(), CountingLoader(), ListedSource::BeforeFirst::kOldest);
  const absl::StatusOr<ForecastCycle> c = oldest.CycleIssuedAt(-kDay);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->id, "a");
  EXPECT_EQ(c->issue_unix_s, -kDay);
  ListedSource empty("nothing", {}, CountingLoader(), ListedSource::BeforeFirst::kOldest);
  EXPECT_EQ(empty.CycleIssuedAt(0).status().code(), absl::StatusCode::kNotFound);
}

TEST_F(ListedSourceTest, ALoaderErrorIsKeptAndLoadsRunOnceUnderThreads) {
  fail_index_ = 2;  // "b"
  ListedSource src("test", Cycles(), CountingLoader());
  std::vector<std::thread> threads;
  std::atomic<int> errors{0};
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int r = 0; r < 50; ++r) {
        if (!src.CycleIssuedAt(kDay + 5).ok()) ++errors;
        EXPECT_TRUE(src.CycleIssuedAt(3 * kDay).ok());
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(errors, 200);
  EXPECT_EQ(loads_[2], 1);
  EXPECT_EQ(loads_[0], 1);
  EXPECT_EQ(src.CycleIssuedAt(kDay).status().code(), absl::StatusCode::kDataLoss);
}

}  // namespace
}  // namespace hh::sim
