// C-grids onto their centre points (issue 12 §2, §8): NEMO with U, V and mesh in their own files,
// ROMS/CROCO u/v points with `angle` and masks, and land/sea masks given with --mask. Each file
// carries a known flow on a rotated grid whose read-back is asserted (direction within 0.5 deg,
// speed, land where the masks say).
#include <cmath>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "server/ingest/errors.h"
#include "server/ingest/reader.h"
#include "tests/cli_util.h"
#include "tests/ingest_cgrid_files.h"
#include "tests/ingest_layout_files.h"
#include "tests/temp_dir.h"

namespace hh {
namespace {

using namespace test;  // NOLINT: the layout builders

struct Checked {
  int flow = 0, land = 0;
};

// Over the regular grid of f at step k: every node whose centre-grid position is 2 cells inside
// the grid and more than 2 cells from the land block is water flowing at (east, north) (direction
// within 0.5 deg, speed within 1 %); every node inside the land block is land.
Checked CheckFlow(const Forecast& f, const RotatedGrid& g, double east, double north, int k = 0) {
  Checked c;
  const LonLatGrid& grid = f.flow.grid();
  const double want_dir = std::atan2(north, east) / kDeg, want_speed = std::hypot(east, north);
  for (int j = 0; j < grid.nlat; ++j) {
    for (int i = 0; i < grid.nlon; ++i) {
      const auto [fj, fi] = g.Index(grid.lon_deg(i), grid.lat_deg(j));
      if (fj >= g.j0 && fj <= g.j1 && fi >= g.i0 && fi <= g.i1) {
        EXPECT_TRUE(f.flow.IsLandNode(i, j)) << "node at centre (" << fj << ", " << fi << ")";
        ++c.land;
        continue;
      }
      if (fj < 2 || fj > g.ny - 3 || fi < 2 || fi > g.nx - 3) continue;
      const double dj = std::max({g.j0 - fj, 0.0, fj - g.j1});
      const double di = std::max({g.i0 - fi, 0.0, fi - g.i1});
      if (std::max(dj, di) <= 2) continue;
      if (f.flow.IsLandNode(i, j)) {
        ADD_FAILURE() << "land at centre (" << fj << ", " << fi << ")";
        continue;
      }
      const double u = U(f, k, i, j), v = V(f, k, i, j);
      const double dir = std::atan2(v, u) / kDeg;
      EXPECT_NEAR(std::remainder(dir - want_dir, 360.0), 0, 0.5)
          << "centre (" << fj << ", " << fi << "): u " << u << " v " << v;
      EXPECT_NEAR(std::hypot(u, v), want_speed, 0.01 * want_speed);
      ++c.flow;
    }
  }
  return c;
}

struct NemoPaths {
  std::string mesh, u, v;
};

NemoPaths WriteNemo(const std::string& name, const RotatedGrid& g, int nt, double east,
                    double north) {
  const NemoFiles files = MakeNemo(g, nt, east, north);
  return {Write(name + "_mesh_mask", files.mesh), Write(name + "_grid_U", files.u),
          Write(name + "_grid_V", files.v)};
}

// ---- NEMO: U, V and the mesh in their own files ----

TEST(IngestCGridTest, NemoSplitFilesUniformEastOnARotatedGrid) {
  for (const double theta : {30.0, -65.0}) {
    SCOPED_TRACE(theta);
    RotatedGrid g;
    g.theta_deg = theta;
    const NemoPaths p =
        WriteNemo("nemo" + std::to_string(static_cast<int>(theta + 100)), g, 2, 1.0, 0.0);
    ReadOptions o;
    o.v_file = p.v;
    o.mesh_file = p.mesh;
    o.zero_is_water = theta < 0;  // then land comes from tmask alone
    absl::StatusOr<Forecast> r = ReadForecast({p.u}, o);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->flow.num_times(), 2);
    for (int k = 0; k < 2; ++k) {
      const Checked c = CheckFlow(*r, g, 1.0, 0.0, k);
      EXPECT_GT(c.flow, 20);
      EXPECT_GT(c.land, 0);
    }
    EXPECT_NE(Meta(*r, "ingest.destaggered").find("NEMO C-grid"), std::string::npos);
    EXPECT_NE(Meta(*r, "ingest.destaggered").find("(east, north)"), std::string::npos)
        << Meta(*r, "ingest.destaggered");
    EXPECT_EQ(Meta(*r, "ingest.cgrid_masks"), "tmask, umask, vmask");
    EXPECT_NE(Meta(*r, "ingest.level").find("level 1 of 2 along 'depthu'"), std::string::npos)
        << Meta(*r, "ingest.level");
    EXPECT_EQ(Meta(*r, "ingest.vector_rotation"), "grid-relative, rotated by the grid direction");
  }
}

TEST(IngestCGridTest, NemoNorthwardFlowAndMeshAsTheOnlyExtraFile) {
  // U and V in one file (uo, vo on their own points, no T coordinates): --mesh alone.
  RotatedGrid g;
  g.theta_deg = 50;
  NemoFiles files = MakeNemo(g, 1, 0.0, 0.5);
  File both = files.u;
  both.dims.push_back({"depthv", 2});
  for (const Var& var : files.v.vars) {
    if (var.name == "vo" || var.name == "depthv") both.vars.push_back(var);
  }
  const std::string mesh = Write("nemo_one_mesh", files.mesh);
  ReadOptions o;
  o.mesh_file = mesh;
  absl::StatusOr<Forecast> r = ReadForecast({Write("nemo_one_uv", both)}, o);
  ASSERT_TRUE(r.ok()) << r.status();
  const Checked c = CheckFlow(*r, g, 0.0, 0.5);
  EXPECT_GT(c.flow, 20);
}

TEST(IngestCGridTest, NemoRefusalsNameTheFix) {
  RotatedGrid g;
  const NemoPaths p = WriteNemo("nemo_refuse", g, 1, 1.0, 0.0);
  // grid_U alone: v is elsewhere.
  absl::StatusOr<Forecast> alone = ReadForecast({p.u}, {});
  ASSERT_FALSE(alone.ok());
  EXPECT_EQ(IngestReasonName(alone.status()), "MISSING_VARIABLE");
  EXPECT_NE(alone.status().message().find("--v-file"), std::string::npos) << alone.status();
  // --v-file without the mesh: no T points.
  ReadOptions o;
  o.v_file = p.v;
  absl::StatusOr<Forecast> no_mesh = ReadForecast({p.u}, o);
  ASSERT_FALSE(no_mesh.ok());
  EXPECT_EQ(IngestReasonName(no_mesh.status()), "MISSING_VARIABLE");
  EXPECT_NE(no_mesh.status().message().find("--mesh FILE"), std::string::npos) << no_mesh.status();
  // --mesh without the V file.
  ReadOptions m;
  m.mesh_file = p.mesh;
  absl::StatusOr<Forecast> no_v = ReadForecast({p.u}, m);
  ASSERT_FALSE(no_v.ok());
  EXPECT_NE(no_v.status().message().find("--v-file"), std::string::npos) << no_v.status();
  // A mesh of another configuration (other shape).
  RotatedGrid other = g;
  other.nx = g.nx + 2;
  const NemoPaths q = WriteNemo("nemo_other", other, 1, 1.0, 0.0);
  o.mesh_file = q.mesh;
  absl::StatusOr<Forecast> wrong = ReadForecast({p.u}, o);
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(IngestReasonName(wrong.status()), "GRID_MISMATCH");
  EXPECT_NE(wrong.status().message().find("--mesh"), std::string::npos) << wrong.status();
  // A V file of another period.
  const NemoPaths later = WriteNemo("nemo_later", g, 3, 1.0, 0.0);
  o.mesh_file = p.mesh;
  o.v_file = later.v;
  absl::StatusOr<Forecast> times = ReadForecast({p.u}, o);
  ASSERT_FALSE(times.ok());
  EXPECT_EQ(IngestReasonName(times.status()), "GRID_MISMATCH");
  EXPECT_NE(times.status().message().find("--v-file"), std::string::npos) << times.status();
  // Two U files with one --v-file.
  o.v_file = p.v;
  absl::StatusOr<Forecast> two = ReadForecast({p.u, later.u}, o);
  ASSERT_FALSE(two.ok());
  EXPECT_NE(two.status().message().find("one U file"), std::string::npos) << two.status();
  // ... names the exact commands that join them.
  EXPECT_NE(two.status().message().find("`ncrcat " + p.u + " " + later.u + " grid_U_joined.nc`"),
            std::string::npos)
      << two.status();
  EXPECT_NE(two.status().message().find("`hitchhike ingest grid_U_joined.nc --v-file "
                                        "grid_V_joined.nc --mesh " +
                                        p.mesh),
            std::string::npos)
      << two.status();
}

// ---- ROMS / CROCO ----

TEST(IngestCGridTest, RomsSurfaceLevelUniformEastWithAngleAndMasks) {
  for (const double theta : {40.0, 135.0}) {
    SCOPED_TRACE(theta);
    RotatedGrid g;
    g.theta_deg = theta;
    const std::string path =
        Write("roms" + std::to_string(static_cast<int>(theta)), MakeRoms(g, 2, 1.0, 0.0, 0.0, 0.5));
    absl::StatusOr<Forecast> r = ReadForecast({path}, {});
    ASSERT_TRUE(r.ok()) << r.status();
    for (int k = 0; k < 2; ++k) {
      const Checked c = CheckFlow(*r, g, 1.0, 0.0, k);
      EXPECT_GT(c.flow, 20);
      EXPECT_GT(c.land, 0);
    }
    EXPECT_NE(Meta(*r, "ingest.destaggered").find("ROMS/CROCO C-grid"), std::string::npos);
    EXPECT_NE(Meta(*r, "ingest.level").find("level 3 of 3 along 's_rho'"), std::string::npos)
        << Meta(*r, "ingest.level");
    EXPECT_EQ(Meta(*r, "ingest.cgrid_masks"), "mask_rho, mask_u, mask_v");
    EXPECT_EQ(Meta(*r, "ingest.vector_rotation"), "grid-relative, rotated by 'angle'");
    // The edges of the rho grid have no faces on one side: land.
    const LonLatGrid& grid = r->flow.grid();
    for (int j = 0; j < grid.nlat; ++j) {
      for (int i = 0; i < grid.nlon; ++i) {
        const auto [fj, fi] = g.Index(grid.lon_deg(i), grid.lat_deg(j));
        if (fj < 0.5 || fi < 0.5 || fj > g.ny - 1.5 || fi > g.nx - 1.5) {
          EXPECT_TRUE(r->flow.IsLandNode(i, j)) << fj << ", " << fi;
        }
      }
    }
    // ubar/vbar (what --roms-barotropic selects): 0.5 m/s north.
    ReadOptions bar;
    bar.u_var = "ubar";
    bar.v_var = "vbar";
    absl::StatusOr<Forecast> b = ReadForecast({path}, bar);
    ASSERT_TRUE(b.ok()) << b.status();
    EXPECT_GT(CheckFlow(*b, g, 0.0, 0.5).flow, 20);
    EXPECT_NE(Meta(*b, "ingest.level").find("no level dimension"), std::string::npos);
  }
}

TEST(IngestCGridTest, RomsWithoutAngleUsesTheGridDirection) {
  RotatedGrid g;
  g.theta_deg = -20;
  File f = MakeRoms(g, 1, 0.3, -0.4, 0, 0);
  f.vars.erase(f.vars.begin() + 3);  // angle
  ASSERT_EQ(f.vars[3].name, "mask_rho");
  absl::StatusOr<Forecast> r = ReadForecast({Write("roms_noangle", f)}, {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GT(CheckFlow(*r, g, 0.3, -0.4).flow, 20);
  EXPECT_EQ(Meta(*r, "ingest.vector_rotation"), "grid-relative, rotated by the grid direction");
}

TEST(IngestCGridTest, CrocoDimensionNamesAreFoundFromTheSizes) {
  // CROCO: u(time, s_rho, eta_rho, xi_u), v(time, s_rho, eta_v, xi_rho).
  RotatedGrid g;
  g.theta_deg = 75;
  File f = MakeRoms(g, 1, 0.6, 0.2, 0, 0);
  for (Var& v : f.vars) {
    if (v.name == "u") v.dims = {"ocean_time", "s_rho", "eta_rho", "xi_u"};
    if (v.name == "v") v.dims = {"ocean_time", "s_rho", "eta_v", "xi_rho"};
  }
  absl::StatusOr<Forecast> r = ReadForecast({Write("croco", f)}, {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GT(CheckFlow(*r, g, 0.6, 0.2).flow, 20);
}

TEST(IngestCGridTest, RomsMaskOnTheWrongPointsIsRefused) {
  RotatedGrid g;
  File f = MakeRoms(g, 1, 1.0, 0, 0, 0);
  for (Var& v : f.vars) {
    if (v.name == "mask_u") v.dims = {"eta_v", "xi_v"};  // the v points' shape
  }
  f.vars[5].values.resize(static_cast<size_t>(g.ny - 1) * g.nx, 1.0);
  absl::StatusOr<Forecast> r = ReadForecast({Write("roms_badmask", f)}, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(IngestReasonName(r.status()), "GRID_MISMATCH");
  EXPECT_NE(r.status().message().find("mask_u"), std::string::npos) << r.status();
}

TEST(IngestCGridTest, RomsFacePositionsAreCheckedAgainstTheCGridConvention) {
  RotatedGrid g;
  const auto with_faces = [&g](double u_di, double v_dj) {
    File f = MakeRoms(g, 1, 1.0, 0, 0, 0);
    const int ny = g.ny, nx = g.nx;
    f.vars.push_back(Field2("lon_u", {"eta_u", "xi_u"}, ny, nx - 1, 1,
                            [&](int, int j, int i) { return g.At(j, i + u_di).first; }));
    f.vars.push_back(Field2("lat_u", {"eta_u", "xi_u"}, ny, nx - 1, 1,
                            [&](int, int j, int i) { return g.At(j, i + u_di).second; }));
    f.vars.push_back(Field2("lon_v", {"eta_v", "xi_v"}, ny - 1, nx, 1,
                            [&](int, int j, int i) { return g.At(j + v_dj, i).first; }));
    f.vars.push_back(Field2("lat_v", {"eta_v", "xi_v"}, ny - 1, nx, 1,
                            [&](int, int j, int i) { return g.At(j + v_dj, i).second; }));
    return f;
  };
  // Halfway between rho(j, i) and rho(j, i + 1) (u), rho(j + 1, i) (v): read as before.
  absl::StatusOr<Forecast> good = ReadForecast({Write("roms_faces", with_faces(0.5, 0.5))}, {});
  ASSERT_TRUE(good.ok()) << good.status();
  EXPECT_GT(CheckFlow(*good, g, 1.0, 0.0).flow, 20);
  // u on the west faces (a file written with the other convention), or v on the rho points.
  for (const auto& [u_di, v_dj, named] :
       {std::tuple{-0.5, 0.5, "'lon_u'/'lat_u'"}, std::tuple{0.5, 0.0, "'lon_v'/'lat_v'"}}) {
    absl::StatusOr<Forecast> r =
        ReadForecast({Write("roms_faces_bad", with_faces(u_di, v_dj))}, {});
    ASSERT_FALSE(r.ok()) << named;
    EXPECT_EQ(IngestReasonName(r.status()), "GRID_MISMATCH");
    EXPECT_NE(r.status().message().find(std::string(named) + " do not follow the ROMS/CROCO "
                                                             "C-grid"),
              std::string::npos)
        << r.status();
  }
}

// ---- --mask FILE[:VAR] ----

// A mask on the regular grid of RegularFile (lon 10 + 0.1 i, lat 40 + 0.1 j): `land` where
// land(j, i), in the given convention.
File MaskFile(int ny, int nx, double step, const std::string& name, bool land_is_one,
              const std::function<bool(int, int)>& land) {
  File f;
  f.dims = {{"lat", ny}, {"lon", nx}};
  Var lat = MakeVar("lat", {"lat"}, {{"units", "degrees_north"}});
  Var lon = MakeVar("lon", {"lon"}, {{"units", "degrees_east"}});
  for (int j = 0; j < ny; ++j) lat.values.push_back(40 + step * j);
  for (int i = 0; i < nx; ++i) lon.values.push_back(10 + step * i);
  f.vars = {lat, lon, Field2(name, {"lat", "lon"}, ny, nx, 1, [&](int, int j, int i) {
              return land(j, i) == land_is_one ? 1.0 : 0.0;
            })};
  return f;
}

TEST(IngestCGridTest, MaskFileMakesLandOnARegularGrid) {
  const int ny = 6, nx = 8;
  auto block = [](int j, int i) { return j >= 2 && j <= 3 && i >= 1 && i <= 4; };
  const std::string fc = Write("mask_fc", RegularFile(
                                              1, ny, nx, [](int, int, int) { return 0.4; },
                                              [](int, int, int) { return 0.1; }));
  for (const bool land_is_one : {false, true}) {
    SCOPED_TRACE(land_is_one);
    const std::string name = land_is_one ? "lsm" : "tmask";
    ReadOptions o;
    o.mask_file = Write("mask_" + name, MaskFile(ny, nx, 0.1, name, land_is_one, block));
    absl::StatusOr<Forecast> r = ReadForecast({fc}, o);
    ASSERT_TRUE(r.ok()) << r.status();
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) EXPECT_EQ(r->flow.IsLandNode(i, j), block(j, i)) << j << i;
    }
    EXPECT_NE(Meta(*r, "ingest.mask").find(": 8 nodes made land"), std::string::npos)
        << Meta(*r, "ingest.mask");
    EXPECT_NE(Meta(*r, "ingest.mask").find(land_is_one ? "1 = land" : "1 = water"),
              std::string::npos);
  }
}

TEST(IngestCGridTest, MaskVariableInTheForecastFileAndRefusals) {
  const int ny = 6, nx = 8;
  File f = RegularFile(
      1, ny, nx, [](int, int, int) { return 0.4; }, [](int, int, int) { return 0.1; });
  f.vars.push_back(
      Field2("sea", {"lat", "lon"}, ny, nx, 1, [](int, int j, int) { return j < 3 ? 1.0 : 0.0; }));
  const std::string fc = Write("mask_in_file", f);
  ReadOptions o;
  o.mask_var = "sea";
  absl::StatusOr<Forecast> r = ReadForecast({fc}, o);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_FALSE(r->flow.IsLandNode(3, 2));
  EXPECT_TRUE(r->flow.IsLandNode(3, 3));
  // A mask on another grid (0.2 deg): refused, naming the fix.
  ReadOptions coarse;
  coarse.mask_file =
      Write("mask_coarse", MaskFile(3, 4, 0.2, "mask", false, [](int, int) { return false; }));
  absl::StatusOr<Forecast> bad = ReadForecast({fc}, coarse);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(IngestReasonName(bad.status()), "GRID_MISMATCH");
  EXPECT_NE(bad.status().message().find("give a mask on the forecast's own grid"),
            std::string::npos)
      << bad.status();
  // No such variable.
  ReadOptions missing;
  missing.mask_var = "nope";
  absl::StatusOr<Forecast> none = ReadForecast({fc}, missing);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(IngestReasonName(none.status()), "MISSING_VARIABLE");
  EXPECT_NE(none.status().message().find("--mask"), std::string::npos) << none.status();
  // A mask that leaves no water.
  ReadOptions all;
  all.mask_file =
      Write("mask_all", MaskFile(ny, nx, 0.1, "mask", false, [](int, int) { return true; }));
  absl::StatusOr<Forecast> dry = ReadForecast({fc}, all);
  ASSERT_FALSE(dry.ok());
  EXPECT_EQ(IngestReasonName(dry.status()), "ALL_LAND");
}

TEST(IngestCGridTest, MaskOnTheSourceNodesOfACurvilinearGrid) {
  const int ny = 8, nx = 10;
  File f = CurvilinearFile(
      1, ny, nx, [](int j, int i) { return std::make_pair(10 + 0.1 * i + 0.02 * j, 50 + 0.1 * j); },
      [](int, int, int) { return 0.5; }, [](int, int, int) { return 0.0; },
      "eastward_sea_water_velocity", "northward_sea_water_velocity");
  File mask;
  mask.dims = {{"y", ny}, {"x", nx}};
  mask.vars = {Field2("tmask", {"y", "x"}, ny, nx, 1, [](int, int j, int i) {
    return j >= 3 && j <= 5 && i >= 3 && i <= 6 ? 0 : 1;
  })};
  ReadOptions o;
  o.mask_file = Write("curv_mask", mask);
  absl::StatusOr<Forecast> r = ReadForecast({Write("curv_for_mask", f)}, o);
  ASSERT_TRUE(r.ok()) << r.status();
  const LonLatGrid& g = r->flow.grid();
  // Source node (4, 4.5) is at lon 10.53, lat 50.4: inside the masked block.
  const int i = static_cast<int>(std::lround((10.53 - g.lon0_deg) / g.dlon_deg));
  const int j = static_cast<int>(std::lround((50.4 - g.lat0_deg) / g.dlat_deg));
  EXPECT_TRUE(r->flow.IsLandNode(i, j));
  EXPECT_FALSE(r->flow.IsLandNode(1, 1));
  EXPECT_NE(Meta(*r, "ingest.mask").find("12 nodes made land"), std::string::npos)
      << Meta(*r, "ingest.mask");
}

// ---- The CLI flags ----

class IngestCGridCliTest : public test::CliFixture {};

TEST_F(IngestCGridCliTest, VFileMeshMaskAndBarotropicFlags) {
  RotatedGrid g;
  const NemoFiles files = MakeNemo(g, 1, 1.0, 0.0);
  const std::string u = Path("grid_U.nc"), v = Path("grid_V.nc"), mesh = Path("mesh_mask.nc");
  WriteFile(u, files.u);
  WriteFile(v, files.v);
  WriteFile(mesh, files.mesh);
  test::RunResult no = Run({"ingest", u, "--data-dir", Path("d")});
  EXPECT_TRUE(no.exited && no.exit_code == 2) << no.err;
  EXPECT_NE(no.err.find("--v-file"), std::string::npos) << no.err;
  test::RunResult ok = RunOk({"ingest", u, "--v-file", v, "--mesh", mesh, "--data-dir", Path("d")});
  EXPECT_NE(ok.err.find("ingest.destaggered = NEMO C-grid"), std::string::npos) << ok.err;
  // A mask in the mesh file, named with FILE:VAR (the same tmask: nothing more becomes land).
  test::RunResult masked = RunOk({"ingest", u, "--v-file", v, "--mesh", mesh, "--mask",
                                  mesh + ":tmask", "--data-dir", Path("d2")});
  EXPECT_NE(masked.err.find("ingest.mask = 'tmask' in " + mesh), std::string::npos) << masked.err;
  const std::string roms = Path("roms.nc");
  WriteFile(roms, MakeRoms(g, 1, 1.0, 0.0, 0.0, 0.5));
  test::RunResult bar = RunOk({"ingest", roms, "--roms-barotropic", "--data-dir", Path("d3")});
  EXPECT_NE(bar.err.find("'ubar' has no level dimension"), std::string::npos) << bar.err;
  test::RunResult both =
      Run({"ingest", roms, "--roms-barotropic", "--u-var", "u", "--data-dir", Path("d4")});
  EXPECT_TRUE(both.exited && both.exit_code == 2) << both.err;
  EXPECT_NE(both.err.find("--roms-barotropic"), std::string::npos) << both.err;
}

}  // namespace
}  // namespace hh
