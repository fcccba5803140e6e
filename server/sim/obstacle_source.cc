#include "server/sim/obstacle_source.h"

#include "absl/strings/str_cat.h"

namespace hh::sim {

absl::StatusOr<ForecastCycle> ObstacleForecastSource::CycleIssuedAt(double issue_unix_s) {
  auto cycle = base_->CycleIssuedAt(issue_unix_s);
  if (!cycle.ok()) return cycle.status();
  ForecastCycle out = *std::move(cycle);
  const std::string base_id = out.id;
  out.id = absl::StrCat(base_id, tag_);
  if (!out.flow) return out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (auto it = converted_.find(base_id); it != converted_.end()) {
      out.flow = it->second;
      return out;
    }
  }
  FlowField copy = *out.flow;
  if (absl::Status s = add_(&copy); !s.ok()) return s;
  auto flow = std::make_shared<const FlowField>(std::move(copy));
  std::lock_guard<std::mutex> lock(mu_);
  out.flow = converted_.emplace(base_id, std::move(flow)).first->second;
  return out;
}

}  // namespace hh::sim
