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
  if (name == "mtr") return std::make_unique<MtrController>(config.solver);
  if (name == "naive") return std::make_unique<NaiveController>();
  if (name == "floating") return std::make_unique<FloatingController>();
  if (name == "waypoint") {
    return std::make_unique<WaypointController>(config.solver, config.waypoint_lookahead_s);
  }
  if (name == "classic") return std::make_unique<ClassicHjController>(config.solver);
  return absl::InvalidArgumentError(
      absl::StrCat("unknown controller \"", std::string(name),
                   "\" (known: ", absl::StrJoin(ControllerNames(), ", "), ")"));
}

}  // namespace hh::sim
