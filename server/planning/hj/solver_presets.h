// Named solver settings, the one place their defaults live (in the manner of hj_reachability's
// SolverSettings.with_accuracy): `plan`, the server, the evaluation and what-ifs all start from
// SolverPreset and change only what their flags name.
//
// Contract:
// - Accuracy::kLow: first order / RK1; kMedium: ENO2 / RK2; kHigh (the default of every
//   caller): WENO3 / RK3; kVeryHigh: WENO5 / RK3 (more accurate on smooth solutions, but see
//   SolverOptions::scheme on narrow reachable channels). Every other field is SolverOptions'
//   default.
// - WithSchemeNames returns `base` with the schemes named ("first|eno2|weno3|weno5",
//   "rk1|rk2|rk3"; an empty name keeps base's), or InvalidArgument naming the bad one and the
//   accepted names. A bad name is always an error, never a silent fallback.
#ifndef HITCHHIKE_SERVER_PLANNING_HJ_SOLVER_PRESETS_H_
#define HITCHHIKE_SERVER_PLANNING_HJ_SOLVER_PRESETS_H_

#include <string_view>

#include "absl/status/statusor.h"
#include "server/planning/hj/solver.h"

namespace hh {

enum class Accuracy { kLow, kMedium, kHigh, kVeryHigh };

SolverOptions SolverPreset(Accuracy accuracy = Accuracy::kHigh);

absl::StatusOr<SolverOptions> WithSchemeNames(SolverOptions base, std::string_view scheme,
                                              std::string_view time_scheme);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_HJ_SOLVER_PRESETS_H_
