#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "gtest/gtest.h"
#include "server/planning/flow/analytic.h"
#include "storage/blob.h"
#include "storage/forecast_blob.h"
#include "storage/hash.h"
#include "tests/temp_dir.h"

namespace hh::storage {
namespace {

namespace fs = std::filesystem;
constexpr double kT0 = 1704067200.0;  // 2024-01-01T00:00:00Z

std::string FreshDir(const std::string& name) { return test::FreshTestDir(name); }

Forecast MakeForecast(int nlon, int nlat, int nt, bool with_land) {
  const LonLatGrid grid = *LonLatGrid::FromBounds(-80, -60, 20, 40, nlon, nlat);
  FlowField flow = *SampleFlow(RigidRotationFlow(-70, 30, 1e-5), grid,
                               EvenTimes(kT0, 3600.0 * (nt - 1), 3600.0));
  if (with_land) {
    std::vector<uint8_t> land(grid.size(), 0);
    for (size_t c = 0; c < land.size(); c += 7) land[c] = 1;
    EXPECT_TRUE(flow.AddObstacles(land).ok());
  }
  Forecast fc;
  fc.source = "cf";
  fc.product = "test-product";
  fc.issue_unix_s = kT0 - 1800;
  fc.files = {"/in/a.nc", "/in/b.nc"};
  fc.flow = std::move(flow);
  return fc;
}

void FlipByte(const std::string& path, off_t offset) {
  const int fd = ::open(path.c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  uint8_t b = 0;
  ASSERT_EQ(::pread(fd, &b, 1, offset), 1);
  b ^= 0x40;
  ASSERT_EQ(::pwrite(fd, &b, 1, offset), 1);
  ::close(fd);
}

TEST(StorageBlobTest, ForecastRoundTripsBitForBit) {
  const std::string path = FreshDir("roundtrip") + "/f.hhb";
  const Forecast fc = MakeForecast(21, 17, 4, /*with_land=*/true);
  ASSERT_TRUE(WriteForecastBlob(path, fc).ok());

  auto blob = MappedBlob::Open(path);
  ASSERT_TRUE(blob.ok()) << blob.status();
  EXPECT_EQ((*blob)->kind(), BlobKind::kForecast);
  EXPECT_EQ((*blob)->num_fields(), 2);
  EXPECT_TRUE((*blob)->grid().SameNodes(fc.flow.grid(), 0));
  // Zero-copy views point into the mapping and hold the written values.
  const size_t n = fc.flow.grid().size();
  ASSERT_EQ((*blob)->field(1).size(), n * 4);
  EXPECT_EQ(std::memcmp((*blob)->field(1).data(), fc.flow.v_slice(0), n * 4 * sizeof(float)), 0);
  EXPECT_EQ(reinterpret_cast<uintptr_t>((*blob)->field(0).data()) % kBlobAlignment, 0u);
  EXPECT_EQ(reinterpret_cast<uintptr_t>((*blob)->times_unix_s().data()) % kBlobAlignment, 0u);

  auto back = ForecastFromBlob(**blob);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->source, "cf");
  EXPECT_EQ(back->product, "test-product");
  EXPECT_EQ(back->issue_unix_s, fc.issue_unix_s);
  EXPECT_EQ(back->files, fc.files);
  EXPECT_EQ(back->flow.times_unix_s(), fc.flow.times_unix_s());
  EXPECT_EQ(back->flow.land_mask(), fc.flow.land_mask());
  EXPECT_GT(back->flow.land_fraction(), 0.1);
  EXPECT_EQ(std::memcmp(back->flow.u_slice(0), fc.flow.u_slice(0), n * 4 * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(back->flow.v_slice(0), fc.flow.v_slice(0), n * 4 * sizeof(float)), 0);
  EXPECT_EQ(back->flow.max_speed_mps(), fc.flow.max_speed_mps());
}

TEST(StorageBlobTest, HeaderFieldsAreWhereTheFormatSays) {
  const std::string path = FreshDir("header") + "/f.hhb";
  ASSERT_TRUE(WriteForecastBlob(path, MakeForecast(5, 4, 3, false)).ok());
  std::ifstream in(path, std::ios::binary);
  char head[kBlobHeaderSize];
  in.read(head, sizeof(head));
  ASSERT_TRUE(in);
  EXPECT_EQ(std::string(head, 6), "HHBLOB");
  uint32_t version, kind, dtype, nfields, ntimes, nlon, nlat;
  std::memcpy(&version, head + 8, 4);
  std::memcpy(&kind, head + 12, 4);
  std::memcpy(&dtype, head + 16, 4);
  std::memcpy(&nfields, head + 20, 4);
  std::memcpy(&ntimes, head + 24, 4);
  std::memcpy(&nlon, head + 28, 4);
  std::memcpy(&nlat, head + 32, 4);
  EXPECT_EQ(version, 1u);
  EXPECT_EQ(kind, 1u);
  EXPECT_EQ(dtype, 1u);
  EXPECT_EQ(nfields, 2u);
  EXPECT_EQ(ntimes, 3u);
  EXPECT_EQ(nlon, 5u);
  EXPECT_EQ(nlat, 4u);
  uint64_t payload_sum;
  std::memcpy(&payload_sum, head + 128, 8);
  std::ifstream all(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(all)), std::istreambuf_iterator<char>());
  EXPECT_EQ(payload_sum, Xxh64(bytes.data() + kBlobHeaderSize, bytes.size() - kBlobHeaderSize));
}

TEST(StorageBlobTest, CorruptPayloadIsDataLoss) {
  const std::string path = FreshDir("corrupt_payload") + "/f.hhb";
  ASSERT_TRUE(WriteForecastBlob(path, MakeForecast(9, 8, 2, false)).ok());
  ASSERT_TRUE(MappedBlob::Open(path).ok());
  FlipByte(path, kBlobHeaderSize + 100);
  auto blob = MappedBlob::Open(path);
  ASSERT_FALSE(blob.ok());
  EXPECT_EQ(blob.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_NE(blob.status().message().find("checksum"), std::string::npos) << blob.status();
  EXPECT_NE(blob.status().message().find(path), std::string::npos);
  // Skipping the payload check is explicit.
  EXPECT_TRUE(MappedBlob::Open(path, /*verify_payload=*/false).ok());
}

TEST(StorageBlobTest, CorruptHeaderTruncationAndVersionAreDataLoss) {
  const std::string dir = FreshDir("corrupt_header");
  const Forecast fc = MakeForecast(9, 8, 2, false);
  for (const off_t offset : {0, 8, 28, 80}) {
    const std::string path = dir + "/h" + std::to_string(offset) + ".hhb";
    ASSERT_TRUE(WriteForecastBlob(path, fc).ok());
    FlipByte(path, offset);
    auto blob = MappedBlob::Open(path);
    ASSERT_FALSE(blob.ok()) << "offset " << offset;
    EXPECT_EQ(blob.status().code(), absl::StatusCode::kDataLoss) << blob.status();
  }
  const std::string path = dir + "/trunc.hhb";
  ASSERT_TRUE(WriteForecastBlob(path, fc).ok());
  fs::resize_file(path, fs::file_size(path) - 3);
  auto blob = MappedBlob::Open(path);
  ASSERT_FALSE(blob.ok());
  EXPECT_EQ(blob.status().code(), absl::StatusCode::kDataLoss);
  fs::resize_file(path, 10);
  blob = MappedBlob::Open(path);
  ASSERT_FALSE(blob.ok());
  EXPECT_EQ(blob.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_EQ(MappedBlob::Open(dir + "/missing.hhb").status().code(), absl::StatusCode::kNotFound);
}

TEST(StorageBlobTest, WriteFaultReportsResourceExhausted) {
  const std::string path = FreshDir("enospc") + "/f.hhb";
  int calls = 0;
  const absl::Status s = WriteForecastBlob(path, MakeForecast(9, 8, 2, false), [&](size_t) {
    ++calls;
    return ENOSPC;
  });
  EXPECT_EQ(s.code(), absl::StatusCode::kResourceExhausted) << s;
  EXPECT_EQ(calls, 1);
}

TEST(StorageBlobTest, RejectsMismatchedSpec) {
  const std::string path = FreshDir("badspec") + "/f.hhb";
  const LonLatGrid grid = *LonLatGrid::Create(0, 0, 1, 1, 3, 3);
  const std::vector<double> times = {kT0};
  const std::vector<float> values(8, 0.0f);  // one short
  const std::vector<uint8_t> mask(9, 0);
  BlobSpec spec;
  spec.kind = BlobKind::kValueFunction;
  spec.grid = grid;
  spec.times_unix_s = times;
  spec.fields = {values};
  spec.mask = mask;
  EXPECT_EQ(WriteBlobFile(path, spec).code(), absl::StatusCode::kInvalidArgument);
  const std::vector<float> ok_values(9, 1.5f);
  spec.fields = {ok_values};
  spec.meta = {{"objective", "min"}, {"forecast_id", "fc-x"}};
  ASSERT_TRUE(WriteBlobFile(path, spec).ok());
  auto blob = MappedBlob::Open(path);
  ASSERT_TRUE(blob.ok()) << blob.status();
  EXPECT_EQ((*blob)->kind(), BlobKind::kValueFunction);
  EXPECT_EQ((*blob)->field(0)[8], 1.5f);
  EXPECT_EQ((*blob)->MetaValue("forecast_id"), "fc-x");
  // A value-function blob is not a forecast.
  EXPECT_EQ(ForecastFromBlob(**blob).status().code(), absl::StatusCode::kFailedPrecondition);
}

// Issue 3 size: 1441 x 661 nodes (1/4 degree box), 8 steps, about 61 MB: the blob round-trips
// (with and without payload verification) and a byte flipped deep in the payload is caught by
// the verified open only. How long a verified open of this size takes is measured by
// bench/storage_bench.cc (BM_MmapLoadCmems, the 1441 x 661 CMEMS sample), not here.
TEST(StorageBlobTest, AnIssue3SizeForecastRoundTrips) {
  const std::string path = FreshDir("big") + "/big.hhb";
  const LonLatGrid grid = *LonLatGrid::Create(-100, -30, 0.25, 0.08, 1441, 661);
  const int nt = 8;
  std::vector<float> u(grid.size() * nt), v(grid.size() * nt);
  for (size_t c = 0; c < u.size(); ++c) {
    u[c] = static_cast<float>(c % 1000) * 1e-3f;
    v[c] = -u[c];
  }
  Forecast fc;
  fc.source = "hycom";
  fc.issue_unix_s = kT0;
  fc.flow = *FlowField::Create(grid, EvenTimes(kT0, 3600.0 * (nt - 1), 3600.0), u, v);
  ASSERT_TRUE(WriteForecastBlob(path, fc).ok());
  EXPECT_GT(fs::file_size(path), 2 * u.size() * sizeof(float));
  ASSERT_TRUE(MappedBlob::Open(path, /*verify_payload=*/false).ok());
  auto blob = MappedBlob::Open(path);
  ASSERT_TRUE(blob.ok()) << blob.status();
  auto copy = ForecastFromBlob(**blob);
  ASSERT_TRUE(copy.ok()) << copy.status();
  ASSERT_EQ(copy->flow.num_times(), nt);
  EXPECT_EQ(copy->flow.grid().nlon, 1441);
  EXPECT_EQ(copy->flow.grid().nlat, 661);
  for (int k = 0; k < nt; ++k) {
    ASSERT_EQ(0, std::memcmp(copy->flow.u_slice(k), u.data() + k * grid.size(),
                             grid.size() * sizeof(float)))
        << "u slice " << k;
    ASSERT_EQ(0, std::memcmp(copy->flow.v_slice(k), v.data() + k * grid.size(),
                             grid.size() * sizeof(float)))
        << "v slice " << k;
  }
  blob = absl::InternalError("closed");
  FlipByte(path, static_cast<off_t>(fs::file_size(path) * 3 / 4));
  EXPECT_TRUE(absl::IsDataLoss(MappedBlob::Open(path).status()));
  EXPECT_TRUE(MappedBlob::Open(path, /*verify_payload=*/false).ok());
}

}  // namespace
}  // namespace hh::storage
