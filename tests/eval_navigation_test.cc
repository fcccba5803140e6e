// The navigation evaluation (eval/navigation.h; issue 5 §6, issue 10 §5): the run resumes from a
// torn journal with identical records and reports, refuses a directory of another run, skips and
// counts infeasible missions, leaves no options.json after a failed start, counts the hindsight
// consistency, refuses unknown controllers; and the mission forecast RMSE against hand-made
// forecasts. The missions themselves are tested in eval_missions_test.cc.
#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "server/sim/eval/metrics.h"
#include "server/sim/eval/missions.h"
#include "server/sim/eval/navigation.h"
#include "server/sim/eval/report.h"
#include "server/sim/synth/synthetic_ocean.h"
#include "tests/eval_test_util.h"
#include "tests/temp_dir.h"
#include "tests/test_util.h"

namespace hh::eval {
namespace {

namespace fs = std::filesystem;
using eval_test::Gen;
using eval_test::kT0;
using eval_test::Truth;

// A forecast source whose every cycle is the truth plus a uniform (du, dv) offset over water.
class OffsetSource : public sim::ForecastSource {
 public:
  OffsetSource(std::shared_ptr<const FlowField> truth, float du, float dv) {
    const FlowField& t = *truth;
    std::vector<float> u, v;
    for (int k = 0; k < t.num_times(); ++k) {
      for (size_t q = 0; q < t.grid().size(); ++q) {
        const bool land = t.land_mask()[q];
        u.push_back(land ? NAN : t.u_slice(k)[q] + du);
        v.push_back(land ? NAN : t.v_slice(k)[q] + dv);
      }
    }
    auto f = FlowField::Create(t.grid(), t.times_unix_s(), std::move(u), std::move(v), "offset");
    EXPECT_TRUE(f.ok());
    flow_ = std::make_shared<const FlowField>(*std::move(f));
  }
  absl::StatusOr<sim::ForecastCycle> CycleIssuedAt(double issue) override {
    return sim::ForecastCycle{absl::StrCat("offset-", issue), issue, flow_};
  }

 private:
  std::shared_ptr<const FlowField> flow_;
};

TEST(MissionForecastRmse, IsZeroForTheTruthAndTheOffsetForAnOffsetForecast) {
  auto truth = Truth();
  sim::Mission m;
  m.start_lon_deg = -86.5;
  m.start_lat_deg = 24;
  m.start_unix_s = kT0 + 3600;
  m.target = TargetDisk{-86, 24.5, 11000};
  sim::TruthSource ts(truth);
  auto zero = MissionForecastRmse(*truth, ts, m, kT0 + 50 * 3600, {});
  ASSERT_TRUE(zero.ok()) << zero.status();
  EXPECT_EQ(*zero, 0.0);
  OffsetSource off(truth, 0.3f, -0.4f);
  auto half = MissionForecastRmse(*truth, off, m, kT0 + 50 * 3600, {});
  ASSERT_TRUE(half.ok());
  EXPECT_NEAR(*half, 0.5, 1e-6);  // sqrt(0.3^2 + 0.4^2)
}

std::string ReadFile(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

constexpr int kSkipMissions = 4;

NavigationRun SmallRun(const std::string& dir) {
  NavigationRun run;
  run.truth = Truth();
  run.forecasts = std::make_shared<OffsetSource>(run.truth, 0.15f, 0.0f);
  run.generation = Gen();
  run.controllers = {"mtr", "naive", "floating"};
  run.controller_config.solver = run.generation.solver;
  run.missions = 4;
  run.threads = 2;
  run.out_dir = dir;
  run.options.set_truth("in-memory synthetic");
  run.options.set_forecast("truth + (0.15, 0) m/s");
  run.options.set_missions(run.missions);
  run.options.set_seed(run.generation.seed);
  return run;
}

TEST(Navigation, ResumesFromATornJournalWithIdenticalRecordsAndReports) {
  const std::string base = test::TestTempDir();
  std::vector<evalpb::MissionRecord> full;
  auto a = RunNavigation(SmallRun(base + "/a"), &full);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_EQ(full.size(), 4u);
  ASSERT_EQ(a->controllers_size(), 4);  // hindsight + 3
  EXPECT_EQ(a->controllers(0).controller(), "hindsight");
  EXPECT_EQ(a->controllers(0).success_rate(), 1.0);
  EXPECT_EQ(a->controllers(0).rho_mean(), 1.0);
  EXPECT_EQ(a->controllers(3).controller(), "floating");
  EXPECT_NEAR(a->mean_forecast_rmse_mps(), 0.15, 1e-5);
  for (const auto& rec : full) {
    ASSERT_EQ(rec.runs_size(), 3);
    EXPECT_EQ(rec.hindsight().status(), "success");
    EXPECT_EQ(rec.hindsight().track(0).hours(), 0.0);
    EXPECT_EQ(rec.hindsight().track(0).lon_deg(), rec.start_lon_deg());
  }

  // A second directory with the same options and a journal of two missions plus a torn line.
  fs::create_directories(base + "/b");
  fs::copy_file(base + "/a/options.json", base + "/b/options.json");
  std::istringstream lines(ReadFile(base + "/a/journal.jsonl"));
  std::string l1, l2, l3;
  std::getline(lines, l1);
  std::getline(lines, l2);
  std::getline(lines, l3);
  std::ofstream(base + "/b/journal.jsonl") << l1 << "\n" << l2 << "\n" << l3.substr(0, 40);
  std::vector<evalpb::MissionRecord> resumed;
  std::vector<Progress> seen;
  auto b =
      RunNavigation(SmallRun(base + "/b"), &resumed, [&](const Progress& p) { seen.push_back(p); });
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.front().resumed, 2);
  EXPECT_EQ(seen.back().done, 4);
  ASSERT_EQ(resumed.size(), full.size());
  for (size_t i = 0; i < full.size(); ++i) {
    EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(full[i], resumed[i]))
        << "mission " << i;
  }
  // The rewritten journal holds exactly the four records.
  std::istringstream jb(ReadFile(base + "/b/journal.jsonl"));
  int n = 0;
  for (std::string line; std::getline(jb, line);) ++n;
  EXPECT_EQ(n, 4);

  // Reports.
  ASSERT_TRUE(WriteReports(base + "/b", *b, resumed).ok());
  evalpb::Results parsed;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(ReadFile(base + "/b/results.json"), &parsed)
          .ok());
  EXPECT_EQ(parsed.missions(), 4);
  std::istringstream csv(ReadFile(base + "/b/missions.csv"));
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 1 + 4 * 4);  // header + (hindsight + 3 controllers) per mission
  const std::string table = ReadFile(base + "/b/table.md");
  for (const char* name : {"| hindsight |", "| mtr |", "| naive |", "| floating |"}) {
    EXPECT_NE(table.find(name), std::string::npos) << name;
  }
  const std::string geo = ReadFile(base + "/b/tracks.geojson");
  EXPECT_EQ(geo.rfind("{\"type\":\"FeatureCollection\"", 0), 0u);
  size_t lines_n = 0;
  for (size_t p = geo.find("LineString"); p != std::string::npos; p = geo.find("LineString", p + 1))
    ++lines_n;
  EXPECT_EQ(lines_n, 16u);
}

TEST(Navigation, RefusesADirectoryHoldingADifferentRun) {
  const std::string dir = test::TestTempDir() + "/run";
  NavigationRun run = SmallRun(dir);
  run.missions = 1;
  run.options.set_missions(1);
  std::vector<evalpb::MissionRecord> recs;
  ASSERT_TRUE(RunNavigation(run, &recs).ok());
  run.options.set_seed(99);
  run.generation.seed = 99;
  auto again = RunNavigation(run, &recs);
  EXPECT_EQ(again.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(again.status().message().find("different options"), std::string::npos);
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// With one draw per mission some indices find no feasible mission: they are skipped (not the end
// of the run), journaled as skipped, counted in the results and the table, and a resumed run
// reuses the journal's verdict instead of drawing again.
TEST(Navigation, InfeasibleMissionsAreSkippedCountedAndResumedAsSkipped) {
  const std::string base = test::TestTempDir();
  auto setup = [&](const std::string& dir) {
    NavigationRun run = SmallRun(dir);
    run.generation.max_attempts = 1;
    run.controllers = {"naive"};
    run.missions = kSkipMissions;
    run.options.set_missions(kSkipMissions);
    return run;
  };
  std::vector<evalpb::MissionRecord> full;
  std::vector<Progress> seen_a;
  auto a =
      RunNavigation(setup(base + "/a"), &full, [&](const Progress& p) { seen_a.push_back(p); });
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_GE(a->skipped_infeasible(), 1) << "the setting must skip at least one mission";
  ASSERT_GE(a->missions(), 1) << "the setting must evaluate at least one mission";
  EXPECT_EQ(a->missions() + a->skipped_infeasible(), kSkipMissions);
  EXPECT_EQ(a->skipped_missions_size(), a->skipped_infeasible());
  EXPECT_EQ(static_cast<int>(full.size()), a->missions());
  EXPECT_EQ(a->controllers(0).missions(), a->missions());  // statistics over evaluated only
  EXPECT_EQ(seen_a.back().skipped, a->skipped_infeasible());
  // Skipped and evaluated indices partition 0..N-1, and a skipped index really is infeasible.
  std::set<int> indices;
  for (const auto& rec : full) {
    EXPECT_FALSE(rec.infeasible());
    indices.insert(rec.index());
  }
  auto nodes = StartNodes(*Truth(), setup("").generation);
  ASSERT_TRUE(nodes.ok());
  for (int i : a->skipped_missions()) {
    EXPECT_TRUE(indices.insert(i).second) << i;
    EXPECT_TRUE(
        IsInfeasibleMission(GenerateMission(*Truth(), *nodes, setup("").generation, i).status()))
        << "mission " << i;
  }
  EXPECT_EQ(indices.size(), static_cast<size_t>(kSkipMissions));
  // Every mission, skipped or not, is one journal line.
  const std::vector<std::string> journal = Lines(ReadFile(base + "/a/journal.jsonl"));
  ASSERT_EQ(journal.size(), static_cast<size_t>(kSkipMissions));
  int skipped_lines = 0;
  for (const std::string& l : journal) skipped_lines += l.find("\"infeasible\":true") != l.npos;
  EXPECT_EQ(skipped_lines, a->skipped_infeasible());

  // Resume from the first half of the journal: identical records and skipped list.
  fs::create_directories(base + "/b");
  fs::copy_file(base + "/a/options.json", base + "/b/options.json");
  {
    std::ofstream j(base + "/b/journal.jsonl");
    for (int k = 0; k < kSkipMissions / 2; ++k) j << journal[k] << "\n";
  }
  std::vector<evalpb::MissionRecord> resumed;
  auto b = RunNavigation(setup(base + "/b"), &resumed);
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_EQ(resumed.size(), full.size());
  for (size_t i = 0; i < full.size(); ++i) {
    EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(full[i], resumed[i])) << i;
  }
  EXPECT_EQ(std::vector<int>(b->skipped_missions().begin(), b->skipped_missions().end()),
            std::vector<int>(a->skipped_missions().begin(), a->skipped_missions().end()));
  EXPECT_EQ(Lines(ReadFile(base + "/b/journal.jsonl")).size(), journal.size());

  // The journal's verdict is final: an evaluated mission journaled as skipped stays skipped
  // (nothing is drawn again on resume).
  fs::create_directories(base + "/c");
  fs::copy_file(base + "/a/options.json", base + "/c/options.json");
  const int evaluated = full[0].index();
  {
    std::ofstream j(base + "/c/journal.jsonl");
    for (const std::string& l : journal) {
      evalpb::MissionRecord r;
      ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(l, &r).ok());
      j << (r.index() == evaluated
                ? absl::StrCat("{\"index\":", evaluated, ",\"attempts\":1,\"infeasible\":true}")
                : l)
        << "\n";
    }
  }
  std::vector<evalpb::MissionRecord> trusted;
  std::vector<Progress> seen_c;
  auto c =
      RunNavigation(setup(base + "/c"), &trusted, [&](const Progress& p) { seen_c.push_back(p); });
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->skipped_infeasible(), a->skipped_infeasible() + 1);
  EXPECT_EQ(seen_c.front().resumed, kSkipMissions);
  EXPECT_EQ(trusted.size() + 1, full.size());

  // Reports: results.json carries the count, the table says it.
  ASSERT_TRUE(WriteReports(base + "/a", *a, full).ok());
  evalpb::Results parsed;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(ReadFile(base + "/a/results.json"), &parsed)
          .ok());
  EXPECT_EQ(parsed.skipped_infeasible(), a->skipped_infeasible());
  EXPECT_EQ(parsed.missions(), a->missions());
  const std::string table = ReadFile(base + "/a/table.md");
  EXPECT_NE(table.find(absl::StrCat("skipped ", a->skipped_infeasible(), " infeasible")),
            std::string::npos)
      << table;
  EXPECT_EQ(Lines(ReadFile(base + "/a/missions.csv")).size(), 1 + 2 * full.size());
}

// A forecast source that cannot deliver any cycle (a store gone offline).
class BrokenSource : public sim::ForecastSource {
 public:
  absl::StatusOr<sim::ForecastCycle> CycleIssuedAt(double) override {
    return absl::UnavailableError("forecast store offline");
  }
};

// A run that fails before any mission is journaled leaves no options.json that would pin its
// options on the directory: a corrected rerun there starts instead of being refused.
TEST(Navigation, AFailedStartLeavesNoOptionsBehind) {
  const std::string dir = test::TestTempDir() + "/run";
  std::vector<evalpb::MissionRecord> recs;
  // Refused before anything is written: a region off the grid, a region without far water.
  NavigationRun off = SmallRun(dir);
  off.generation.lon0_deg = -95;
  off.generation.lon1_deg = -90;
  auto r = RunNavigation(off, &recs);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << r.status();
  EXPECT_NE(r.status().message().find("not inside"), absl::string_view::npos) << r.status();
  EXPECT_FALSE(fs::exists(dir));
  NavigationRun far = SmallRun(dir);
  far.generation.min_land_distance_km = 3000;
  far.options.set_min_land_distance_km(3000);
  EXPECT_EQ(RunNavigation(far, &recs).status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_FALSE(fs::exists(dir));
  // Fails in its first mission (the forecasts cannot be read): options.json is removed again,
  // with the empty journal; a directory that existed before is kept.
  fs::create_directories(dir);
  NavigationRun broken = SmallRun(dir);
  broken.missions = 1;
  broken.threads = 1;
  broken.options.set_missions(1);
  broken.forecasts = std::make_shared<BrokenSource>();
  r = RunNavigation(broken, &recs);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kUnavailable) << r.status();
  EXPECT_FALSE(fs::exists(dir + "/options.json"));
  EXPECT_FALSE(fs::exists(dir + "/journal.jsonl"));
  EXPECT_TRUE(fs::exists(dir));
  // A different run on the same directory now starts (every mission skipped: a 5 degree target
  // is never 2 radii from a start within these leads, so no mission is solved).
  NavigationRun other = SmallRun(dir);
  other.missions = 2;
  other.options.set_missions(2);
  other.generation.target_radius_deg = 5;
  other.generation.max_attempts = 3;
  other.options.set_target_radius_deg(5);
  auto ok = RunNavigation(other, &recs);
  ASSERT_TRUE(ok.ok()) << ok.status();
  EXPECT_EQ(ok->skipped_infeasible(), 2);
  EXPECT_EQ(ok->missions(), 0);
  EXPECT_TRUE(recs.empty());
  EXPECT_TRUE(fs::exists(dir + "/options.json"));
}

// Hand-made records with known ratios: TTR 10 h over arrivals of 10, 8 and 12.5 h (ratios 1,
// 1.25, 0.8), leads 20, 10 and 10 h; naive is 5 % faster on the first, 1 % on the second, and
// fails on the third.
TEST(Navigation, HindsightConsistencyCountsRatiosAndNaiveWins) {
  std::vector<evalpb::MissionRecord> recs(3);
  const double arrival[] = {10, 8, 12.5}, lead[] = {20, 10, 10};
  const double naive[] = {9.5, 7.92, 0};
  for (int i = 0; i < 3; ++i) {
    recs[i].set_hindsight_ttr_hours(10);
    recs[i].set_lead_hours(lead[i]);
    recs[i].mutable_hindsight()->set_status("success");
    recs[i].mutable_hindsight()->set_travel_time_hours(arrival[i]);
    evalpb::ControllerRun* n = recs[i].add_runs();
    n->set_controller("naive");
    n->set_status(i < 2 ? "success" : "timeout");
    n->set_travel_time_hours(naive[i]);
  }
  const evalpb::HindsightConsistency c = HindsightConsistencyOf(recs);
  EXPECT_EQ(c.missions(), 3);
  EXPECT_DOUBLE_EQ(c.ttr_over_arrival_median(), 1.0);
  EXPECT_DOUBLE_EQ(c.ttr_over_arrival_min(), 0.8);
  EXPECT_DOUBLE_EQ(c.ttr_over_arrival_max(), 1.25);
  EXPECT_DOUBLE_EQ(c.ttr_over_arrival_p90(), 1.0 + 0.8 * 0.25);  // type 7: 1 + 0.8 (1.25 - 1)
  EXPECT_DOUBLE_EQ(c.ttr_over_lead_median(), 1.0);
  EXPECT_DOUBLE_EQ(c.ttr_over_lead_max(), 1.0);
  EXPECT_EQ(c.naive_faster_missions(), 1);
  EXPECT_DOUBLE_EQ(c.naive_faster_fraction(), 1.0 / 3);
  // Without a naive run the fraction is NaN, not 0.
  for (auto& r : recs) r.clear_runs();
  EXPECT_TRUE(std::isnan(HindsightConsistencyOf(recs).naive_faster_fraction()));
}

TEST(Navigation, UnknownControllerIsAnInvalidArgument) {
  NavigationRun run = SmallRun(test::TestTempDir() + "/run");
  run.controllers = {"mtr", "teleport"};
  std::vector<evalpb::MissionRecord> recs;
  auto r = RunNavigation(run, &recs);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace hh::eval
