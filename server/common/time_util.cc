#include "server/common/time_util.h"

#include <cmath>
#include <string>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "absl/time/time.h"

namespace hh {

absl::StatusOr<double> ParseRfc3339(std::string_view text) {
  absl::Time t;
  std::string err;
  if (!absl::ParseTime(absl::RFC3339_full, std::string(text), &t, &err)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "not an RFC 3339 time (e.g. 2024-01-01T00:00:00Z): '", std::string(text), "'"));
  }
  return absl::ToDoubleSeconds(t - absl::UnixEpoch());
}

std::string FormatRfc3339(double unix_s) {
  const double whole = std::floor(unix_s);
  const absl::Time t = absl::UnixEpoch() + absl::Seconds(unix_s);
  if (unix_s - whole < 5e-4) {
    return absl::FormatTime("%Y-%m-%dT%H:%M:%SZ",
                            absl::FromUnixSeconds(static_cast<int64_t>(whole)),
                            absl::UTCTimeZone());
  }
  return absl::FormatTime("%Y-%m-%dT%H:%M:%E3SZ", t, absl::UTCTimeZone());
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
  const absl::Time t = absl::FromCivil(cs, absl::UTCTimeZone());
  out.reference_unix_s = absl::ToDoubleSeconds(t - absl::UnixEpoch()) + s;
  return out;
}

}  // namespace hh
