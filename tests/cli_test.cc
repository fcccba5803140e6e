// End-to-end tests of the `hitchhike` binary as external scripts drive it: flag names, exit codes,
// the single "error:" line on stderr, and the JSON keys of `query --json` are a contract. Here:
// synth flow, the error cases, demo; plan + query in cli_plan_test.cc (fixture:
// cli_plan_fixture.h).

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "server/ingest/netcdf/netcdf_currents.h"
#include "server/ingest/netcdf/netcdf_value.h"
#include "server/ingest/reader.h"
#include "server/planning/flow/flow_field.h"
#include "server/planning/geo/lonlat_grid.h"
#include "server/planning/hj/value_function.h"
#include "tests/cli_plan_fixture.h"
#include "tests/cli_util.h"
#include "tests/test_util.h"

namespace hh {
namespace {

namespace fs = std::filesystem;

constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();

using test::Axis;
using test::CliTest;
using test::JsonObject;
using test::JsonValue;
using test::kStart;
using test::kT0;
using test::NonEmptyLines;
using test::RunResult;
using test::WriteHandMadeCurrents;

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
