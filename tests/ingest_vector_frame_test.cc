// Vectors in east/north always (issue 12): grid-relative components on rotated, polar, projected
// and lon/lat grids read back as the known eastward flow, or are refused naming the fix.
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "server/ingest/errors.h"
#include "server/ingest/reader.h"
#include "tests/ingest_layout_files.h"
#include "tests/temp_dir.h"

namespace hh {
namespace {

using namespace test;  // NOLINT: the layout builders

// ---- 3. Vectors in east/north always ----

struct P3 {
  double x, y, z;
};
P3 Unit3(double lon_deg, double lat_deg) {
  const double lo = lon_deg * kDeg, la = lat_deg * kDeg;
  return {std::cos(la) * std::cos(lo), std::cos(la) * std::sin(lo), std::sin(la)};
}

// The true angle (radians from east, counter-clockwise) of the i axis of a grid given by a smooth
// map (j, i) -> (lon, lat): a derivative by a tiny step, projected on the local east/north plane.
double TrueAxisAngle(const std::function<std::pair<double, double>(double, double)>& map, double j,
                     double i) {
  const double h = 1e-5;
  const auto [lo1, la1] = map(j, i + h);
  const auto [lo0, la0] = map(j, i - h);
  const P3 a = Unit3(lo1, la1), b = Unit3(lo0, la0);
  const P3 d{a.x - b.x, a.y - b.y, a.z - b.z};
  const auto [lo, la] = map(j, i);
  const double l = lo * kDeg, p = la * kDeg;
  const double de = -std::sin(l) * d.x + std::cos(l) * d.y;
  const double dn =
      -std::sin(p) * std::cos(l) * d.x - std::sin(p) * std::sin(l) * d.y + std::cos(p) * d.z;
  return std::atan2(dn, de);
}

// Every water node of `f` carries 1 m/s towards the east within 0.5 deg and 1 %; returns how
// many water nodes there are.
int ExpectEastward(const Forecast& f) {
  const LonLatGrid& g = f.flow.grid();
  int water = 0;
  double worst = 0;
  for (int k = 0; k < f.flow.num_times(); ++k) {
    for (int j = 0; j < g.nlat; ++j) {
      for (int i = 0; i < g.nlon; ++i) {
        if (f.flow.IsLandNode(i, j)) continue;
        water += k == 0;
        const double u = U(f, k, i, j), v = V(f, k, i, j);
        const double dir = std::atan2(v, u) / kDeg;
        worst = std::max(worst, std::abs(dir));
        EXPECT_LT(std::abs(dir), 0.5)
            << "node " << i << "," << j << " at " << g.lon_deg(i) << "," << g.lat_deg(j);
        EXPECT_NEAR(std::hypot(u, v), 1.0, 0.01) << i << "," << j;
      }
    }
  }
  std::printf("%d water nodes, worst direction error %.3g deg\n", water, worst);
  return water;
}

// A grid rotated by 30 deg near the equator (locally conformal): node (j, i) at
// d * (i cos t - j sin t, i sin t + j cos t) from (5 E, 0 N).
std::pair<double, double> Rotated30(double j, double i) {
  const double t = 30 * kDeg, d = 0.1;
  const double x = d * (i * std::cos(t) - j * std::sin(t));
  const double y = d * (i * std::sin(t) + j * std::cos(t));
  return {5 + x / std::cos(y * kDeg), y};
}

// 1 m/s east as components along the grid's axes: cos(a), -sin(a) for an i axis a from east.
File EastwardOnGrid(const std::function<std::pair<double, double>(double, double)>& map, int ny,
                    int nx, const std::string& u_std, const std::string& v_std) {
  auto angle = [&](int j, int i) { return TrueAxisAngle(map, j, i); };
  return CurvilinearFile(
      2, ny, nx, [&](int j, int i) { return map(j, i); },
      [&](int, int j, int i) { return std::cos(angle(j, i)); },
      [&](int, int j, int i) { return -std::sin(angle(j, i)); }, u_std, v_std);
}

TEST(IngestLayoutsTest, GridRelativeOnARotatedGridReadsEastward) {
  const File f = EastwardOnGrid(Rotated30, 16, 20, "sea_water_x_velocity", "sea_water_y_velocity");
  absl::StatusOr<Forecast> r = ReadForecast({Write("rot30", f)}, {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GT(ExpectEastward(*r), 100);
  EXPECT_EQ(Meta(*r, "ingest.vector_rotation"), "grid-relative, rotated by the grid direction");
  // Without the rotation the field would point 30 deg south of east.
  ReadOptions as_is;
  as_is.vector_frame = "east-north";
  absl::StatusOr<Forecast> wrong = ReadForecast({Write("rot30b", f)}, as_is);
  ASSERT_TRUE(wrong.ok()) << wrong.status();
  const LonLatGrid& g = wrong->flow.grid();
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 0; i < g.nlon; ++i) {
      if (wrong->flow.IsLandNode(i, j)) continue;
      ASSERT_NEAR(std::atan2(V(*wrong, 0, i, j), U(*wrong, 0, i, j)) / kDeg, -30, 0.5);
    }
  }
}

TEST(IngestLayoutsTest, RomsAngleRotatesComponentsWithoutStandardNames) {
  // ROMS/CROCO: u, v along xi/eta, no standard_name, `angle` (radians) from east to xi. The
  // angle says 40 deg although the coordinates are those of the 30 deg grid: the variable wins.
  const int ny = 16, nx = 20;
  const double a = 40 * kDeg;
  File f = CurvilinearFile(
      1, ny, nx, [](int j, int i) { return Rotated30(j, i); },
      [a](int, int, int) { return std::cos(a); }, [a](int, int, int) { return -std::sin(a); }, "",
      "");
  Var angle = MakeVar("angle", {"y", "x"}, {{"units", "radians"}});
  angle.values.assign(ny * nx, a);
  f.vars.push_back(angle);
  absl::StatusOr<Forecast> r = ReadForecast({Write("roms_angle", f)}, {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GT(ExpectEastward(*r), 100);
  EXPECT_EQ(Meta(*r, "ingest.vector_rotation"), "grid-relative, rotated by 'angle'");
}

// A polar grid (azimuthal equidistant about the North Pole), 50 km cells, 80.4 .. 88.2 N: node
// (j, i) at x = -400 + 50 i km, y = -1000 + 50 j km from the pole.
std::pair<double, double> Polar(double j, double i) {
  const double r_km = 6371.0088, x = -400 + 50 * i, y = -1000 + 50 * j;
  return {std::atan2(y, x) / kDeg, 90 - std::hypot(x, y) / r_km / kDeg};
}

TEST(IngestLayoutsTest, GridRelativeNearThePoleReadsEastward) {
  const File f = EastwardOnGrid(Polar, 17, 17, "x_sea_water_velocity", "y_sea_water_velocity");
  // The grid's i axis turns through more than 100 deg from east along its northern row.
  EXPECT_GT(std::abs(TrueAxisAngle(Polar, 16, 0) - TrueAxisAngle(Polar, 16, 16)) / kDeg, 100);
  absl::StatusOr<Forecast> r = ReadForecast({Write("polar", f)}, {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GT(ExpectEastward(*r), 50);
  int north = 0;  // water nodes above 86 N, where the grid turns fastest
  const LonLatGrid& g = r->flow.grid();
  for (int j = 0; j < g.nlat; ++j) {
    for (int i = 0; i < g.nlon; ++i) north += g.lat_deg(j) > 86 && !r->flow.IsLandNode(i, j);
  }
  EXPECT_GT(north, 0);
}

TEST(IngestLayoutsTest, ProjectedXYInKmBesideLonLatReadsEastward) {
  // Polar stereographic style (OpenDrift): 1-D x/y in km with axis X/Y (once taken for lon/lat
  // degrees), 2-D lon/lat, x_/y_ components.
  File f = EastwardOnGrid(Polar, 17, 17, "x_sea_water_velocity", "y_sea_water_velocity");
  Var x = MakeVar("x", {"x"}, {{"units", "km"}, {"axis", "X"}});
  Var y = MakeVar("y", {"y"}, {{"units", "km"}, {"axis", "Y"}});
  for (int i = 0; i < 17; ++i) x.values.push_back(-400 + 50 * i);
  for (int j = 0; j < 17; ++j) y.values.push_back(-1000 + 50 * j);
  x.text["standard_name"] = "projection_x_coordinate";
  f.vars.push_back(x);
  f.vars.push_back(y);
  absl::StatusOr<Forecast> r = ReadForecast({Write("polar_xy", f)}, {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GT(r->flow.grid().lat0_deg, 80.0);  // real latitudes, not kilometres
  EXPECT_GT(ExpectEastward(*r), 50);
}

TEST(IngestLayoutsTest, ProjectedXYBesideLonLatWithADecreasingYAxisReadsEastward) {
  // As above, stored north to south: row j holds y = -200 - 50 j km. CF's y_ component points
  // to increasing y (up the projection), which is against the j index here: without honouring
  // that, v comes out mirrored (the flow 2 x (axis angle) off east).
  const auto flipped = [](double j, double i) { return Polar(16 - j, i); };
  File f = EastwardOnGrid(flipped, 17, 17, "x_sea_water_velocity", "y_sea_water_velocity");
  // EastwardOnGrid writes v as the component 90 deg counter-clockwise of the i axis: +y here.
  Var x = MakeVar("x", {"x"}, {{"units", "km"}, {"axis", "X"}});
  Var y = MakeVar("y", {"y"}, {{"units", "km"}, {"axis", "Y"}});
  for (int i = 0; i < 17; ++i) x.values.push_back(-400 + 50 * i);
  for (int j = 0; j < 17; ++j) y.values.push_back(-1000 + 50 * (16 - j));
  f.vars.push_back(x);
  f.vars.push_back(y);
  absl::StatusOr<Forecast> r = ReadForecast({Write("polar_xy_down", f)}, {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GT(ExpectEastward(*r), 50);
}

TEST(IngestLayoutsTest, GridRelativeOnALonLatGridIsEastNorthInAnyStorageOrder) {
  // x_/y_ components on a 1-D lon/lat grid stored north to south: CF's y component is positive
  // towards increasing latitude, so 0.2 north stays 0.2 north (no mirroring).
  File f = RegularFile(
      2, 4, 3, [](int, int, int) { return 0.3; }, [](int, int j, int) { return 0.2 + 0.01 * j; });
  std::reverse(f.vars[1].values.begin(), f.vars[1].values.end());  // lat 40.3 .. 40.0
  f.vars[3].text["standard_name"] = "x_sea_water_velocity";
  f.vars[4].text["standard_name"] = "y_sea_water_velocity";
  absl::StatusOr<Forecast> r = ReadForecast({Write("ns_grid", f)}, {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_NEAR(U(*r, 1, 0, 0), 0.3, 1e-6);
  EXPECT_NEAR(V(*r, 1, 0, 0), 0.23, 1e-6);  // southern row = file row 3
  EXPECT_NEAR(V(*r, 1, 0, 3), 0.20, 1e-6);
}

TEST(IngestLayoutsTest, CurvilinearWithoutAFrameIsRefusedNamingTheFix) {
  const File f = CurvilinearFile(
      1, 16, 20, [](int j, int i) { return Rotated30(j, i); }, [](int, int, int) { return 0.5; },
      [](int, int, int) { return 0.1; }, "", "");
  const std::string path = Write("no_frame", f);
  absl::StatusOr<Forecast> r = ReadForecast({path}, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(IngestReasonName(r.status()), "UNSUPPORTED");
  EXPECT_NE(r.status().message().find("--vector-frame"), std::string::npos) << r.status();
  EXPECT_NE(r.status().message().find("standard_name"), std::string::npos) << r.status();
  ReadOptions grid;
  grid.vector_frame = "grid";
  EXPECT_TRUE(ReadForecast({path}, grid).ok());
}

}  // namespace
}  // namespace hh
