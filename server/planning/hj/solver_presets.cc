#include "server/planning/hj/solver_presets.h"

#include "absl/strings/str_cat.h"

namespace hh {

SolverOptions SolverPreset(Accuracy accuracy) {
  SolverOptions o;
  switch (accuracy) {
    case Accuracy::kLow:
      o.scheme = SpatialScheme::kFirstOrder;
      o.time_scheme = TimeScheme::kRk1;
      break;
    case Accuracy::kMedium:
      o.scheme = SpatialScheme::kEno2;
      o.time_scheme = TimeScheme::kRk2;
      break;
    case Accuracy::kHigh:
      o.scheme = SpatialScheme::kWeno3;
      o.time_scheme = TimeScheme::kRk3;
      break;
    case Accuracy::kVeryHigh:
      o.scheme = SpatialScheme::kWeno5;
      o.time_scheme = TimeScheme::kRk3;
      break;
  }
  return o;
}

absl::StatusOr<SolverOptions> WithSchemeNames(SolverOptions base, std::string_view scheme,
                                              std::string_view time_scheme) {
  if (!scheme.empty()) {
    absl::StatusOr<SpatialScheme> s = ParseSpatialScheme(scheme);
    if (!s.ok()) return absl::InvalidArgumentError(absl::StrCat("scheme: ", s.status().message()));
    base.scheme = *s;
  }
  if (!time_scheme.empty()) {
    absl::StatusOr<TimeScheme> t = ParseTimeScheme(time_scheme);
    if (!t.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("time scheme: ", t.status().message()));
    }
    base.time_scheme = *t;
  }
  return base;
}

}  // namespace hh
