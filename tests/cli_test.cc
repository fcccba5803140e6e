// End-to-end tests of the `hitchhike` binary as external scripts drive it: flag names, exit codes,
// the single "error:" line on stderr, and the JSON keys of `query --json` are a contract.
#include <netcdf.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "server/ingest/netcdf/netcdf_currents.h"
#include "server/ingest/netcdf/netcdf_value.h"
#include "server/ingest/reader.h"
#include "server/planning/common/time_util.h"
#include "server/planning/flow/analytic.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/geo/lonlat_grid.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/hj/value_function.h"
#include "tests/cli_util.h"
#include "tests/test_util.h"

namespace hh {
namespace {

namespace fs = std::filesystem;

constexpr double kT0 = 1704067200.0;  // 2024-01-01T00:00:00Z
constexpr const char* kStart = "2024-01-01T00:00:00Z";
constexpr double kRadiusM = 10e3;  // --target-radius-km 10 in every plan below
constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();

#define NC_OK(expr)                                                      \
  do {                                                                   \
    const int nc_rc_ = (expr);                                           \
    ASSERT_EQ(nc_rc_, NC_NOERR) << #expr << ": " << nc_strerror(nc_rc_); \
  } while (0)

using test::Binary;
using test::NonEmptyLines;
using test::RunResult;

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

using test::AngleDiffDeg;

// ---- Fixture ----

class CliTest : public test::CliFixture {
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
    if (!fs::exists(out)) RunOk(PlanArgs(ZeroCurrents(), horizon_h, out));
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
void WriteHandMadeCurrents(const std::string& path, const std::vector<double>& lat,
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

std::vector<double> Axis(double first, double step, int n) {
  std::vector<double> a;
  for (int k = 0; k < n; ++k) a.push_back(first + k * step);
  return a;
}

// ---- synth flow ----

TEST_F(CliTest, SynthFlowEveryKindWritesAPlannableFile) {
  struct Probe {
    double lon, lat, u, v;
  };
  const double m_per_deg = kEarthRadiusM * kDegToRad;
  const std::map<std::string, std::vector<Probe>> kinds = {
      {"zero", {{0.2, -0.3, 0, 0}}},
      {"uniform", {{0.2, -0.3, 0.5, 0}, {-0.4, 0.4, 0.5, 0}}},
      // omega 1e-5 about the region centre: east of it the flow runs north at omega * x.
      {"rotation", {{0.2, 0, 0, 1e-5 * m_per_deg * 0.2}, {0, 0.3, -1e-5 * m_per_deg * 0.3, 0}}},
      // u = k * y, y measured north of the region centre.
      {"shear", {{0.1, 0.3, 1e-5 * m_per_deg * 0.3, 0}, {0.1, -0.2, -1e-5 * m_per_deg * 0.2, 0}}},
      // 0.5 m/s east in the band -0.2 .. 0.2, still outside.
      {"highway", {{0.1, 0, 0.5, 0}, {0.1, 0.4, 0, 0}, {0.1, -0.4, 0, 0}}},
      // Peak 1 m/s: u = -sin(pi x) cos(pi y) with x = 2 (lon + 0.5), y = lat + 0.5 on the box
      // [-0.5, 0.5]^2 (the node at x = 0.48, y = 0), and -1 m/s north at the box centre.
      {"double-gyre", {{-0.26, -0.5, -std::sin(0.48 * kPi), 0}, {0, 0, 0, -1}}},
  };
  for (const auto& [kind, probes] : kinds) {
    SCOPED_TRACE(kind);
    const std::string file = Path(kind + ".nc");
    RunResult r = RunOk({"synth", "flow", "--kind", kind, "--region", "-0.5,-0.5,0.5,0.5",
                         "--resolution-deg", "0.02", "--hours", "24", "--out", file});
    ASSERT_TRUE(fs::exists(file));
    absl::StatusOr<FlowField> flow = ReadCurrents({file});
    ASSERT_TRUE(flow.ok()) << flow.status();
    EXPECT_EQ(flow->grid().nlon, 51);
    EXPECT_EQ(flow->grid().nlat, 51);
    EXPECT_NEAR(flow->grid().lon0_deg, -0.5, 1e-9);
    EXPECT_NEAR(flow->grid().lat0_deg, -0.5, 1e-9);
    EXPECT_NEAR(flow->grid().dlon_deg, 0.02, 1e-9);
    ASSERT_EQ(flow->num_times(), 9);  // every 3 h over 24 h
    EXPECT_DOUBLE_EQ(flow->times_unix_s().front(), kT0);
    EXPECT_DOUBLE_EQ(flow->times_unix_s().back(), kT0 + 86400);
    EXPECT_EQ(flow->land_fraction(), 0.0);
    for (const Probe& p : probes) {
      Velocity w;
      ASSERT_TRUE(flow->Sample(p.lon, p.lat, kT0 + 3600, &w));
      EXPECT_NEAR(w.u_mps, p.u, 1e-4) << "at " << p.lon << ", " << p.lat;
      EXPECT_NEAR(w.v_mps, p.v, 1e-4) << "at " << p.lon << ", " << p.lat;
    }
    const std::string value = Path(kind + "_value.nc");
    RunOk(PlanArgs(file, 12, value));
    absl::StatusOr<ValueFunction> vf = ReadValueNetcdf(value);
    ASSERT_TRUE(vf.ok()) << vf.status();
    EXPECT_DOUBLE_EQ(vf->t_start(), kT0);
    EXPECT_DOUBLE_EQ(vf->t_end(), kT0 + 12 * 3600);
    Query(value, 0.1, 0.1, kStart);
  }
}

// ---- plan + query on still water ----

TEST_F(CliTest, StillWaterQueryJsonMatchesClosedForm) {
  const std::string value = ZeroValue(24);
  struct Point {
    double lon, lat;
    const char* time;
    double t;
  };
  for (const Point& p : {Point{0.3, 0.2, kStart, kT0}, Point{-0.25, 0.35, kStart, kT0},
                         Point{0.1, -0.4, "2024-01-01T01:30:00Z", kT0 + 5400},
                         Point{-0.3, -0.3, "2024-01-01T02:00:00+01:00", kT0 + 3600}}) {
    SCOPED_TRACE(testing::Message() << p.lon << ", " << p.lat << " at " << p.time);
    JsonObject j = Query(value, p.lon, p.lat, p.time);
    const double d = GreatCircleDistanceM(p.lon, p.lat, 0, 0);
    const double expected_ttr = (d - kRadiusM) / 1.0;
    ASSERT_EQ(j["ttr_s"].kind, JsonValue::kNumber);
    EXPECT_NEAR(j["ttr_s"].number, expected_ttr, 0.01 * expected_ttr);
    ASSERT_EQ(j["reachable"].kind, JsonValue::kBool);
    EXPECT_TRUE(j["reachable"].boolean);
    ASSERT_EQ(j["heading_deg"].kind, JsonValue::kNumber);
    EXPECT_LT(AngleDiffDeg(j["heading_deg"].number, InitialBearingDeg(p.lon, p.lat, 0, 0)), 1.0)
        << "heading " << j["heading_deg"].number;
    EXPECT_GE(j["heading_deg"].number, 0.0);
    EXPECT_LT(j["heading_deg"].number, 360.0);
    ASSERT_EQ(j["thrust_fraction"].kind, JsonValue::kNumber);
    EXPECT_EQ(j["thrust_fraction"].number, 1.0);
    ASSERT_EQ(j["closest_approach_m"].kind, JsonValue::kNumber);
    EXPECT_EQ(j["closest_approach_m"].number, 0.0);
    ASSERT_EQ(j["arrival_time"].kind, JsonValue::kString);
    const std::string& arrival = j["arrival_time"].text;
    EXPECT_TRUE(std::regex_match(
        arrival, std::regex(R"(\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}(\.\d+)?(Z|[+-]\d{2}:\d{2}))")))
        << arrival;
    absl::StatusOr<double> arrival_s = ParseRfc3339(arrival);
    ASSERT_TRUE(arrival_s.ok()) << arrival_s.status();
    EXPECT_NEAR(*arrival_s, p.t + j["ttr_s"].number, 0.1);
  }
}

TEST_F(CliTest, StillWaterInsideTargetNeedsNoThrust) {
  const std::string value = ZeroValue(24);
  for (const auto& [lon, lat] :
       {std::pair{0.0, 0.0}, std::pair{0.02, 0.01}, std::pair{-0.05, 0.05}}) {
    SCOPED_TRACE(testing::Message() << lon << ", " << lat);
    ASSERT_LT(GreatCircleDistanceM(lon, lat, 0, 0), kRadiusM);
    JsonObject j = Query(value, lon, lat, "2024-01-01T06:00:00Z");
    ASSERT_EQ(j["ttr_s"].kind, JsonValue::kNumber);
    EXPECT_EQ(j["ttr_s"].number, 0.0);
    EXPECT_EQ(j["reachable"].kind, JsonValue::kBool);
    EXPECT_TRUE(j["reachable"].boolean);
    ASSERT_EQ(j["thrust_fraction"].kind, JsonValue::kNumber);
    EXPECT_EQ(j["thrust_fraction"].number, 0.0);
    ASSERT_EQ(j["arrival_time"].kind, JsonValue::kString);
    EXPECT_EQ(j["arrival_time"].text, "2024-01-01T06:00:00Z");
  }
}

TEST_F(CliTest, StillWaterUnreachableReportsClosestApproach) {
  const std::string value = ZeroValue(6);
  const double u_max = 1.0, horizon_s = 6 * 3600.0;
  struct Point {
    double lon, lat;
    const char* time;
    double remaining_s;
  };
  for (const Point& p : {Point{0.45, 0.45, kStart, horizon_s}, Point{-0.45, 0.4, kStart, horizon_s},
                         Point{0.3, -0.44, "2024-01-01T03:00:00Z", horizon_s - 3 * 3600},
                         Point{0.2, 0.2, "2024-01-01T03:00:00Z", horizon_s - 3 * 3600}}) {
    SCOPED_TRACE(testing::Message() << p.lon << ", " << p.lat << " at " << p.time);
    const double expected =
        GreatCircleDistanceM(p.lon, p.lat, 0, 0) - kRadiusM - u_max * p.remaining_s;
    ASSERT_GT(expected, 5000);  // the point really is out of reach
    JsonObject j = Query(value, p.lon, p.lat, p.time);
    EXPECT_EQ(j["ttr_s"].kind, JsonValue::kNull);
    ASSERT_EQ(j["reachable"].kind, JsonValue::kBool);
    EXPECT_FALSE(j["reachable"].boolean);
    EXPECT_EQ(j["arrival_time"].kind, JsonValue::kNull);
    ASSERT_EQ(j["closest_approach_m"].kind, JsonValue::kNumber);
    EXPECT_GT(j["closest_approach_m"].number, 0);
    EXPECT_NEAR(j["closest_approach_m"].number, expected, 0.02 * expected);
  }
}

// ---- Errors: exit code 2 and exactly one "error:" line ----

struct ErrorCase {
  const char* name;
  std::vector<std::string> args;  // placeholders: {zero} {value} {text} {novar} {land} {missing}
                                  // {out}
};

// Prints the case name (ctest shows it) instead of the struct's bytes.
void PrintTo(const ErrorCase& c, std::ostream* os) { *os << c.name; }

std::vector<std::string> PlanWith(const std::map<std::string, std::string>& overrides,
                                  const std::string& currents = "{zero}") {
  std::vector<std::string> args = {"plan"};
  const std::vector<std::pair<std::string, std::string>> defaults = {
      {"--currents", currents}, {"--target", "0,0"}, {"--target-radius-km", "10"},
      {"--u-max", "1"},         {"--start", kStart}, {"--horizon-hours", "12"},
      {"--threads", "1"},       {"--out", "{out}"}};
  for (const auto& [flag, value] : defaults) {
    args.push_back(flag);
    const auto it = overrides.find(flag);
    args.push_back(it == overrides.end() ? value : it->second);
  }
  for (const auto& [flag, value] : overrides) {
    bool known = false;
    for (const auto& d : defaults) known = known || d.first == flag;
    if (!known) {
      args.push_back(flag);
      args.push_back(value);
    }
  }
  return args;
}

std::vector<std::string> QueryWith(const std::string& value, const std::string& lon,
                                   const std::string& lat, const std::string& time) {
  return {"query", "--value", value, "--lon", lon, "--lat", lat, "--time", time, "--json"};
}

class CliErrorTest : public CliTest, public ::testing::WithParamInterface<ErrorCase> {
 protected:
  std::string Resolve(const std::string& token) {
    if (token == "{zero}") return ZeroCurrents();
    if (token == "{value}") return ZeroValue(6);
    if (token == "{missing}") return Path("no_such_file.nc");
    if (token == "{out}") return Path("out_value.nc");
    if (token == "{text}") {
      const std::string p = Path("notes.nc");
      std::ofstream(p) << "this is a text file, not NetCDF\nlon,lat,u,v\n0,0,0.1,0.2\n";
      return p;
    }
    if (token == "{novar}") {
      const std::string p = Path("no_v.nc");
      WriteHandMadeCurrents(
          p, Axis(-0.5, 0.02, 51), Axis(-0.5, 0.02, 51), {0, 12, 24},
          [](double, double) {
            return Velocity{0.1, 0.1};
          },
          /*write_v=*/false);
      return p;
    }
    if (token == "{land}") {
      // Still water with an island of radius 0.1 deg around the target (0, 0).
      const std::string p = Path("island.nc");
      absl::StatusOr<LonLatGrid> g = LonLatGrid::Create(-0.5, -0.5, 0.02, 0.02, 51, 51);
      EXPECT_TRUE(g.ok());
      const std::vector<double> times = {kT0, kT0 + 86400};
      std::vector<float> u(g->size() * times.size(), 0.0f), v = u;
      for (int j = 0; j < g->nlat; ++j) {
        for (int i = 0; i < g->nlon; ++i) {
          if (std::hypot(g->lon_deg(i), g->lat_deg(j)) < 0.1) u[g->index(i, j)] = kNanF;
        }
      }
      absl::StatusOr<FlowField> f = FlowField::Create(*g, times, u, v);
      EXPECT_TRUE(f.ok()) << f.status();
      EXPECT_GT(f->land_fraction(), 0);
      EXPECT_TRUE(f->IsLandAt(0, 0));
      const absl::Status s = WriteCfCurrents(*f, p);
      EXPECT_TRUE(s.ok()) << s;
      return p;
    }
    return token;
  }
};

TEST_P(CliErrorTest, ExitsTwoWithOneErrorLine) {
  std::vector<std::string> args;
  for (const std::string& a : GetParam().args) args.push_back(Resolve(a));
  ASSERT_FALSE(HasFailure()) << "could not prepare the inputs";
  const bool writes_value = !args.empty() && args[0] == "plan";
  RunResult r = Run(args);
  ASSERT_TRUE(r.exited) << r.command << "\nkilled by signal " << r.signal << "\nstderr: " << r.err;
  EXPECT_EQ(r.exit_code, 2) << r.command << "\nstderr: " << r.err;
  const std::vector<std::string> lines = NonEmptyLines(r.err);
  ASSERT_EQ(lines.size(), 1u) << r.command << "\nstderr: '" << r.err << "'";
  EXPECT_EQ(lines[0].rfind("error: ", 0), 0u) << lines[0];
  EXPECT_GT(lines[0].size(), std::string("error: ").size() + 5) << lines[0];
  EXPECT_EQ(r.err.back(), '\n');
  if (writes_value) {
    EXPECT_FALSE(fs::exists(Path("out_value.nc"))) << "a failed plan wrote its output";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cli, CliErrorTest,
    ::testing::Values(
        ErrorCase{"PlanMissingCurrentsFile", PlanWith({}, "{missing}")},
        ErrorCase{"PlanTextFileAsCurrents", PlanWith({}, "{text}")},
        ErrorCase{"PlanNetcdfWithoutV", PlanWith({}, "{novar}")},
        ErrorCase{"PlanTargetOutsideGrid", PlanWith({{"--target", "5,5"}})},
        ErrorCase{"PlanStartBeforeData", PlanWith({{"--start", "2023-12-31T00:00:00Z"}})},
        ErrorCase{"PlanStartAfterData", PlanWith({{"--start", "2024-01-03T00:00:00Z"}})},
        ErrorCase{"PlanHorizonPastData", PlanWith({{"--start", "2024-01-01T18:00:00Z"}})},
        ErrorCase{"PlanNegativeRadius", PlanWith({{"--target-radius-km", "-5"}})},
        ErrorCase{"PlanNegativeUMax", PlanWith({{"--u-max", "-1"}})},
        ErrorCase{"PlanZeroHorizon", PlanWith({{"--horizon-hours", "0"}})},
        ErrorCase{"PlanTargetOnLand", PlanWith({}, "{land}")},
        ErrorCase{"PlanBadScheme", PlanWith({{"--scheme", "weno7"}})},
        ErrorCase{"PlanBadTimeScheme", PlanWith({{"--time-scheme", "rk9"}})},
        ErrorCase{"PlanMalformedTarget", PlanWith({{"--target", "abc"}})},
        ErrorCase{"PlanMalformedStart", PlanWith({{"--start", "yesterday"}})},
        ErrorCase{"PlanNegativeGridDeg", PlanWith({{"--grid-deg", "-0.05"}})},
        ErrorCase{"PlanZeroThreads", PlanWith({{"--threads", "0"}})},
        ErrorCase{"PlanMissingRequiredFlag",
                  {"plan", "--currents", "{zero}", "--target", "0,0", "--target-radius-km", "10",
                   "--start", kStart, "--horizon-hours", "12", "--out", "{out}"}},
        ErrorCase{"QueryMissingValueFile", QueryWith("{missing}", "0", "0", kStart)},
        ErrorCase{"QueryCurrentsFileAsValue", QueryWith("{zero}", "0", "0", kStart)},
        ErrorCase{"QueryOutsideGrid", QueryWith("{value}", "5", "0", kStart)},
        ErrorCase{"QueryTimeAfterValue", QueryWith("{value}", "0.1", "0", "2024-01-02T00:00:00Z")},
        ErrorCase{"QueryTimeBeforeValue", QueryWith("{value}", "0.1", "0", "2023-12-31T23:00:00Z")},
        ErrorCase{"QueryMalformedTime", QueryWith("{value}", "0.1", "0", "noon")},
        ErrorCase{"SynthUnknownKind",
                  {"synth", "flow", "--kind", "whirlpool", "--out", "{missing}"}},
        ErrorCase{"NoSubcommand", {}}),
    [](const ::testing::TestParamInfo<ErrorCase>& info) { return std::string(info.param.name); });

// ---- plan options ----

TEST_F(CliTest, PlanGridDegResamples) {
  const std::string currents = ZeroCurrents();
  for (const auto& [deg, text, nodes] :
       {std::tuple{0.05, "0.05", 21}, std::tuple{0.03, "0.03", 34}}) {
    SCOPED_TRACE(text);
    const std::string value = Path(std::string("grid_") + text + ".nc");
    std::vector<std::string> args = PlanArgs(currents, 24, value);
    args.push_back("--grid-deg");
    args.push_back(text);
    RunOk(args);
    absl::StatusOr<ValueFunction> vf = ReadValueNetcdf(value);
    ASSERT_TRUE(vf.ok()) << vf.status();
    EXPECT_NEAR(vf->grid().dlon_deg, deg, 1e-9);
    EXPECT_NEAR(vf->grid().dlat_deg, deg, 1e-9);
    EXPECT_EQ(vf->grid().nlon, nodes);
    EXPECT_EQ(vf->grid().nlat, nodes);
    EXPECT_NEAR(vf->grid().lon0_deg, -0.5, 1e-9);
    EXPECT_NEAR(vf->grid().lat0_deg, -0.5, 1e-9);
    JsonObject j = Query(value, 0.3, 0.2, kStart);
    const double expected = GreatCircleDistanceM(0.3, 0.2, 0, 0) - kRadiusM;
    ASSERT_EQ(j["ttr_s"].kind, JsonValue::kNumber);
    EXPECT_NEAR(j["ttr_s"].number, expected, 0.03 * expected);
  }
}

TEST_F(CliTest, PlanEverySchemeAgrees) {
  const std::string currents = ZeroCurrents();
  const double expected = GreatCircleDistanceM(0.3, 0.2, 0, 0) - kRadiusM;
  double lo = 1e300, hi = 0;
  for (const char* scheme : {"first", "eno2", "weno3", "weno5"}) {
    SCOPED_TRACE(scheme);
    const std::string value = Path(std::string("scheme_") + scheme + ".nc");
    std::vector<std::string> args = PlanArgs(currents, 24, value);
    args.push_back("--scheme");
    args.push_back(scheme);
    RunOk(args);
    absl::StatusOr<ValueFunction> vf = ReadValueNetcdf(value);
    ASSERT_TRUE(vf.ok()) << vf.status();
    EXPECT_EQ(vf->meta().spatial_scheme, scheme);
    JsonObject j = Query(value, 0.3, 0.2, kStart);
    ASSERT_EQ(j["ttr_s"].kind, JsonValue::kNumber);
    const double ttr = j["ttr_s"].number;
    EXPECT_NEAR(ttr, expected, 0.05 * expected);
    lo = std::min(lo, ttr);
    hi = std::max(hi, ttr);
  }
  EXPECT_LT(hi / lo, 1.05) << "schemes disagree: " << lo << " .. " << hi;
}

TEST_F(CliTest, PlanSingleTimeFileIsSteadyWithANote) {
  const std::string file = Path("steady.nc");
  RunOk({"synth", "flow", "--kind", "uniform", "--u-mps", "0.2", "--region", "-0.5,-0.5,0.5,0.5",
         "--resolution-deg", "0.02", "--hours", "0", "--out", file});
  const std::string value = Path("steady_value.nc");
  RunResult r = RunOk(PlanArgs(file, 12, value));
  EXPECT_NE(r.err.find("note:"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("error"), std::string::npos) << r.err;
  JsonObject j = Query(value, -0.3, 0.0, kStart);
  // Straight east with a 0.2 m/s following current.
  const double expected = (GreatCircleDistanceM(-0.3, 0, 0, 0) - kRadiusM) / 1.2;
  ASSERT_EQ(j["ttr_s"].kind, JsonValue::kNumber);
  EXPECT_NEAR(j["ttr_s"].number, expected, 0.01 * expected);
  EXPECT_LT(AngleDiffDeg(j["heading_deg"].number, 90), 1.0);
}

// A hand-made file with latitude running north to south, a 0.3/0.2 m/s current and land north
// of 0.3 N: the reader must flip rows, and the land must stay in the north.
TEST_F(CliTest, NorthToSouthLatitudeFile) {
  const std::string file = Path("north_to_south.nc");
  const std::vector<double> lat = Axis(0.5, -0.02, 51), lon = Axis(-0.5, 0.02, 51);
  ASSERT_GT(lat.front(), lat.back());
  ASSERT_NO_FATAL_FAILURE(WriteHandMadeCurrents(
      file, lat, lon, {0, 12, 24},
      [](double, double la) {
        return la > 0.29 ? Velocity{NAN, NAN} : Velocity{0.3, 0.2};
      },
      /*write_v=*/true));
  absl::StatusOr<FlowField> flow = ReadCurrents({file});
  ASSERT_TRUE(flow.ok()) << flow.status();
  EXPECT_GT(flow->grid().dlat_deg, 0);
  EXPECT_NEAR(flow->grid().lat0_deg, -0.5, 1e-9);
  EXPECT_TRUE(flow->IsLandAt(0, 0.4));
  EXPECT_FALSE(flow->IsLandAt(0, -0.4));

  const std::string value = Path("north_to_south_value.nc");
  RunOk(PlanArgs(file, 12, value));
  const double lon0 = -0.3, lat0 = -0.2;
  const double dx = (0 - lon0) * kDegToRad * kEarthRadiusM * std::cos(0.5 * lat0 * kDegToRad);
  const double dy = (0 - lat0) * kDegToRad * kEarthRadiusM;
  const double expected = test::ConstantCurrentTtr(dx, dy, kRadiusM, 1.0, 0.3, 0.2);
  ASSERT_GT(expected, 0);
  JsonObject j = Query(value, lon0, lat0, kStart);
  ASSERT_EQ(j["ttr_s"].kind, JsonValue::kNumber);
  EXPECT_NEAR(j["ttr_s"].number, expected, 0.01 * expected);
  // The south is water (reachable), the north is land.
  JsonObject south = Query(value, 0, -0.4, kStart);
  EXPECT_TRUE(south["reachable"].boolean);
  EXPECT_EQ(south["ttr_s"].kind, JsonValue::kNumber);
  JsonObject north = Query(value, 0, 0.4, kStart);
  EXPECT_FALSE(north["reachable"].boolean);
  EXPECT_EQ(north["ttr_s"].kind, JsonValue::kNull);
  EXPECT_EQ(north["thrust_fraction"].number, 0.0);
}

// ---- demo ----

TEST_F(CliTest, DemoWritesAQueryableValueFile) {
  const std::string out_dir = Path("demo");
  RunResult r = RunOk({"demo", "--out-dir", out_dir, "--threads", "1"});
  EXPECT_NE(r.out.find("arrived"), std::string::npos) << r.out;
  const std::string value = out_dir + "/demo_value.nc";
  ASSERT_TRUE(fs::exists(value));
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(r.out, m, std::regex(R"(predicted time-to-reach from \S+: ([0-9.]+) h)")))
      << r.out;
  const double predicted_h = std::stod(m[1].str());
  JsonObject j = Query(value, -91.8, 24.3, kStart);
  ASSERT_EQ(j["reachable"].kind, JsonValue::kBool);
  EXPECT_TRUE(j["reachable"].boolean);
  ASSERT_EQ(j["ttr_s"].kind, JsonValue::kNumber);
  EXPECT_NEAR(j["ttr_s"].number / 3600, predicted_h, 0.051);
  ASSERT_EQ(j["heading_deg"].kind, JsonValue::kNumber);
  EXPECT_EQ(j["thrust_fraction"].number, 1.0);
}

}  // namespace
}  // namespace hh
