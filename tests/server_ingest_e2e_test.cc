// End-to-end tests of hitchhiked's ingest side (issue 13): broken and good NetCDF-4 (HDF5)
// files through the inbox and ImportForecast leave only JSON lines in the daemon's log (the
// HDF5 library's own "HDF5-DIAG" error printing is silenced on every thread).
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "server/ingest/netcdf/netcdf_currents.h"
#include "server/planning/flow/analytic.h"
#include "tests/server_e2e_fixture.h"
#include "tests/server_util.h"
#include "tests/wait_util.h"

namespace hh::test {
namespace {

namespace fs = std::filesystem;

std::string ReadBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Writes `bytes` as inbox/<name> (through a temp name outside the inbox and a rename).
void DropInInbox(const std::string& data, const std::string& name, const std::string& bytes) {
  fs::create_directories(data + "/inbox");
  const std::string tmp = absl::StrCat(data, "/", name, ".tmp");
  std::ofstream(tmp, std::ios::binary) << bytes;
  fs::rename(tmp, absl::StrCat(data, "/inbox/", name));
}

TEST_F(ServerE2eTest, BrokenNetcdf4FilesLeaveOnlyJsonLinesInTheLog) {
  ASSERT_NO_FATAL_FAILURE(StartServer({"--inbox-poll-s", "0.2", "--inbox-min-age-s", "0.2"}));
  // A valid NetCDF-4 (HDF5) forecast, and a copy with its middle scrambled: HDF5 opens it and
  // then fails inside, which is where it prints its error stack.
  auto grid = LonLatGrid::FromBounds(-90, -88, 24, 26, 41, 41);
  ASSERT_TRUE(grid.ok());
  auto flow = SampleFlow(UniformFlow(0.2, 0), *grid, EvenTimes(1704067200, 48 * 3600.0, 3600.0));
  ASSERT_TRUE(flow.ok());
  const std::string good_path = Path("good.nc");
  ASSERT_TRUE(WriteCfCurrents(*flow, good_path).ok());
  const std::string good = ReadBytes(good_path);
  ASSERT_EQ(good.substr(1, 3), "HDF") << "not a NetCDF-4 file";
  std::string broken = good;
  for (size_t i = broken.size() / 3; i < broken.size() * 2 / 3; ++i) broken[i] ^= 0x5a;

  DropInInbox(data_, "good.nc", good);
  DropInInbox(data_, "broken.nc", broken);
  ASSERT_TRUE(WaitUntil(
      [&] {
        return fs::exists(data_ + "/archive/good.nc") &&
               fs::exists(data_ + "/failed/broken.nc.reason");
      },
      "the inbox to archive good.nc and reject broken.nc"));
  // The same broken bytes through ImportForecast (the import thread).
  const RestResult r =
      Rest("POST", "/v1/forecasts:import", acme_,
           absl::StrCat(R"({"filename":"up.nc","content":")", absl::Base64Escape(broken), "\"}"));
  ASSERT_EQ(r.status, 200) << r.body;
  ASSERT_TRUE(WaitUntil([&] { return fs::exists(data_ + "/failed/up.nc.reason"); },
                        "the broken upload in failed/"));

  const std::string log = server_->Log();
  int lines = 0;
  for (absl::string_view line : absl::StrSplit(log, '\n', absl::SkipEmpty())) {
    ++lines;
    google::protobuf::Struct s;
    EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(std::string(line), &s).ok() &&
                s.fields().contains("msg"))
        << "not a JSON log line: " << line;
  }
  EXPECT_GT(lines, 3);
  EXPECT_EQ(log.find("HDF5-DIAG"), std::string::npos);
}

}  // namespace
}  // namespace hh::test
