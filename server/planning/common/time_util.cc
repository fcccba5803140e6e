#include "server/planning/common/time_util.h"

#include <cmath>
#include <string>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "absl/time/time.h"

namespace hh {

absl::StatusOr<double> ParseRfc3339(std::string_view text) {
  absl::Time t;
  std::string err;
  const std::string in(text);
  // Full form with seconds (and optional fraction), or the same without seconds.
  if (!absl::ParseTime(absl::RFC3339_full, in, &t, &err) &&
      !absl::ParseTime("%Y-%m-%d%ET%H:%M%Ez", in, &t, &err)) {
    return absl::InvalidArgumentError(
        absl::StrCat("not an RFC 3339 time (e.g. 2024-01-01T00:00:00Z): '", in, "'"));
  }
  // Whole seconds plus the fraction, so that representable values stay exact.
  const int64_t whole = absl::ToUnixSeconds(t);
  const int64_t nanos = absl::ToInt64Nanoseconds(t - absl::FromUnixSeconds(whole));
  return static_cast<double>(whole) + static_cast<double>(nanos) * 1e-9;
}

std::string FormatRfc3339(double unix_s) {
  // Round to the nearest millisecond; print the fraction only when it is not zero.
  const int64_t ms = std::llround(unix_s * 1000.0);
  const int64_t sec = ms >= 0 ? ms / 1000 : -((-ms + 999) / 1000);
  const int64_t frac = ms - sec * 1000;
  const std::string base =
      absl::FormatTime("%Y-%m-%dT%H:%M:%S", absl::FromUnixSeconds(sec), absl::UTCTimeZone());
  if (frac == 0) return base + "Z";
  return absl::StrFormat("%s.%03dZ", base, frac);
}

absl::StatusOr<CfTimeUnits> ParseCfTimeUnits(std::string_view units) {
  std::string u = absl::AsciiStrToLower(absl::StripAsciiWhitespace(std::string(units)));
  const size_t pos = u.find(" since ");
  if (pos == std::string::npos) {
    return absl::InvalidArgumentError(absl::StrCat("time units '", std::string(units),
                                                   "' are not of the form '<unit> since <date>'"));
  }
  const std::string unit = u.substr(0, pos);
  std::string ref(absl::StripAsciiWhitespace(u.substr(pos + 7)));
  CfTimeUnits out;
  if (unit == "seconds" || unit == "second" || unit == "secs" || unit == "sec" || unit == "s") {
    out.seconds_per_unit = 1;
  } else if (unit == "minutes" || unit == "minute" || unit == "mins" || unit == "min") {
    out.seconds_per_unit = 60;
  } else if (unit == "hours" || unit == "hour" || unit == "hrs" || unit == "hr" || unit == "h") {
    out.seconds_per_unit = 3600;
  } else if (unit == "days" || unit == "day" || unit == "d") {
    out.seconds_per_unit = 86400;
  } else {
    return absl::InvalidArgumentError(absl::StrCat("unsupported time unit '", unit, "'"));
  }
  // Reference forms seen in the wild: "1970-01-01", "1970-01-01 00:00:00", "1970-01-01T00:00:00Z",
  // "2000-12-31 00:00:00 UTC", "1970-1-1 0:0:0".
  if (absl::EndsWith(ref, " utc")) ref.resize(ref.size() - 4);
  if (absl::EndsWith(ref, "z")) ref.pop_back();
  std::vector<std::string> parts = absl::StrSplit(ref, absl::ByAnyChar(" t"), absl::SkipEmpty());
  if (parts.empty() || parts.size() > 2) {
    return absl::InvalidArgumentError(absl::StrCat("cannot parse time reference '", ref, "'"));
  }
  int y = 0, mo = 0, d = 0, h = 0, mi = 0;
  double s = 0;
  std::vector<std::string> date = absl::StrSplit(parts[0], '-');
  if (date.size() != 3 || !absl::SimpleAtoi(date[0], &y) || !absl::SimpleAtoi(date[1], &mo) ||
      !absl::SimpleAtoi(date[2], &d) || mo < 1 || mo > 12 || d < 1 || d > 31) {
    return absl::InvalidArgumentError(absl::StrCat("cannot parse time reference '", ref, "'"));
  }
  if (parts.size() == 2) {
    std::vector<std::string> hms = absl::StrSplit(parts[1], ':');
    if (hms.size() < 2 || hms.size() > 3 || !absl::SimpleAtoi(hms[0], &h) ||
        !absl::SimpleAtoi(hms[1], &mi) || (hms.size() == 3 && !absl::SimpleAtod(hms[2], &s))) {
      return absl::InvalidArgumentError(absl::StrCat("cannot parse time reference '", ref, "'"));
    }
  }
  const absl::CivilSecond cs(y, mo, d, h, mi, 0);
  if (cs.year() != y || cs.month() != mo || cs.day() != d || cs.hour() != h || cs.minute() != mi ||
      s < 0 || s >= 61) {
    return absl::InvalidArgumentError(
        absl::StrCat("time reference '", ref, "' is not a valid date"));
  }
  const absl::Time t = absl::FromCivil(cs, absl::UTCTimeZone());
  out.reference_unix_s = absl::ToDoubleSeconds(t - absl::UnixEpoch()) + s;
  return out;
}

}  // namespace hh
