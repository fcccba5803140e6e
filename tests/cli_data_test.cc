// End-to-end tests of the data-directory commands of `hitchhike` (issue 3): ingest, forecasts
// list|show|delete, bathymetry import, plan --data-dir, inbox, synth ocean and forecast-error,
// run as an external script would, on the real samples under HH_SHARED_DATA_DIR.
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "server/ingest/netcdf/netcdf_value.h"
#include "server/ingest/reader.h"
#include "server/planning/common/time_util.h"
#include "server/planning/hj/value_function.h"
#include "tests/cli_util.h"

namespace hh {
namespace {

namespace fs = std::filesystem;

using test::Binary;
using test::NonEmptyLines;
using test::RunResult;

const std::string kData = HH_SHARED_DATA_DIR;
const std::string kRtofs = kData + "/hycom/rtofs_global_wa-coast_20241028-20241105_3h.nc";
const std::string kGofs = kData + "/hycom/gofs31_glby008_wa-coast_3h.nc";
const std::string kCmemsDaily =
    kData + "/cmems/cmems_mod_glo_phy-cur_anfc_0.083deg_P1D-m_20240101_100W-020E_10N-65N.nc";
const std::string kCmems5Day =
    kData + "/cmems/cmems_mod_glo_phy-cur_anfc_1deg_5day-means_202401_global.nc";
const std::string kCmemsPacked =
    kData + "/cmems/cmems_glo_phy_001_024_monthly_202001_south-sandwich_packed.nc";
const std::string kEtopoWa = kData + "/bathymetry/etopo5_wa-coast.nc";
const std::string kEtopoGulf = kData + "/bathymetry/etopo5_gulf-of-mexico.nc";

// ---- Minimal JSON field access for the flat objects the CLI prints ----

// The top-level {...} objects inside the array `key` of `json` (no nested objects expected).
std::vector<std::string> ArrayObjects(const std::string& json, const std::string& key) {
  std::vector<std::string> out;
  const size_t k = json.find("\"" + key + "\"");
  if (k == std::string::npos) return out;
  size_t p = json.find('[', k);
  if (p == std::string::npos) return out;
  size_t depth = 0, start = 0;
  bool in_str = false;
  for (++p; p < json.size(); ++p) {
    const char c = json[p];
    if (in_str) {
      if (c == '\\') {
        ++p;
      } else if (c == '"') {
        in_str = false;
      }
      continue;
    }
    if (c == '"') {
      in_str = true;
    } else if (c == '{') {
      if (depth++ == 0) start = p;
    } else if (c == '}') {
      if (--depth == 0) out.push_back(json.substr(start, p - start + 1));
    } else if (c == ']' && depth == 0) {
      break;
    }
  }
  return out;
}

// The raw value of "key" in a flat object: a string's contents, or the literal text.
std::optional<std::string> Field(const std::string& obj, const std::string& key) {
  const std::regex re("\"" + key + "\"\\s*:\\s*(\"((?:[^\"\\\\]|\\\\.)*)\"|[^,}\\]]+)");
  std::smatch m;
  if (!std::regex_search(obj, m, re)) return std::nullopt;
  if (m[2].matched) return m[2].str();
  std::string v = m[1].str();
  while (!v.empty() && std::isspace(static_cast<unsigned char>(v.back()))) v.pop_back();
  return v;
}

double Num(const std::string& obj, const std::string& key) {
  const std::optional<std::string> v = Field(obj, key);
  EXPECT_TRUE(v.has_value()) << "no " << key << " in " << obj;
  if (!v) return -1e300;
  char* end = nullptr;
  const double d = std::strtod(v->c_str(), &end);
  EXPECT_TRUE(end != v->c_str() && *end == '\0') << key << " is not a number: " << *v;
  return d;
}

std::string Str(const std::string& obj, const std::string& key) {
  const std::optional<std::string> v = Field(obj, key);
  EXPECT_TRUE(v.has_value()) << "no " << key << " in " << obj;
  return v.value_or("");
}

bool IsRfc3339Z(const std::string& s) {
  return std::regex_match(s, std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)"));
}

// yyyymmddThhmmZ of an RFC 3339 time "yyyy-mm-ddThh:mm:ssZ".
std::string IdTime(const std::string& rfc) {
  if (rfc.size() < 16) return "?";
  return rfc.substr(0, 4) + rfc.substr(5, 2) + rfc.substr(8, 2) + "T" + rfc.substr(11, 2) +
         rfc.substr(14, 2) + "Z";
}

std::string ReadBytes(const fs::path& p) { return test::ReadWhole(p.string()); }

// relative path -> bytes of every regular file below `dir`.
std::map<std::string, std::string> DirContents(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& de : fs::recursive_directory_iterator(dir)) {
    if (de.is_regular_file()) out[fs::relative(de.path(), dir).string()] = ReadBytes(de.path());
  }
  return out;
}

std::vector<std::string> SortedFiles(const fs::path& dir, bool recursive) {
  std::vector<std::string> out;
  if (recursive) {
    for (const auto& de : fs::recursive_directory_iterator(dir))
      if (de.is_regular_file()) out.push_back(de.path().string());
  } else {
    for (const auto& de : fs::directory_iterator(dir))
      if (de.is_regular_file()) out.push_back(de.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// ---- Fixture ----

class CliDataTest : public test::CliFixture {
 protected:
  // Requires exit 2 and exactly one stderr line "error: ..." containing `needle`.
  void ExpectBadInput(const std::vector<std::string>& args, const std::string& needle = "") {
    RunResult r = Run(args);
    EXPECT_TRUE(r.exited) << r.command << " crashed, signal " << r.signal;
    EXPECT_EQ(r.exit_code, 2) << r.command << "\nstdout: " << r.out << "\nstderr: " << r.err;
    const std::vector<std::string> lines = NonEmptyLines(r.err);
    ASSERT_EQ(lines.size(), 1u) << r.command << "\nstderr: " << r.err;
    EXPECT_EQ(lines[0].rfind("error: ", 0), 0u) << lines[0];
    if (!needle.empty()) {
      EXPECT_NE(lines[0].find(needle), std::string::npos) << lines[0];
    }
  }

  // `ingest FILE --data-dir D --json` -> (id, already_present).
  std::pair<std::string, bool> Ingest(const std::vector<std::string>& files, const std::string& d,
                                      const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {"ingest"};
    args.insert(args.end(), files.begin(), files.end());
    args.insert(args.end(), {"--data-dir", d, "--json"});
    args.insert(args.end(), extra.begin(), extra.end());
    RunResult r = RunOk(args);
    const std::vector<std::string> lines = NonEmptyLines(r.out);
    EXPECT_EQ(lines.size(), 1u) << r.out;
    const std::string id = Str(r.out, "id");
    const std::string present = Str(r.out, "already_present");
    EXPECT_TRUE(present == "true" || present == "false") << r.out;
    return {id, present == "true"};
  }

  std::string ListJson(const std::string& d) {
    return RunOk({"forecasts", "list", "--data-dir", d, "--json"}).out;
  }
  std::vector<std::string> ListEntries(const std::string& d) {
    const std::string json = ListJson(d);
    EXPECT_NE(json.find("\"forecasts\""), std::string::npos) << json;
    return ArrayObjects(json, "forecasts");
  }

  std::vector<std::string> PlanArgs(const std::string& out) {
    // The whole forecast as the operating area, unrefined: these tests compare node by node.
    return {"plan",
            "--target",
            "-124.9,47.5",
            "--target-radius-km",
            "10",
            "--u-max",
            "0.2",
            "--start",
            "2024-10-29T00:00:00Z",
            "--horizon-hours",
            "48",
            "--operating-area",
            "-180,-89,180,89",
            "--min-target-cells",
            "0.01",
            "--out",
            out};
  }
};

// ---- ingest, forecasts list/show/delete ----

TEST_F(CliDataTest, IngestListShowDeleteRtofs) {
  const std::string d = Path("data");
  const auto [id, present] = Ingest({kRtofs}, d);
  EXPECT_FALSE(present);
  EXPECT_EQ(id.rfind("fc-hycom-", 0), 0u) << id;
  const auto [id2, present2] = Ingest({kRtofs}, d);
  EXPECT_TRUE(present2);
  EXPECT_EQ(id2, id);

  const std::vector<std::string> rows = ListEntries(d);
  ASSERT_EQ(rows.size(), 1u);
  const std::string& e = rows[0];
  EXPECT_EQ(Str(e, "id"), id);
  EXPECT_EQ(Str(e, "source"), "hycom");
  const std::string issue = Str(e, "issue_time");
  EXPECT_TRUE(IsRfc3339Z(issue)) << issue;
  EXPECT_LE(issue, "2024-10-28T03:00:00Z");  // RFC 3339 Z strings order like times
  EXPECT_NE(id.find("-" + IdTime(issue) + "-"), std::string::npos) << id << " vs " << issue;
  EXPECT_EQ(Str(e, "start_time"), "2024-10-28T03:00:00Z");
  EXPECT_EQ(Str(e, "end_time"), "2024-11-05T00:00:00Z");
  EXPECT_EQ(Num(e, "nlon"), 34);
  EXPECT_EQ(Num(e, "nlat"), 38);
  EXPECT_EQ(Num(e, "num_times"), 64);
  EXPECT_GT(Num(e, "blob_bytes"), 34 * 38 * 64 * 8);  // u and v float32 at least
  EXPECT_NEAR(Num(e, "lon_min_deg"), -126.8, 0.1);
  EXPECT_NEAR(Num(e, "lat_max_deg"), 49.7, 0.1);
  EXPECT_EQ(Str(e, "pinned"), "false");

  RunResult show = RunOk({"forecasts", "show", id, "--data-dir", d, "--json"});
  EXPECT_EQ(NonEmptyLines(show.out).size(), 1u);
  EXPECT_EQ(Str(show.out, "id"), id);
  EXPECT_EQ(Str(show.out, "start_time"), "2024-10-28T03:00:00Z");
  EXPECT_EQ(Num(show.out, "num_times"), 64);
  EXPECT_NE(Str(show.out, "content_hash"), "");
  EXPECT_NE(show.out.find("rtofs_global_wa-coast"), std::string::npos) << show.out;

  ExpectBadInput({"forecasts", "show", "fc-hycom-20000101T0000Z-deadbeef", "--data-dir", d},
                 "fc-hycom-20000101T0000Z-deadbeef");
  ExpectBadInput({"forecasts", "delete", "fc-nope", "--data-dir", d, "--json"});
  EXPECT_EQ(ListEntries(d).size(), 1u);  // an unknown delete removes nothing

  RunOk({"forecasts", "delete", id, "--data-dir", d});
  EXPECT_TRUE(ListEntries(d).empty());
  ExpectBadInput({"forecasts", "show", id, "--data-dir", d});
  // After a delete the same file ingests anew.
  const auto [id3, present3] = Ingest({kRtofs}, d);
  EXPECT_FALSE(present3);
  EXPECT_EQ(id3, id);
}

TEST_F(CliDataTest, EverySampleGetsItsOwnIdSourceAndIssuedFlags) {
  const std::string d = Path("data");
  std::set<std::string> ids;
  std::map<std::string, std::string> source_of;
  for (const std::string& f : {kRtofs, kGofs, kCmemsDaily, kCmems5Day, kCmemsPacked}) {
    SCOPED_TRACE(f);
    const auto [id, present] = Ingest({f}, d);
    EXPECT_FALSE(present);
    ids.insert(id);
    source_of[id] = f.find("/hycom/") != std::string::npos ? "hycom" : "cmems";
  }
  EXPECT_EQ(ids.size(), 5u);
  const std::vector<std::string> rows = ListEntries(d);
  ASSERT_EQ(rows.size(), 5u);
  for (const std::string& e : rows) {
    const std::string id = Str(e, "id");
    ASSERT_EQ(source_of.count(id), 1u) << id;
    EXPECT_EQ(Str(e, "source"), source_of[id]) << id;
    EXPECT_EQ(id.rfind("fc-" + source_of[id] + "-", 0), 0u) << id;
  }

  // Forcing the wrong reader is bad input; the reason is named and nothing is catalogued.
  const std::string d2 = Path("data2");
  RunResult r = Run({"ingest", kRtofs, "--data-dir", d2, "--source", "cmems"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const std::vector<std::string> lines = NonEmptyLines(r.err);
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_TRUE(std::regex_search(lines[0], std::regex("^error: [A-Z_]+: "))) << lines[0];
  EXPECT_TRUE(ListEntries(d2).empty());

  // --issued replaces the issue part of the id. Reader options are part of the content hash
  // (docs/data.md "Reader options"), so the hash part differs too and the same bytes with
  // another --issued are another forecast, not a duplicate that keeps the old issue time.
  const auto [plain_id, p1] = Ingest({kRtofs}, Path("data3"));
  const auto [issued_id, p2] =
      Ingest({kRtofs}, Path("data4"), {"--issued", "2024-10-27T00:00:00Z"});
  EXPECT_FALSE(p1);
  EXPECT_FALSE(p2);
  EXPECT_EQ(issued_id.rfind("fc-hycom-20241027T0000Z-", 0), 0u) << issued_id;
  EXPECT_NE(issued_id, plain_id);
  EXPECT_NE(issued_id.substr(issued_id.rfind('-')), plain_id.substr(plain_id.rfind('-')));
  const auto [issued_again, p3] =
      Ingest({kRtofs}, Path("data3"), {"--issued", "2024-10-27T00:00:00Z"});
  EXPECT_FALSE(p3) << "taken for the plain ingest already in data3";
  EXPECT_EQ(issued_again, issued_id);
  const std::vector<std::string> rows4 = ListEntries(Path("data4"));
  ASSERT_EQ(rows4.size(), 1u);
  EXPECT_EQ(Str(rows4[0], "issue_time"), "2024-10-27T00:00:00Z");
  ExpectBadInput({"ingest", kRtofs, "--data-dir", Path("data5"), "--issued", "yesterday"});
}

TEST_F(CliDataTest, BadInputLeavesTheCatalogUnchanged) {
  const std::string d = Path("data");
  Ingest({kCmems5Day}, d);
  const std::string before = ListJson(d);
  ASSERT_EQ(ArrayObjects(before, "forecasts").size(), 1u);

  const std::string text = Path("notes.nc");
  std::ofstream(text) << "time,u,v\n0,0.1,0.2\n";
  const std::string empty = Path("empty.nc");
  std::ofstream(empty).close();
  const std::string half = Path("rtofs_half.nc");
  fs::copy_file(kRtofs, half);
  fs::resize_file(half, fs::file_size(kRtofs) / 2);

  for (const auto& [file, code] : std::vector<std::pair<std::string, std::string>>{
           {text, "NOT_NETCDF"}, {empty, "EMPTY_FILE"}, {half, "TRUNCATED"}}) {
    SCOPED_TRACE(code);
    ExpectBadInput({"ingest", file, "--data-dir", d, "--json"}, code);
    EXPECT_EQ(ListJson(d), before);
  }
  // No stray blobs either.
  EXPECT_EQ(SortedFiles(fs::path(d) / "blobs", false).size(), 1u);
}

// ---- bathymetry import and plan --data-dir ----

TEST_F(CliDataTest, BathymetryObstaclesInPlan) {
  const std::string d = Path("data");
  const auto [id, present] = Ingest({kRtofs}, d);
  ASSERT_FALSE(id.empty());
  RunOk({"bathymetry", "import", kEtopoWa, "--data-dir", d, "--min-depth-m", "50"});
  const std::string text = Path("bathy.txt");
  std::ofstream(text) << "not a bathymetry\n";
  ExpectBadInput({"bathymetry", "import", text, "--data-dir", d});
  // The failed import kept the previous one.
  EXPECT_EQ(ReadBytes(fs::path(d) / "bathymetry" / "bathymetry.nc"), ReadBytes(kEtopoWa));

  auto plan = [&](const std::vector<std::string>& source, const std::string& out) {
    std::vector<std::string> args = PlanArgs(out);
    args.insert(args.begin() + 1, source.begin(), source.end());
    RunOk(args);
    absl::StatusOr<ValueFunction> vf = ReadValueNetcdf(out);
    EXPECT_TRUE(vf.ok()) << vf.status();
    return vf;
  };
  auto with_bathy = plan({"--data-dir", d, "--forecast", "latest"}, Path("v_bathy.nc"));
  auto direct = plan({"--currents", kRtofs}, Path("v_direct.nc"));
  auto zero =
      plan({"--data-dir", d, "--forecast", id, "--obstacles-min-depth-m", "0"}, Path("v_zero.nc"));
  ASSERT_TRUE(with_bathy.ok() && direct.ok() && zero.ok());

  absl::StatusOr<Forecast> rtofs = ReadForecast({kRtofs}, ReadOptions{});
  ASSERT_TRUE(rtofs.ok()) << rtofs.status();
  const std::vector<uint8_t>& land = rtofs->flow.land_mask();
  auto count = [](std::span<const uint8_t> m) {
    return std::count_if(m.begin(), m.end(), [](uint8_t b) { return b != 0; });
  };
  for (const auto* vf : {&*with_bathy, &*direct, &*zero}) {
    ASSERT_EQ(vf->obstacle().size(), land.size());
    for (size_t n = 0; n < land.size(); ++n) {
      if (land[n]) {
        EXPECT_TRUE(vf->obstacle()[n]) << "RTOFS land node " << n << " is water";
      }
    }
  }
  EXPECT_GT(count(land), 0);
  EXPECT_EQ(count(direct->obstacle()), count(land));
  EXPECT_GT(count(with_bathy->obstacle()), count(direct->obstacle()));
  EXPECT_GE(count(zero->obstacle()), count(land));
  EXPECT_LE(count(zero->obstacle()), count(with_bathy->obstacle()));

  EXPECT_EQ(with_bathy->meta().forecast_id, id) << "forecast_id attribute of the plan output";
  EXPECT_EQ(zero->meta().forecast_id, id);

  {
    std::vector<std::string> a = PlanArgs(Path("x1.nc"));
    a.insert(a.begin() + 1, {"--data-dir", Path("empty_data")});
    ExpectBadInput(a);
  }
  {
    std::vector<std::string> a = PlanArgs(Path("x2.nc"));
    a.insert(a.begin() + 1, {"--currents", kRtofs, "--data-dir", d});
    ExpectBadInput(a);
  }
  {
    std::vector<std::string> a = PlanArgs(Path("x3.nc"));
    a.insert(a.begin() + 1, {"--currents", kRtofs, "--obstacles-min-depth-m", "10"});
    ExpectBadInput(a);
  }
  EXPECT_FALSE(fs::exists(Path("x1.nc")) || fs::exists(Path("x2.nc")) || fs::exists(Path("x3.nc")));
}

// ---- synth ocean and forecast-error ----

TEST_F(CliDataTest, SynthOceanIsDeterministicIngestsAndScores) {
  auto synth = [&](const std::string& format, const std::string& seed, const std::string& out) {
    RunOk({"synth", "ocean", "--region", "-95,20,-85,26", "--start", "2024-01-01T00:00:00Z",
           "--days", "3", "--bathymetry", kEtopoGulf, "--format", format, "--seed", seed,
           "--out-dir", out});
  };
  synth("hycom", "7", Path("A"));
  synth("hycom", "7", Path("B"));
  synth("hycom", "8", Path("C"));
  const auto a = DirContents(Path("A")), b = DirContents(Path("B")), c = DirContents(Path("C"));
  ASSERT_GE(a.size(), 6u);  // 3 truth + 3 forecasts (+ manifest)
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [rel, bytes] : a) {
    ASSERT_EQ(b.count(rel), 1u) << rel;
    EXPECT_TRUE(b.at(rel) == bytes) << rel << " differs between two runs with the same seed";
  }
  bool any_nc_differs = false;
  for (const auto& [rel, bytes] : a) {
    if (rel.size() > 3 && rel.substr(rel.size() - 3) == ".nc" && c.count(rel) &&
        c.at(rel) != bytes) {
      any_nc_differs = true;
    }
  }
  EXPECT_TRUE(any_nc_differs) << "seed 8 wrote the same NetCDF bytes as seed 7";

  // forecast-error of the forecasts against the truth.
  std::vector<std::string> args = {"forecast-error", "--truth"};
  for (const std::string& f : SortedFiles(fs::path(Path("A")) / "truth", false)) args.push_back(f);
  args.push_back("--forecast");
  const std::vector<std::string> fcs = SortedFiles(fs::path(Path("A")) / "forecasts", true);
  ASSERT_EQ(fcs.size(), 3u);
  args.insert(args.end(), fcs.begin(), fcs.end());
  args.push_back("--json");
  RunResult fe = RunOk(args);
  EXPECT_EQ(Num(fe.out, "forecasts"), 3);
  const std::vector<std::string> leads = ArrayObjects(fe.out, "by_lead");
  ASSERT_GE(leads.size(), 2u) << fe.out;
  EXPECT_EQ(Num(leads.front(), "lead_h"), 0);
  double prev_lead = -1;
  for (const std::string& row : leads) {
    const double lead = Num(row, "lead_h");
    EXPECT_GT(lead, prev_lead) << row;
    prev_lead = lead;
    const double vc = Num(row, "vector_correlation");
    EXPECT_GE(vc, 0) << row;
    EXPECT_LE(vc, 2) << row;
    EXPECT_GE(Num(row, "rmse_mps"), 0) << row;
    EXPECT_GT(Num(row, "samples"), 0) << row;
  }
  EXPECT_LT(Num(leads.front(), "rmse_mps"), Num(leads.back(), "rmse_mps")) << fe.out;

  // The cmems layout ingests; day 1 of the truth is one forecast of source cmems.
  synth("cmems", "7", Path("M"));
  const std::vector<std::string> truth = SortedFiles(fs::path(Path("M")) / "truth", false);
  ASSERT_EQ(truth.size(), 3u);
  const std::string d = Path("data");
  const auto [id, present] = Ingest({truth[0]}, d);
  EXPECT_FALSE(present);
  EXPECT_EQ(id.rfind("fc-cmems-", 0), 0u) << id;
  const std::vector<std::string> rows = ListEntries(d);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(Str(rows[0], "source"), "cmems");
  EXPECT_EQ(Str(rows[0], "start_time").substr(0, 10), "2024-01-01");
  // And the hycom layout's forecast ingests as hycom.
  const auto [hid, hpresent] = Ingest({fcs[0]}, d);
  EXPECT_FALSE(hpresent);
  EXPECT_EQ(hid.rfind("fc-hycom-", 0), 0u) << hid;
}

// ---- inbox ----

TEST_F(CliDataTest, InboxArchivesGoodAndFailsBad) {
  const std::string d = Path("data");
  fs::create_directories(fs::path(d) / "inbox");
  fs::copy_file(kCmems5Day, fs::path(d) / "inbox" / "good.nc");
  std::ofstream(fs::path(d) / "inbox" / "bad.nc") << "time,u,v\n0,0.1,0.2\n";
  RunResult r = RunOk({"inbox", "--data-dir", d, "--min-age-s", "0", "--json"});
  const std::vector<std::string> items = ArrayObjects(r.out, "items");
  ASSERT_EQ(items.size(), 2u) << r.out;
  std::map<std::string, std::string> by_name;
  for (const std::string& it : items) by_name[Str(it, "name")] = it;
  ASSERT_EQ(by_name.count("good.nc"), 1u) << r.out;
  ASSERT_EQ(by_name.count("bad.nc"), 1u) << r.out;
  EXPECT_EQ(Str(by_name["good.nc"], "outcome"), "ingested");
  EXPECT_EQ(Str(by_name["bad.nc"], "outcome"), "rejected");
  EXPECT_EQ(Str(by_name["bad.nc"], "reason"), "NOT_NETCDF");
  const std::string good_id = Str(by_name["good.nc"], "forecast_id");

  EXPECT_TRUE(fs::is_empty(fs::path(d) / "inbox"));
  EXPECT_EQ(ReadBytes(fs::path(d) / "archive" / "good.nc"), ReadBytes(kCmems5Day));
  EXPECT_TRUE(fs::exists(fs::path(d) / "failed" / "bad.nc"));
  EXPECT_FALSE(fs::exists(fs::path(d) / "archive" / "bad.nc"));
  EXPECT_FALSE(fs::exists(fs::path(d) / "failed" / "good.nc"));
  const std::string reason = ReadBytes(fs::path(d) / "failed" / "bad.nc.reason");
  EXPECT_EQ(reason.rfind("NOT_NETCDF: ", 0), 0u) << reason;

  const std::vector<std::string> rows = ListEntries(d);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(Str(rows[0], "id"), good_id);
  EXPECT_EQ(Str(rows[0], "source"), "cmems");
}

}  // namespace
}  // namespace hh
