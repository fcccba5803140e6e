// Navigation evaluation (issue 5 §3, §6): generated missions are feasible (every one is reached
// by best in hindsight, checked by an independent closed loop that replans on the truth every
// day), starts respect the region, window and land distance, generation is deterministic per
// index; the run resumes from a torn journal with identical records; the mission forecast RMSE
// against hand-made forecasts; report files.
#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "server/bathy/distance.h"
#include "server/eval/missions.h"
#include "server/eval/navigation.h"
#include "server/eval/report.h"
#include "server/geo/sphere.h"
#include "server/sim/controllers.h"
#include "server/synth/synthetic_ocean.h"

namespace hh::eval {
namespace {

namespace fs = std::filesystem;
constexpr double kT0 = 1704067200.0;  // 2024-01-01T00:00:00Z

SyntheticOceanOptions SmallOcean() {
  SyntheticOceanOptions o;
  o.lon0_deg = -88;
  o.lat0_deg = 23;
  o.lon1_deg = -85;
  o.lat1_deg = 26;
  // 0.05 deg: at 0.1 deg the solver's TTR on this jet-and-eddy field is off by up to 2x (the
  // closed loop still arrives); see docs/results.md.
  o.resolution_deg = 0.05;
  o.days = 8;
  o.seed = 3;
  // A land block in the north-west corner, so starts must keep their distance from it.
  auto g = SyntheticOceanGrid(o);
  EXPECT_TRUE(g.ok());
  o.land_mask.assign(g->size(), 0);
  for (int j = 0; j < g->nlat; ++j)
    for (int i = 0; i < g->nlon; ++i)
      if (g->lon_deg(i) < -87.3 && g->lat_deg(j) > 25.2) o.land_mask[g->index(i, j)] = 1;
  return o;
}

std::shared_ptr<const FlowField> Truth() {
  static auto* truth = [] {
    auto f = SynthesizeTruth(SmallOcean());
    EXPECT_TRUE(f.ok()) << f.status();
    return new std::shared_ptr<const FlowField>(std::make_shared<const FlowField>(*std::move(f)));
  }();
  return *truth;
}

MissionGenOptions Gen() {
  MissionGenOptions g;
  g.lon0_deg = -87.8;
  g.lat0_deg = 23.2;
  g.lon1_deg = -85.2;
  g.lat1_deg = 25.8;
  g.window_start_unix_s = kT0;
  g.window_end_unix_s = kT0 + 36 * 3600;
  g.seed = 7;
  g.min_land_distance_km = 30;
  g.u_max_mps = 0.1;
  g.lead_min_s = 20 * 3600;
  g.lead_max_s = 60 * 3600;
  g.t_max_s = 100 * 3600;
  g.solver.scheme = SpatialScheme::kWeno3;
  g.solver.output_interval_s = 1800;
  return g;
}

class ConstantControl : public sim::Controller {
 public:
  explicit ConstantControl(sim::Control c) : c_(c) {}
  std::string name() const override { return "constant"; }
  absl::Status OnForecast(const sim::ForecastCycle&, const sim::Mission&) override {
    return absl::OkStatus();
  }
  sim::Control Decide(const sim::VesselState&, const sim::Mission&) override { return c_; }

 private:
  sim::Control c_;
};

TEST(MissionGeneration, EveryMissionIsReachedByBestInHindsightAndRespectsTheDraw) {
  auto truth = Truth();
  const MissionGenOptions g = Gen();
  auto nodes = StartNodes(*truth, g);
  ASSERT_TRUE(nodes.ok()) << nodes.status();
  const std::vector<float> land_km = DistanceToObstacleKm(truth->grid(), truth->land_mask());
  const double radius_m = 0.1 * kDegToRad * kEarthRadiusM;
  for (int i = 0; i < 6; ++i) {
    auto m = GenerateMission(*truth, *nodes, g, i);
    ASSERT_TRUE(m.ok()) << m.status();
    const sim::Mission& ms = m->mission;
    EXPECT_GE(ms.start_unix_s, g.window_start_unix_s);
    EXPECT_LE(ms.start_unix_s, g.window_end_unix_s);
    // Within half a cell of a region node that is >= 30 km from land.
    EXPECT_GE(ms.start_lon_deg, g.lon0_deg - 0.05);
    EXPECT_LE(ms.start_lat_deg, g.lat1_deg + 0.05);
    const LonLatGrid& grid = truth->grid();
    const int ni = static_cast<int>(std::lround(grid.FracLon(ms.start_lon_deg)));
    const int nj = static_cast<int>(std::lround(grid.FracLat(ms.start_lat_deg)));
    EXPECT_GE(land_km[grid.index(ni, nj)], 30.0f);
    EXPECT_NEAR(ms.target.radius_m, radius_m, 1e-6);
    EXPECT_GE(GreatCircleDistanceM(ms.start_lon_deg, ms.start_lat_deg, ms.target.lon_deg,
                                   ms.target.lat_deg),
              2 * radius_m);
    EXPECT_GE(m->lead_s, g.lead_min_s);
    EXPECT_LE(m->lead_s, g.lead_max_s);
    // The target is in the true forward reachable set at `lead`: the recorded constant control,
    // integrated on the truth from the start for `lead`, ends on the target centre.
    EXPECT_GE(m->path_control.thrust_fraction, 0.0);
    EXPECT_LE(m->path_control.thrust_fraction, 1.0);
    sim::Mission path = ms;
    path.t_max_s = m->lead_s;
    path.target = TargetDisk{ms.start_lon_deg + 180, -ms.start_lat_deg, 1.0};  // never reached
    ConstantControl walker(m->path_control);
    sim::TruthSource ignored(truth);
    auto walked = sim::Simulate(path, *truth, ignored, walker, g.sim);
    ASSERT_TRUE(walked.ok()) << walked.status();
    EXPECT_EQ(walked->status, sim::Status::kTimeout) << "the path stranded or left the domain";
    EXPECT_LT(GreatCircleDistanceM(walked->track.back().lon_deg, walked->track.back().lat_deg,
                                   ms.target.lon_deg, ms.target.lat_deg),
              1.0);
    // (The solver's TTR to it may exceed the lead: on this small, jet-crossed domain its
    // dissipation and edge closures make TTR long; best in hindsight still arrives.)
    EXPECT_EQ(m->hindsight.status, sim::Status::kSuccess);
    // Independent check: MTR replanning every day on the truth reaches it too.
    sim::TruthSource truth_source(truth);
    sim::MtrController mtr(g.solver);
    auto r = sim::Simulate(ms, *truth, truth_source, mtr, g.sim);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->status, sim::Status::kSuccess) << "mission " << i;
    EXPECT_NEAR(r->arrival_unix_s, m->hindsight.arrival_unix_s, 0.05 * m->hindsight_ttr_s + 1800);
  }
}

TEST(MissionGeneration, IsDeterministicPerIndexAndIndicesDiffer) {
  auto truth = Truth();
  const MissionGenOptions g = Gen();
  auto nodes = StartNodes(*truth, g);
  ASSERT_TRUE(nodes.ok());
  auto a = GenerateMission(*truth, *nodes, g, 4);
  auto b = GenerateMission(*truth, *nodes, g, 4);
  auto c = GenerateMission(*truth, *nodes, g, 5);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a->mission.start_lon_deg, b->mission.start_lon_deg);
  EXPECT_EQ(a->mission.target.lat_deg, b->mission.target.lat_deg);
  EXPECT_EQ(a->hindsight.arrival_unix_s, b->hindsight.arrival_unix_s);
  EXPECT_NE(a->mission.start_lon_deg, c->mission.start_lon_deg);
}

TEST(MissionGeneration, RegionWithoutFarWaterFailsClearly) {
  MissionGenOptions g = Gen();
  g.lon0_deg = -88;
  g.lon1_deg = -87.4;
  g.lat0_deg = 25.3;
  g.lat1_deg = 26;  // inside the land block
  auto nodes = StartNodes(*Truth(), g);
  EXPECT_EQ(nodes.status().code(), absl::StatusCode::kFailedPrecondition);
}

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
  const std::string base = testing::TempDir() + "/eval_nav_resume";
  fs::remove_all(base);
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
  const std::string dir = testing::TempDir() + "/eval_nav_mismatch";
  fs::remove_all(dir);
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

TEST(Navigation, UnknownControllerIsAnInvalidArgument) {
  NavigationRun run = SmallRun(testing::TempDir() + "/eval_nav_unknown");
  run.controllers = {"mtr", "teleport"};
  std::vector<evalpb::MissionRecord> recs;
  auto r = RunNavigation(run, &recs);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace hh::eval
