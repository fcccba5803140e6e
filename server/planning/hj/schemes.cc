#include "server/planning/hj/schemes.h"

#include "absl/strings/str_cat.h"

namespace hh {

absl::StatusOr<SpatialScheme> ParseSpatialScheme(std::string_view name) {
  if (name == "first" || name == "upwind1") return SpatialScheme::kFirstOrder;
  if (name == "eno2") return SpatialScheme::kEno2;
  if (name == "weno3") return SpatialScheme::kWeno3;
  if (name == "weno5") return SpatialScheme::kWeno5;
  return absl::InvalidArgumentError(
      absl::StrCat("unknown scheme '", std::string(name), "' (expected first|eno2|weno3|weno5)"));
}

std::string SchemeName(SpatialScheme s) {
  switch (s) {
    case SpatialScheme::kFirstOrder:
      return "first";
    case SpatialScheme::kEno2:
      return "eno2";
    case SpatialScheme::kWeno3:
      return "weno3";
    case SpatialScheme::kWeno5:
      return "weno5";
  }
  return "?";
}

absl::StatusOr<TimeScheme> ParseTimeScheme(std::string_view name) {
  if (name == "rk1") return TimeScheme::kRk1;
  if (name == "rk2") return TimeScheme::kRk2;
  if (name == "rk3") return TimeScheme::kRk3;
  return absl::InvalidArgumentError(
      absl::StrCat("unknown time scheme '", std::string(name), "' (expected rk1|rk2|rk3)"));
}

std::string SchemeName(TimeScheme s) {
  switch (s) {
    case TimeScheme::kRk1:
      return "rk1";
    case TimeScheme::kRk2:
      return "rk2";
    case TimeScheme::kRk3:
      return "rk3";
  }
  return "?";
}

int StencilHalfWidth(SpatialScheme s) {
  switch (s) {
    case SpatialScheme::kFirstOrder:
      return 1;
    case SpatialScheme::kEno2:
    case SpatialScheme::kWeno3:
      return 2;
    case SpatialScheme::kWeno5:
      return 3;
  }
  return 3;
}

namespace schemes {
void OneSidedDynamic(SpatialScheme s, const double* v, double* dm, double* dp) {
  switch (s) {
    case SpatialScheme::kFirstOrder:
      return OneSided<SpatialScheme::kFirstOrder>(v, dm, dp);
    case SpatialScheme::kEno2:
      return OneSided<SpatialScheme::kEno2>(v, dm, dp);
    case SpatialScheme::kWeno3:
      return OneSided<SpatialScheme::kWeno3>(v, dm, dp);
    case SpatialScheme::kWeno5:
      return OneSidedRobust<SpatialScheme::kWeno5>(v, dm, dp);
  }
}
}  // namespace schemes

}  // namespace hh
