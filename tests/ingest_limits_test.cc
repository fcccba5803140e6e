// Resource limits of an ingest (server/ingest/limits.h): declared sizes are checked before any
// read, so a decompression bomb (a small compressed NetCDF-4 file declaring huge variables) is
// refused as TOO_LARGE without allocating; and a deadline fails an ingest cleanly.
#include <netcdf.h>
#include <sys/resource.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "absl/time/clock.h"
#include "gtest/gtest.h"
#include "server/ingest/errors.h"
#include "server/ingest/limits.h"
#include "server/ingest/reader.h"
#include "tests/temp_dir.h"

namespace hh {
namespace {

#define NC_OK(x) ASSERT_EQ((x), NC_NOERR) << nc_strerror(x)

void PutText(int ncid, int varid, const char* name, const std::string& value) {
  ASSERT_EQ(nc_put_att_text(ncid, varid, name, value.size(), value.data()), NC_NOERR);
}

// u at flat index q = (k * ny + j) * nx + i of the file (v is -0.1 everywhere).
float UAt(size_t q) { return 0.3f + 0.0001f * static_cast<float>(q % 997); }

// A NetCDF-4 file with (time, lat, lon) float u/v, deflated and chunked. With write_data false
// nothing but the time axis is written: HDF5 allocates no chunk, so the file stays a few KB
// whatever the declared sizes.
void WriteFile(const std::string& path, size_t nt, size_t ny, size_t nx, bool write_data,
               double t0_s = 0, std::vector<size_t> chunk = {}, bool unlimited_time = false) {
  int ncid = -1, td = -1, yd = -1, xd = -1, tv = -1, yv = -1, xv = -1, uv = -1, vv = -1;
  NC_OK(nc_create(path.c_str(), NC_CLOBBER | NC_NETCDF4, &ncid));
  NC_OK(nc_def_dim(ncid, "time", unlimited_time ? NC_UNLIMITED : nt, &td));
  NC_OK(nc_def_dim(ncid, "lat", ny, &yd));
  NC_OK(nc_def_dim(ncid, "lon", nx, &xd));
  NC_OK(nc_def_var(ncid, "time", NC_DOUBLE, 1, &td, &tv));
  PutText(ncid, tv, "units", "seconds since 2024-01-01 00:00:00");
  NC_OK(nc_def_var(ncid, "lat", NC_DOUBLE, 1, &yd, &yv));
  PutText(ncid, yv, "units", "degrees_north");
  NC_OK(nc_def_var(ncid, "lon", NC_DOUBLE, 1, &xd, &xv));
  PutText(ncid, xv, "units", "degrees_east");
  const int d3[3] = {td, yd, xd};
  if (chunk.empty()) chunk = {1, std::min<size_t>(ny, 1000), std::min<size_t>(nx, 1000)};
  for (const char* name : {"u", "v"}) {
    int* id = name[0] == 'u' ? &uv : &vv;
    NC_OK(nc_def_var(ncid, name, NC_FLOAT, 3, d3, id));
    NC_OK(nc_def_var_chunking(ncid, *id, NC_CHUNKED, chunk.data()));
    NC_OK(nc_def_var_deflate(ncid, *id, 1, 1, 9));
    PutText(ncid, *id, "units", "m s-1");
  }
  for (int id : {yv, xv}) {
    const size_t c1[1] = {std::min<size_t>(id == yv ? ny : nx, 1000)};
    NC_OK(nc_def_var_chunking(ncid, id, NC_CHUNKED, c1));
    NC_OK(nc_def_var_deflate(ncid, id, 1, 1, 9));
  }
  NC_OK(nc_enddef(ncid));
  std::vector<double> t(nt);
  for (size_t k = 0; k < nt; ++k) t[k] = t0_s + 3600.0 * k;
  const size_t t_start[1] = {0}, t_count[1] = {nt};
  NC_OK(nc_put_vara_double(ncid, tv, t_start, t_count, t.data()));
  if (write_data) {
    std::vector<double> lat(ny), lon(nx);
    for (size_t j = 0; j < ny; ++j) lat[j] = 10 + 0.1 * j;
    for (size_t i = 0; i < nx; ++i) lon[i] = -40 + 0.1 * i;
    NC_OK(nc_put_var_double(ncid, yv, lat.data()));
    NC_OK(nc_put_var_double(ncid, xv, lon.data()));
    std::vector<float> u(nt * ny * nx), v(nt * ny * nx, -0.1f);
    for (size_t q = 0; q < u.size(); ++q) u[q] = UAt(q);
    const size_t start[3] = {0, 0, 0}, count[3] = {nt, ny, nx};
    NC_OK(nc_put_vara_float(ncid, uv, start, count, u.data()));
    NC_OK(nc_put_vara_float(ncid, vv, start, count, v.data()));
  }
  NC_OK(nc_close(ncid));
}

int64_t MaxRssBytes() {
  struct rusage ru;
  ::getrusage(RUSAGE_SELF, &ru);
  return int64_t{ru.ru_maxrss} * 1024;
}

TEST(IngestLimitsTest, DecodedBytesCountsBothComponentsAndOneSliceBuffer) {
  EXPECT_EQ(ingest::DecodedBytes(3, 4, 5), 3 * 4 * 5 * 2 * 4 + 4 * 5 * 8);
  EXPECT_EQ(ingest::DecodedBytes(0, 4, 5), ingest::DecodedBytes(1, 4, 5));  // scalar time
  // The bomb: 41 x 20 000 x 20 000 is 134 GB to decode.
  EXPECT_EQ(ingest::DecodedBytes(41, 20000, 20000),
            int64_t{41} * 20000 * 20000 * 8 + int64_t{20000} * 20000 * 8);
  // Hostile declared lengths saturate instead of wrapping to a small number.
  const uint64_t huge = std::numeric_limits<uint64_t>::max();
  EXPECT_EQ(ingest::DecodedBytes(huge, huge, 2), std::numeric_limits<int64_t>::max());
  EXPECT_EQ(ingest::DecodedBytes(2, uint64_t{1} << 32, uint64_t{1} << 32),
            std::numeric_limits<int64_t>::max());
}

TEST(IngestLimitsTest, CheckDecodedSizeRefusesOverTheLimitOnDimensionsAlone) {
  const int64_t need = ingest::DecodedBytes(41, 20000, 20000);
  EXPECT_TRUE(ingest::CheckDecodedSize("f.nc", "u", 41, 20000, 20000, need).ok());
  EXPECT_TRUE(ingest::CheckDecodedSize("f.nc", "u", 41, 20000, 20000, 0).ok());  // no limit
  EXPECT_TRUE(ingest::CheckDecodedSize("f.nc", "u", 41, 20000, 20000, -1).ok());
  const absl::Status s = ingest::CheckDecodedSize("f.nc", "u", 41, 20000, 20000, need - 1);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(IngestReasonName(s), "TOO_LARGE");
  EXPECT_NE(s.message().find("41 time steps x 20000 x 20000"), std::string::npos) << s;
  EXPECT_NE(s.message().find("too large"), std::string::npos) << s;
}

TEST(IngestLimitsTest, MemoryLimitIsKnownHere) {
  EXPECT_GT(ingest::MemoryLimitBytes(), 0);
  EXPECT_EQ(ingest::DefaultDecodeBudgetBytes(), ingest::MemoryLimitBytes() / 2);
}

// The bomb of issue 13: a file of a few KB declaring 41 x 20 000 x 20 000 floats per component.
// It is refused with TOO_LARGE before any velocity buffer exists: the process's peak RSS does not
// move by anything near one slice (20 000 x 20 000 doubles = 3.2 GB), let alone the data.
TEST(IngestLimitsTest, DecompressionBombIsRefusedBeforeReading) {
  const std::string path = test::TestTempDir() + "/bomb.nc";
  WriteFile(path, 41, 20000, 20000, /*write_data=*/false);
  EXPECT_LT(std::filesystem::file_size(path), 200u * 1024) << "not a bomb: the file is large";
  ReadOptions o;
  o.max_decoded_bytes = int64_t{1} << 30;
  const int64_t rss_before = MaxRssBytes();
  const absl::StatusOr<Forecast> f = ReadForecast({path}, o);
  const int64_t rss_growth = MaxRssBytes() - rss_before;
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), absl::StatusCode::kInvalidArgument) << f.status();
  EXPECT_EQ(IngestReasonName(f.status()), "TOO_LARGE") << f.status();
  EXPECT_NE(f.status().message().find("'u' declares 41 time steps x 20000 x 20000"),
            std::string::npos)
      << f.status();
  EXPECT_LT(rss_growth, int64_t{256} << 20) << "the reader allocated before refusing";
}

// Without an explicit limit every reader (CLI, inbox, server) gets half the memory limit, which
// no machine running this test has 134 GB for.
TEST(IngestLimitsTest, TheDefaultLimitRefusesTheBombToo) {
  ASSERT_LT(ingest::DefaultDecodeBudgetBytes(), ingest::DecodedBytes(41, 20000, 20000));
  const std::string path = test::TestTempDir() + "/bomb.nc";
  WriteFile(path, 41, 20000, 20000, /*write_data=*/false);
  const absl::StatusOr<Forecast> f = ReadForecast({path}, ReadOptions{});
  EXPECT_EQ(IngestReasonName(f.status()), "TOO_LARGE") << f.status();
}

// The estimate is taken from the right dimensions: a small real file passes at exactly its
// DecodedBytes and is refused one byte below it.
TEST(IngestLimitsTest, LimitIsExactOnASmallFile) {
  const std::string path = test::TestTempDir() + "/small.nc";
  WriteFile(path, 3, 5, 7, /*write_data=*/true);
  ReadOptions o;
  o.source = "cf";
  o.max_decoded_bytes = ingest::DecodedBytes(3, 5, 7);
  const absl::StatusOr<Forecast> ok = ReadForecast({path}, o);
  ASSERT_TRUE(ok.ok()) << ok.status();
  EXPECT_EQ(ok->flow.num_times(), 3);
  o.max_decoded_bytes -= 1;
  const absl::StatusOr<Forecast> refused = ReadForecast({path}, o);
  EXPECT_EQ(IngestReasonName(refused.status()), "TOO_LARGE") << refused.status();
}

// A cycle of several files is also checked as a whole (the merge holds every step once more):
// two files that each fit are refused together.
TEST(IngestLimitsTest, AMergedCycleIsCheckedAsAWhole) {
  const std::string a = test::TestTempDir() + "/a.nc", b = test::TestTempDir() + "/b.nc";
  WriteFile(a, 3, 5, 7, /*write_data=*/true, 0);
  WriteFile(b, 3, 5, 7, /*write_data=*/true, 3 * 3600.0);
  ReadOptions o;
  o.source = "cf";
  o.max_decoded_bytes = ingest::DecodedBytes(3, 5, 7);
  ASSERT_TRUE(ReadForecast({a}, o).ok());
  ASSERT_TRUE(ReadForecast({b}, o).ok());
  const absl::StatusOr<Forecast> both = ReadForecast({a, b}, o);
  EXPECT_EQ(IngestReasonName(both.status()), "TOO_LARGE") << both.status();
  EXPECT_NE(both.status().message().find("merged cycle"), std::string::npos) << both.status();
  o.max_decoded_bytes = ingest::DecodedBytes(6, 5, 7);
  const absl::StatusOr<Forecast> fits = ReadForecast({a, b}, o);
  ASSERT_TRUE(fits.ok()) << fits.status();
  EXPECT_EQ(fits->flow.num_times(), 6);
}

TEST(IngestLimitsTest, PastTheDeadlineTheReadFailsWithDeadlineExceeded) {
  const std::string path = test::TestTempDir() + "/small.nc";
  WriteFile(path, 3, 5, 7, /*write_data=*/true);
  ReadOptions o;
  o.deadline = absl::Now() - absl::Seconds(1);
  const absl::StatusOr<Forecast> f = ReadForecast({path}, o);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), absl::StatusCode::kDeadlineExceeded) << f.status();
  EXPECT_EQ(IngestReasonName(f.status()), "DEADLINE_EXCEEDED");
  o.deadline = absl::Now() + absl::Hours(1);
  EXPECT_TRUE(ReadForecast({path}, o).ok());
}

// One huge slice is not one uninterruptible read: it is read in bands of at most
// max_cells_per_read values, whole chunks each, with the deadline checked before each band. The
// clock here advances one second per look, so the look count is exact: 2 components x 4 bands
// (a 1 x 400 x 50 slice, chunks of 100 rows, bands of 5 000 values = 100 rows) plus the one
// before the file. Read as one block per slice it would be 3, and a deadline falling inside a
// slice would pass unnoticed until the slice ended.
TEST(IngestLimitsTest, AHugeSliceIsReadInBandsWithTheDeadlineCheckedBeforeEach) {
  const std::string path = test::TestTempDir() + "/tall.nc";
  WriteFile(path, 1, 400, 50, /*write_data=*/true, 0, {1, 100, 50});
  int looks = 0;
  const absl::Time t0 = absl::Now();
  ReadOptions o;
  o.source = "cf";
  o.max_cells_per_read = 5000;
  o.now = [&] { return t0 + absl::Seconds(++looks); };
  o.deadline = absl::InfiniteFuture();
  const absl::StatusOr<Forecast> whole = ReadForecast({path}, o);
  ASSERT_TRUE(whole.ok()) << whole.status();
  EXPECT_EQ(looks, 1 + 2 * 4);
  const LonLatGrid& g = whole->flow.grid();
  ASSERT_EQ(g.nlon, 50);
  ASSERT_EQ(g.nlat, 400);
  for (int j : {0, 99, 100, 101, 250, 399}) {  // Rows on both sides of band edges.
    for (int i : {0, 17, 49}) {
      EXPECT_FLOAT_EQ(whole->flow.u_slice(0)[g.index(i, j)], UAt(j * 50 + i)) << i << "," << j;
      EXPECT_FLOAT_EQ(whole->flow.v_slice(0)[g.index(i, j)], -0.1f);
    }
  }
  // The same file in one read per slice gives the same field.
  o.max_cells_per_read = 0;
  looks = 0;
  const absl::StatusOr<Forecast> one = ReadForecast({path}, o);
  ASSERT_TRUE(one.ok()) << one.status();
  EXPECT_EQ(looks, 1 + 2);
  EXPECT_TRUE(
      std::equal(one->flow.u_slice(0), one->flow.u_slice(0) + g.size(), whole->flow.u_slice(0)));
  // A deadline that passes after u's second band stops the read inside u's only slice.
  o.max_cells_per_read = 5000;
  looks = 0;
  o.deadline = t0 + absl::Seconds(3.5);
  const absl::StatusOr<Forecast> late = ReadForecast({path}, o);
  ASSERT_FALSE(late.ok());
  EXPECT_EQ(IngestReasonName(late.status()), "DEADLINE_EXCEEDED") << late.status();
  EXPECT_EQ(looks, 4);
}

// A chunk is decompressed whole to read any part of it, and on an unlimited time dimension it
// may be declared far longer than the data: one time step of 20 x 30 nodes (which fits the
// budget) stored in chunks of 64 steps is refused as TOO_LARGE before anything is read.
TEST(IngestLimitsTest, AChunkLargerThanTheBudgetIsRefusedBeforeReading) {
  const std::string path = test::TestTempDir() + "/long_chunks.nc";
  WriteFile(path, 1, 20, 30, /*write_data=*/true, 0, {64, 20, 30}, /*unlimited_time=*/true);
  ReadOptions o;
  o.source = "cf";
  o.max_decoded_bytes = ingest::DecodedBytes(1, 20, 30) * 4;  // The data fits 4 times over.
  const absl::StatusOr<Forecast> f = ReadForecast({path}, o);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(IngestReasonName(f.status()), "TOO_LARGE") << f.status();
  EXPECT_NE(f.status().message().find("chunks of 64 x 20 x 30 values (153600 bytes"),
            std::string::npos)
      << f.status();
  o.max_decoded_bytes = 64 * 20 * 30 * 4;  // Exactly one chunk: read.
  const absl::StatusOr<Forecast> ok = ReadForecast({path}, o);
  ASSERT_TRUE(ok.ok()) << ok.status();
  EXPECT_EQ(ok->flow.num_times(), 1);
}

}  // namespace
}  // namespace hh
