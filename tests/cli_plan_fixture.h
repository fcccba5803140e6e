// The CliTest fixture of the `hitchhike` CLI tests (cli_test.cc, cli_plan_test.cc): a still-water
// currents file and value functions planned on it (target (0, 0), 10 km, u_max 1 m/s), `query
// --json` run and parsed by a tolerant flat-JSON parser, and CF currents files written by hand
// with the NetCDF C API.
#ifndef HITCHHIKE_TESTS_CLI_PLAN_FIXTURE_H_
#define HITCHHIKE_TESTS_CLI_PLAN_FIXTURE_H_

#include <gtest/gtest.h>
#include <netcdf.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "server/planning/flow/flow_field.h"
#include "tests/cli_util.h"

namespace hh::test {

inline constexpr const char* kStart = "2024-01-01T00:00:00Z";
inline constexpr double kRadiusM = 10e3;  // --target-radius-km 10 in every plan of PlanArgs

#define NC_OK(expr)                                                      \
  do {                                                                   \
    const int nc_rc_ = (expr);                                           \
    ASSERT_EQ(nc_rc_, NC_NOERR) << #expr << ": " << nc_strerror(nc_rc_); \
  } while (0)

// ---- A tolerant parser for the flat JSON object `query --json` prints ----

struct JsonValue {
  enum Kind { kNull, kBool, kNumber, kString } kind = kNull;
  bool boolean = false;
  double number = 0;
  std::string text;
};
using JsonObject = std::map<std::string, JsonValue>;

class FlatJsonParser {
 public:
  explicit FlatJsonParser(std::string_view s) : s_(s) {}

  std::optional<JsonObject> Parse() {
    JsonObject obj;
    Ws();
    if (!Eat('{')) return std::nullopt;
    Ws();
    if (Eat('}')) return Finish(obj);
    while (true) {
      Ws();
      std::optional<std::string> key = String();
      if (!key) return std::nullopt;
      Ws();
      if (!Eat(':')) return std::nullopt;
      Ws();
      std::optional<JsonValue> value = Value();
      if (!value) return std::nullopt;
      obj[*key] = *value;
      Ws();
      if (Eat(',')) continue;
      if (Eat('}')) return Finish(obj);
      return std::nullopt;
    }
  }

 private:
  std::optional<JsonObject> Finish(const JsonObject& obj) {
    Ws();
    if (p_ != s_.size()) return std::nullopt;
    return obj;
  }
  void Ws() {
    while (p_ < s_.size() && (s_[p_] == ' ' || s_[p_] == '\t' || s_[p_] == '\n' || s_[p_] == '\r'))
      ++p_;
  }
  bool Eat(char c) {
    if (p_ < s_.size() && s_[p_] == c) {
      ++p_;
      return true;
    }
    return false;
  }
  bool Word(std::string_view w) {
    if (s_.substr(p_, w.size()) != w) return false;
    p_ += w.size();
    return true;
  }
  std::optional<std::string> String() {
    if (!Eat('"')) return std::nullopt;
    std::string out;
    while (p_ < s_.size() && s_[p_] != '"') {
      if (s_[p_] == '\\') {
        if (++p_ >= s_.size()) return std::nullopt;
      }
      out.push_back(s_[p_++]);
    }
    if (!Eat('"')) return std::nullopt;
    return out;
  }
  std::optional<JsonValue> Value() {
    JsonValue v;
    if (p_ >= s_.size()) return std::nullopt;
    if (s_[p_] == '"') {
      std::optional<std::string> t = String();
      if (!t) return std::nullopt;
      v.kind = JsonValue::kString;
      v.text = *t;
      return v;
    }
    if (Word("true")) {
      v.kind = JsonValue::kBool;
      v.boolean = true;
      return v;
    }
    if (Word("false")) {
      v.kind = JsonValue::kBool;
      return v;
    }
    if (Word("null")) return v;
    const std::string rest(s_.substr(p_));
    char* end = nullptr;
    v.number = std::strtod(rest.c_str(), &end);
    if (end == rest.c_str()) return std::nullopt;
    p_ += static_cast<size_t>(end - rest.c_str());
    v.kind = JsonValue::kNumber;
    return v;
  }

  std::string_view s_;
  size_t p_ = 0;
};

// ---- Fixture ----

class CliTest : public CliFixture {
 protected:
  // A still-water field on [-0.5, 0.5]^2 at 0.02 deg, 2024-01-01 .. 2024-01-02 every 3 h.
  std::string ZeroCurrents() {
    if (zero_.empty()) {
      zero_ = Path("zero.nc");
      RunOk({"synth", "flow", "--kind", "zero", "--region", "-0.5,-0.5,0.5,0.5", "--resolution-deg",
             "0.02", "--hours", "24", "--out", zero_});
    }
    return zero_;
  }

  static std::vector<std::string> PlanArgs(const std::string& currents, double horizon_h,
                                           const std::string& out) {
    return {"plan", "--currents", currents, "--target", "0,0", "--target-radius-km", "10",
            "--u-max", "1", "--start", kStart, "--horizon-hours", std::to_string(horizon_h),
            "--threads", "1",
            // The whole file, unrefined: these tests check the CLI against closed forms node by
            // node (the planning grid has its own tests in hj_oracle_test and cli_plan checks).
            "--operating-area", "-180,-89,180,89", "--min-target-cells", "0.01", "--out", out};
  }

  // A value function on the still-water field, target (0, 0), r = 10 km, u_max = 1 m/s.
  std::string ZeroValue(double horizon_h) {
    const std::string out =
        Path("zero_value_" + std::to_string(static_cast<int>(horizon_h)) + ".nc");
    if (!std::filesystem::exists(out)) RunOk(PlanArgs(ZeroCurrents(), horizon_h, out));
    return out;
  }

  // `query --json`, parsed.
  JsonObject Query(const std::string& value, double lon, double lat, const std::string& time) {
    RunResult r = RunOk({"query", "--value", value, "--lon", std::to_string(lon), "--lat",
                         std::to_string(lat), "--time", time, "--json"});
    std::optional<JsonObject> obj = FlatJsonParser(r.out).Parse();
    EXPECT_TRUE(obj.has_value()) << "not one JSON object: '" << r.out << "'";
    if (!obj) return {};
    for (const char* key : {"ttr_s", "reachable", "heading_deg", "thrust_fraction", "arrival_time",
                            "closest_approach_m"}) {
      EXPECT_EQ(obj->count(key), 1u) << "missing key " << key << " in " << r.out;
    }
    return *obj;
  }

  std::string zero_;
};

// Writes a CF currents file by hand with the NetCDF C API: lat in the given order (may run
// north to south), u/v(time, lat, lon) in file order from `uv(lon, lat)`; NaN marks land.
// write_v = false leaves out the northward component.
inline void WriteHandMadeCurrents(const std::string& path, const std::vector<double>& lat,
                                  const std::vector<double>& lon, const std::vector<double>& hours,
                                  const std::function<Velocity(double, double)>& uv, bool write_v) {
  int ncid = -1;
  NC_OK(nc_create(path.c_str(), NC_CLOBBER | NC_NETCDF4, &ncid));
  int tdim, ydim, xdim, tvar, yvar, xvar, uvar, vvar = -1;
  NC_OK(nc_def_dim(ncid, "time", hours.size(), &tdim));
  NC_OK(nc_def_dim(ncid, "lat", lat.size(), &ydim));
  NC_OK(nc_def_dim(ncid, "lon", lon.size(), &xdim));
  NC_OK(nc_def_var(ncid, "time", NC_DOUBLE, 1, &tdim, &tvar));
  const std::string tunits = "hours since 2024-01-01 00:00:00";
  NC_OK(nc_put_att_text(ncid, tvar, "units", tunits.size(), tunits.c_str()));
  NC_OK(nc_def_var(ncid, "lat", NC_DOUBLE, 1, &ydim, &yvar));
  NC_OK(nc_put_att_text(ncid, yvar, "units", 13, "degrees_north"));
  NC_OK(nc_def_var(ncid, "lon", NC_DOUBLE, 1, &xdim, &xvar));
  NC_OK(nc_put_att_text(ncid, xvar, "units", 12, "degrees_east"));
  const int dims[3] = {tdim, ydim, xdim};
  NC_OK(nc_def_var(ncid, "u", NC_FLOAT, 3, dims, &uvar));
  NC_OK(nc_put_att_text(ncid, uvar, "units", 5, "m s-1"));
  if (write_v) {
    NC_OK(nc_def_var(ncid, "v", NC_FLOAT, 3, dims, &vvar));
    NC_OK(nc_put_att_text(ncid, vvar, "units", 5, "m s-1"));
  }
  NC_OK(nc_enddef(ncid));
  NC_OK(nc_put_var_double(ncid, tvar, hours.data()));
  NC_OK(nc_put_var_double(ncid, yvar, lat.data()));
  NC_OK(nc_put_var_double(ncid, xvar, lon.data()));
  std::vector<float> u, v;
  for (size_t k = 0; k < hours.size(); ++k) {
    for (double la : lat) {
      for (double lo : lon) {
        const Velocity w = uv(lo, la);
        u.push_back(static_cast<float>(w.u_mps));
        v.push_back(static_cast<float>(w.v_mps));
      }
    }
  }
  NC_OK(nc_put_var_float(ncid, uvar, u.data()));
  if (write_v) NC_OK(nc_put_var_float(ncid, vvar, v.data()));
  NC_OK(nc_close(ncid));
}

inline std::vector<double> Axis(double first, double step, int n) {
  std::vector<double> a;
  for (int k = 0; k < n; ++k) a.push_back(first + k * step);
  return a;
}

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_CLI_PLAN_FIXTURE_H_
