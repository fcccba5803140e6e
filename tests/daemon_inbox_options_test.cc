// The inbox quiet time is one number everywhere (issue 13): the daemon's default, the CLI's
// and the library's default are 10 s, and docs/data.md says so.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "server/ingest/inbox.h"
#include "server/transport/daemon/server.h"

namespace hh {
namespace {

TEST(DaemonInboxOptions, QuietTimeDefaultsAgreeWithTheDocs) {
  EXPECT_EQ(daemon::DaemonOptions().inbox_min_age_s, 10);
  EXPECT_EQ(ingest::InboxOptions().min_age_s, daemon::DaemonOptions().inbox_min_age_s);
  // docs/ is beside tests/. __FILE__ is relative to the build directory when ccache rewrites
  // paths (CCACHE_BASEDIR; Ninja compiles from the build directory).
  std::filesystem::path file(__FILE__);
  if (file.is_relative()) file = std::filesystem::path(HH_BINARY_DIR) / file;
  const std::filesystem::path docs_path = file.parent_path().parent_path() / "docs" / "data.md";
  std::ifstream docs(docs_path);
  ASSERT_TRUE(docs.good()) << docs_path;
  std::stringstream ss;
  ss << docs.rdbuf();
  EXPECT_NE(ss.str().find("`--inbox-min-age-s` (default 10 s"), std::string::npos);
}

}  // namespace
}  // namespace hh
