// `hitchhike eval navigation` as a script runs it (issue 5 §4; the 10-mission smoke run CI does):
// a synthetic ocean with the real ETOPO5 Gulf coast, every report file, the flags' errors (and
// that a refused start leaves nothing that blocks the corrected command), infeasible missions
// skipped and reported, and a run killed with SIGKILL mid-way that resumes to the same records as
// an uninterrupted one.
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "absl/strings/str_cat.h"
#include "hitchhike/eval/v1/navigation.pb.h"
#include "tests/cli_util.h"

namespace hh::test {
namespace {

namespace fs = std::filesystem;
const std::string kEtopoGulf =
    std::string(HH_SHARED_DATA_DIR) + "/bathymetry/etopo5_gulf-of-mexico.nc";

class CliEvalTest : public CliFixture {
 protected:
  // A small eastern-Gulf ocean with the Florida coast: 5 days at 0.1 deg, forecasts exact for the
  // first day.
  void MakeOcean() {
    RunOk({"synth", "ocean", "--region", "-88,23,-82,28", "--start", "2024-01-01T00:00:00Z",
           "--days", "5", "--resolution-deg", "0.1", "--bathymetry", kEtopoGulf, "--seed", "5",
           "--error-free-hours", "24", "--out-dir", Path("ocean")});
  }
  std::vector<std::string> EvalArgs(const std::string& out, int missions) {
    return {"eval", "navigation", "--truth", Path("ocean"), "--forecast", Path("ocean"), "--region",
            "-87.5,24,-84.5,27", "--start-window", "2024-01-01T00:00:00Z,2024-01-02T00:00:00Z",
            "--missions", std::to_string(missions), "--seed", "3", "--controllers",
            "mtr,naive,floating", "--t-max-hours", "72", "--lead-hours", "20,48",
            // Reports and resumption do not hinge on the resolution. A 0.2 deg target keeps the
            // planning grids at the ocean's 0.1 deg (0.1 refines them to 0.05, 8x the work), and
            // the reference at 2 cells instead of 4 (eval_missions_test checks what 4 buys).
            "--target-radius-deg", "0.2", "--hindsight-min-target-cells", "2", "--threads", "2",
            "--out", out};
  }
};

hitchhike::eval::v1::Results ReadResults(const std::string& path) {
  hitchhike::eval::v1::Results r;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(ReadWhole(path), &r).ok()) << path;
  return r;
}

TEST_F(CliEvalTest, TenMissionSmokeRunWritesEveryReport) {
  MakeOcean();
  RunResult r = RunOk(EvalArgs(Path("run"), 10));
  EXPECT_NE(r.err.find("10/10 missions"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("ETA"), std::string::npos) << r.err;
  for (const char* f : {"options.json", "journal.jsonl", "results.json", "missions.csv", "table.md",
                        "tracks.geojson"}) {
    EXPECT_TRUE(fs::exists(Path("run/") + f)) << f;
  }
  const auto res = ReadResults(Path("run/results.json"));
  EXPECT_EQ(res.missions(), 10);
  ASSERT_EQ(res.controllers_size(), 4);  // hindsight, mtr, naive, floating
  EXPECT_EQ(res.controllers(0).controller(), "hindsight");
  EXPECT_EQ(res.controllers(0).success_rate(), 1.0);  // every mission is feasible in hindsight
  EXPECT_GT(res.missions_per_minute(), 0);
  // Forecasts are exact for the first day: zero error at leads below 24 h, not after.
  ASSERT_GT(res.forecast_error_by_lead_size(), 10);
  EXPECT_EQ(res.forecast_error_by_lead(0).lead_hours(), 0);
  EXPECT_LT(res.forecast_error_by_lead(0).rmse_mps(), 1e-6);
  bool later_error = false;
  for (const auto& e : res.forecast_error_by_lead()) {
    if (e.lead_hours() >= 48 && e.rmse_mps() > 0.02) later_error = true;
  }
  EXPECT_TRUE(later_error);
  // The table on stdout is the one in table.md.
  EXPECT_EQ(r.out, ReadWhole(Path("run/table.md")));
  EXPECT_NE(r.out.find("| mtr |"), std::string::npos);
  EXPECT_EQ(NonEmptyLines(ReadWhole(Path("run/missions.csv"))).size(), 1u + 10 * 4);
  EXPECT_EQ(NonEmptyLines(ReadWhole(Path("run/journal.jsonl"))).size(), 10u);

  // A rerun with the same options finds everything done and writes the same results.
  const std::string csv = ReadWhole(Path("run/missions.csv"));
  const std::string tracks = ReadWhole(Path("run/tracks.geojson"));
  fs::remove(Path("run/missions.csv"));
  RunResult again = RunOk(EvalArgs(Path("run"), 10));
  EXPECT_NE(again.err.find("10 resumed"), std::string::npos) << again.err;
  EXPECT_EQ(ReadWhole(Path("run/missions.csv")), csv);
  EXPECT_EQ(ReadWhole(Path("run/tracks.geojson")), tracks);

  // `eval pool` of the one run gives back its figures, in pooled.json and on stdout.
  const RunResult pool = RunOk({"eval", "pool", Path("run"), "--out", Path("pooled")});
  EXPECT_EQ(pool.out, ReadWhole(Path("pooled/pooled.md")));
  hitchhike::eval::v1::PooledResults pooled;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(ReadWhole(Path("pooled/pooled.json")), &pooled)
          .ok());
  EXPECT_EQ(pooled.pooled().missions(), 10);
  ASSERT_EQ(pooled.pooled().controllers_size(), res.controllers_size());
  for (int c = 0; c < res.controllers_size(); ++c) {
    EXPECT_EQ(pooled.pooled().controllers(c).success_rate(), res.controllers(c).success_rate());
    EXPECT_EQ(pooled.pooled().controllers(c).success_ci95_lo(),
              res.controllers(c).success_ci95_lo());
  }
  EXPECT_EQ(Run({"eval", "pool", Path("nothing-here")}).exit_code, 2);
}

// Issue 10 §5's real-data table: the RTOFS file as the truth, persistence forecasts issued at
// its own 03Z. The first start (06Z) uses the 03Z cycle, which lies before the start window:
// the truth is loaded from that issue, not from the window's start.
TEST_F(CliEvalTest, RealRtofsTruthWithPersistenceFromTheFilesOwnCycleHour) {
  const std::string rtofs =
      std::string(HH_SHARED_DATA_DIR) + "/hycom/rtofs_global_wa-coast_20241028-20241105_3h.nc";
  RunOk({"ingest", rtofs, "--data-dir", Path("data"), "--source", "hycom"});
  const RunResult r = RunOk({"eval", "navigation", "--truth", Path("data") + ":hycom", "--forecast",
                             "persistence", "--region=-126.6,46.8,-124.4,49.5", "--start-window",
                             "2024-10-28T06:00:00Z,2024-10-29T12:00:00Z", "--missions", "2",
                             "--seed", "1", "--controllers", "naive", "--forecast-hour-utc", "3",
                             // Planning grids at the file's 1/12 deg: this test is about sources.
                             "--target-radius-deg", "0.2", "--hindsight-min-target-cells", "2",
                             "--threads", "2", "--quiet", "--out", Path("rtofs")});
  const auto res = ReadResults(Path("rtofs/results.json"));
  EXPECT_EQ(res.missions(), 2);
  EXPECT_EQ(res.controllers(0).success_rate(), 1.0);
  // Persistence is exact at lead 0 and wrong later (the coast's tides and inertial swings).
  ASSERT_GT(res.forecast_error_by_lead_size(), 2);
  EXPECT_LT(res.forecast_error_by_lead(0).rmse_mps(), 1e-6);
  EXPECT_GT(res.mean_forecast_rmse_mps(), 0.05);
  // With the forecast hour at 0 the first cycle (00Z) precedes the file: refused, not misread.
  const RunResult early =
      Run({"eval", "navigation", "--truth", Path("data") + ":hycom", "--forecast", "persistence",
           "--region=-126.6,46.8,-124.4,49.5", "--start-window",
           "2024-10-28T06:00:00Z,2024-10-29T12:00:00Z", "--missions", "1", "--controllers", "naive",
           "--quiet", "--out", Path("rtofs0")});
  EXPECT_EQ(early.exit_code, 2) << early.err;
  EXPECT_NE(early.err.find("2024-10-28T00:00:00Z"), std::string::npos) << early.err;
}

TEST_F(CliEvalTest, KilledRunResumesToTheSameRecords) {
  MakeOcean();
  RunOk(EvalArgs(Path("whole"), 6));
  // The same run, SIGKILLed once two missions are in its journal, then run again.
  std::string cmd = absl::StrCat("exec ", ShellQuote(Binary()));
  for (const std::string& a : EvalArgs(Path("killed"), 6))
    absl::StrAppend(&cmd, " ", ShellQuote(a));
  const std::string journal = Path("killed/journal.jsonl");
  const std::string script = absl::StrCat(
      "(", cmd, " >/dev/null 2>&1 & p=$!; for i in $(seq 1 6000); do n=$(cat ", ShellQuote(journal),
      " 2>/dev/null | wc -l); [ \"$n\" -ge 2 ] && break; sleep 0.01; done; ",
      "kill -9 $p; wait $p)");
  ASSERT_NE(std::system(absl::StrCat("sh -c ", ShellQuote(script), " 2>/dev/null").c_str()), -1);
  const size_t before = NonEmptyLines(ReadWhole(journal)).size();
  ASSERT_GE(before, 2u);
  ASSERT_LT(before, 6u) << "the run finished before it could be killed";
  RunResult resumed = RunOk(EvalArgs(Path("killed"), 6));
  EXPECT_NE(resumed.err.find(std::to_string(before) + " resumed"), std::string::npos)
      << resumed.err;
  EXPECT_EQ(ReadWhole(Path("killed/missions.csv")), ReadWhole(Path("whole/missions.csv")));
  EXPECT_EQ(ReadWhole(Path("killed/tracks.geojson")), ReadWhole(Path("whole/tracks.geojson")));
}

TEST_F(CliEvalTest, BadFlagsAreUserErrors) {
  MakeOcean();
  auto expect_error = [&](std::vector<std::string> args, const std::string& needle) {
    RunResult r = Run(args);
    EXPECT_TRUE(r.exited) << "crashed: " << r.command;
    EXPECT_EQ(r.exit_code, 2) << r.command << "\n" << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  };
  auto with = [&](const std::string& flag, const std::string& value) {
    std::vector<std::string> a = EvalArgs(Path("bad"), 2);
    for (size_t i = 0; i + 1 < a.size(); ++i) {
      if (a[i] == flag) a[i + 1] = value;
    }
    return a;
  };
  expect_error(with("--region", "-87,24,-85"), "--region");
  // A region off the truth's grid (lon -88..-82, lat 23..28), reaching beyond it, or empty: one
  // line naming the flag.
  for (const char* region :
       {"-95,24,-90,27", "-87.5,24,-80,27", "-84.5,24,-87.5,27", "-87.5,26,-84.5,26"}) {
    RunResult r = Run(with("--region", region));
    EXPECT_EQ(r.exit_code, 2) << region << "\n" << r.err;
    EXPECT_EQ(NonEmptyLines(r.err).size(), 1u) << r.err;
    EXPECT_EQ(r.err.rfind("error: --region", 0), 0u) << r.err;
  }
  EXPECT_NE(Run(with("--region", "-95,24,-90,27")).err.find("not inside the truth's grid"),
            std::string::npos);
  EXPECT_NE(Run(with("--region", "-84.5,24,-87.5,27")).err.find("LON0 < LON1"), std::string::npos);
  expect_error(with("--start-window", "2024-01-02T00:00:00Z,2024-01-01T00:00:00Z"), "END");
  expect_error(with("--controllers", "mtr,teleport"), "teleport");
  expect_error(with("--truth", Path("nowhere")), "nowhere");
  expect_error(with("--lead-hours", "50,20"), "--lead-hours");
  std::vector<std::string> draw = EvalArgs(Path("bad"), 2);
  draw.insert(draw.end(), {"--mission-draw", "teleport"});
  expect_error(draw, "--mission-draw");
  // Starts in a window the truth cannot carry for t_max.
  expect_error(with("--start-window", "2024-01-04T00:00:00Z,2024-01-05T00:00:00Z"), "cover");
  // No water node that far from land (the grid holds the Florida coast).
  std::vector<std::string> far = EvalArgs(Path("bad"), 2);
  far.push_back("--min-land-distance-km");
  far.push_back("3000");
  expect_error(far, "from land");
  // None of these failed starts left an options.json that would refuse the corrected command:
  // this different run on the same directory starts (its 5 degree targets are never two radii
  // from the start, so every mission is skipped as infeasible, which is also reported).
  EXPECT_FALSE(fs::exists(Path("bad/options.json")));
  const std::vector<std::string> skip = with("--target-radius-deg", "5");
  RunResult skipped = RunOk(skip);
  EXPECT_NE(skipped.err.find("skipped 2 infeasible"), std::string::npos) << skipped.err;
  EXPECT_NE(skipped.out.find("skipped 2 infeasible"), std::string::npos) << skipped.out;
  EXPECT_EQ(ReadWhole(Path("bad/table.md")), skipped.out);
  const auto res = ReadResults(Path("bad/results.json"));
  EXPECT_EQ(res.skipped_infeasible(), 2);
  EXPECT_EQ(res.missions(), 0);
  EXPECT_EQ(NonEmptyLines(ReadWhole(Path("bad/journal.jsonl"))).size(), 2u);
  EXPECT_EQ(NonEmptyLines(ReadWhole(Path("bad/missions.csv"))).size(), 1u);  // the header
  // Resumed: both come from the journal, with the same report.
  RunResult again = RunOk(skip);
  EXPECT_NE(again.err.find("2 resumed, skipped 2 infeasible"), std::string::npos) << again.err;
  EXPECT_EQ(ReadResults(Path("bad/results.json")).skipped_missions_size(), 2);
  // Another run's directory.
  RunOk(EvalArgs(Path("one"), 1));
  std::vector<std::string> other = EvalArgs(Path("one"), 1);
  other.push_back("--u-max");
  other.push_back("0.2");
  expect_error(other, "different options");
}
}  // namespace
}  // namespace hh::test
