// UTC time helpers. Internally times are double seconds since 1970-01-01T00:00:00Z ("unix_s");
// the API and CLI speak RFC 3339.
//
// Contract: ParseRfc3339 accepts "YYYY-MM-DDTHH:MM[:SS[.fff]](Z|+hh:mm)" and returns a clear
// InvalidArgument otherwise. FormatRfc3339 always writes UTC with a trailing "Z", rounded to the
// nearest millisecond, and prints the milliseconds only when they are not zero.
#ifndef HITCHHIKE_SERVER_PLANNING_COMMON_TIME_UTIL_H_
#define HITCHHIKE_SERVER_PLANNING_COMMON_TIME_UTIL_H_

#include <string>
#include <string_view>

#include "absl/status/statusor.h"

namespace hh {

absl::StatusOr<double> ParseRfc3339(std::string_view text);
std::string FormatRfc3339(double unix_s);

// Parses CF time units "<unit> since <reference>" and returns seconds per unit and the reference
// as unix seconds. Units: seconds, minutes, hours, days (and their singular/abbreviated forms).
struct CfTimeUnits {
  double seconds_per_unit = 1;
  double reference_unix_s = 0;
};
absl::StatusOr<CfTimeUnits> ParseCfTimeUnits(std::string_view units);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_COMMON_TIME_UTIL_H_
