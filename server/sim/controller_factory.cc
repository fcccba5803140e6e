#include "server/sim/controller_factory.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "server/sim/controllers.h"

namespace hh::sim {

const std::vector<std::string>& ControllerNames() {
  static const std::vector<std::string> kNames = {"mtr", "naive", "floating", "waypoint",
                                                  "classic"};
  return kNames;
}

absl::StatusOr<std::unique_ptr<Controller>> MakeController(std::string_view name,
                                                           const ControllerConfig& config) {
  if (name == "mtr") {
    auto c = std::make_unique<MtrController>(config.solver);
    c->set_solve_cache(config.cache);
    return c;
  }
  if (name == "naive") return std::make_unique<NaiveController>();
  if (name == "floating") return std::make_unique<FloatingController>();
  if (name == "waypoint") {
    auto c = std::make_unique<WaypointController>(config.solver, config.waypoint_lookahead_s);
    c->set_solve_cache(config.cache);
    return c;
  }
  if (name == "classic") {
    auto c = std::make_unique<ClassicHjController>(config.solver);
    c->set_solve_cache(config.cache);
    return c;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("unknown controller \"", std::string(name),
                   "\" (known: ", absl::StrJoin(ControllerNames(), ", "), ")"));
}

}  // namespace hh::sim
