// SolveCache: multi-time solves shared by the controllers that simulate one mission. A solve
// is fixed by (forecast cycle id, start time, target, speed), so MTR, waypoint tracking and the
// classic controller's earliest-arrival solve, which all plan on the same arrival, run it once.
//
// Contract: thread-safe; holds every value function put into it (make one per mission and let it
// go with the mission). Key() is the one way to build a key.
#ifndef HITCHHIKE_SERVER_SIM_SOLVE_CACHE_H_
#define HITCHHIKE_SERVER_SIM_SOLVE_CACHE_H_

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "server/planning/hj/reach_problem.h"
#include "server/planning/hj/value_function.h"

namespace hh::sim {

class SolveCache {
 public:
  static std::string Key(const std::string& cycle_id, double t0_unix_s, const TargetDisk& target,
                         double u_max_mps);
  std::shared_ptr<const ValueFunction> Find(const std::string& key);
  void Put(const std::string& key, std::shared_ptr<const ValueFunction> vf);
  int hits() const;
  int misses() const;

 private:
  mutable std::mutex mu_;
  std::map<std::string, std::shared_ptr<const ValueFunction>> map_;
  int hits_ = 0, misses_ = 0;
};

}  // namespace hh::sim

#endif  // HITCHHIKE_SERVER_SIM_SOLVE_CACHE_H_
