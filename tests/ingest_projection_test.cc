// Projected and rotated grids without 2-D lon/lat (CF grid_mapping) and POP files: the projection
// maths against published and hand-computed points, and known flows (1 m/s true east) read back
// as eastward everywhere with the right speed and land.
#include <cmath>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "server/ingest/errors.h"
#include "server/ingest/grid_reader.h"
#include "server/ingest/projection.h"
#include "server/ingest/reader.h"
#include "tests/cli_util.h"
#include "tests/ingest_projection_files.h"

namespace hh {
namespace {

using ingest::MakeProjection;
using ingest::MappingParams;
using test::kDeg;

ingest::Projection Make(const MappingParams& p) {
  absl::StatusOr<ingest::Projection> proj = MakeProjection(p);
  EXPECT_TRUE(proj.ok()) << proj.status();
  return *proj;
}

void ExpectRoundTrip(const ingest::Projection& p, double lon, double lat) {
  const auto [x, y] = p.Forward(lon, lat);
  const auto [lon2, lat2] = p.Inverse(x, y);
  EXPECT_NEAR(lat2, lat, 1e-8) << lon << " " << lat;
  EXPECT_NEAR(std::remainder(lon2 - lon, 360.0), 0, 1e-8) << lon << " " << lat;
}

// Snyder (1987), USGS PP 1395, numerical example for the ellipsoidal polar stereographic
// (International ellipsoid, south pole, true scale at 71 S, lon0 100 W): (150 E, 75 S) is at
// x = -1 540 033.6 m, y = -560 526.4 m.
TEST(ProjectionTest, PolarStereographicMatchesSnydersEllipsoidExample) {
  MappingParams p;
  p.name = "polar_stereographic";
  p.semi_major_m = 6378388.0;
  p.inverse_flattening = 297.0;
  p.origin_latitude_deg = -90;
  p.standard_parallel_deg = {-71};
  p.central_longitude_deg = -100;
  const ingest::Projection proj = Make(p);
  const auto [x, y] = proj.Forward(150, -75);
  EXPECT_NEAR(x, -1540033.6, 1.0);
  EXPECT_NEAR(y, -560526.4, 1.0);
  const auto [lon, lat] = proj.Inverse(-1540033.6, -560526.4);
  EXPECT_NEAR(lon, 150, 1e-5);
  EXPECT_NEAR(lat, -75, 1e-5);
  for (double lat2 : {-89.5, -80.0, -60.0, -30.0}) {
    for (double lon2 : {-179.0, -100.0, 0.0, 45.0, 170.0}) ExpectRoundTrip(proj, lon2, lat2);
  }
}

// On the sphere with scale 1 at the pole, rho = 2 R tan(45 - lat / 2): 60 N, 90 deg east of
// lon0 is at (rho, 0); on lon0 at (0, -rho); the opposite meridian at (0, +rho).
TEST(ProjectionTest, PolarStereographicSphereByHand) {
  MappingParams p;
  p.name = "polar_stereographic";
  p.earth_radius_m = 6371000;
  p.origin_latitude_deg = 90;
  p.central_longitude_deg = -45;
  p.false_easting_m = 1000;
  const ingest::Projection proj = Make(p);
  const double rho = 2 * 6371000 * std::tan(15 * kDeg);
  auto [x, y] = proj.Forward(45, 60);
  EXPECT_NEAR(x, 1000 + rho, 1e-3);
  EXPECT_NEAR(y, 0, 1e-3);
  std::tie(x, y) = proj.Forward(-45, 60);
  EXPECT_NEAR(x, 1000, 1e-3);
  EXPECT_NEAR(y, -rho, 1e-3);
  const auto [lon, lat] = proj.Inverse(1000, rho);
  EXPECT_NEAR(lon, 135, 1e-9);
  EXPECT_NEAR(lat, 60, 1e-9);
}

// Snyder's ellipsoidal Lambert conformal conic example (Clarke 1866, parallels 33 and 45 N,
// origin 23 N 96 W): (75 W, 35 N) is at x = 1 894 410.9 m, y = 1 564 649.5 m.
TEST(ProjectionTest, LambertMatchesSnydersEllipsoidExample) {
  MappingParams p;
  p.name = "lambert_conformal_conic";
  p.semi_major_m = 6378206.4;
  p.semi_minor_m = 6378206.4 * std::sqrt(1 - 0.00676866);
  p.standard_parallel_deg = {33, 45};
  p.origin_latitude_deg = 23;
  p.central_longitude_deg = -96;
  const ingest::Projection proj = Make(p);
  const auto [x, y] = proj.Forward(-75, 35);
  EXPECT_NEAR(x, 1894410.9, 1.0);
  EXPECT_NEAR(y, 1564649.5, 1.0);
  for (double lat : {0.0, 23.0, 50.0, 80.0}) {
    for (double lon : {-170.0, -96.0, -10.0}) ExpectRoundTrip(proj, lon, lat);
  }
  // One standard parallel: the origin maps to the false origin.
  p.standard_parallel_deg = {45};
  p.origin_latitude_deg = 45;
  p.false_easting_m = 500;
  p.false_northing_m = 700;
  const ingest::Projection one = Make(p);
  const auto [x0, y0] = one.Forward(-96, 45);
  EXPECT_NEAR(x0, 500, 1e-6);
  EXPECT_NEAR(y0, 700, 1e-6);
}

// EURO-CORDEX EUR-11: pole at (162 W, 39.25 N); the rotated origin is at (18 E, 50.75 N), the
// rotated pole at the pole, and the true north pole at rotated (0, 39.25).
TEST(ProjectionTest, RotatedPoleKnownPoints) {
  MappingParams p;
  p.name = "rotated_latitude_longitude";
  p.pole_latitude_deg = 39.25;
  p.pole_longitude_deg = -162;
  const ingest::Projection proj = Make(p);
  auto [lon, lat] = proj.Inverse(0, 0);
  EXPECT_NEAR(lon, 18, 1e-9);
  EXPECT_NEAR(lat, 50.75, 1e-9);
  std::tie(lon, lat) = proj.Inverse(37, 90);
  EXPECT_NEAR(lon, -162, 1e-6);
  EXPECT_NEAR(lat, 39.25, 1e-9);
  auto [rx, ry] = proj.Forward(123, 90);
  EXPECT_NEAR(rx, 0, 1e-6);
  EXPECT_NEAR(ry, 39.25, 1e-9);
  // Rotated (0, -10) lies 10 deg south of the origin on the great circle through the pole.
  std::tie(lon, lat) = proj.Inverse(0, -10);
  EXPECT_NEAR(lon, 18, 1e-9);
  EXPECT_NEAR(lat, 40.75, 1e-9);
  for (double la : {-60.0, 0.0, 45.0, 70.0}) {
    for (double lo : {-150.0, 0.0, 18.0, 100.0}) ExpectRoundTrip(proj, lo, la);
  }
}

TEST(ProjectionTest, UnknownMappingNamesTheSupportedOnes) {
  MappingParams p;
  p.name = "transverse_mercator";
  absl::StatusOr<ingest::Projection> proj = MakeProjection(p);
  ASSERT_FALSE(proj.ok());
  EXPECT_NE(proj.status().message().find("polar_stereographic"), std::string::npos);
}

std::vector<double> Range(double from, double to, double step) {
  std::vector<double> out;
  const int n = static_cast<int>(std::lround((to - from) / step));
  for (int k = 0; k <= n; ++k) out.push_back(from + k * step);
  return out;
}

test::MappedSpec PolarSpec() {
  test::MappedSpec s;
  s.mapping_text = {{"grid_mapping_name", "polar_stereographic"}};
  s.mapping_num = {{"straight_vertical_longitude_from_pole", {-45}},
                   {"latitude_of_projection_origin", {90}},
                   {"standard_parallel", {70}},
                   {"semi_major_axis", {6378137}},
                   {"inverse_flattening", {298.257223563}}};
  s.x = Range(-2000, 2000, 50);   // km, across the pole
  s.y = Range(2000, -2000, -50);  // decreasing, as many products store it
  s.x_units = s.y_units = "km";
  s.to_projection = 1000;
  // Land: a block around 90 E, 72 N.
  s.land = [](double lon, double lat) {
    return std::abs(std::remainder(lon - 90, 360.0)) < 15 && lat > 68 && lat < 76;
  };
  return s;
}

TEST(IngestProjectionTest, PolarStereographicEastwardEverywhereWithLand) {
  const std::string path = test::WriteMappedFile("polar", PolarSpec());
  absl::StatusOr<Forecast> f = ReadForecast({path}, {});
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_GT(test::ExpectEastward(*f, 0), 1000);
  test::ExpectEastward(*f, 1);
  EXPECT_NE(test::Meta(*f, "ingest.grid_mapping").find("polar_stereographic"), std::string::npos);
  EXPECT_NE(test::Meta(*f, "ingest.vector_rotation"), "");
  // Ocean all around the pole at 80 N and 88.5 N (no gap at the longitude seam), land at 90 E.
  const std::vector<uint8_t>& land = f->flow.land_mask();
  for (double lon = -180; lon < 180; lon += 5) {
    for (double lat : {80.0, 88.5}) {
      const int q = test::NodeNear(*f, lon, lat);
      ASSERT_GE(q, 0) << lon << " " << lat;
      EXPECT_FALSE(land[q]) << lon << " " << lat;
    }
  }
  const int dry = test::NodeNear(*f, 90, 72);
  ASSERT_GE(dry, 0);
  EXPECT_TRUE(land[dry]);
  // Native spacing: 50 km is 0.45 deg of latitude; the default is no coarser.
  EXPECT_LE(f->flow.grid().dlat_deg, 0.46);
  EXPECT_GT(f->flow.grid().dlat_deg, 0.2);
}

TEST(IngestProjectionTest, ComponentsWithoutStandardNameAreJudgedByTheirNamesOrRefused) {
  // u/v say nothing: refused naming --vector-frame; with it, read east.
  test::MappedSpec s = PolarSpec();
  s.u_std = s.v_std = "";
  const std::string plain = test::WriteMappedFile("polar_nostd", s);
  absl::StatusOr<Forecast> refused = ReadForecast({plain}, {});
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(IngestReasonName(refused.status()), "UNSUPPORTED");
  EXPECT_NE(refused.status().message().find("polar_stereographic grid_mapping have no "
                                            "standard_name"),
            std::string::npos)
      << refused.status();
  EXPECT_NE(refused.status().message().find("--vector-frame grid"), std::string::npos);
  ReadOptions grid;
  grid.vector_frame = "grid";
  absl::StatusOr<Forecast> with_flag = ReadForecast({plain}, grid);
  ASSERT_TRUE(with_flag.ok()) << with_flag.status();
  EXPECT_GT(test::ExpectEastward(*with_flag, 0), 1000);
  // x_/y_ names on a grid_mapping grid are along the projection's axes: read east, noted.
  s.u_name = "x_velocity";
  s.v_name = "y_velocity";
  ReadOptions names;  // names the readers do not know, given with --u-var/--v-var
  names.u_var = s.u_name;
  names.v_var = s.v_name;
  absl::StatusOr<Forecast> named =
      ReadForecast({test::WriteMappedFile("polar_xy_names", s)}, names);
  ASSERT_TRUE(named.ok()) << named.status();
  EXPECT_GT(test::ExpectEastward(*named, 0), 1000);
  EXPECT_EQ(test::Meta(*named, "ingest.vector_frame_rule"),
            "grid-relative, from the names 'x_velocity'/'y_velocity' (no standard_name; override: "
            "--vector-frame)");
  EXPECT_EQ(ingest::FrameFromVariableNames("u_east", "v_north"), ingest::VectorFrame::kEastNorth);
  EXPECT_EQ(ingest::FrameFromVariableNames("U_XI", "V_ETA"), ingest::VectorFrame::kGrid);
  EXPECT_EQ(ingest::FrameFromVariableNames("uo", "vo"), ingest::VectorFrame::kUnknown);
}

TEST(IngestProjectionTest, RotatedPoleEastward) {
  test::MappedSpec s;
  s.mapping_text = {{"grid_mapping_name", "rotated_latitude_longitude"}};
  s.mapping_num = {{"grid_north_pole_latitude", {39.25}}, {"grid_north_pole_longitude", {-162}}};
  s.x = Range(-25, 15, 0.5);
  s.y = Range(-20, 20, 0.5);
  s.x_units = s.y_units = "degrees";
  s.x_std = "grid_longitude";
  s.y_std = "grid_latitude";
  s.u_std = "grid_eastward_sea_water_velocity";
  s.v_std = "grid_northward_sea_water_velocity";
  s.land = [](double lon, double lat) { return std::hypot(lon - 10, lat - 50) < 3; };
  const std::string path = test::WriteMappedFile("rotated", s);
  absl::StatusOr<Forecast> f = ReadForecast({path}, {});
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_GT(test::ExpectEastward(*f, 0), 1000);
  const int dry = test::NodeNear(*f, 10, 50), wet = test::NodeNear(*f, 18, 40);
  ASSERT_GE(dry, 0);
  ASSERT_GE(wet, 0);
  EXPECT_TRUE(f->flow.land_mask()[dry]);
  EXPECT_FALSE(f->flow.land_mask()[wet]);
  // The pole is tilted: the domain reaches 70 N, far north of rotated latitude 20.
  EXPECT_GT(f->flow.grid().lat_max_deg(), 69);
}

TEST(IngestProjectionTest, LambertEastwardInMetres) {
  test::MappedSpec s;
  s.mapping_text = {{"grid_mapping_name", "lambert_conformal_conic"}};
  s.mapping_num = {{"standard_parallel", {30, 60}},
                   {"longitude_of_central_meridian", {-100}},
                   {"latitude_of_projection_origin", {45}},
                   {"earth_radius", {6371000}},
                   {"false_easting", {3e6}}};
  s.x = Range(3e6 - 2.4e6, 3e6 + 2.4e6, 6e4);
  s.y = Range(-1.8e6, 1.8e6, 6e4);
  s.land = [](double lon, double lat) { return std::hypot(lon + 100, lat - 45) < 4; };
  const std::string path = test::WriteMappedFile("lambert", s);
  absl::StatusOr<Forecast> f = ReadForecast({path}, {});
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_GT(test::ExpectEastward(*f, 0), 1000);
  const int dry = test::NodeNear(*f, -100, 45);
  ASSERT_GE(dry, 0);
  EXPECT_TRUE(f->flow.land_mask()[dry]);
  EXPECT_FALSE(f->flow.land_mask()[test::NodeNear(*f, -90, 50)]);
  // Metres, not degrees: the grid spans tens of degrees.
  EXPECT_GT(f->flow.grid().lon_max_deg() - f->flow.grid().lon0_deg, 40);
}

TEST(IngestProjectionTest, GridDegOverridesTheNativeSpacing) {
  const std::string path = test::WriteMappedFile("polar_coarse", PolarSpec());
  ReadOptions o;
  o.regrid_deg = 1.0;
  absl::StatusOr<Forecast> f = ReadForecast({path}, o);
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_DOUBLE_EQ(f->flow.grid().dlat_deg, 1.0);
  EXPECT_NE(test::Meta(*f, "ingest.stored_resolution_deg").find("1 (--grid-deg)"),
            std::string::npos);
  EXPECT_NE(test::Meta(*f, "ingest.native_resolution_deg"), "");
}

TEST(IngestProjectionTest, UnsupportedMappingIsRefusedNamingTheFix) {
  test::MappedSpec s = PolarSpec();
  const std::string path = test::WriteMappedFile("polar_then_tm", s);
  // Rename the mapping after writing: the reader cannot use it.
  int ncid = -1;
  NC_OK(nc_open(path.c_str(), NC_WRITE, &ncid));
  int id = -1;
  NC_OK(nc_inq_varid(ncid, "crs", &id));
  NC_OK(nc_redef(ncid));
  const std::string tm = "transverse_mercator";
  NC_OK(nc_put_att_text(ncid, id, "grid_mapping_name", tm.size(), tm.data()));
  NC_OK(nc_close(ncid));
  absl::StatusOr<Forecast> f = ReadForecast({path}, {});
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(IngestReasonName(f.status()), "UNSUPPORTED");
  const std::string m(f.status().message());
  EXPECT_NE(m.find("transverse_mercator"), std::string::npos) << m;
  EXPECT_NE(m.find("lambert_conformal_conic"), std::string::npos) << m;
  EXPECT_NE(m.find("2-D longitude/latitude"), std::string::npos) << m;
  EXPECT_NE(m.find("regrid"), std::string::npos) << m;
}

TEST(IngestProjectionTest, ProjectedAxesWithoutLengthUnitsAreRefused) {
  test::MappedSpec s = PolarSpec();
  s.x_units = s.y_units = "degrees";
  const std::string path = test::WriteMappedFile("polar_deg", s);
  absl::StatusOr<Forecast> f = ReadForecast({path}, {});
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(IngestReasonName(f.status()), "UNKNOWN_UNITS") << f.status();
  EXPECT_NE(f.status().message().find("m or km"), std::string::npos) << f.status();
}

TEST(IngestPopTest, UlongUlatInRadiansAngleAndCmPerSecond) {
  test::PopSpec s;
  s.land = [](int j, int i) { return j > 20 && i < 10; };
  const std::string path = test::WritePopFile("pop", s);
  // No time axis: refused naming --valid-time, then read with it.
  absl::StatusOr<Forecast> f = ReadForecast({path}, {});
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(IngestReasonName(f.status()), "BAD_TIME") << f.status();
  EXPECT_NE(f.status().message().find("--valid-time"), std::string::npos);
  ReadOptions o;
  o.valid_time_unix_s = 1.7e9;
  f = ReadForecast({path}, o);
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->flow.num_times(), 1);
  EXPECT_GT(test::ExpectEastward(*f, 0), 300);  // the surface level, 100 cm/s = 1 m/s
  EXPECT_NE(test::Meta(*f, "ingest.coordinates").find("radians"), std::string::npos);
  EXPECT_NE(test::Meta(*f, "ingest.vector_rotation").find("angle"), std::string::npos);
  // Land (u = v = 0 at U points): node (j 25, i 3) of the turned grid.
  const double a = s.angle_deg * kDeg;
  const double lon = 200 + 0.2 * (3 * std::cos(a) - 25 * std::sin(a));
  const double lat = 20 + 0.2 * (3 * std::sin(a) + 25 * std::cos(a));
  const int dry = test::NodeNear(*f, lon, lat);
  ASSERT_GE(dry, 0);
  EXPECT_TRUE(f->flow.land_mask()[dry]);
  EXPECT_NE(test::Meta(*f, "ingest.zero_land_nodes"), "");
}

TEST(IngestPopTest, DegreesWithTimeAxis) {
  test::PopSpec s;
  s.radians = false;
  s.with_time = true;
  s.angle_deg = -50;
  const std::string path = test::WritePopFile("pop_deg", s);
  absl::StatusOr<Forecast> f = ReadForecast({path}, {});
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_GT(test::ExpectEastward(*f, 0), 300);
}

class IngestProjectionCliTest : public test::CliFixture {};

// `ingest --grid-deg` sets the stored spacing; `forecasts show` prints both resolutions.
TEST_F(IngestProjectionCliTest, GridDegAndResolutionsInForecastsShow) {
  const std::string file = test::WriteMappedFile("polar_cli", PolarSpec());
  test::RunResult r = RunOk({"ingest", file, "--data-dir", Path("d"), "--grid-deg", "0.75"});
  EXPECT_NE(r.err.find("note: ingest.stored_resolution_deg = 0.75 (--grid-deg)"), std::string::npos)
      << r.err;
  const std::string id = r.out.substr(0, r.out.find(' '));
  test::RunResult show = RunOk({"forecasts", "show", id, "--data-dir", Path("d")});
  EXPECT_NE(show.out.find("ingest.native_resolution_deg = 0.4"), std::string::npos) << show.out;
  EXPECT_NE(show.out.find("ingest.stored_resolution_deg = 0.75"), std::string::npos) << show.out;
  EXPECT_NE(show.out.find("ingest.grid_mapping = polar_stereographic"), std::string::npos)
      << show.out;
  test::RunResult bad = Run({"ingest", file, "--data-dir", Path("d"), "--grid-deg", "-1"});
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("--grid-deg"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace hh
