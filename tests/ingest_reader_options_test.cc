// Reader options by name (issue 12, server/ingest/reader_options.h): the one parser behind the
// CLI flags, ImportForecast's reader_options and the inbox's NAME.options.json refuses unknown
// and bad options naming them, and the inbox reads an entry with its options file: the same
// grid-relative file is refused without one, read eastward with "vector-frame": "grid" and 30 deg
// off with "east-north" (another forecast: the options are in the content hash), and a NEMO
// cycle directory brings its V and mesh files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "absl/strings/match.h"
#include "server/ingest/inbox.h"
#include "server/ingest/reader_options.h"
#include "storage/catalog.h"
#include "tests/reader_options_files.h"
#include "tests/temp_dir.h"

namespace hh {
namespace {

namespace fs = std::filesystem;
using ingest::ApplyReaderOptions;
using ingest::InboxItem;
using ingest::InboxOutcome;
using ingest::ReaderOptionContext;
using ingest::ReaderOptionValues;

absl::Status Apply(const ReaderOptionValues& v, ReadOptions* o = nullptr) {
  ReadOptions scratch;
  return ApplyReaderOptions(v, ReaderOptionContext{}, o != nullptr ? o : &scratch);
}

void ExpectRefused(const ReaderOptionValues& v, const std::string& named) {
  const absl::Status s = Apply(v);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << named << ": " << s;
  EXPECT_TRUE(absl::StartsWith(s.message(), "--" + named + ":")) << s;
}

TEST(ReaderOptionsTest, UnknownAndBadOptionsAreRefusedNamingThem) {
  ExpectRefused({{"frobnicate", "1"}}, "frobnicate");
  EXPECT_NE(Apply({{"frobnicate", "1"}}).message().find("known: source, issued"),
            std::string::npos);
  ExpectRefused({{"vector-frame", "sideways"}}, "vector-frame");
  ExpectRefused({{"vector-frame", "grid"}, {"vector-frame", "grid"}}, "vector-frame");
  ExpectRefused({{"valid-time", "yesterday"}}, "valid-time");
  ExpectRefused({{"time-origin", "2024-13-01"}}, "time-origin");
  ExpectRefused({{"issued", "noon"}}, "issued");
  ExpectRefused({{"time-units", "fortnights"}}, "time-units");
  ExpectRefused({{"grid-deg", "11"}}, "grid-deg");
  ExpectRefused({{"grid-deg", "0.1x"}}, "grid-deg");
  ExpectRefused({{"zero-is-water", "yes"}}, "zero-is-water");
  ExpectRefused({{"source", "nemo"}}, "source");
  ExpectRefused({{"u-var", ""}}, "u-var");
  ExpectRefused({{"mask", "m.nc:"}}, "mask");
  ExpectRefused({{"roms-barotropic", "true"}, {"u-var", "u"}}, "roms-barotropic");
  // A resolver that refuses a file names the option.
  ReaderOptionContext ctx;
  ctx.prefix = "reader option ";
  ctx.resolve = [](const std::string&) -> absl::StatusOr<std::string> {
    return absl::NotFoundError("not uploaded");
  };
  ReadOptions o;
  const absl::Status s = ApplyReaderOptions({{"mesh", "m.nc"}}, ctx, &o);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "reader option mesh: not uploaded");
}

TEST(ReaderOptionsTest, GoodOptionsSetTheReadOptions) {
  ReadOptions o;
  ASSERT_TRUE(Apply({{"vector-frame", "grid"},
                     {"zero-is-water", "true"},
                     {"valid-time", "2024-01-02T00:00:00Z"},
                     {"time-origin", "2024-01-01T00:00:00Z"},
                     {"time-units", "hours since 2024-01-01"},
                     {"grid-deg", "0.25"},
                     {"source", "cf"},
                     {"issued", "2024-01-01T06:00:00Z"},
                     {"roms-barotropic", "true"},
                     {"v-file", "V.nc"},
                     {"mesh", "mesh.nc"},
                     {"mask", "mesh.nc:tmask"}},
                    &o)
                  .ok());
  EXPECT_EQ(o.vector_frame, "grid");
  EXPECT_TRUE(o.zero_is_water);
  EXPECT_EQ(*o.valid_time_unix_s, 1704153600.0);
  EXPECT_EQ(*o.time_origin_unix_s, 1704067200.0);
  EXPECT_EQ(*o.issued_unix_s, 1704067200.0 + 6 * 3600);
  EXPECT_EQ(o.time_units, "hours since 2024-01-01");
  EXPECT_EQ(o.regrid_deg, 0.25);
  EXPECT_EQ(o.source, "cf");
  EXPECT_EQ(o.u_var, "ubar");
  EXPECT_EQ(o.v_var, "vbar");
  EXPECT_EQ(o.v_file, "V.nc");
  EXPECT_EQ(o.mesh_file, "mesh.nc");
  EXPECT_EQ(o.mask_file, "mesh.nc");
  EXPECT_EQ(o.mask_var, "tmask");
  // A mask that names no file is a variable of the forecast file.
  ReadOptions m;
  ASSERT_TRUE(Apply({{"mask", "lsm"}}, &m).ok());
  EXPECT_EQ(m.mask_file, "");
  EXPECT_EQ(m.mask_var, "lsm");
  // "false" leaves a flag off.
  ReadOptions f;
  ASSERT_TRUE(Apply({{"zero-is-water", "false"}}, &f).ok());
  EXPECT_FALSE(f.zero_is_water);
}

TEST(ReaderOptionsTest, FingerprintIsEmptyForDefaultsAndDiffersByOption) {
  EXPECT_EQ(ingest::ReadOptionsFingerprint(ReadOptions{}), "");
  ReadOptions limits;  // limits and deadlines do not shape the forecast
  limits.max_decoded_bytes = 5;
  EXPECT_EQ(ingest::ReadOptionsFingerprint(limits), "");
  ReadOptions a, b;
  a.vector_frame = "grid";
  b.vector_frame = "east-north";
  EXPECT_NE(ingest::ReadOptionsFingerprint(a), ingest::ReadOptionsFingerprint(b));
  ReadOptions v1, v2;  // file options by role, not by path (a staged upload's path varies)
  v1.v_file = "/a/V.nc";
  v2.v_file = "/b/V.nc";
  EXPECT_EQ(ingest::ReadOptionsFingerprint(v1), ingest::ReadOptionsFingerprint(v2));
}

TEST(ReaderOptionsTest, OptionsJson) {
  auto v = ingest::ParseOptionsJson(
      " {\"vector-frame\": \"grid\", \"zero-is-water\": true, \"grid-deg\": 0.5,\n"
      "  \"u-var\": \"u\\\"x\"} ");
  ASSERT_TRUE(v.ok()) << v.status();
  EXPECT_EQ(*v, (ReaderOptionValues{{"vector-frame", "grid"},
                                    {"zero-is-water", "true"},
                                    {"grid-deg", "0.5"},
                                    {"u-var", "u\"x"}}));
  EXPECT_TRUE(ingest::ParseOptionsJson("{}")->empty());
  for (const char* bad : {"", "[]", "{\"a\": null}", "{\"a\": {\"b\": 1}}", "{\"a\": \"x\"",
                          "{\"a\" \"x\"}", "{\"a\": \"x\"} trailing", "{a: 1}"}) {
    EXPECT_EQ(ingest::ParseOptionsJson(bad).status().code(), absl::StatusCode::kInvalidArgument)
        << bad;
  }
}

std::string ReadText(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// docs/ is beside tests/ (see daemon_inbox_options_test.cc for the path).
std::string Docs(const std::string& name) {
  fs::path file(__FILE__);
  if (file.is_relative()) file = fs::path(HH_BINARY_DIR) / file;
  return ReadText(file.parent_path().parent_path() / "docs" / name);
}

TEST(ReaderOptionsTest, EveryOptionIsDocumented) {
  const std::string data = Docs("data.md"), cli = Docs("cli.md");
  ASSERT_FALSE(data.empty());
  for (const ingest::ReaderOptionSpec& s : ingest::ReaderOptionSpecs()) {
    const std::string flag = std::string("--") + s.name;
    EXPECT_NE(cli.find(flag), std::string::npos) << flag << " not in docs/cli.md";
    EXPECT_NE(data.find(std::string("`") + s.name + "`"), std::string::npos)
        << s.name << " not in docs/data.md's table of reader options";
  }
}

// ---- The inbox ----

class InboxOptionsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    data_ = test::TestTempDir() + "/data";
    fs::create_directories(data_ + "/inbox");
    auto c = storage::Catalog::Open(data_);
    ASSERT_TRUE(c.ok()) << c.status();
    catalog_ = *std::move(c);
  }
  std::string inbox() const { return data_ + "/inbox/"; }
  void WriteText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }
  std::vector<InboxItem> Run() {
    const ingest::InboxReader reader = [](const std::vector<std::string>& paths,
                                          const ReadOptions& entry) {
      return ingest::MakeForecastReader(entry)(paths);
    };
    auto items = ingest::ProcessInbox(data_, *catalog_, reader, {.min_age_s = 0});
    EXPECT_TRUE(items.ok()) << items.status();
    return items.ok() ? *items : std::vector<InboxItem>{};
  }
  const InboxItem& Item(const std::vector<InboxItem>& items, const std::string& name) {
    for (const InboxItem& it : items) {
      if (it.name == name) return it;
    }
    ADD_FAILURE() << "no item " << name;
    static const InboxItem kNone;
    return kNone;
  }
  test::ReadDirection Direction(const std::string& id) {
    auto f = catalog_->LoadForecast(id);
    EXPECT_TRUE(f.ok()) << f.status();
    return f.ok() ? test::DirectionOf(*f) : test::ReadDirection{};
  }

  std::string data_;
  std::unique_ptr<storage::Catalog> catalog_;
};

TEST_F(InboxOptionsTest, TheOptionsFileDecidesHowAnEntryIsRead) {
  const test::File f = test::GridRelativeNoFrameFile();
  test::WriteFile(inbox() + "a_plain.nc", f);
  test::WriteFile(inbox() + "b_grid.nc", f);
  WriteText(inbox() + "b_grid.nc.options.json", "{\"vector-frame\": \"grid\"}");
  test::WriteFile(inbox() + "c_as_is.nc", f);
  WriteText(inbox() + "c_as_is.nc.options.json", "{\"vector-frame\": \"east-north\"}");
  test::WriteFile(inbox() + "d_bad.nc", f);
  WriteText(inbox() + "d_bad.nc.options.json", "{\"vector-frame\": \"sideways\"}");
  test::WriteFile(inbox() + "e_file_option.nc", f);
  WriteText(inbox() + "e_file_option.nc.options.json", "{\"v-file\": \"V.nc\"}");
  WriteText(inbox() + "f_later.nc.options.json", "{\"zero-is-water\": true}");
  const std::vector<InboxItem> items = Run();
  EXPECT_EQ(items.size(), 6u);  // the options files of entries are not entries

  const InboxItem& plain = Item(items, "a_plain.nc");
  EXPECT_EQ(plain.outcome, InboxOutcome::kRejected);
  EXPECT_NE(plain.status.message().find("--vector-frame"), std::string::npos) << plain.status;

  const InboxItem& grid = Item(items, "b_grid.nc");
  ASSERT_EQ(grid.outcome, InboxOutcome::kIngested) << grid.status;
  const test::ReadDirection g = Direction(grid.forecast_id);
  EXPECT_GT(g.water, 50);
  EXPECT_NEAR(g.dir_deg, 0, 0.5);
  EXPECT_NEAR(g.speed_mps, 1, 0.01);
  EXPECT_TRUE(fs::exists(data_ + "/archive/b_grid.nc.options.json"));

  const InboxItem& as_is = Item(items, "c_as_is.nc");
  ASSERT_EQ(as_is.outcome, InboxOutcome::kIngested) << as_is.status;
  EXPECT_NE(as_is.forecast_id, grid.forecast_id);  // same bytes, other options: other forecast
  EXPECT_NEAR(Direction(as_is.forecast_id).dir_deg, -30, 0.5);

  const InboxItem& bad = Item(items, "d_bad.nc");
  EXPECT_EQ(bad.outcome, InboxOutcome::kRejected);
  EXPECT_EQ(bad.status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ReadText(data_ + "/failed/d_bad.nc.reason"),
            "INVALID_ARGUMENT: d_bad.nc.options.json: vector-frame: must be auto, east-north or "
            "grid, got 'sideways'\n");
  EXPECT_TRUE(fs::exists(data_ + "/failed/d_bad.nc.options.json"));

  const InboxItem& file_option = Item(items, "e_file_option.nc");
  EXPECT_EQ(file_option.outcome, InboxOutcome::kRejected);
  EXPECT_NE(file_option.status.message().find("v-file: names the file 'V.nc'"), std::string::npos)
      << file_option.status;
  EXPECT_NE(file_option.status.message().find("CYCLE.options.json"), std::string::npos);

  const InboxItem& lone = Item(items, "f_later.nc.options.json");
  EXPECT_EQ(lone.outcome, InboxOutcome::kDeferred);
  EXPECT_NE(lone.status.message().find("without its entry"), std::string::npos) << lone.status;
  EXPECT_TRUE(fs::exists(inbox() + "f_later.nc.options.json"));

  // An entry waits while its options file is still being written.
  test::WriteFile(inbox() + "g_wait.nc", f);
  WriteText(inbox() + "g_wait.nc.options.json.part", "{\"vector-frame\": \"grid\"}");
  const std::vector<InboxItem> first = Run();
  EXPECT_EQ(Item(first, "g_wait.nc").outcome, InboxOutcome::kDeferred);
  fs::rename(inbox() + "g_wait.nc.options.json.part", inbox() + "g_wait.nc.options.json");
  const std::vector<InboxItem> second = Run();
  const InboxItem& waited = Item(second, "g_wait.nc");
  EXPECT_EQ(waited.outcome, InboxOutcome::kDuplicate) << waited.status;  // as b_grid.nc
  EXPECT_EQ(waited.forecast_id, grid.forecast_id);
}

TEST_F(InboxOptionsTest, ANemoCycleDirectoryBringsItsVAndMeshFiles) {
  test::RotatedGrid g;
  const test::NemoFiles nemo = test::MakeNemo(g, 2, 1.0, 0.0);
  for (const std::string cycle : {"nemo_a", "nemo_b"}) {
    fs::create_directories(inbox() + cycle);
    test::WriteFile(inbox() + cycle + "/grid_U.nc", nemo.u);
    test::WriteFile(inbox() + cycle + "/grid_V.nc", nemo.v);
    test::WriteFile(inbox() + cycle + "/mesh_mask.nc", nemo.mesh);
  }
  WriteText(
      inbox() + "nemo_a.options.json",
      "{\"v-file\": \"grid_V.nc\", \"mesh\": \"mesh_mask.nc\", \"mask\": \"mesh_mask.nc:tmask\"}");
  const std::vector<InboxItem> items = Run();
  const InboxItem& with = Item(items, "nemo_a");
  ASSERT_EQ(with.outcome, InboxOutcome::kIngested) << with.status;
  const test::ReadDirection d = Direction(with.forecast_id);
  EXPECT_GT(d.water, 20);
  EXPECT_NEAR(d.dir_deg, 0, 0.5);
  EXPECT_NEAR(d.speed_mps, 1, 0.01);
  const storage::ForecastEntry* e = catalog_->snapshot()->Get(with.forecast_id);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->num_times, 2);  // grid_V and the mesh were not read as time steps
  // Without the options the three files are three time steps of one cycle, and refused.
  EXPECT_EQ(Item(items, "nemo_b").outcome, InboxOutcome::kRejected);
}

}  // namespace
}  // namespace hh
