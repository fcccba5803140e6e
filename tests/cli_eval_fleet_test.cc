// `hitchhike eval fleet` (issue 16 §4) as a script runs it: a tiny run on a synthetic ocean with
// the real ETOPO5 Gulf coast writes every report file with both settings and all three
// coordinations, every vessel's track in tracks.geojson, starts that are connected,
// collision-free and able to reach; a rerun resumes; changed options and bad flags are user
// errors that leave nothing behind.
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "absl/strings/str_cat.h"
#include "hitchhike/eval/v1/fleet.pb.h"
#include "server/planning/geo/sphere.h"
#include "tests/cli_util.h"

namespace hh::test {
namespace {

namespace fs = std::filesystem;
const std::string kEtopoGulf =
    std::string(HH_SHARED_DATA_DIR) + "/bathymetry/etopo5_gulf-of-mexico.nc";

class CliEvalFleetTest : public CliFixture {
 protected:
  void MakeOcean() {
    RunOk({"synth", "ocean", "--region", "-88,23,-82,28", "--start", "2024-01-01T00:00:00Z",
           "--days", "5", "--resolution-deg", "0.1", "--bathymetry", kEtopoGulf, "--seed", "5",
           "--error-free-hours", "24", "--out-dir", Path("ocean")});
  }
  std::vector<std::string> Args(const std::string& out, int missions) {
    return {"eval", "fleet", "--truth", Path("ocean"), "--forecast", Path("ocean"), "--region",
            "-87.5,24,-84.5,27", "--start-window", "2024-01-01T00:00:00Z,2024-01-02T00:00:00Z",
            "--missions", std::to_string(missions), "--seed", "3", "--vessels", "5",
            "--t-max-hours", "72", "--lead-hours", "20,48", "--min-land-distance-km", "20",
            // As cli_eval_test: a 0.2 deg target keeps the planning grids at 0.1 deg.
            "--target-radius-deg", "0.2", "--hindsight-min-target-cells", "2", "--threads", "2",
            "--out", out};
  }
};

TEST_F(CliEvalFleetTest, TinyRunWritesEveryReportAndResumes) {
  MakeOcean();
  RunResult r = RunOk(Args(Path("run"), 2));
  EXPECT_NE(r.err.find("2/2 missions"), std::string::npos) << r.err;
  for (const char* f : {"options.json", "journal.jsonl", "results.json", "missions.csv", "table.md",
                        "tracks.geojson"}) {
    EXPECT_TRUE(fs::exists(Path("run/") + f)) << f;
  }
  hitchhike::eval::v1::FleetResults res;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(ReadWhole(Path("run/results.json")), &res).ok());
  EXPECT_EQ(res.missions() + res.skipped_infeasible(), 2);
  ASSERT_GE(res.missions(), 1) << "both tiny missions infeasible";
  ASSERT_EQ(res.summaries_size(), 6);  // 2 settings x 3 coordinations
  EXPECT_EQ(res.summaries(0).setting(), "hc-hc");
  EXPECT_EQ(res.summaries(0).coordination(), "uncoordinated");
  EXPECT_EQ(res.summaries(5).setting(), "fc-hc");
  EXPECT_EQ(res.summaries(5).coordination(), "lisic");
  EXPECT_TRUE(std::isnan(res.summaries(5).p_collision_vs_lisic()));
  for (const auto& s : res.summaries()) {
    EXPECT_EQ(s.missions(), res.missions());
    EXPECT_GE(s.mean_lambda2_min(), 0);
  }
  EXPECT_EQ(r.out, ReadWhole(Path("run/table.md")));
  EXPECT_NE(r.out.find("| fc-hc | lisic |"), std::string::npos) << r.out;
  EXPECT_EQ(NonEmptyLines(ReadWhole(Path("run/missions.csv"))).size(), 1u + res.missions() * 6);

  // The journal's starts: 5 per mission, pairwise >= 2 km apart (collision-free), each within
  // 6 km of another (connected), each able to reach in [20 h, 72 h].
  for (const std::string& line : NonEmptyLines(ReadWhole(Path("run/journal.jsonl")))) {
    hitchhike::eval::v1::FleetMissionRecord rec;
    ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(line, &rec).ok());
    if (rec.infeasible()) continue;
    ASSERT_EQ(rec.start_lon_deg_size(), 5);
    for (int i = 0; i < 5; ++i) {
      double nearest = 1e18;
      for (int j = 0; j < 5; ++j) {
        if (i == j) continue;
        const double d = GreatCircleDistanceM(rec.start_lon_deg(i), rec.start_lat_deg(i),
                                              rec.start_lon_deg(j), rec.start_lat_deg(j));
        EXPECT_GE(d, 2000 - 1e-6);
        nearest = std::min(nearest, d);
      }
      EXPECT_LE(nearest, 6000 + 1e-6);
      EXPECT_GE(rec.start_ttr_hours(i), 20);
      EXPECT_LE(rec.start_ttr_hours(i), 72);
    }
    ASSERT_EQ(rec.runs_size(), 6);
    for (const auto& run : rec.runs()) {
      EXPECT_EQ(run.vessels_size(), 5);
      for (const auto& v : run.vessels()) EXPECT_GE(v.lon_deg_size(), 2);
    }
  }
  // Every vessel of every run is a LineString, and every target a Point.
  const std::string tracks = ReadWhole(Path("run/tracks.geojson"));
  size_t lines = 0, points = 0;
  for (size_t at = 0; (at = tracks.find("\"LineString\"", at)) != std::string::npos; ++at) ++lines;
  for (size_t at = 0; (at = tracks.find("\"Point\"", at)) != std::string::npos; ++at) ++points;
  EXPECT_EQ(lines, static_cast<size_t>(res.missions()) * 6 * 5);
  EXPECT_EQ(points, static_cast<size_t>(res.missions()));

  // A rerun resumes and writes the same files; other options on the same directory are refused.
  const std::string csv = ReadWhole(Path("run/missions.csv"));
  RunResult again = RunOk(Args(Path("run"), 2));
  EXPECT_NE(again.err.find("2 resumed"), std::string::npos) << again.err;
  EXPECT_EQ(ReadWhole(Path("run/missions.csv")), csv);
  EXPECT_EQ(ReadWhole(Path("run/tracks.geojson")), tracks);
  std::vector<std::string> other = Args(Path("run"), 2);
  other.insert(other.end(), {"--rho", "3"});
  RunResult refused = Run(other);
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find("different options"), std::string::npos) << refused.err;
}

TEST_F(CliEvalFleetTest, BadFlagsAreUserErrors) {
  MakeOcean();
  auto expect_error = [&](std::vector<std::string> extra, const std::string& needle) {
    std::vector<std::string> a = Args(Path("bad"), 1);
    a.insert(a.end(), extra.begin(), extra.end());
    RunResult r = Run(a);
    EXPECT_TRUE(r.exited) << "crashed: " << r.command;
    EXPECT_EQ(r.exit_code, 2) << r.command << "\n" << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(Path("bad"))) << "a refused start left " << Path("bad");
  };
  expect_error({"--coordinations", "lisic,flock"}, "flock");
  expect_error({"--settings", "hc-fc"}, "hc-fc");
  expect_error({"--spacing-km", "0.05,6"}, "--spacing-km");
  expect_error({"--spacing-km", "2,10"}, "--spacing-km");
  expect_error({"--epsilon-m", "0"}, "eps");
  expect_error({"--vessels", "1"}, "--vessels");
  expect_error({"--lead-hours", "50,20"}, "--lead-hours");
}

}  // namespace
}  // namespace hh::test
