// Staggering detected from the coordinates, C-grids onto T points, and readable CF (names and
// unit attributes in any case, spacing tolerance) through ReadForecast (issue 12).
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "server/ingest/errors.h"
#include "server/ingest/reader.h"
#include "tests/cli_util.h"
#include "tests/ingest_layout_files.h"
#include "tests/temp_dir.h"

namespace hh {
namespace {

using namespace test;  // NOLINT: the layout builders

// ---- 4. Staggering detected from the coordinates ----

// NEMO-style U and V on the same dimensions (y, x) but on their own coordinates: nav_lon_u/
// nav_lat_u and nav_lon_v/nav_lat_v, `offset` cells apart.
File TwoPointFile(double offset) {
  const int ny = 6, nx = 8;
  File f = CurvilinearFile(
      1, ny, nx, [](int j, int i) { return std::make_pair(10 + 0.25 * i, 50 + 0.25 * j); },
      [](int, int, int) { return 0.5; }, [](int, int, int) { return 0.0; },
      "eastward_sea_water_velocity", "northward_sea_water_velocity");
  f.vars[1].name = "nav_lat_u";
  f.vars[2].name = "nav_lon_u";
  Var lat_v = f.vars[1], lon_v = f.vars[2];
  lat_v.name = "nav_lat_v";
  lon_v.name = "nav_lon_v";
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      f.vars[2].values[j * nx + i] += 0.25 * offset;  // U points: half a cell east
      lat_v.values[j * nx + i] += 0.25 * offset;      // V points: half a cell north
    }
  }
  f.vars.push_back(lat_v);
  f.vars.push_back(lon_v);
  f.vars[3].text["coordinates"] = "nav_lon_u nav_lat_u";
  f.vars[4].text["coordinates"] = "nav_lon_v nav_lat_v";
  return f;
}

TEST(IngestLayoutsTest, RomsStaggeredDimensionsNameTheWayOut) {
  // ROMS: u(time, eta_u, xi_u), v(time, eta_v, xi_v).
  File f;
  f.dims = {{"time", 1}, {"eta_u", 3}, {"xi_u", 3}, {"eta_v", 2}, {"xi_v", 4}};
  f.vars = {TimeVar(1), MakeVar("u", {"time", "eta_u", "xi_u"}),
            MakeVar("v", {"time", "eta_v", "xi_v"})};
  f.vars[1].values.assign(9, 0.1);
  f.vars[2].values.assign(8, 0.1);
  absl::StatusOr<Forecast> r = ReadForecast({Write("roms_cgrid", f)}, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(IngestReasonName(r.status()), "STAGGERED_GRID");
  EXPECT_NE(r.status().message().find("--u-var/--v-var"), std::string::npos) << r.status();
  EXPECT_NE(r.status().message().find("interpolate u and v onto one set of points"),
            std::string::npos)
      << r.status();
}

TEST(IngestLayoutsTest, HalfCellOffsetCoordinatesAreAStaggeredGrid) {
  absl::StatusOr<Forecast> r = ReadForecast({Write("cgrid", TwoPointFile(0.5))}, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(IngestReasonName(r.status()), "STAGGERED_GRID");
  const std::string m(r.status().message());
  EXPECT_NE(m.find("unsupported: staggered C-grid"), std::string::npos) << m;
  EXPECT_NE(m.find("nav_lon_u/nav_lat_u"), std::string::npos) << m;
  EXPECT_NE(m.find("nav_lon_v/nav_lat_v"), std::string::npos) << m;
  EXPECT_NE(m.find("0.125 deg"), std::string::npos) << m;
  // Two copies of the same coordinates are collocated: accepted, flow as written.
  absl::StatusOr<Forecast> same = ReadForecast({Write("cgrid0", TwoPointFile(0.0))}, {});
  ASSERT_TRUE(same.ok()) << same.status();
  EXPECT_NEAR(U(*same, 0, 2, 2), 0.5, 1e-6);
}

// NEMO-style C-grid in one file: T points nav_lon/nav_lat (0.25 deg), U points half a cell east,
// V points half a cell north; u = 0.2 + 0.1 (lon - 10), v = -0.1 + 0.05 (lat - 50) on their own
// points, and land T cells (j 3..4, i 5..6) whose faces are 0 (umask = tmask(i) tmask(i+1)).
TEST(IngestLayoutsTest, NemoCGridWithTPointsIsAveragedOntoTheTPoints) {
  // sd = +1: NEMO (U east of T, V north of T); sd = -1: faces on the west/south sides.
  for (const int sd : {1, -1}) {
    SCOPED_TRACE(sd);
    const int ny = 8, nx = 10;
    auto land = [](int j, int i) { return j >= 3 && j <= 4 && i >= 5 && i <= 6; };
    auto t = [](double j, double i) { return std::make_pair(10 + 0.25 * i, 50 + 0.25 * j); };
    auto fu = [](double lon) { return 0.2 + 0.1 * (lon - 10); };
    auto fv = [](double lat) { return -0.1 + 0.05 * (lat - 50); };
    File f = CurvilinearFile(
        1, ny, nx, [&](int j, int i) { return t(j, i); },
        [&](int, int j, int i) {
          return land(j, i) || land(j, i + sd) ? 0.0 : fu(t(j, i + 0.5 * sd).first);
        },
        [&](int, int j, int i) {
          return land(j, i) || land(j + sd, i) ? 0.0 : fv(t(j + 0.5 * sd, i).second);
        },
        "eastward_sea_water_velocity", "northward_sea_water_velocity");
    Var pts[4] = {MakeVar("nav_lon_u", {"y", "x"}, {{"units", "degrees_east"}}),
                  MakeVar("nav_lat_u", {"y", "x"}, {{"units", "degrees_north"}}),
                  MakeVar("nav_lon_v", {"y", "x"}, {{"units", "degrees_east"}}),
                  MakeVar("nav_lat_v", {"y", "x"}, {{"units", "degrees_north"}})};
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        pts[0].values.push_back(t(j, i + 0.5 * sd).first);
        pts[1].values.push_back(t(j, i + 0.5 * sd).second);
        pts[2].values.push_back(t(j + 0.5 * sd, i).first);
        pts[3].values.push_back(t(j + 0.5 * sd, i).second);
      }
    }
    for (const Var& p : pts) f.vars.push_back(p);
    f.vars[3].text["coordinates"] = "nav_lon_u nav_lat_u";
    f.vars[4].text["coordinates"] = "nav_lon_v nav_lat_v";
    absl::StatusOr<Forecast> r = ReadForecast({Write("cgrid" + std::to_string(sd + 1), f)}, {});
    ASSERT_TRUE(r.ok()) << r.status();
    const LonLatGrid& g = r->flow.grid();
    EXPECT_NEAR(g.lon0_deg, 10, 1e-9);  // the T points' grid
    EXPECT_NEAR(g.lat0_deg, 50, 1e-9);
    EXPECT_NEAR(g.dlon_deg, 0.25, 1e-9);
    EXPECT_NE(Meta(*r, "ingest.destaggered").find("nav_lon/nav_lat"), std::string::npos);
    // Ocean T points carry the field at the T point (not at a face, 0.0125 m/s off).
    for (const auto& [i, j] : {std::pair{2, 6}, std::pair{7, 2}, std::pair{3, 2}}) {
      SCOPED_TRACE(testing::Message() << i << "," << j);
      ASSERT_FALSE(r->flow.IsLandNode(i, j));
      EXPECT_NEAR(U(*r, 0, i, j), fu(t(j, i).first), 1e-6);
      EXPECT_NEAR(V(*r, 0, i, j), fv(t(j, i).second), 1e-6);
    }
    // Land T cells (all faces 0) are land; so is the edge column without its second face.
    EXPECT_TRUE(r->flow.IsLandNode(5, 3));
    EXPECT_TRUE(r->flow.IsLandNode(6, 4));
    EXPECT_TRUE(r->flow.IsLandNode(sd > 0 ? 0 : nx - 1, 5));
  }
}

// ---- 5. Readable CF ----

TEST(IngestLayoutsTest, NamesAndUnitAttributesInAnyCase) {
  for (const auto& [u_name, v_name] : {std::pair<std::string, std::string>{"U", "V"},
                                       std::pair<std::string, std::string>{"UVEL", "VVEL"}}) {
    SCOPED_TRACE(u_name);
    File f = RegularFile(
        2, 3, 4, [](int, int, int) { return 50.0; }, [](int, int, int) { return -20.0; });
    f.vars[0].text = {{"Unit", "hours since 2024-01-01"}};  // time
    f.vars[3].name = u_name;
    f.vars[4].name = v_name;
    for (int c : {3, 4}) f.vars[c].text = {{"UNITS", "cm/s"}};  // no standard_name
    absl::StatusOr<Forecast> r = ReadForecast({Write("case_" + u_name, f)}, {});
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_NEAR(U(*r, 1, 2, 1), 0.5, 1e-6);  // cm/s understood from UNITS
    EXPECT_NEAR(V(*r, 1, 2, 1), -0.2, 1e-6);
    EXPECT_DOUBLE_EQ(r->flow.times_unix_s()[1] - r->flow.times_unix_s()[0], 3 * 3600.0);
    EXPECT_DOUBLE_EQ(r->flow.times_unix_s()[0], 1704067200);  // 2024-01-01T00:00:00Z from "Unit"
  }
}

// A mean field: u(lat, lon) = 0.4, v(lat, lon) = -0.1 m/s on 3 x 4 nodes from (10 E, 40 N) by
// 0.1 deg, with no time variable at all; optionally with east/north standard names.
File MeanFieldFile(const std::string& u_name, const std::string& v_name, bool standard_names) {
  File f;
  f.dims = {{"lat", 3}, {"lon", 4}};
  Var lat = MakeVar("lat", {"lat"}, {{"units", "degrees_north"}});
  Var lon = MakeVar("lon", {"lon"}, {{"units", "degrees_east"}});
  for (int j = 0; j < 3; ++j) lat.values.push_back(40 + 0.1 * j);
  for (int i = 0; i < 4; ++i) lon.values.push_back(10 + 0.1 * i);
  Var u = MakeVar(u_name, {"lat", "lon"}, {{"units", "m/s"}});
  Var v = MakeVar(v_name, {"lat", "lon"}, {{"units", "m/s"}});
  if (standard_names) {
    u.text["standard_name"] = "eastward_sea_water_velocity";
    v.text["standard_name"] = "northward_sea_water_velocity";
  }
  u.values.assign(12, 0.4);
  v.values.assign(12, -0.1);
  f.vars = {lat, lon, u, v};
  return f;
}

TEST(IngestLayoutsTest, TimeUnitsAndOriginOverrides) {
  constexpr double kMar1 = 1709251200;  // 2024-03-01T00:00:00Z
  // Units "unknown": refused naming the override; --time-units decodes the steps (0, 3 h).
  File f = RegularFile(
      2, 3, 4, [](int, int, int) { return 0.5; }, [](int, int, int) { return 0.0; });
  f.vars[0].text = {{"units", "unknown"}};
  const std::string unknown = Write("time_unknown", f);
  absl::StatusOr<Forecast> bad = ReadForecast({unknown}, {});
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(IngestReasonName(bad.status()), "BAD_TIME");
  EXPECT_NE(bad.status().message().find("--time-units"), std::string::npos) << bad.status();
  absl::StatusOr<Forecast> r = ReadForecast({unknown}, {.time_units = "hours since 2024-03-01"});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->flow.times_unix_s(), (std::vector<double>{kMar1, kMar1 + 3 * 3600.0}));
  // A wrong origin ("days since 0001-01-01", values 0 and 1): --time-origin keeps the days.
  f.vars[0].text = {{"units", "days since 0001-01-01"}};
  f.vars[0].values = {0, 1};
  const std::string wrong = Write("time_origin", f);
  absl::StatusOr<Forecast> o = ReadForecast({wrong}, {.time_origin_unix_s = kMar1});
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->flow.times_unix_s(), (std::vector<double>{kMar1, kMar1 + 86400.0}));
  // A unit word alone ("hours") with an origin.
  f.vars[0].text = {{"units", "hours"}};
  absl::StatusOr<Forecast> w = ReadForecast({Write("time_word", f)}, {.time_origin_unix_s = kMar1});
  ASSERT_TRUE(w.ok()) << w.status();
  EXPECT_EQ(w->flow.times_unix_s(), (std::vector<double>{kMar1, kMar1 + 3600.0}));
}

TEST(IngestLayoutsTest, NoTimeAxisTakesTheValidTimeAndIsSteady) {
  const File f = MeanFieldFile("u", "v", true);
  const std::string path = Write("no_time", f);
  absl::StatusOr<Forecast> bad = ReadForecast({path}, {});
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(IngestReasonName(bad.status()), "BAD_TIME");
  EXPECT_NE(bad.status().message().find("--valid-time"), std::string::npos) << bad.status();
  absl::StatusOr<Forecast> r = ReadForecast({path}, {.valid_time_unix_s = 1709251200});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->flow.steady());
  EXPECT_EQ(r->flow.times_unix_s(), std::vector<double>{1709251200});
  EXPECT_NEAR(U(*r, 0, 2, 1), 0.4, 1e-6);
  EXPECT_NEAR(V(*r, 0, 2, 1), -0.1, 1e-6);
}

TEST(IngestLayoutsTest, RegularSpacingToleranceIsRelativeToTheSpacing) {
  // 1/12 deg latitudes from float32 arithmetic, stored as float64: node 5 is 1.1e-5 deg off (the
  // issue's 48.083344 for 48.083333); accepted. 1 % of a cell off is not a regular grid.
  for (const double err : {1.1e-5, 0.01 / 12}) {
    SCOPED_TRACE(err);
    File f = RegularFile(
        1, 9, 4, [](int, int, int) { return 0.3; }, [](int, int, int) { return 0.0; });
    for (int j = 0; j < 9; ++j) f.vars[1].values[j] = 48 + j / 12.0 + (j == 5 ? err : 0.0);
    absl::StatusOr<Forecast> r = ReadForecast({Write("spacing", f)}, {});
    if (err < 1e-4) {
      ASSERT_TRUE(r.ok()) << r.status();
      EXPECT_NEAR(r->flow.grid().dlat_deg, 1 / 12.0, 1e-12);
      EXPECT_NEAR(r->flow.grid().lat0_deg, 48, 1e-12);
    } else {
      ASSERT_FALSE(r.ok());
      EXPECT_NE(r.status().message().find("not regularly spaced"), std::string::npos);
    }
  }
}

TEST(IngestLayoutsTest, UnstructuredMeshIsRefusedAsSuch) {
  // FESOM-style: u(time, nod2), lon(nod2), lat(nod2).
  File f;
  const int n = 12;
  f.dims = {{"time", 1}, {"nod2", n}};
  f.vars.push_back(TimeVar(1));
  Var lon = MakeVar("lon", {"nod2"}, {{"units", "degrees_east"}});
  Var lat = MakeVar("lat", {"nod2"}, {{"units", "degrees_north"}});
  Var u = MakeVar("u", {"time", "nod2"}, {{"units", "m/s"}});
  Var v = MakeVar("v", {"time", "nod2"}, {{"units", "m/s"}});
  for (int q = 0; q < n; ++q) {
    lon.values.push_back(q * 0.37);
    lat.values.push_back(50 + q * 0.21);
    u.values.push_back(0.1);
    v.values.push_back(0.0);
  }
  f.vars = {f.vars[0], lon, lat, u, v};
  absl::StatusOr<Forecast> r = ReadForecast({Write("fesom", f)}, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(IngestReasonName(r.status()), "UNSUPPORTED");
  EXPECT_NE(r.status().message().find("unsupported: unstructured mesh (FESOM, ADCIRC"),
            std::string::npos)
      << r.status();
}

class IngestTimeCliTest : public test::CliFixture {};

TEST_F(IngestTimeCliTest, ValidTimeAndTimeUnitsFlags) {
  const File f = MeanFieldFile("uo", "vo", false);
  const std::string file = Path("mean.nc");
  WriteFile(file, f);
  test::RunResult no = Run({"ingest", file, "--data-dir", Path("d")});
  EXPECT_TRUE(no.exited && no.exit_code == 2) << no.err;
  EXPECT_NE(no.err.find("--valid-time"), std::string::npos) << no.err;
  test::RunResult bad_flag =
      Run({"ingest", file, "--data-dir", Path("d"), "--time-units", "fortnights since x"});
  EXPECT_TRUE(bad_flag.exited && bad_flag.exit_code == 2) << bad_flag.err;
  EXPECT_NE(bad_flag.err.find("--time-units"), std::string::npos) << bad_flag.err;
  test::RunResult ok =
      RunOk({"ingest", file, "--data-dir", Path("d"), "--valid-time", "2024-03-01T00:00:00Z"});
  const std::string id = ok.out.substr(0, ok.out.find(' '));
  test::RunResult show = RunOk({"forecasts", "show", id, "--data-dir", Path("d")});
  EXPECT_NE(show.out.find("valid 2024-03-01T00:00:00Z .. 2024-03-01T00:00:00Z"), std::string::npos)
      << show.out;
  EXPECT_NE(show.out.find("held steady"), std::string::npos) << show.out;
}

}  // namespace
}  // namespace hh
