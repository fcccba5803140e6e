#include "server/sim/listed_source.h"

#include <algorithm>
#include <numeric>
#include <utility>

#include "absl/strings/str_cat.h"
#include "server/planning/common/time_util.h"

namespace hh::sim {
namespace {
constexpr double kIssueTolS = 1e-6;
}  // namespace

ListedSource::ListedSource(std::string name, std::vector<ListedCycle> cycles, Loader loader,
                           BeforeFirst before_first)
    : name_(std::move(name)),
      cycles_(std::move(cycles)),
      by_issue_(cycles_.size()),
      loader_(std::move(loader)),
      before_first_(before_first) {
  std::iota(by_issue_.begin(), by_issue_.end(), size_t{0});
  std::stable_sort(by_issue_.begin(), by_issue_.end(), [this](size_t a, size_t b) {
    return cycles_[a].issue_unix_s < cycles_[b].issue_unix_s;
  });
  for (size_t k = 0; k < cycles_.size(); ++k) slots_.push_back(std::make_unique<Slot>());
}

absl::StatusOr<ForecastCycle> ListedSource::CycleIssuedAt(double issue_unix_s) {
  const auto it =
      std::upper_bound(by_issue_.begin(), by_issue_.end(), issue_unix_s + kIssueTolS,
                       [this](double t, size_t k) { return t < cycles_[k].issue_unix_s; });
  size_t k;
  double issue;
  if (it != by_issue_.begin()) {
    k = *(it - 1);
    issue = cycles_[k].issue_unix_s;
  } else if (before_first_ == BeforeFirst::kOldest && !by_issue_.empty()) {
    k = by_issue_.front();
    issue = issue_unix_s;
  } else {
    return absl::NotFoundError(absl::StrCat(
        name_, " has no forecast issued at or before ", FormatRfc3339(issue_unix_s),
        by_issue_.empty()
            ? std::string()
            : absl::StrCat(" (the first is ",
                           FormatRfc3339(cycles_[by_issue_.front()].issue_unix_s), ")")));
  }
  Slot& slot = *slots_[k];
  std::lock_guard<std::mutex> lock(slot.mu);
  if (!slot.done) {
    slot.flow = loader_(k);
    slot.done = true;
  }
  if (!slot.flow.ok()) return slot.flow.status();
  return ForecastCycle{cycles_[k].id, issue, *slot.flow};
}

}  // namespace hh::sim
