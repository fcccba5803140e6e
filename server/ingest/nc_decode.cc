#include "server/ingest/nc_decode.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/ingest/errors.h"
#include "server/ingest/netcdf/netcdf_util.h"
#include "server/planning/common/time_util.h"

namespace hh::ingest {

using netcdf_util::NumAtt;
using netcdf_util::TextAtt;

std::string Normalized(absl::string_view s) {
  std::string out;
  for (char c : absl::StripAsciiWhitespace(s)) {
    if (absl::ascii_isspace(static_cast<unsigned char>(c))) {
      if (!out.empty() && out.back() != ' ') out.push_back(' ');
    } else {
      out.push_back(absl::ascii_tolower(static_cast<unsigned char>(c)));
    }
  }
  return out;
}

std::optional<std::string> UnitsAtt(int ncid, int varid) {
  if (std::optional<std::string> u = TextAtt(ncid, varid, "units")) return u;
  int natts = 0;
  if (varid == NC_GLOBAL) return std::nullopt;
  nc_inq_varnatts(ncid, varid, &natts);
  for (int a = 0; a < natts; ++a) {
    char name[NC_MAX_NAME + 1] = {0};
    if (nc_inq_attname(ncid, varid, a, name) != NC_NOERR) continue;
    const std::string lower = absl::AsciiStrToLower(name);
    if (lower == "units" || lower == "unit") {
      if (std::optional<std::string> u = TextAtt(ncid, varid, name)) return u;
    }
  }
  return std::nullopt;
}

std::optional<double> VelocityUnitScale(absl::string_view units) {
  static const char* const kDenominators[] = {
      " s-1",   "/s",      " s^-1",  " second-1", ".s-1",        " seconds-1",
      " s**-1", "/second", " sec-1", "/sec",      " per second", "s-1",
  };
  const std::string u = Normalized(units);
  struct Numerator {
    const char* text;
    double scale;
  };
  static const Numerator kNumerators[] = {
      {"m", 1.0},           {"meter", 1.0},        {"meters", 1.0},      {"metre", 1.0},
      {"metres", 1.0},      {"cm", 0.01},          {"centimeter", 0.01}, {"centimeters", 0.01},
      {"centimetre", 0.01}, {"centimetres", 0.01},
  };
  for (const Numerator& n : kNumerators) {
    for (const char* d : kDenominators) {
      if (u == absl::StrCat(n.text, d)) return n.scale;
    }
  }
  if (u == "mps") return 1.0;
  return std::nullopt;
}

absl::StatusOr<double> VelocityScale(int ncid, int varid, const std::string& path) {
  std::optional<std::string> units = UnitsAtt(ncid, varid);
  if (!units || Normalized(*units).empty()) return 1.0;
  if (std::optional<double> s = VelocityUnitScale(*units)) return *s;
  return IngestError(
      IngestReason::kUnknownUnits,
      absl::StrCat(path, ": variable '", VarName(ncid, varid), "' has unknown velocity units '",
                   *units, "' (need m s-1 or cm s-1)"));
}

namespace {

double DefaultFill(nc_type t) {
  switch (t) {
    case NC_SHORT:
      return NC_FILL_SHORT;
    case NC_INT:
      return NC_FILL_INT;
    case NC_FLOAT:
      return NC_FILL_FLOAT;
    case NC_DOUBLE:
      return NC_FILL_DOUBLE;
    case NC_USHORT:
      return NC_FILL_USHORT;
    case NC_UINT:
      return NC_FILL_UINT;
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
}

}  // namespace

Packing ReadPacking(int ncid, int varid, double unit_scale) {
  nc_type type = NC_NAT;
  nc_inq_vartype(ncid, varid, &type);
  Packing p;
  if (const std::vector<double> s = NumAtt(ncid, varid, "scale_factor"); !s.empty()) p.scale = s[0];
  if (const std::vector<double> o = NumAtt(ncid, varid, "add_offset"); !o.empty()) p.offset = o[0];
  p.scale *= unit_scale;
  p.offset *= unit_scale;
  std::vector<double> fill = NumAtt(ncid, varid, "_FillValue");
  if (fill.empty()) fill.push_back(DefaultFill(type));
  p.missing.push_back(fill[0]);
  for (double m : NumAtt(ncid, varid, "missing_value")) p.missing.push_back(m);
  // Raw float32 data compare against the float32 rounding of a (possibly double) attribute.
  if (type == NC_FLOAT) {
    for (double& m : p.missing) m = static_cast<double>(static_cast<float>(m));
  }
  return p;
}

double Decode(double raw, const Packing& p) {
  if (std::isnan(raw)) return std::numeric_limits<double>::quiet_NaN();
  for (double m : p.missing) {
    if (raw == m) return std::numeric_limits<double>::quiet_NaN();
  }
  return raw * p.scale + p.offset;
}

absl::StatusOr<RegularAxis> FitRegularAxis(std::vector<double> x, bool is_lon, bool is_float,
                                           const std::string& path, const char* what) {
  RegularAxis a;
  std::vector<double> kept;
  for (int k = 0; k < static_cast<int>(x.size()); ++k) {
    if (!std::isfinite(x[k])) {
      return IngestError(IngestReason::kGridMismatch,
                         absl::StrFormat("%s: %s coordinate %d is not finite", path, what, k));
    }
    if (!is_lon && std::abs(x[k]) > 89.0) continue;
    kept.push_back(x[k]);
    a.file_index.push_back(k);
  }
  const int n = static_cast<int>(kept.size());
  if (n < 2) {
    return IngestError(IngestReason::kGridMismatch,
                       absl::StrFormat("%s: need at least 2 %s nodes, got %d", path, what, n));
  }
  double max_abs = 0;
  for (int k = 0; k < n; ++k) {
    if (is_lon && k > 0) {
      while (kept[k] - kept[k - 1] < -180) kept[k] += 360;
      while (kept[k] - kept[k - 1] > 180) kept[k] -= 360;
    }
    max_abs = std::max(max_abs, std::abs(kept[k]));
  }
  const double dx = (kept[n - 1] - kept[0]) / (n - 1);
  if (!(dx != 0)) {
    return IngestError(IngestReason::kGridMismatch,
                       absl::StrFormat("%s: %s coordinate is not strictly monotonic", path, what));
  }
  const double tol = 1e-3 * std::abs(dx) + (is_float ? 4 * FLT_EPSILON * max_abs : 0.0);
  for (int k = 0; k < n; ++k) {
    const double expected = kept[0] + k * dx;
    if (std::abs(kept[k] - expected) > tol) {
      return IngestError(
          IngestReason::kUnsupported,
          absl::StrFormat("%s: %s is not regularly spaced (node %d at %.8g, expected %.8g)", path,
                          what, k, kept[k], expected));
    }
  }
  a.n = n;
  a.reversed = dx < 0;
  a.x0 = a.reversed ? kept[n - 1] : kept[0];
  a.dx = std::abs(dx);
  if (a.reversed) std::reverse(a.file_index.begin(), a.file_index.end());
  return a;
}

absl::StatusOr<std::vector<double>> ReadTimes(int ncid, int varid, const std::string& path,
                                              const std::string& units_override,
                                              std::optional<double> origin_unix_s) {
  const std::optional<std::string> units =
      units_override.empty() ? UnitsAtt(ncid, varid) : std::optional<std::string>(units_override);
  if (!units) {
    return IngestError(
        IngestReason::kBadTime,
        absl::StrCat(path, ": time variable '", VarName(ncid, varid),
                     "' has no units attribute (pass --time-units 'hours since 2024-01-01', or "
                     "add one: ncatted -a units,time,o,c,'hours since 2024-01-01 00:00:00')"));
  }
  absl::StatusOr<CfTimeUnits> tu = CfTimeUnits{};
  if (origin_unix_s) {
    // Only the unit word counts ("days" or "days since ..."): the origin is the user's.
    const absl::string_view all(*units);
    const std::string word(absl::StripAsciiWhitespace(all.substr(0, all.find(" since"))));
    tu = ParseCfTimeUnits(absl::StrCat(word, " since 1970-01-01"));
    if (tu.ok()) tu->reference_unix_s = *origin_unix_s;
  } else {
    tu = ParseCfTimeUnits(*units);
  }
  if (!tu.ok()) {
    return IngestError(IngestReason::kBadTime,
                       absl::StrCat(path, ": ", tu.status().message(),
                                    " (override with --time-units 'UNIT since DATE' or "
                                    "--time-origin DATE)"));
  }
  const std::string calendar = Normalized(TextAtt(ncid, varid, "calendar").value_or(""));
  if (!calendar.empty() && calendar != "standard" && calendar != "gregorian" &&
      calendar != "proleptic_gregorian") {
    return IngestError(IngestReason::kBadTime,
                       absl::StrCat(path, ": unsupported time calendar '", calendar, "'"));
  }
  int ndims = 0;
  nc_inq_varndims(ncid, varid, &ndims);
  size_t len = 1;
  if (ndims == 1) {
    int dim = -1;
    nc_inq_vardimid(ncid, varid, &dim);
    nc_inq_dimlen(ncid, dim, &len);
  } else if (ndims != 0) {
    return IngestError(IngestReason::kBadTime, absl::StrCat(path, ": time is not 1-D"));
  }
  if (len == 0) return IngestError(IngestReason::kBadTime, absl::StrCat(path, ": no time steps"));
  std::vector<double> t(len);
  if (const int rc = nc_get_var_double(ncid, varid, t.data()); rc != NC_NOERR) {
    return IngestError(IngestReason::kTruncated,
                       absl::StrCat(path, ": cannot read time: ", nc_strerror(rc)));
  }
  for (size_t k = 0; k < len; ++k) {
    if (!std::isfinite(t[k])) {
      return IngestError(IngestReason::kBadTime,
                         absl::StrFormat("%s: time %d is not finite", path, k));
    }
    t[k] = tu->reference_unix_s + t[k] * tu->seconds_per_unit;
  }
  return t;
}

absl::Status CheckTimeOrder(const std::vector<double>& t, const std::string& what) {
  for (size_t k = 1; k < t.size(); ++k) {
    if (t[k] == t[k - 1]) {
      return IngestError(
          IngestReason::kDuplicateTime,
          absl::StrFormat("%s: duplicate time %s (step %d)", what, FormatRfc3339(t[k]), k));
    }
    if (t[k] < t[k - 1]) {
      return IngestError(IngestReason::kNonMonotonicTime,
                         absl::StrFormat("%s: times are not increasing (step %d: %s after %s)",
                                         what, k, FormatRfc3339(t[k]), FormatRfc3339(t[k - 1])));
    }
  }
  return absl::OkStatus();
}

}  // namespace hh::ingest
