// ListedSource: a ForecastSource over cycles known up front (the catalogued cycles of a data
// directory, the daily forecasts of a synthetic ocean), each loaded on first use and kept. The
// evaluation (eval/sources.h) and the what-if engine (serving/whatif.h) both use it.
//
// Contract:
// - `cycles` may come in any order. CycleIssuedAt(t) returns the newest cycle issued at or
//   before t (within 1e-6 s), with that cycle's own issue time.
// - Before the first cycle: NotFound naming the source and its first issue; or, with
//   BeforeFirst::kOldest, the oldest cycle with its issue time set to t (a what-if may start a
//   vessel before the oldest forecast the catalogue kept).
// - The loader runs at most once per cycle (its argument is the cycle's index in `cycles` as
//   given), under a per-cycle lock so that different cycles load in parallel; a loader error is
//   kept and returned for that cycle. Thread-safe.
#ifndef HITCHHIKE_SERVER_SIM_LISTED_SOURCE_H_
#define HITCHHIKE_SERVER_SIM_LISTED_SOURCE_H_

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/planning/flow/flow_field.h"
#include "server/sim/simulator.h"

namespace hh::sim {

struct ListedCycle {
  std::string id;
  double issue_unix_s = 0;
};

class ListedSource : public ForecastSource {
 public:
  using Loader = std::function<absl::StatusOr<std::shared_ptr<const FlowField>>(size_t index)>;
  enum class BeforeFirst { kNotFound, kOldest };

  ListedSource(std::string name, std::vector<ListedCycle> cycles, Loader loader,
               BeforeFirst before_first = BeforeFirst::kNotFound);

  absl::StatusOr<ForecastCycle> CycleIssuedAt(double issue_unix_s) override;

 private:
  struct Slot {
    std::mutex mu;
    bool done = false;
    absl::StatusOr<std::shared_ptr<const FlowField>> flow = absl::UnknownError("not loaded");
  };
  std::string name_;
  std::vector<ListedCycle> cycles_;  // as given
  std::vector<size_t> by_issue_;     // indices into cycles_, oldest first
  Loader loader_;
  BeforeFirst before_first_;
  std::vector<std::unique_ptr<Slot>> slots_;  // per cycle, as given
};

}  // namespace hh::sim

#endif  // HITCHHIKE_SERVER_SIM_LISTED_SOURCE_H_
