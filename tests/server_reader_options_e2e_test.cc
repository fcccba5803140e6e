// Reader options through the real daemon (issue 12): `hitchhike forecasts import --option` and
// REST ImportForecast's reader_options read a grid-relative file that is refused without them;
// a bad or unknown option is INVALID_ARGUMENT / HTTP 400 naming it; an inbox entry's
// NAME.options.json is honoured by the daemon's inbox loop. After the server stops, the stored
// forecasts read east (vector-frame grid), as `hitchhike ingest --vector-frame grid` reads it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "storage/catalog.h"
#include "tests/reader_options_files.h"
#include "tests/server_e2e_fixture.h"
#include "tests/server_util.h"
#include "tests/wait_util.h"

namespace hh::test {
namespace {

namespace fs = std::filesystem;

TEST_F(ServerE2eTest, ReaderOptionsOnImportsAndTheInbox) {
  ASSERT_NO_FATAL_FAILURE(StartServer({"--inbox-poll-s", "0.2", "--inbox-min-age-s", "0"}));
  const std::string file = Path("rot.nc");
  WriteFile(file, GridRelativeNoFrameFile());
  const std::vector<std::string> import = {
      "--server", server_->grpc_target(), "--api-key", acme_, "forecasts", "import", "--file", file,
      "--wait"};
  // Without the option: the import fails naming the flag.
  RunResult plain = Run(import);
  EXPECT_EQ(plain.exit_code, 2) << plain.err;
  EXPECT_NE(plain.err.find("--vector-frame"), std::string::npos) << plain.err;
  // With it: catalogued.
  std::vector<std::string> with = import;
  with.insert(with.end(), {"--option", "vector-frame=grid", "--json"});
  RunOk(with);
  // A bad value: refused before anything runs (exit 2), the option named.
  std::vector<std::string> bad = import;
  bad.insert(bad.end(), {"--option", "vector-frame=sideways"});
  RunResult refused = Run(bad);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("reader option vector-frame: must be auto, east-north or grid"),
            std::string::npos)
      << refused.err;
  // REST: an unknown option is 400 naming it.
  const std::string body =
      absl::StrCat(R"({"filename":"rot.nc","content":")", absl::Base64Escape(ReadWhole(file)),
                   R"(","reader_options":{"frobnicate":"1"}})");
  RestResult r = Rest("POST", "/v1/forecasts:import", acme_, body);
  ExpectRestError(r, 400, "INVALID_ARGUMENT");
  EXPECT_NE(ErrorMessage(r.body).find("reader option frobnicate: unknown reader option"),
            std::string::npos)
      << r.body;
  // The inbox: an options file beside the entry (east-north: read 30 deg south of east).
  fs::create_directories(data_ + "/inbox");
  std::ofstream(data_ + "/inbox/rot_inbox.nc.options.json") << R"({"vector-frame": "east-north"})";
  fs::copy_file(file, data_ + "/inbox/.rot_inbox.nc");
  fs::rename(data_ + "/inbox/.rot_inbox.nc", data_ + "/inbox/rot_inbox.nc");
  // The options file follows its entry (a crash in between leaves it, not the entry, behind).
  ASSERT_TRUE(WaitUntil(
      [&] {
        return fs::exists(data_ + "/archive/rot_inbox.nc") &&
               fs::exists(data_ + "/archive/rot_inbox.nc.options.json");
      },
      "the inbox entry and its options archived"))
      << server_->Log();
  server_->Kill(SIGTERM);
  server_->Wait();

  auto catalog = storage::Catalog::Open(data_);
  ASSERT_TRUE(catalog.ok()) << catalog.status();
  const auto snap = (*catalog)->snapshot();
  ASSERT_EQ(snap->entries().size(), 2u);
  std::vector<double> dirs;
  for (const storage::ForecastEntry& e : snap->entries()) {
    auto f = (*catalog)->LoadForecast(e.id);
    ASSERT_TRUE(f.ok()) << f.status();
    dirs.push_back(DirectionOf(*f).dir_deg);
  }
  std::sort(dirs.begin(), dirs.end());
  EXPECT_NEAR(dirs[0], -30, 0.5);  // the inbox's east-north
  EXPECT_NEAR(dirs[1], 0, 0.5);    // the import's grid
}

}  // namespace
}  // namespace hh::test
