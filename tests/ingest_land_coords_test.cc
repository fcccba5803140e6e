// Land and coordinates through ReadForecast (issue 12): land stored as exact zeros (NEMO) and
// invalid coordinates (NEMO's eliminated land processors), on small files with a known flow.
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "server/ingest/errors.h"
#include "server/ingest/reader.h"
#include "storage/blob.h"
#include "storage/forecast_blob.h"
#include "tests/cli_util.h"
#include "tests/ingest_layout_files.h"
#include "tests/temp_dir.h"

namespace hh {
namespace {

using namespace test;  // NOLINT: the layout builders

// ---- 1. Land stored as exact zeros (NEMO) ----

// 0.5 m/s east, 0.2 m/s north everywhere but a 2 x 3 block (i 1..2, j 2..4) that is exactly 0 at
// every step (NEMO land), and one calm node (i 4, j 0) that is 0 at step 1 only.
bool InZeroBlock(int j, int i) { return i >= 1 && i <= 2 && j >= 2 && j <= 4; }
File ZeroLandFile() {
  auto calm = [](int k, int j, int i) { return InZeroBlock(j, i) || (k == 1 && j == 0 && i == 4); };
  return RegularFile(
      3, 6, 5, [&](int k, int j, int i) { return calm(k, j, i) ? 0.0 : 0.5; },
      [&](int k, int j, int i) { return calm(k, j, i) ? 0.0 : 0.2; });
}

TEST(IngestLayoutsTest, ExactZerosAtEveryStepAreLand) {
  const std::string path = Write("zero_land", ZeroLandFile());
  absl::StatusOr<Forecast> f = ReadForecast({path}, {});
  ASSERT_TRUE(f.ok()) << f.status();
  ASSERT_EQ(f->flow.grid().nlon, 5);
  ASSERT_EQ(f->flow.grid().nlat, 6);
  int land = 0;
  for (int j = 0; j < 6; ++j) {
    for (int i = 0; i < 5; ++i) {
      EXPECT_EQ(f->flow.IsLandNode(i, j), InZeroBlock(j, i)) << i << "," << j;
      land += f->flow.IsLandNode(i, j);
    }
  }
  EXPECT_EQ(land, 6);
  // The calm node stays water, with its own values.
  EXPECT_FLOAT_EQ(U(*f, 1, 4, 0), 0.0f);
  EXPECT_FLOAT_EQ(U(*f, 0, 4, 0), 0.5f);
  EXPECT_FLOAT_EQ(V(*f, 2, 4, 0), 0.2f);
  EXPECT_EQ(Meta(*f, "ingest.zero_land_nodes"), "6");
  EXPECT_NE(Meta(*f, "ingest.zero_land_rule").find("--zero-is-water"), std::string::npos);

  ReadOptions water;
  water.zero_is_water = true;
  absl::StatusOr<Forecast> w = ReadForecast({path}, water);
  ASSERT_TRUE(w.ok()) << w.status();
  EXPECT_EQ(w->flow.land_fraction(), 0.0);
  EXPECT_TRUE(w->ingest_meta.empty());
}

TEST(IngestLayoutsTest, ZeroLandTestSpansEveryFileOfACycle) {
  // One step per file: the calm node is 0 in the second file only, the block in all three.
  std::vector<std::string> paths;
  for (int k = 0; k < 3; ++k) {
    auto calm = [k](int j, int i) { return InZeroBlock(j, i) || (k == 1 && j == 0 && i == 4); };
    File f = RegularFile(
        1, 6, 5, [&](int, int j, int i) { return calm(j, i) ? 0.0 : 0.5; },
        [&](int, int j, int i) { return calm(j, i) ? 0.0 : 0.2; });
    f.vars[0].values = {3.0 * k};
    paths.push_back(Write("zero_part" + std::to_string(k), f));
  }
  absl::StatusOr<Forecast> f = ReadForecast(paths, {});
  ASSERT_TRUE(f.ok()) << f.status();
  ASSERT_EQ(f->flow.num_times(), 3);
  EXPECT_FALSE(f->flow.IsLandNode(4, 0));
  EXPECT_TRUE(f->flow.IsLandNode(1, 2));
  EXPECT_EQ(Meta(*f, "ingest.zero_land_nodes"), "6");
}

TEST(IngestLayoutsTest, AllZeroFileNamesTheOverride) {
  const std::string path = Write("all_zero", RegularFile(
                                                 2, 3, 3, [](int, int, int) { return 0.0; },
                                                 [](int, int, int) { return 0.0; }));
  absl::StatusOr<Forecast> f = ReadForecast({path}, {});
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(IngestReasonName(f.status()), "ALL_LAND");
  EXPECT_NE(f.status().message().find("--zero-is-water"), std::string::npos) << f.status();
  // A file that declares fill-only land (our own writer's files) keeps still water as water.
  File declared = RegularFile(
      2, 3, 3, [](int, int, int) { return 0.0; }, [](int, int, int) { return 0.0; });
  declared.global["land_encoding"] = "fill";
  absl::StatusOr<Forecast> d = ReadForecast({Write("declared", declared)}, {});
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->flow.land_fraction(), 0.0);
}

// ---- 2. Invalid coordinates (NEMO's eliminated land processors) ----

TEST(IngestLayoutsTest, OriginCoordinatesDoNotStretchTheGrid) {
  // A 0.1 deg grid over 20..21.9 E, 50..51.4 N stored with 2-D coordinates; a 4 x 5 block in one
  // corner (an eliminated land processor) has lon = lat = 0 and zero velocities (or garbage,
  // which is not range-checked there).
  for (const double junk : {0.0, 1e20}) {
    SCOPED_TRACE(junk);
    const int ny = 15, nx = 20;
    auto block = [](int j, int i) { return j >= 11 && i >= 15; };
    auto node = [&](int j, int i) {
      return block(j, i) ? std::make_pair(0.0, 0.0) : std::make_pair(20 + 0.1 * i, 50 + 0.1 * j);
    };
    const std::string path =
        Write("origin_block",
              CurvilinearFile(
                  2, ny, nx, node, [&](int, int j, int i) { return block(j, i) ? junk : 0.4; },
                  [&](int, int j, int i) { return block(j, i) ? 0.0 : -0.1; },
                  "eastward_sea_water_velocity", "northward_sea_water_velocity"));
    absl::StatusOr<Forecast> f = ReadForecast({path}, {});
    ASSERT_TRUE(f.ok()) << f.status();
    const LonLatGrid& g = f->flow.grid();
    // The hull and spacing of the valid points only (without the fix: lon0 = lat0 = 0, and a
    // spacing stretched by the 50-degree jumps).
    EXPECT_NEAR(g.lon0_deg, 20.0, 1e-9);
    EXPECT_NEAR(g.lat0_deg, 50.0, 1e-9);
    EXPECT_NEAR(g.dlon_deg, 0.1, 1e-9);
    EXPECT_NEAR(g.dlat_deg, 0.1, 1e-9);
    EXPECT_EQ(g.nlon, nx);
    EXPECT_EQ(g.nlat, ny);
    EXPECT_EQ(Meta(*f, "ingest.invalid_coordinate_nodes"), "20");
    // Water keeps its flow; the block's place (21.5.. E, 51.1.. N) is land, not water.
    EXPECT_FALSE(f->flow.IsLandNode(3, 3));
    EXPECT_NEAR(U(*f, 1, 3, 3), 0.4, 1e-6);
    EXPECT_NEAR(V(*f, 1, 3, 3), -0.1, 1e-6);
    EXPECT_TRUE(f->flow.IsLandNode(17, 13));
    EXPECT_TRUE(f->flow.IsLandNode(15, 11));  // corner of a cell touching the block
    EXPECT_FALSE(f->flow.IsLandNode(14, 10));
  }
}

TEST(IngestLayoutsTest, MergedCurvilinearFilesKeepTheirIngestMetadata) {
  // Two one-step files of one cycle, each with the (0, 0) block and a grid-relative frame.
  std::vector<std::string> paths;
  for (int k = 0; k < 2; ++k) {
    auto block = [](int j, int i) { return j >= 11 && i >= 15; };
    File f = CurvilinearFile(
        1, 15, 20,
        [&](int j, int i) {
          return block(j, i) ? std::make_pair(0.0, 0.0)
                             : std::make_pair(20 + 0.1 * i, 50 + 0.1 * j);
        },
        [&](int, int j, int i) { return block(j, i) ? 0.0 : 0.4; },
        [&](int, int j, int i) { return block(j, i) ? 0.0 : -0.1; }, "sea_water_x_velocity",
        "sea_water_y_velocity");
    f.vars[0].values = {3.0 * k};
    paths.push_back(Write("merge_part" + std::to_string(k), f));
  }
  absl::StatusOr<Forecast> f = ReadForecast(paths, {});
  ASSERT_TRUE(f.ok()) << f.status();
  ASSERT_EQ(f->flow.num_times(), 2);
  EXPECT_EQ(Meta(*f, "ingest.invalid_coordinate_nodes"), "20");
  EXPECT_EQ(Meta(*f, "ingest.vector_rotation"), "grid-relative, rotated by the grid direction");
  EXPECT_EQ(Meta(*f, "ingest.zero_land_nodes"), "");  // the block is invalid, not zero land
  EXPECT_NEAR(U(*f, 1, 3, 3), 0.4, 1e-6);  // a 0.1 deg lon/lat grid: its axes are east/north
  EXPECT_NEAR(V(*f, 1, 3, 3), -0.1, 1e-6);
}

TEST(IngestLayoutsTest, FillCoordinatesAreDroppedAndARealOriginNodeIsKept) {
  // A grid around (0, 0) (Gulf of Guinea): its node at exactly (0, 0) is real. Row 0 has fill
  // coordinates (-999) instead.
  const int ny = 6, nx = 6;
  auto node = [](int j, int i) {
    return j == 0 ? std::make_pair(-999.0, -999.0)
                  : std::make_pair(0.1 * (i - 2), 0.1 * (j - 3));  // exactly (0, 0) at j 3, i 2
  };
  File file = CurvilinearFile(
      1, ny, nx, node, [](int, int, int) { return 0.3; }, [](int, int, int) { return 0.0; },
      "eastward_sea_water_velocity", "northward_sea_water_velocity");
  const std::string path = Write("fill_coords", file);
  {
    int ncid = -1;
    NC_OK(nc_open(path.c_str(), NC_WRITE, &ncid));
    NC_OK(nc_redef(ncid));
    const double fill = -999;
    for (const char* name : {"nav_lat", "nav_lon"}) {
      int id = -1;
      NC_OK(nc_inq_varid(ncid, name, &id));
      NC_OK(nc_put_att_double(ncid, id, "missing_value", NC_DOUBLE, 1, &fill));
    }
    NC_OK(nc_close(ncid));
  }
  absl::StatusOr<Forecast> f = ReadForecast({path}, {});
  ASSERT_TRUE(f.ok()) << f.status();
  const LonLatGrid& g = f->flow.grid();
  EXPECT_NEAR(g.lat0_deg, -0.2, 1e-9);
  EXPECT_NEAR(g.lon0_deg, -0.2, 1e-9);
  EXPECT_NEAR(g.dlon_deg, 0.1, 1e-9);
  EXPECT_EQ(Meta(*f, "ingest.invalid_coordinate_nodes"), "6");
  // The node at the origin is water.
  EXPECT_FALSE(f->flow.IsLandNode(2, 2));
  EXPECT_NEAR(U(*f, 0, 2, 2), 0.3, 1e-6);
}

// ---- The CLI: the note, the stored metadata and the override ----

class IngestLayoutsCliTest : public test::CliFixture {};

TEST_F(IngestLayoutsCliTest, IngestRecordsZeroLandAndTakesZeroIsWater) {
  const std::string file = Path("zero_land.nc");
  WriteFile(file, ZeroLandFile());
  test::RunResult r = RunOk({"ingest", file, "--data-dir", Path("d1")});
  EXPECT_NE(r.err.find("note: ingest.zero_land_nodes = 6"), std::string::npos) << r.err;
  // Stored with the forecast.
  int blobs = 0;
  for (const auto& e : std::filesystem::directory_iterator(Path("d1") + "/blobs")) {
    absl::StatusOr<std::shared_ptr<const storage::MappedBlob>> b =
        storage::MappedBlob::Open(e.path().string());
    ASSERT_TRUE(b.ok()) << b.status();
    absl::StatusOr<Forecast> fc = storage::ForecastFromBlob(**b);
    ASSERT_TRUE(fc.ok()) << fc.status();
    EXPECT_EQ(Meta(*fc, "ingest.zero_land_nodes"), "6");
    EXPECT_TRUE(fc->flow.IsLandNode(1, 2));
    EXPECT_FALSE(fc->flow.IsLandNode(4, 0));
    ++blobs;
  }
  EXPECT_EQ(blobs, 1);
  // `forecasts show` prints the readers' decisions kept with the forecast.
  const std::string id = r.out.substr(0, r.out.find(' '));
  test::RunResult show = RunOk({"forecasts", "show", id, "--data-dir", Path("d1")});
  EXPECT_NE(show.out.find("ingest.zero_land_nodes = 6"), std::string::npos) << show.out;
  test::RunResult js = RunOk({"forecasts", "show", id, "--data-dir", Path("d1"), "--json"});
  EXPECT_NE(js.out.find("\"ingest\": {\"ingest."), std::string::npos) << js.out;
  EXPECT_NE(js.out.find("\"ingest.zero_land_nodes\": \"6\""), std::string::npos) << js.out;
  EXPECT_NE(js.out.find("\"steady\": false"), std::string::npos) << js.out;
  test::RunResult w = RunOk({"ingest", file, "--data-dir", Path("d2"), "--zero-is-water"});
  EXPECT_EQ(w.err.find("zero_land"), std::string::npos) << w.err;
  // The same bytes with another reader flag are another forecast in the same catalogue (the
  // options are part of the content hash); the same flag again is the same one.
  test::RunResult w1 = RunOk({"ingest", file, "--data-dir", Path("d1"), "--zero-is-water"});
  EXPECT_NE(w1.out.substr(0, w1.out.find(' ')), id) << w1.out;
  EXPECT_NE(w1.out.find("ingested"), std::string::npos) << w1.out;
  test::RunResult w2 = RunOk({"ingest", file, "--data-dir", Path("d1"), "--zero-is-water"});
  EXPECT_NE(w2.out.find("already catalogued"), std::string::npos) << w2.out;
  // Bad flag values exit 2 naming the flag (the shared option parser, reader_options.h).
  for (const auto& [flag, value, message] :
       {std::tuple<std::string, std::string, std::string>{"--vector-frame", "sideways",
                                                          "error: --vector-frame: must be auto"},
        {"--grid-deg", "20", "error: --grid-deg: must be a number in [0, 10]"},
        {"--valid-time", "noon", "error: --valid-time: "}}) {
    test::RunResult b = Run({"ingest", file, "--data-dir", Path("d4"), flag, value});
    EXPECT_TRUE(b.exited && b.exit_code == 2) << b.err;
    EXPECT_NE(b.err.find(message), std::string::npos) << b.err;
  }

  const std::string still = Path("all_zero.nc");
  WriteFile(still,
            RegularFile(
                2, 3, 3, [](int, int, int) { return 0.0; }, [](int, int, int) { return 0.0; }));
  test::RunResult bad = Run({"ingest", still, "--data-dir", Path("d3")});
  EXPECT_TRUE(bad.exited && bad.exit_code != 0) << bad.err;
  EXPECT_NE(bad.err.find("ALL_LAND"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("--zero-is-water"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace hh
