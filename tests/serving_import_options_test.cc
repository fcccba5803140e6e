// Reader options on the server (issue 12): ImportForecast's reader_options and extra_files, and
// the inbox's NAME.options.json through Backend::PollInbox, read a file the way `hitchhike
// ingest` with the same flags does; unknown or bad options are INVALID_ARGUMENT naming the
// option before anything is staged; extra uploads are disposed of with their import; pending
// options survive in the import journal.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "hitchhike/v1/forecast.pb.h"
#include "server/serving/api.h"
#include "server/serving/backend.h"
#include "server/serving/import_journal.h"
#include "storage/blob.h"
#include "storage/forecast_blob.h"
#include "tests/import_test_util.h"
#include "tests/reader_options_files.h"
#include "tests/temp_dir.h"
#include "tests/wait_util.h"

namespace hh::serving {
namespace {

namespace fs = std::filesystem;
namespace v1 = hitchhike::v1;
using test::Names;

class ImportOptionsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::TestTempDir();
    BackendOptions o;
    o.data_dir = data();
    auto b = Backend::Open(o);
    ASSERT_TRUE(b.ok()) << b.status();
    backend_ = *std::move(b);
    api_ = std::make_unique<Api>(backend_.get(), ApiLimits{});
  }
  std::string data() const { return dir_ + "/data"; }
  std::string Bytes(const std::string& name, const test::File& f) {
    return test::ReadWhole(test::Write(name, f));
  }
  // Imports `content` with `options`; returns the finished operation (or the refusal).
  absl::StatusOr<v1::Operation> Import(
      const std::string& content, const std::map<std::string, std::string>& options,
      const std::vector<std::pair<std::string, std::string>>& extra = {}) {
    v1::ImportForecastRequest r;
    r.set_filename("grid_U.nc");
    r.set_content(content);
    for (const auto& [k, v] : options) (*r.mutable_reader_options())[k] = v;
    for (const auto& [name, bytes] : extra) {
      v1::ImportFile* f = r.add_extra_files();
      f->set_filename(name);
      f->set_content(bytes);
    }
    v1::Operation op;
    if (absl::Status s = api_->ImportForecast(admin_, r, &op); !s.ok()) return s;
    return Done(op.name());
  }
  v1::Operation Done(const std::string& name) { return test::WaitDone(*api_, admin_, name); }
  // The forecast an operation imported, as stored.
  test::ReadDirection Direction(const v1::Operation& op, std::string* id = nullptr) {
    v1::ImportForecastResponse resp;
    EXPECT_TRUE(op.response().UnpackTo(&resp)) << op.DebugString();
    if (id != nullptr) *id = resp.forecast().forecast_id();
    return DirectionOfId(resp.forecast().forecast_id());
  }
  test::ReadDirection DirectionOfId(const std::string& id) {
    const storage::ForecastEntry* e = backend_->snapshot()->catalog->Get(id);
    EXPECT_NE(e, nullptr) << id;
    if (e == nullptr) return {};
    auto blob = storage::MappedBlob::Open(e->blob_path);
    EXPECT_TRUE(blob.ok()) << blob.status();
    auto f = storage::ForecastFromBlob(**blob);
    EXPECT_TRUE(f.ok()) << f.status();
    return test::DirectionOf(*f);
  }

  std::string dir_;
  std::unique_ptr<Backend> backend_;
  std::unique_ptr<Api> api_;
  Caller admin_{"k0", "ops", true};
};

TEST_F(ImportOptionsTest, AGridRelativeFileIsReadAsItsReaderOptionsSay) {
  const std::string bytes = Bytes("rot", test::GridRelativeNoFrameFile());
  absl::StatusOr<v1::Operation> plain = Import(bytes, {});
  ASSERT_TRUE(plain.ok()) << plain.status();
  ASSERT_TRUE(plain->has_error());
  EXPECT_NE(plain->error().message().find("--vector-frame"), std::string::npos);

  absl::StatusOr<v1::Operation> grid = Import(bytes, {{"vector-frame", "grid"}});
  ASSERT_TRUE(grid.ok()) << grid.status();
  ASSERT_FALSE(grid->has_error()) << grid->error().message();
  std::string grid_id;
  const test::ReadDirection g = Direction(*grid, &grid_id);
  EXPECT_GT(g.water, 50);
  EXPECT_NEAR(g.dir_deg, 0, 0.5);
  EXPECT_NEAR(g.speed_mps, 1, 0.01);

  absl::StatusOr<v1::Operation> as_is = Import(bytes, {{"vector-frame", "east-north"}});
  ASSERT_TRUE(as_is.ok() && !as_is->has_error()) << as_is.status();
  std::string as_is_id;
  EXPECT_NEAR(Direction(*as_is, &as_is_id).dir_deg, -30, 0.5);
  EXPECT_NE(as_is_id, grid_id);
}

TEST_F(ImportOptionsTest, UnknownOrBadOptionsAreInvalidArgumentNamingTheOption) {
  const std::string bytes = Bytes("rot", test::GridRelativeNoFrameFile());
  const struct {
    std::map<std::string, std::string> options;
    std::vector<std::pair<std::string, std::string>> extra;
    std::string message;
  } kCases[] = {
      {{{"frobnicate", "1"}}, {}, "reader option frobnicate: unknown reader option (known: "},
      {{{"vector-frame", "sideways"}}, {}, "reader option vector-frame: must be auto"},
      {{{"zero-is-water", "1"}}, {}, "reader option zero-is-water: is a flag"},
      {{{"valid-time", "noon"}}, {}, "reader option valid-time: "},
      {{{"v-file", "grid_V.nc"}}, {}, "reader option v-file: names \"grid_V.nc\", which is not"},
      {{}, {{"grid_V.nc", "x"}}, "extra file \"grid_V.nc\" is not named by a file option"},
      {{{"v-file", "grid_V.nc"}}, {{"grid_V.nc", "x"}, {"grid_V.nc", "y"}}, "given twice"},
      {{{"v-file", "a/b.nc"}}, {{"a/b.nc", "x"}}, "extra_files: filename \"a/b.nc\""},
  };
  for (const auto& c : kCases) {
    absl::StatusOr<v1::Operation> r = Import(bytes, c.options, c.extra);
    ASSERT_FALSE(r.ok()) << c.message;
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << r.status();
    EXPECT_NE(r.status().message().find(c.message), std::string::npos) << r.status();
  }
  // The legacy field and the option at once.
  v1::ImportForecastRequest r;
  r.set_content(bytes);
  r.set_u_var("uo");
  (*r.mutable_reader_options())["u-var"] = "uo";
  v1::Operation op;
  const absl::Status s = api_->ImportForecast(admin_, r, &op);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("reader option u-var: given twice"), std::string::npos) << s;
  EXPECT_TRUE(Names(data() + "/imports").empty()) << "a refused import staged something";
}

TEST_F(ImportOptionsTest, ANemoImportUploadsItsVAndMeshFiles) {
  test::RotatedGrid g;
  const test::NemoFiles nemo = test::MakeNemo(g, 2, 1.0, 0.0);
  const std::string u = Bytes("u", nemo.u), v = Bytes("v", nemo.v), mesh = Bytes("m", nemo.mesh);
  absl::StatusOr<v1::Operation> ok = Import(u, {{"v-file", "grid_V.nc"}, {"mesh", "mesh_mask.nc"}},
                                            {{"grid_V.nc", v}, {"mesh_mask.nc", mesh}});
  ASSERT_TRUE(ok.ok()) << ok.status();
  ASSERT_FALSE(ok->has_error()) << ok->error().message();
  const test::ReadDirection d = Direction(*ok);
  EXPECT_GT(d.water, 20);
  EXPECT_NEAR(d.dir_deg, 0, 0.5);
  for (const std::string& n : Names(data() + "/imports")) {
    EXPECT_TRUE(n.ends_with(".done")) << n << " left behind";
  }
  // A failed one (the mesh given as the V file) leaves its extra files in failed/ with reasons.
  absl::StatusOr<v1::Operation> bad = Import(u, {{"v-file", "mesh_mask.nc"}, {"mesh", "grid_V.nc"}},
                                             {{"grid_V.nc", v}, {"mesh_mask.nc", mesh}});
  ASSERT_TRUE(bad.ok()) << bad.status();
  ASSERT_TRUE(bad->has_error());
  EXPECT_EQ(Names(data() + "/failed"),
            (std::vector<std::string>{"grid_U.nc", "grid_U.nc.reason", "grid_V.nc",
                                      "grid_V.nc.reason", "mesh_mask.nc", "mesh_mask.nc.reason"}));
  // An inbox import names files of DATA/inbox/.
  fs::create_directories(data() + "/inbox/run");
  std::ofstream(data() + "/inbox/run/U.nc") << u;
  std::ofstream(data() + "/inbox/run/V.nc") << v;
  std::ofstream(data() + "/inbox/run/mesh.nc") << mesh;
  v1::ImportForecastRequest r;
  r.set_inbox_file("run/U.nc");
  (*r.mutable_reader_options())["v-file"] = "run/V.nc";
  (*r.mutable_reader_options())["mesh"] = "run/mesh.nc";
  v1::Operation op;
  ASSERT_TRUE(api_->ImportForecast(admin_, r, &op).ok());
  const v1::Operation inbox = Done(op.name());
  EXPECT_FALSE(inbox.has_error()) << inbox.error().message();
  (*r.mutable_reader_options())["mesh"] = "run/nothere.nc";
  const absl::Status missing = api_->ImportForecast(admin_, r, &op);
  EXPECT_EQ(missing.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(missing.message().find("reader option mesh: names \"run/nothere.nc\""),
            std::string::npos)
      << missing;
}

TEST_F(ImportOptionsTest, PollInboxReadsTheEntrysOptionsFile) {
  fs::create_directories(data() + "/inbox");
  test::WriteFile(data() + "/inbox/rot.nc", test::GridRelativeNoFrameFile());
  std::ofstream(data() + "/inbox/rot.nc.options.json") << "{\"vector-frame\": \"grid\"}";
  ASSERT_TRUE(backend_->PollInbox(0).ok());
  ASSERT_EQ(backend_->snapshot()->catalog->entries().size(), 1u)
      << test::ReadWhole(data() + "/failed/rot.nc.reason");
  const test::ReadDirection d = DirectionOfId(backend_->snapshot()->catalog->entries()[0].id);
  EXPECT_NEAR(d.dir_deg, 0, 0.5);
  EXPECT_EQ(Names(data() + "/archive"),
            (std::vector<std::string>{"rot.nc", "rot.nc.options.json"}));
}

TEST(ImportJournalOptionsTest, PendingOptionsAndExtraFilesSurviveInTheJournal) {
  const std::string dir = test::TestTempDir();
  auto j = ImportJournal::Open(dir);
  ASSERT_TRUE(j.ok());
  PendingImport p;
  p.id = "operations/import-1-2-3";
  p.filename = "U.nc";
  p.path = (*j)->UploadPath(p.id, p.filename);
  p.staged = true;
  p.reader_options = {{"mesh", "m.nc"}, {"v-file", "V.nc"}, {"vector-frame", "grid"}};
  p.extra = {{"V.nc", (*j)->ExtraUploadPath(p.id, "V.nc")},
             {"m.nc", (*j)->ExtraUploadPath(p.id, "m.nc")}};
  ASSERT_TRUE((*j)->StageUpload(p.path, "u").ok());
  for (const auto& [name, path] : p.extra) ASSERT_TRUE((*j)->StageUpload(path, name).ok());
  ASSERT_TRUE((*j)->PutPending(p).ok());
  auto rec = (*j)->Recover();
  ASSERT_TRUE(rec.ok()) << rec.status();
  ASSERT_EQ(rec->pending.size(), 1u);
  EXPECT_EQ(rec->pending[0].reader_options, p.reader_options);
  EXPECT_EQ(rec->pending[0].extra, p.extra);
  EXPECT_TRUE(rec->orphan_uploads.empty());
  // Extra uploads without a pending record are orphans, as the upload is.
  ASSERT_TRUE(
      (*j)->StageUpload((*j)->ExtraUploadPath("operations/import-9-9-9", "V.nc"), "v").ok());
  rec = (*j)->Recover();
  ASSERT_TRUE(rec.ok());
  EXPECT_EQ(rec->orphan_uploads,
            (std::vector<std::string>{(*j)->ExtraUploadPath("operations/import-9-9-9", "V.nc")}));
}

}  // namespace
}  // namespace hh::serving
