// Issue 3 §6 "Bad input": every bad file dropped into DATA/inbox/ is rejected by the REAL reader
// (ReadForecast + HashFiles, as `hitchhike inbox` wires it), moved to DATA/failed/ with a
// .reason file that starts with the stable reason code, and the catalog stays unchanged.
#include <netcdf.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "server/ingest/errors.h"
#include "server/ingest/inbox.h"
#include "server/ingest/reader.h"
#include "storage/catalog.h"
#include "storage/hash.h"
#include "tests/sample_files.h"

namespace hh {
namespace {

namespace fs = std::filesystem;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

#define NC_OK(x) ASSERT_EQ((x), NC_NOERR) << nc_strerror(x)

// The reader of RunInbox (server/tools/local/data_commands.cc).
absl::StatusOr<std::pair<Forecast, std::string>> RealReader(const std::vector<std::string>& paths,
                                                            const ReadOptions& = {}) {
  auto fc = ReadForecast(paths, ReadOptions{});
  if (!fc.ok()) return fc.status();
  auto hash = storage::HashFiles(paths);
  if (!hash.ok()) return hash.status();
  return std::make_pair(*std::move(fc), *std::move(hash));
}

// A small CF currents file; values f(k, j, i) in file order.
struct Spec {
  std::vector<double> lon = {10, 11, 12, 13};
  std::vector<double> lat = {40, 41, 42};
  std::vector<double> time = {0, 3600};  // seconds since 2024-01-01
  std::string units = "m s-1";
  std::function<double(int, int, int)> u = [](int k, int j, int i) {
    return 0.1 * k + 0.1 * j + 0.01 * i;
  };
  std::function<double(int, int, int)> v = [](int, int, int) { return -0.2; };
  bool omit_u = false, omit_v = false;
};

void PutText(int ncid, int varid, const std::string& name, const std::string& value) {
  ASSERT_EQ(nc_put_att_text(ncid, varid, name.c_str(), value.size(), value.data()), NC_NOERR);
}

void WriteSpec(const std::string& path, const Spec& s) {
  int ncid = -1, td = -1, yd = -1, xd = -1;
  NC_OK(nc_create(path.c_str(), NC_CLOBBER, &ncid));
  const int nt = s.time.size(), ny = s.lat.size(), nx = s.lon.size();
  NC_OK(nc_def_dim(ncid, "time", NC_UNLIMITED, &td));
  NC_OK(nc_def_dim(ncid, "lat", ny, &yd));
  NC_OK(nc_def_dim(ncid, "lon", nx, &xd));
  int tv = -1, yv = -1, xv = -1, uv = -1, vv = -1;
  NC_OK(nc_def_var(ncid, "time", NC_DOUBLE, 1, &td, &tv));
  PutText(ncid, tv, "units", "seconds since 2024-01-01 00:00:00");
  NC_OK(nc_def_var(ncid, "lat", NC_DOUBLE, 1, &yd, &yv));
  PutText(ncid, yv, "units", "degrees_north");
  NC_OK(nc_def_var(ncid, "lon", NC_DOUBLE, 1, &xd, &xv));
  PutText(ncid, xv, "units", "degrees_east");
  const int d3[3] = {td, yd, xd};
  if (!s.omit_u) {
    NC_OK(nc_def_var(ncid, "u", NC_FLOAT, 3, d3, &uv));
  }
  if (!s.omit_v) {
    NC_OK(nc_def_var(ncid, "v", NC_FLOAT, 3, d3, &vv));
  }
  for (int varid : {uv, vv}) {
    if (varid < 0) continue;
    const float fill = std::numeric_limits<float>::quiet_NaN();
    NC_OK(nc_put_att_float(ncid, varid, "_FillValue", NC_FLOAT, 1, &fill));
    PutText(ncid, varid, "units", s.units);
  }
  NC_OK(nc_enddef(ncid));
  const size_t t0[1] = {0}, tn[1] = {s.time.size()};
  NC_OK(nc_put_vara_double(ncid, tv, t0, tn, s.time.data()));
  NC_OK(nc_put_var_double(ncid, yv, s.lat.data()));
  NC_OK(nc_put_var_double(ncid, xv, s.lon.data()));
  for (int c = 0; c < 2; ++c) {
    const int varid = c == 0 ? uv : vv;
    if (varid < 0) continue;
    std::vector<float> buf;
    for (int k = 0; k < nt; ++k) {
      for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i)
          buf.push_back(static_cast<float>((c == 0 ? s.u : s.v)(k, j, i)));
      }
    }
    const size_t st[3] = {0, 0, 0}, ct[3] = {s.time.size(), s.lat.size(), s.lon.size()};
    NC_OK(nc_put_vara_float(ncid, varid, st, ct, buf.data()));
  }
  NC_OK(nc_close(ncid));
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::set<std::string> Names(const fs::path& dir) {
  std::set<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& de : fs::directory_iterator(dir)) out.insert(de.path().filename().string());
  return out;
}

class IngestInboxTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("hh_ingest_inbox_" + std::string(info->name()) + "_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(inbox());
    auto cat = storage::Catalog::Open(dir_.string());
    ASSERT_TRUE(cat.ok()) << cat.status();
    catalog_ = *std::move(cat);
    // One good forecast already catalogued, so "unchanged" is not trivially "empty".
    const std::string good = (inbox() / "seed.nc").string();
    Spec s;
    s.u = [](int, int, int) { return 0.3; };
    WriteSpec(good, s);
    auto items =
        ingest::ProcessInbox(dir_.string(), *catalog_, RealReader, ingest::InboxOptions{0});
    ASSERT_TRUE(items.ok()) << items.status();
    ASSERT_EQ(items->size(), 1u);
    ASSERT_EQ((*items)[0].outcome, ingest::InboxOutcome::kIngested) << (*items)[0].status;
    ASSERT_EQ(Ids().size(), 1u);
  }
  void TearDown() override {
    catalog_.reset();
    std::error_code ec;
    if (!HasFailure()) fs::remove_all(dir_, ec);
  }

  fs::path inbox() const { return dir_ / "inbox"; }
  fs::path failed() const { return dir_ / "failed"; }
  std::string InboxPath(const std::string& name) const { return (inbox() / name).string(); }

  std::set<std::string> Ids() const {
    std::set<std::string> ids;
    for (const auto& e : catalog_->snapshot()->entries()) ids.insert(e.id);
    return ids;
  }

  // Processes the inbox, which must hold exactly the entry `name`, and checks the rejection.
  void ExpectRejected(const std::string& name, const std::string& code) {
    SCOPED_TRACE(name + " -> " + code);
    const std::set<std::string> before = Ids();
    const std::set<std::string> failed_before = Names(failed());
    ASSERT_EQ(Names(inbox()), std::set<std::string>{name});
    auto items =
        ingest::ProcessInbox(dir_.string(), *catalog_, RealReader, ingest::InboxOptions{0});
    ASSERT_TRUE(items.ok()) << items.status();
    ASSERT_EQ(items->size(), 1u);
    const ingest::InboxItem& it = (*items)[0];
    EXPECT_EQ(it.name, name);
    EXPECT_EQ(it.outcome, ingest::InboxOutcome::kRejected) << it.status;
    EXPECT_EQ(IngestReasonName(it.status), code) << it.status;
    EXPECT_TRUE(it.forecast_id.empty());
    EXPECT_EQ(fs::path(it.moved_to), failed() / name);
    EXPECT_TRUE(fs::exists(failed() / name));
    const std::string reason = ReadAll((failed() / (name + ".reason")).string());
    const std::string first_token = reason.substr(0, reason.find(' '));
    EXPECT_EQ(first_token, code + ":") << reason;
    EXPECT_GT(reason.size(), code.size() + 2) << "no message after the code: " << reason;
    EXPECT_TRUE(Names(inbox()).empty());
    EXPECT_EQ(Ids(), before);
    std::set<std::string> failed_after = Names(failed());
    for (const std::string& n : failed_before) failed_after.erase(n);
    EXPECT_EQ(failed_after, (std::set<std::string>{name, name + ".reason"}));
  }

  void WriteBytes(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary).write(bytes.data(), bytes.size());
  }

  fs::path dir_;
  std::unique_ptr<storage::Catalog> catalog_;
};

TEST_F(IngestInboxTest, TruncatedRealSamples) {
  for (const std::string& src : test::IngestSamplePaths()) {
    const std::string bytes = ReadAll(src);
    ASSERT_GT(bytes.size(), 1000u) << src;
    const std::string name = "half_" + fs::path(src).filename().string();
    WriteBytes(InboxPath(name), bytes.substr(0, bytes.size() / 2));
    ExpectRejected(name, "TRUNCATED");
  }
}

TEST_F(IngestInboxTest, TextFile) {
  WriteBytes(InboxPath("notes.nc"), "time,u,v\n0,0.1,0.2\n");
  ExpectRejected("notes.nc", "NOT_NETCDF");
}

TEST_F(IngestInboxTest, ZeroByteFile) {
  WriteBytes(InboxPath("empty.nc"), "");
  ExpectRejected("empty.nc", "EMPTY_FILE");
}

// An HDF5 signature followed by junk. ingest_errors_test documents NOT_NETCDF for a valid-looking
// HDF5 superblock with a garbage object header; bare junk after the signature is the same case
// from the reader's point of view (HDF5 but not NetCDF), and it must not be mistaken for a
// damaged NetCDF-4 file.
TEST_F(IngestInboxTest, Hdf5SignatureThenJunk) {
  std::string bytes = "\x89HDF\r\n\x1a\n";
  for (int k = 0; k < 504; ++k) bytes.push_back(static_cast<char>('a' + k % 26));
  WriteBytes(InboxPath("fake_hdf5.nc"), bytes);
  ExpectRejected("fake_hdf5.nc", "NOT_NETCDF");
}

TEST_F(IngestInboxTest, MissingU) {
  Spec s;
  s.omit_u = true;
  WriteSpec(InboxPath("no_u.nc"), s);
  ExpectRejected("no_u.nc", "MISSING_VARIABLE");
}

TEST_F(IngestInboxTest, MissingV) {
  Spec s;
  s.omit_v = true;
  WriteSpec(InboxPath("no_v.nc"), s);
  ExpectRejected("no_v.nc", "MISSING_VARIABLE");
}

TEST_F(IngestInboxTest, NonMonotonicTimes) {
  Spec s;
  s.time = {0, 7200, 3600};
  WriteSpec(InboxPath("nonmono.nc"), s);
  ExpectRejected("nonmono.nc", "NON_MONOTONIC_TIME");
}

TEST_F(IngestInboxTest, DuplicateTimes) {
  Spec s;
  s.time = {0, 3600, 3600};
  WriteSpec(InboxPath("dup.nc"), s);
  ExpectRejected("dup.nc", "DUPLICATE_TIME");
}

TEST_F(IngestInboxTest, AllNanCurrents) {
  Spec s;
  s.u = [](int, int, int) { return kNan; };
  s.v = [](int, int, int) { return kNan; };
  WriteSpec(InboxPath("all_nan.nc"), s);
  ExpectRejected("all_nan.nc", "ALL_LAND");
}

TEST_F(IngestInboxTest, ThousandMetresPerSecond) {
  Spec s;
  s.u = [](int, int, int) { return 1e3; };
  WriteSpec(InboxPath("fast.nc"), s);
  ExpectRejected("fast.nc", "SPEED_OUT_OF_RANGE");
}

TEST_F(IngestInboxTest, UnknownUnits) {
  Spec s;
  s.units = "furlongs per fortnight";
  WriteSpec(InboxPath("furlongs.nc"), s);
  ExpectRejected("furlongs.nc", "UNKNOWN_UNITS");
}

TEST_F(IngestInboxTest, MultiFileCycleWithMismatchedGrids) {
  fs::create_directories(inbox() / "cycle");
  Spec a, b;
  a.time = {0};
  b.time = {3600};
  b.lon = {10.5, 11.5, 12.5, 13.5};
  WriteSpec(InboxPath("cycle/a.nc"), a);
  WriteSpec(InboxPath("cycle/b.nc"), b);
  ExpectRejected("cycle", "GRID_MISMATCH");
  // The whole directory moved, both files with it.
  EXPECT_EQ(Names(failed() / "cycle"), (std::set<std::string>{"a.nc", "b.nc"}));
}

TEST_F(IngestInboxTest, GoodMultiFileCycleIsOneForecast) {
  fs::create_directories(inbox() / "cycle");
  Spec a, b;
  a.time = {0, 3600};
  b.time = {7200, 10800, 14400};
  WriteSpec(InboxPath("cycle/a.nc"), a);
  WriteSpec(InboxPath("cycle/b.nc"), b);
  const std::set<std::string> before = Ids();
  auto items = ingest::ProcessInbox(dir_.string(), *catalog_, RealReader, ingest::InboxOptions{0});
  ASSERT_TRUE(items.ok()) << items.status();
  ASSERT_EQ(items->size(), 1u);
  const ingest::InboxItem& it = (*items)[0];
  EXPECT_EQ(it.name, "cycle");
  ASSERT_EQ(it.outcome, ingest::InboxOutcome::kIngested) << it.status;
  EXPECT_EQ(fs::path(it.moved_to), dir_ / "archive" / "cycle");
  EXPECT_EQ(Names(dir_ / "archive" / "cycle"), (std::set<std::string>{"a.nc", "b.nc"}));
  EXPECT_TRUE(Names(inbox()).empty());
  std::set<std::string> after = Ids();
  EXPECT_EQ(after.size(), before.size() + 1);
  EXPECT_EQ(after.count(it.forecast_id), 1u);
  const storage::ForecastEntry* e = catalog_->snapshot()->Get(it.forecast_id);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->num_times, 5);
  EXPECT_EQ(e->nlon, 4);
  EXPECT_EQ(e->nlat, 3);
  EXPECT_EQ(e->files.size(), 2u);
  EXPECT_DOUBLE_EQ(e->valid_end_unix_s - e->valid_start_unix_s, 14400.0);
}

TEST_F(IngestInboxTest, PathsOutsideTheInboxAreRejected) {
  for (const std::string& name : {std::string("../x.nc"), std::string("sub/../../x.nc"),
                                  (dir_ / "x.nc").string(), std::string("/etc/passwd")}) {
    auto p = ingest::ResolveInboxPath(dir_.string(), name);
    EXPECT_FALSE(p.ok()) << name << " -> " << (p.ok() ? *p : "");
    EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument) << name;
  }
  // A plain name resolves inside the inbox (so the refusals above are about the path).
  auto ok = ingest::ResolveInboxPath(dir_.string(), "x.nc");
  ASSERT_TRUE(ok.ok()) << ok.status();
  EXPECT_EQ(fs::path(*ok).lexically_normal(), (inbox() / "x.nc").lexically_normal());
}

}  // namespace
}  // namespace hh
