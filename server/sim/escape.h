// The reactive escape from obstacles of the seed's switching controller (§7.5, Table 7.1), and
// the controller that switches to it near obstacles.
//
// Contract:
// - The obstacle map is a FlowField whose land mask holds the obstacles (land, shallow water);
//   its currents are not read. Distances are great circle to the nearest obstacle NODE
//   (FindNearestObstacle, stranding.h), as everywhere in the stranding code.
// - EscapeHeadingDeg: of the kEscapeDirections headings 0, 22.5, ..., 337.5 deg (clockwise from
//   north), the one whose end point after step_s of full thrust (u_max) plus `current` (held;
//   the vessel's forecast at its position) is farthest from the obstacles. Ties (within 1 mm)
//   go to the heading closest in angle to the bearing away from the nearest obstacle, then to
//   the smaller heading. nullopt when the map has no obstacle or the vessel is outside it.
// - SwitchingController wraps a controller (e.g. MTR planned without obstacles): every forecast
//   and every step go to the inner controller as usual (it keeps its own state), but while the
//   vessel is closer than escape_distance_m to an obstacle its control is replaced by full thrust
//   along EscapeHeadingDeg (the current is the latest forecast's at the vessel, zero before the
//   first forecast or off its grid). At or beyond the distance it follows the inner controller.
// - Single-threaded, like every controller; the obstacle map is shared read-only.
#ifndef HITCHHIKE_SERVER_SIM_ESCAPE_H_
#define HITCHHIKE_SERVER_SIM_ESCAPE_H_

#include <memory>
#include <optional>
#include <string>

#include "server/planning/flow/flow_field.h"
#include "server/sim/simulator.h"

namespace hh::sim {

inline constexpr int kEscapeDirections = 16;
inline constexpr double kDefaultEscapeDistanceM = 20e3;
inline constexpr double kDefaultEscapeStepS = 3600;

std::optional<double> EscapeHeadingDeg(const FlowField& obstacles, double lon_deg, double lat_deg,
                                       Velocity current, double u_max_mps,
                                       double step_s = kDefaultEscapeStepS);

struct EscapeOptions {
  double escape_distance_m = kDefaultEscapeDistanceM;
  double step_s = kDefaultEscapeStepS;
};

class SwitchingController : public Controller {
 public:
  SwitchingController(std::unique_ptr<Controller> inner, std::shared_ptr<const FlowField> obstacles,
                      std::string name, EscapeOptions options = {})
      : inner_(std::move(inner)),
        obstacles_(std::move(obstacles)),
        name_(std::move(name)),
        options_(options) {}
  std::string name() const override { return name_; }
  absl::Status OnForecast(const ForecastCycle& cycle, const Mission& m) override;
  Control Decide(const VesselState& s, const Mission& m) override;
  // Steps decided by the escape rule so far.
  int escape_steps() const { return escape_steps_; }

 private:
  std::unique_ptr<Controller> inner_;
  std::shared_ptr<const FlowField> obstacles_;
  std::string name_;
  EscapeOptions options_;
  std::shared_ptr<const FlowField> forecast_;
  int escape_steps_ = 0;
};

// The escape decision alone, shared by the controller and the stranding-risk policy of a
// switching controller: the escape control when (lon, lat) is closer than escape_distance_m to
// an obstacle of the map, nullopt otherwise.
std::optional<Control> EscapeControl(const FlowField& obstacles, double lon_deg, double lat_deg,
                                     Velocity current, double u_max_mps,
                                     const EscapeOptions& options);

}  // namespace hh::sim

#endif  // HITCHHIKE_SERVER_SIM_ESCAPE_H_
