#include "server/sim/solve_cache.h"

#include "absl/strings/str_format.h"

namespace hh::sim {

std::string SolveCache::Key(const std::string& cycle_id, double t0, const TargetDisk& target,
                            double u_max_mps) {
  return absl::StrFormat("%s|%.3f|%.9f,%.9f,%.3f|%.9f", cycle_id, t0, target.lon_deg,
                         target.lat_deg, target.radius_m, u_max_mps);
}

std::shared_ptr<const ValueFunction> SolveCache::Find(const std::string& key) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = map_.find(key);
  if (it == map_.end()) {
    ++misses_;
    return nullptr;
  }
  ++hits_;
  return it->second;
}

void SolveCache::Put(const std::string& key, std::shared_ptr<const ValueFunction> vf) {
  std::lock_guard<std::mutex> lock(mu_);
  map_[key] = std::move(vf);
}

int SolveCache::hits() const {
  std::lock_guard<std::mutex> lock(mu_);
  return hits_;
}

int SolveCache::misses() const {
  std::lock_guard<std::mutex> lock(mu_);
  return misses_;
}

}  // namespace hh::sim
