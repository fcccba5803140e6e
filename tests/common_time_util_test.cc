// The UTC time helpers (time_util.h): RFC 3339 parsing and formatting (rounding, round trips,
// rejects) and CF time units.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "gtest/gtest.h"
#include "server/planning/common/time_util.h"

namespace hh {
namespace {

TEST(TimeUtilTest, ParseRfc3339) {
  auto parse = [](const char* s) {
    absl::StatusOr<double> t = ParseRfc3339(s);
    EXPECT_TRUE(t.ok()) << s << ": " << t.status();
    return t.ok() ? *t : std::numeric_limits<double>::quiet_NaN();
  };
  EXPECT_EQ(parse("2024-01-01T00:00:00Z"), 1704067200.0);
  EXPECT_EQ(parse("1970-01-01T00:00:00Z"), 0.0);
  EXPECT_EQ(parse("2000-03-01T00:00:00Z"), 951868800.0);  // after a leap day
  EXPECT_EQ(parse("2024-01-01T02:00:00+02:00"), 1704067200.0);
  EXPECT_EQ(parse("2023-12-31T19:00:00-05:00"), 1704067200.0);
  EXPECT_EQ(parse("2024-01-01T05:30:00+05:30"), 1704067200.0);
  // Fractions to a microsecond (a double at 1.7e9 s resolves 2.4e-7 s).
  EXPECT_NEAR(parse("2024-01-01T00:00:00.5Z"), 1704067200.5, 1e-6);
  EXPECT_NEAR(parse("2024-01-01T00:00:00.123456Z"), 1704067200.123456, 1e-6);
  EXPECT_NEAR(parse("2024-01-01T01:00:00.25+01:00"), 1704067200.25, 1e-6);
  EXPECT_NEAR(parse("2024-01-01T00:00:00.001Z") - 1704067200.0, 0.001, 1e-6);
  EXPECT_EQ(parse("2024-01-01T12:34:56Z"), 1704067200.0 + 12 * 3600 + 34 * 60 + 56);
}

// time_util.h: "accepts YYYY-MM-DDTHH:MM[:SS[.fff]](Z|+hh:mm)" -- the seconds are optional.
TEST(TimeUtilTest, ParseRfc3339WithoutSeconds) {
  absl::StatusOr<double> t = ParseRfc3339("2024-01-01T06:30Z");
  ASSERT_TRUE(t.ok()) << t.status();
  EXPECT_EQ(*t, 1704067200.0 + 6.5 * 3600);
  absl::StatusOr<double> z = ParseRfc3339("2024-01-01T08:30+02:00");
  ASSERT_TRUE(z.ok()) << z.status();
  EXPECT_EQ(*z, 1704067200.0 + 6.5 * 3600);
}

TEST(TimeUtilTest, ParseRfc3339RejectsGarbage) {
  for (const char* s : {"", "yesterday", "2024-01-01", "2024-01-01T00:00:00",
                        "2024-01-01 00:00:00Z", "2024-13-01T00:00:00Z", "2024-01-32T00:00:00Z",
                        "2024-01-01T25:00:00Z", "2024-01-01T00:61:00Z", "2024-01-01T00:00:00Zjunk",
                        " 2024-01-01T00:00:00Z x", "1704067200", "2024-01-01T00:00:00+2"}) {
    absl::StatusOr<double> t = ParseRfc3339(s);
    EXPECT_FALSE(t.ok()) << "'" << s << "' parsed as " << (t.ok() ? *t : 0);
    if (!t.ok()) {
      EXPECT_EQ(t.status().code(), absl::StatusCode::kInvalidArgument) << s;
    }
  }
}

TEST(TimeUtilTest, FormatRfc3339) {
  EXPECT_EQ(FormatRfc3339(1704067200), "2024-01-01T00:00:00Z");
  EXPECT_EQ(FormatRfc3339(0), "1970-01-01T00:00:00Z");
  EXPECT_EQ(FormatRfc3339(-1), "1969-12-31T23:59:59Z");
  EXPECT_EQ(FormatRfc3339(951782400), "2000-02-29T00:00:00Z");
  EXPECT_EQ(FormatRfc3339(1704067200.5), "2024-01-01T00:00:00.500Z");
  EXPECT_EQ(FormatRfc3339(1704067200.25 + 86399), "2024-01-01T23:59:59.250Z");
  EXPECT_EQ(FormatRfc3339(-0.5), "1969-12-31T23:59:59.500Z");
}

// Fractional seconds are written to the nearest millisecond (not truncated: a double just below
// a millisecond boundary, such as 1704067200.123 = 1704067200.1229999, still reads .123).
TEST(TimeUtilTest, FormatRfc3339RoundsToTheNearestMillisecond) {
  EXPECT_EQ(FormatRfc3339(1704067200.123), "2024-01-01T00:00:00.123Z");
  EXPECT_EQ(FormatRfc3339(1704067200.0006), "2024-01-01T00:00:00.001Z");
  const std::string almost = FormatRfc3339(1704067200.9996);
  EXPECT_TRUE(almost == "2024-01-01T00:00:01Z" || almost == "2024-01-01T00:00:01.000Z") << almost;
}

TEST(TimeUtilTest, FormatParseRoundTrip) {
  // Whole seconds, across several years.
  for (double t = 0; t < 2e9; t += 12345677.0) {
    absl::StatusOr<double> back = ParseRfc3339(FormatRfc3339(t));
    ASSERT_TRUE(back.ok()) << FormatRfc3339(t);
    EXPECT_EQ(*back, t) << FormatRfc3339(t);
  }
  // Every millisecond of one second: text -> seconds -> the same text.
  int mismatches = 0;
  std::string first_mismatch;
  for (int ms = 1; ms < 1000; ++ms) {
    const std::string text = absl::StrFormat("2024-03-15T12:34:56.%03dZ", ms);
    absl::StatusOr<double> t = ParseRfc3339(text);
    ASSERT_TRUE(t.ok()) << text;
    const std::string again = FormatRfc3339(*t);
    if (again != text) {
      if (mismatches++ == 0) first_mismatch = text + " -> " + again;
    }
  }
  EXPECT_EQ(mismatches, 0) << "first: " << first_mismatch;
}

TEST(TimeUtilTest, ParseCfTimeUnits) {
  struct Case {
    const char* units;
    double seconds_per_unit;
    double reference;
  };
  const Case cases[] = {
      {"days since 2000-12-31", 86400, 978220800},
      {"hours since 1970-01-01 00:00:00", 3600, 0},
      {"seconds since 1970-01-01T00:00:00Z", 1, 0},
      {"days since 2024-01-01 00:00:00 UTC", 86400, 1704067200},
      {"minutes since 2024-01-01 12:30", 60, 1704067200 + 12.5 * 3600},
      {"minutes since 2024-01-01 12:30:00", 60, 1704067200 + 12.5 * 3600},
      {"hours since 1950-01-01", 3600, -631152000},
      {"Hours Since 1970-01-01 00:00:00", 3600, 0},
      {"hour since 1970-01-02", 3600, 86400},
      {"second since 1970-01-01 00:00:30.5", 1, 30.5},
      {"  days since 1970-1-1 0:0:0  ", 86400, 0},
  };
  for (const Case& c : cases) {
    absl::StatusOr<CfTimeUnits> u = ParseCfTimeUnits(c.units);
    ASSERT_TRUE(u.ok()) << c.units << ": " << u.status();
    EXPECT_EQ(u->seconds_per_unit, c.seconds_per_unit) << c.units;
    EXPECT_NEAR(u->reference_unix_s, c.reference, 1e-6) << c.units;
  }
  for (const char* bad : {"fortnights since 2000-01-01", "days after 2000", "days since",
                          "days since yesterday", "days since 2000-13-01", "since 2000-01-01",
                          "days", "", "days since 2000-01-01 00:00:00 junk"}) {
    absl::StatusOr<CfTimeUnits> u = ParseCfTimeUnits(bad);
    EXPECT_FALSE(u.ok()) << "'" << bad << "' parsed";
  }
}

}  // namespace
}  // namespace hh
