// `hitchhike eval safety` as a script runs it (issue 14 §4): a steady eastward current of
// 0.4 m/s over the eastern Gulf with the real ETOPO5 coast as obstacles, every report file, a
// coast-bound floating start that strands where the closed form says and whose risk query said
// so, resumption, and the flags' errors.
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "hitchhike/eval/v1/navigation.pb.h"
#include "server/ingest/bathy/bathymetry.h"
#include "tests/cli_util.h"

namespace hh::test {
namespace {

namespace fs = std::filesystem;
const std::string kEtopoGulf =
    std::string(HH_SHARED_DATA_DIR) + "/bathymetry/etopo5_gulf-of-mexico.nc";
constexpr double kCurrentMps = 0.4;

class CliEvalSafetyTest : public CliFixture {
 protected:
  void MakeData() {
    RunOk({"synth", "flow", "--kind", "uniform", "--u-mps", "0.4", "--region", "-88,23,-82,28",
           "--resolution-deg", "0.1", "--start", "2024-01-01T00:00:00Z", "--hours", "168",
           "--step-hours", "3", "--out", Path("east.nc")});
    RunOk({"ingest", Path("east.nc"), "--data-dir", Path("data"), "--source", "cf"});
  }
  std::vector<std::string> Args(const std::string& out) {
    return {"eval",
            "safety",
            "--truth",
            Path("data") + ":cf",
            "--forecast",
            "persistence",
            "--bathymetry",
            kEtopoGulf,
            "--region=-87.5,24,-83,27.5",
            "--start-window",
            "2024-01-01T00:00:00Z,2024-01-01T12:00:00Z",
            "--t-max-hours",
            "150",
            "--lead-hours",
            "60,100",
            "--hindsight-min-target-cells",
            "2",
            "--target-obstacle-deg",
            "0.025,0.5",
            "--missions",
            "4",
            "--risk-members",
            "16",
            "--risk-horizon-hours",
            "150",
            "--threads",
            "2",
            "--out",
            out};
  }
};

hitchhike::eval::v1::Results ReadResults(const std::string& path) {
  hitchhike::eval::v1::Results r;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(ReadWhole(path), &r).ok()) << path;
  return r;
}

// The shallowest ETOPO5 elevation within 0.1 deg of a point (the obstacle cells are 0.1 deg,
// shallowest wins).
double ShallowestNear(const Bathymetry& b, double lon, double lat) {
  double best = -1e9;
  for (int j = 0; j < b.grid.nlat; ++j) {
    if (std::fabs(b.grid.lat_deg(j) - lat) > 0.1) continue;
    for (int i = 0; i < b.grid.nlon; ++i) {
      if (std::fabs(b.grid.lon_deg(i) - lon) > 0.1) continue;
      const float e = b.elevation_m[b.grid.index(i, j)];
      if (std::isfinite(e)) best = std::max(best, static_cast<double>(e));
    }
  }
  return best;
}

TEST_F(CliEvalSafetyTest, TinyRunWritesEveryReportAndAFloatingStartStrandsOnTheShelf) {
  MakeData();
  const RunResult r = RunOk(Args(Path("run")));
  EXPECT_NE(r.err.find("eval safety: 4/4 missions"), std::string::npos) << r.err;
  for (const char* f : {"options.json", "journal.jsonl", "results.json", "missions.csv", "table.md",
                        "tracks.geojson"}) {
    EXPECT_TRUE(fs::exists(Path("run/") + f)) << f;
  }
  const auto res = ReadResults(Path("run/results.json"));
  EXPECT_EQ(res.options().kind(), "safety");
  EXPECT_EQ(res.options().obstacles_min_depth_m(), 150);
  EXPECT_EQ(res.missions(), 4);
  const std::vector<std::string> names = {
      "hindsight", "mtr", "mtr-no-obstacles", "switching", "switching-obstacles", "floating"};
  ASSERT_EQ(res.controllers_size(), 6);
  for (int c = 0; c < 6; ++c) EXPECT_EQ(res.controllers(c).controller(), names[c]);
  EXPECT_EQ(res.controllers(0).success_rate(), 1.0);  // feasible on the truth by construction
  EXPECT_EQ(res.controllers(1).baseline(), "mtr-no-obstacles");
  ASSERT_EQ(res.reliability_size(), 5);
  EXPECT_EQ(res.reliability_by_controller_size(), 5);
  EXPECT_EQ(r.out, ReadWhole(Path("run/table.md")));
  EXPECT_NE(r.out.find("| floating |"), std::string::npos);
  EXPECT_NE(r.out.find("Stranding-risk query"), std::string::npos);
  const std::string csv = ReadWhole(Path("run/missions.csv"));
  EXPECT_EQ(NonEmptyLines(csv).size(), 1u + 4 * 6);
  EXPECT_NE(csv.find("risk_probability"), std::string::npos);

  // The current carries a floating vessel due east at 0.4 m/s, onto the West Florida shelf: its
  // latitude stays, its longitude grows by u t / (R cos lat), and it ends on water shallower
  // than 150 m. The risk query (the same drift plus 0.2 m/s errors, over the whole 150 h) saw
  // it coming.
  auto bathy = ReadBathymetry(kEtopoGulf);
  ASSERT_TRUE(bathy.ok()) << bathy.status();
  std::vector<hitchhike::eval::v1::MissionRecord> records;
  for (const std::string& line : NonEmptyLines(ReadWhole(Path("run/journal.jsonl")))) {
    hitchhike::eval::v1::MissionRecord rec;
    ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(line, &rec).ok());
    records.push_back(rec);
  }
  int stranded = 0;
  for (const auto& rec : records) {
    for (const auto& run : rec.runs()) {
      if (run.controller() != "floating" || run.status() != "stranded") continue;
      ++stranded;
      const auto& end = run.track(run.track_size() - 1);
      EXPECT_NEAR(end.hours(), run.travel_time_hours(), 1e-9);
      double lon = rec.start_lon_deg();
      for (const auto& p : run.track()) {
        EXPECT_NEAR(p.lat_deg(), rec.start_lat_deg(), 1e-9);  // v = 0 everywhere
        EXPECT_GE(p.lon_deg(), lon - 1e-12);
        lon = p.lon_deg();
      }
      // The full 0.4 m/s, less where the current fades to zero over the cell next to an
      // obstacle node (FlowField keeps 0 there): at most about a cell and a half short.
      const double dlon = kCurrentMps * end.hours() * 3600 /
                          (6371e3 * std::cos(rec.start_lat_deg() * M_PI / 180)) * 180 / M_PI;
      EXPECT_LE(end.lon_deg(), rec.start_lon_deg() + dlon + 1e-9);
      EXPECT_GE(end.lon_deg(), rec.start_lon_deg() + dlon - 0.15);
      EXPECT_GT(ShallowestNear(*bathy, end.lon_deg(), end.lat_deg()), -150);
      EXPECT_TRUE(run.risk().stranded_within_horizon());
      EXPECT_GE(run.risk().probability(), 0.5) << rec.index();
    }
  }
  EXPECT_GE(stranded, 1);
  EXPECT_GE(res.controllers(5).stranding_rate(), 0.25);

  // Resumed: nothing left to run, the same files.
  fs::remove(Path("run/missions.csv"));
  const RunResult again = RunOk(Args(Path("run")));
  EXPECT_NE(again.err.find("4 resumed"), std::string::npos) << again.err;
  EXPECT_EQ(ReadWhole(Path("run/missions.csv")), csv);
}

TEST_F(CliEvalSafetyTest, BadFlagsAreUserErrors) {
  MakeData();
  auto expect_error = [&](std::vector<std::string> args, const std::string& needle) {
    RunResult r = Run(args);
    EXPECT_TRUE(r.exited) << "crashed: " << r.command;
    EXPECT_EQ(r.exit_code, 2) << r.command << "\n" << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  };
  auto with = [&](const std::string& flag, const std::string& value) {
    std::vector<std::string> a = Args(Path("bad"));
    bool replaced = false;
    for (size_t i = 0; i + 1 < a.size(); ++i) {
      if (a[i] == flag) {
        a[i + 1] = value;
        replaced = true;
      }
    }
    if (!replaced) a.insert(a.end(), {flag, value});
    return a;
  };
  expect_error(with("--controllers", "mtr,naive"), "naive");
  expect_error(with("--target-obstacle-deg", "3,1"), "--target-obstacle-deg");
  expect_error(with("--risk-horizon-hours", "500"), "--risk-horizon-hours");
  expect_error(with("--bathymetry", Path("nowhere.nc")), "nowhere.nc");
  std::vector<std::string> no_bathy = Args(Path("bad"));
  for (size_t i = 0; i + 1 < no_bathy.size(); ++i) {
    if (no_bathy[i] == "--bathymetry")
      no_bathy.erase(no_bathy.begin() + i, no_bathy.begin() + i + 2);
  }
  expect_error(no_bathy, "needs obstacles");
  EXPECT_FALSE(fs::exists(Path("bad/options.json")));
}

}  // namespace
}  // namespace hh::test
